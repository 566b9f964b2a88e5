//! Wavefront OBJ meshes, read with `tobj` and flattened to triangles.

use glam::Vec3;
use std::path::Path;

/// The triangles of every model in the OBJ file at `path` (faces are triangulated,
/// materials and normals ignored), or a message saying why it cannot be read.
pub fn load_obj(path: &Path) -> Result<Vec<[Vec3; 3]>, String> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj(path, &opts)
        .map_err(|e| format!("cannot load OBJ file {}: {e}", path.display()))?;
    let mut tris = Vec::new();
    for m in &models {
        let pos = &m.mesh.positions;
        let vertex = |i: u32| -> Option<Vec3> {
            let i = i as usize * 3;
            Some(Vec3::new(*pos.get(i)?, *pos.get(i + 1)?, *pos.get(i + 2)?))
        };
        for f in m.mesh.indices.chunks_exact(3) {
            let (a, b, c) = (vertex(f[0]), vertex(f[1]), vertex(f[2]));
            let (Some(a), Some(b), Some(c)) = (a, b, c) else {
                return Err(format!(
                    "OBJ file {}: model \"{}\" has a face with a vertex index out of range",
                    path.display(),
                    m.name
                ));
            };
            if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                return Err(format!(
                    "OBJ file {}: model \"{}\" has a non-finite vertex",
                    path.display(),
                    m.name
                ));
            }
            tris.push([a, b, c]);
        }
    }
    Ok(tris)
}

//! `photonscope export`: the scene written for another renderer (pbrt-v4, Mitsuba 3), so
//! that its images can be checked against photonscope's with `photonscope check`.
//!
//! The scene is first put into a neutral form ([`Exported`]): the camera, the lights, the
//! materials and every object as a sphere or a list of triangles (planes become large
//! quads, OBJ meshes their transformed triangles). Each writer then spells that form in
//! its renderer's format. What has no exact equivalent is said in a warning that the
//! command prints (and `--strict` turns into an error): the seed's ambient term, glossy
//! lobes (the nearest microfacet conductor), tinted glass, coloured mirrors in pbrt-v4.

pub mod mitsuba;
pub mod pbrt;

use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_core::light::Light;
use photonscope_core::material::{Material, Rgb};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use serde_json::Value;
use std::path::Path;

/// A plane becomes a square quad this many scene diagonals wide.
pub const PLANE_SIZE: f32 = 1000.0;

/// An object's surface in the neutral form.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
    /// Triangles, with per-corner normals for a smooth mesh.
    Triangles {
        /// Corners.
        p: Vec<[Vec3; 3]>,
        /// Corner normals, when every triangle has them.
        n: Option<Vec<[Vec3; 3]>>,
    },
}

/// One object: its surface and its material's index.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// What the scene file calls it ("plane", "mesh", ...).
    pub kind: String,
    /// The surface.
    pub shape: Shape,
    /// Index into [`Scene::materials`].
    pub material: usize,
}

/// The scene in the neutral form both writers read.
pub struct Exported<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its settings (image size, depth).
    pub settings: &'a Settings,
    /// Samples per pixel to ask for.
    pub spp: u32,
    /// The objects of the scene file, in order.
    pub objects: Vec<Object>,
    /// Notes on documented translations (planes as quads).
    pub notes: Vec<String>,
}

fn vec3(v: &Value) -> Option<Vec3> {
    let a = v.as_array()?;
    if a.len() != 3 {
        return None;
    }
    Some(Vec3::new(
        a[0].as_f64()? as f32,
        a[1].as_f64()? as f32,
        a[2].as_f64()? as f32,
    ))
}

/// Two unit vectors that make a right-handed frame with unit `n`.
fn tangents(n: Vec3) -> (Vec3, Vec3) {
    let a = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let t = n.cross(a).normalize();
    (t, n.cross(t))
}

/// Reads the scene file's objects (the loaded `scene` has validated them) into the
/// neutral form.
pub fn neutral<'a>(
    path: &Path,
    scene: &'a Scene,
    settings: &'a Settings,
    spp: u32,
) -> Result<Exported<'a>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
    let top: Value = serde_json::from_str(&text)
        .map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    let objs = top["objects"].as_array().cloned().unwrap_or_default();
    let size = PLANE_SIZE * scene.bounds().extent().length().max(1.0);
    let mut objects = Vec::new();
    let mut notes = Vec::new();
    for (i, o) in objs.iter().enumerate() {
        let at = |f: &str| {
            Error::input(format!(
                "{}: objects[{i}].{f}: not readable",
                path.display()
            ))
        };
        let name = o["material"].as_str().unwrap_or("");
        let material = scene
            .material_names
            .iter()
            .position(|m| m == name)
            .ok_or_else(|| at("material"))?;
        let kind = o["type"].as_str().unwrap_or("").to_string();
        let verts = |k: usize| -> Result<Vec<Vec3>> {
            let v: Option<Vec<Vec3>> = o["vertices"]
                .as_array()
                .map(|a| a.iter().filter_map(vec3).collect());
            v.filter(|v| v.len() == k).ok_or_else(|| at("vertices"))
        };
        let shape = match kind.as_str() {
            "sphere" => Shape::Sphere {
                center: vec3(&o["center"]).ok_or_else(|| at("center"))?,
                radius: o["radius"].as_f64().ok_or_else(|| at("radius"))? as f32,
            },
            "triangle" => {
                let v = verts(3)?;
                Shape::Triangles {
                    p: vec![[v[0], v[1], v[2]]],
                    n: None,
                }
            }
            "quad" => {
                let v = verts(4)?;
                Shape::Triangles {
                    p: vec![[v[0], v[1], v[2]], [v[0], v[2], v[3]]],
                    n: None,
                }
            }
            "plane" => {
                let p = vec3(&o["point"]).ok_or_else(|| at("point"))?;
                let n = vec3(&o["normal"]).ok_or_else(|| at("normal"))?.normalize();
                let (t, b) = tangents(n);
                let h = 0.5 * size;
                let c = [
                    p - t * h - b * h,
                    p + t * h - b * h,
                    p + t * h + b * h,
                    p - t * h + b * h,
                ];
                notes.push(format!(
                    "objects[{i}] (plane) is written as a square quad {} units wide centred on its point",
                    photonscope_inspect::text::sig(size as f64)
                ));
                Shape::Triangles {
                    p: vec![[c[0], c[1], c[2]], [c[0], c[2], c[3]]],
                    n: None,
                }
            }
            "mesh" => mesh(path, o, i)?,
            _ => return Err(at("type")),
        };
        objects.push(Object {
            kind,
            shape,
            material,
        });
    }
    Ok(Exported {
        scene,
        settings,
        spp,
        objects,
        notes,
    })
}

fn mesh(path: &Path, o: &Value, i: usize) -> Result<Shape> {
    let file = o["obj"].as_str().unwrap_or("");
    let obj_path = path.parent().unwrap_or(Path::new(".")).join(file);
    let m =
        photonscope_core::load::load_obj_limited(&obj_path, photonscope_core::load::MAX_OBJ_BYTES)
            .map_err(|e| Error::input(format!("{}: objects[{i}].obj: {e}", path.display())))?;
    let scale = o["scale"].as_f64().unwrap_or(1.0) as f32;
    let translate = vec3(&o["translate"]).unwrap_or(Vec3::ZERO);
    let mut p = Vec::new();
    let mut n = Vec::new();
    let mut smooth = true;
    for (tri, normals) in m.iter() {
        p.push(tri.map(|v| v * scale + translate));
        match normals {
            Some(nn) => n.push(nn),
            None => smooth = false,
        }
    }
    Ok(Shape::Triangles {
        p,
        n: smooth.then_some(n),
    })
}

impl Exported<'_> {
    /// What has no exact equivalent in the target renderer, one sentence each.
    pub fn common_warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        for (name, m) in self.scene.material_names.iter().zip(&self.scene.materials) {
            match m {
                Material::Diffuse { ambient, .. } if ambient.max_element() > 0.0 => w.push(format!(
                    "material {name}: the ambient term {} has no equivalent and is dropped (only the seed methods add it)",
                    rgb_text(*ambient)
                )),
                Material::Glossy { roughness, .. } => w.push(format!(
                    "material {name}: the modified Phong lobe (roughness {roughness}) is written as its nearest equivalent, a rough conductor of microfacet α = roughness (Beckmann in Mitsuba, Trowbridge–Reitz in pbrt-v4; Walter et al. 2007: α = √(2/(e + 2)))"
                )),
                Material::Glass { tint, .. } if *tint != Rgb::ONE => w.push(format!(
                    "material {name}: the glass tint {} is written as the specular transmittance where the format has one (Mitsuba) and dropped otherwise (pbrt-v4)",
                    rgb_text(*tint)
                )),
                _ => {}
            }
        }
        w
    }

    /// The point lights' intensity I = Φ / (4π) (W/sr), which both formats ask for.
    pub fn intensity(power: Rgb) -> Rgb {
        power / (4.0 * std::f32::consts::PI)
    }

    /// An area light's two triangles, wound so that their normal is the light's.
    pub fn light_triangles(l: &Light) -> Option<[[Vec3; 3]; 2]> {
        match *l {
            Light::Area {
                corner,
                edge_u,
                edge_v,
                ..
            } => {
                let (a, b, c, d) = (
                    corner,
                    corner + edge_u,
                    corner + edge_u + edge_v,
                    corner + edge_v,
                );
                if edge_u.cross(edge_v).dot(l.normal()) >= 0.0 {
                    Some([[a, b, c], [a, c, d]])
                } else {
                    Some([[a, c, b], [a, d, c]])
                }
            }
            Light::Point { .. } => None,
        }
    }

    /// The camera: eye, target and up, and the vertical field of view in degrees.
    pub fn camera(&self) -> (Vec3, Vec3, Vec3, f32) {
        let c = &self.scene.camera;
        (c.eye, c.eye + c.forward, c.up, c.fov_deg)
    }
}

/// What a writer returns: the scene text, the side files (name, bytes) and the warnings.
pub type Written = (String, Vec<(String, Vec<u8>)>, Vec<String>);

/// "[r, g, b]".
pub fn rgb_text(c: Rgb) -> String {
    format!("[{}, {}, {}]", c.x, c.y, c.z)
}

/// Writes the export of `scene` for `target` into `out` (and its side files next to it),
/// returning the warnings and notes to print.
pub fn export(
    path: &Path,
    scene: &Scene,
    settings: &Settings,
    target: crate::cli::ExportTarget,
    out: &Path,
    spp: u32,
    strict: bool,
) -> Result<Vec<String>> {
    let ex = neutral(path, scene, settings, spp)?;
    let stem = out
        .file_stem()
        .map_or("scene".to_string(), |s| s.to_string_lossy().to_string());
    let (text, side, warnings) = match target {
        crate::cli::ExportTarget::PbrtV4 => pbrt::write(&ex, &stem),
        crate::cli::ExportTarget::Mitsuba3 => mitsuba::write(&ex, &stem),
    };
    if strict && !warnings.is_empty() {
        return Err(Error::input(format!(
            "{}: does not translate exactly (--strict): {}",
            path.display(),
            warnings.join("; ")
        )));
    }
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    for (name, bytes) in &side {
        photonscope_core::output::write_atomic(&dir.join(name), bytes)?;
    }
    photonscope_core::output::write_atomic(out, text.as_bytes())?;
    let mut lines: Vec<String> = warnings
        .into_iter()
        .map(|w| format!("warning: {w}"))
        .collect();
    lines.extend(ex.notes.iter().map(|n| format!("note: {n}")));
    lines.extend(
        side.iter()
            .map(|(n, _)| format!("wrote {}", dir.join(n).display())),
    );
    Ok(lines)
}

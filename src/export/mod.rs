//! `photonscope export`: the scene written for another renderer (pbrt-v4, Mitsuba 3), so
//! that its images can be checked against photonscope's with `photonscope check`.
//!
//! The scene is first put into a neutral form ([`Exported`]): the camera, the lights, the
//! materials and every object as a sphere or a list of triangles (planes become large
//! quads, OBJ meshes their transformed triangles). Each writer then spells that form in
//! its renderer's format. What has no exact equivalent is said in a warning that the
//! command prints (and `--strict` turns into an error): the seed's ambient term, glossy
//! lobes (the nearest microfacet conductor), tinted glass, coloured mirrors in pbrt-v4,
//! material names that Mitsuba cannot take as ids.
//!
//! Nothing from the scene or the command line can steer the written file: every string
//! is written by its format's quoting rules (or refused), and a comment never ends
//! before its line does. The main file and its side files are written all or nothing
//! ([`photonscope_core::output::FileSet`]), never over the scene or a mesh it reads.

pub mod mitsuba;
pub mod pbrt;

use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_core::input::shown_path;
use photonscope_core::light::Light;
use photonscope_core::load::shown_name;
use photonscope_core::material::{Material, Rgb};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The renderers export writes for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// pbrt-v4's scene format (a .pbrt file, meshes as PLY files beside it).
    PbrtV4,
    /// Mitsuba 3's XML scene format (meshes as OBJ files beside it).
    Mitsuba3,
}

impl Format {
    /// The main file's usual extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::PbrtV4 => "pbrt",
            Format::Mitsuba3 => "xml",
        }
    }
}

/// What to write, beside the scene.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// The renderer.
    pub format: Format,
    /// Samples per pixel to ask for.
    pub spp: u32,
    /// Refuse what does not translate exactly instead of warning.
    pub strict: bool,
}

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
    /// The files the export reads (the scene file and its OBJ meshes), which it must
    /// never write over.
    pub inputs: Vec<PathBuf>,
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

/// Reads the objects of the scene file `path`, whose text `source` the loaded `scene`
/// was parsed from (and validated by), into the neutral form.
pub fn neutral<'a>(
    path: &Path,
    source: &str,
    scene: &'a Scene,
    settings: &'a Settings,
    spp: u32,
) -> Result<Exported<'a>> {
    let top: Value = serde_json::from_str(source)
        .map_err(|e| Error::input(format!("{}: {e}", shown_path(path))))?;
    let objs = top["objects"].as_array().cloned().unwrap_or_default();
    let size = PLANE_SIZE * scene.bounds().extent().length().max(1.0);
    let mut objects = Vec::new();
    let mut notes = Vec::new();
    let mut inputs = vec![path.to_path_buf()];
    for (i, o) in objs.iter().enumerate() {
        let at = |f: &str| {
            Error::input(format!(
                "{}: objects[{i}].{f}: not readable",
                shown_path(path)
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
            "mesh" => mesh(path, o, i, &mut inputs)?,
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
        inputs,
    })
}

fn mesh(path: &Path, o: &Value, i: usize, inputs: &mut Vec<PathBuf>) -> Result<Shape> {
    let file = o["obj"].as_str().unwrap_or("");
    let obj_path = path.parent().unwrap_or(Path::new(".")).join(file);
    let m =
        photonscope_core::load::load_obj_limited(&obj_path, photonscope_core::load::MAX_OBJ_BYTES)
            .map_err(|e| Error::input(format!("{}: objects[{i}].obj: {e}", shown_path(path))))?;
    inputs.push(obj_path);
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
            let name = shown_name(name);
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

/// Writes the export of `scene` (parsed from the text `source` of the scene file `path`)
/// into `out` and its side files beside it, all or nothing, returning the warnings and
/// notes to print. No mesh is read before `out` is known to name a file in an existing
/// folder, and nothing is written over the scene file or a mesh it reads.
pub fn export(
    path: &Path,
    source: &str,
    scene: &Scene,
    settings: &Settings,
    out: &Path,
    opts: Options,
) -> Result<Vec<String>> {
    let stem = output_stem(path, out, opts.format)?;
    photonscope_core::output::check_folder_exists(out)?;
    let ex = neutral(path, source, scene, settings, opts.spp)?;
    let (text, side, warnings) = match opts.format {
        Format::PbrtV4 => pbrt::write(&ex, &stem),
        Format::Mitsuba3 => mitsuba::write(&ex, &stem).map_err(|why| {
            Error::input(format!(
                "{}: {why}; choose another name (nothing was written)",
                shown_path(out)
            ))
        })?,
    };
    if opts.strict && !warnings.is_empty() {
        return Err(Error::input(format!(
            "{}: does not translate exactly (--strict): {}",
            shown_path(path),
            warnings.join("; ")
        )));
    }
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut files: Vec<(PathBuf, &[u8])> = side
        .iter()
        .map(|(n, b)| (dir.join(n), b.as_slice()))
        .collect();
    files.push((out.to_path_buf(), text.as_bytes()));
    for (target, _) in &files {
        if let Some(input) = ex
            .inputs
            .iter()
            .find(|i| photonscope_core::output::same_file(target, i))
        {
            let what = if input == path {
                "the scene file".to_string()
            } else {
                format!("the mesh {}", shown_path(input))
            };
            return Err(Error::input(format!(
                "{}: the export would write {} over {what}, which it reads; choose another output name (nothing was written)",
                shown_path(out),
                shown_path(target)
            )));
        }
    }
    let mut set = photonscope_core::output::FileSet::new();
    for (target, bytes) in &files {
        set.add(target, bytes)?;
    }
    set.commit()?;
    let mut lines: Vec<String> = warnings
        .into_iter()
        .map(|w| format!("warning: {w}"))
        .collect();
    lines.extend(ex.notes.iter().map(|n| format!("note: {n}")));
    lines.extend(
        files
            .iter()
            .map(|(p, _)| format!("wrote {}", shown_path(p))),
    );
    Ok(lines)
}

/// The name the side files (and pbrt's film) are named after: `out`'s file name without
/// its extension. Refused: an output that is a folder (or names one), and a name that is
/// not UTF-8, which the written file could not spell.
fn output_stem(scene: &Path, out: &Path, format: Format) -> Result<String> {
    let ends_in_slash = out
        .as_os_str()
        .to_string_lossy()
        .ends_with(['/', std::path::MAIN_SEPARATOR]);
    let is_dir = out.is_dir();
    if is_dir || out.file_name().is_none() || ends_in_slash {
        let example = out.join(format!(
            "{}.{}",
            scene
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy()),
            format.extension()
        ));
        return Err(Error::io(
            out,
            "write",
            std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                format!(
                    "it {} a folder, not a file; name the file to write in it (such as {}); nothing was written",
                    if is_dir { "is" } else { "names" },
                    shown_path(&example)
                ),
            ),
        ));
    }
    let name = out.file_stem().unwrap_or_default();
    name.to_str().map(str::to_string).ok_or_else(|| {
        Error::input(format!(
            "{}: the output's name is not valid UTF-8, and the exported scene names its files after it; choose another name (nothing was written)",
            shown_path(out)
        ))
    })
}

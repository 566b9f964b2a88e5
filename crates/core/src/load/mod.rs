//! Reading a scene file: JSON syntax, then every field checked and converted, with
//! errors of the form `FILE:LINE:COL: FIELD: what is wrong`.

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::geometry::{Aabb, Geometry, Plane, Shape, Sphere, Tag, Triangle};
use crate::input::locate::{
    duplicate_key, join_key, line_col, locate, parse_path, quoted, written_at,
};
use crate::input::{shown_path, InputFile, BOM};
use crate::light::Light;
use crate::material::{Material, Rgb};
use crate::scene::{ObjectInfo, Scene, SpecularTarget, TargetShape};
use crate::settings::{CacheSettings, Settings};
use glam::Vec3;
use serde_json::{Map, Value};
use std::fmt::Display;
use std::path::Path;

/// Largest scene file read, in bytes. Scene files describe objects and settings; the
/// geometry of big meshes lives in OBJ files, which have their own limit.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// Reads and validates the scene file at `path`.
pub fn load_scene(path: &Path) -> Result<(Scene, Settings)> {
    load_scene_with(path, obj::MAX_OBJ_BYTES)
}

/// [`load_scene`], reading OBJ files of at most `obj_limit` bytes (the memory budget's).
pub fn load_scene_with(path: &Path, obj_limit: u64) -> Result<(Scene, Settings)> {
    parse_scene_with(path, &read_scene_source(path)?, obj_limit)
}

/// The text of the scene file at `path`, read as every command reads it: a regular file
/// of at most [`MAX_SCENE_BYTES`], valid UTF-8, a leading byte-order mark skipped.
pub fn read_scene_source(path: &Path) -> Result<String> {
    let bytes = InputFile::open(path, "scene file")?.read_all(MAX_SCENE_BYTES, "")?;
    // A UTF-8 byte-order mark (some Windows editors write one) is not part of the JSON;
    // positions in messages count from the character after it.
    let bytes = match bytes.strip_prefix(BOM) {
        Some(rest) => rest.to_vec(),
        None => bytes,
    };
    String::from_utf8(bytes).map_err(|e| {
        let (line, col) = line_col_bytes(e.as_bytes(), e.utf8_error().valid_up_to());
        Error::input(format!(
            "{}:{line}:{col}: invalid UTF-8 in the scene file",
            shown_path(path)
        ))
    })
}

fn line_col_bytes(b: &[u8], offset: usize) -> (usize, usize) {
    line_col(&String::from_utf8_lossy(&b[..offset.min(b.len())]), offset)
}

/// Validates scene text `source`, naming `path` in errors and resolving OBJ paths
/// relative to it. The steps, in order: JSON syntax and duplicate keys, camera,
/// materials, lights, objects, the area lights' surfaces, the values derived from all
/// of them (bounds, default radii), then the photon and render settings.
pub fn parse_scene(path: &Path, source: &str) -> Result<(Scene, Settings)> {
    parse_scene_with(path, source, obj::MAX_OBJ_BYTES)
}

/// [`parse_scene`], reading OBJ files of at most `obj_limit` bytes.
pub fn parse_scene_with(path: &Path, source: &str, obj_limit: u64) -> Result<(Scene, Settings)> {
    let cx = Ctx {
        file: path,
        source,
        obj_limit,
    };
    let root = cx.syntax()?;
    let top = cx.object(
        &root,
        "",
        "the scene",
        &[
            "camera",
            "lights",
            "materials",
            "objects",
            "photons",
            "render",
            "sppm",
        ],
    )?;
    let cam = cx.object(
        cx.get(top, "", "camera")?,
        "camera",
        "the camera",
        CAMERA_KEYS,
    )?;
    let camera = cx.camera(cam)?;
    let mut read = cx.settings_in(cam, "camera")?;
    let (mut materials, mut material_names) = cx.materials(top)?;
    let lights = cx.lights(top)?;
    let mut parts = cx.objects(top, &materials, &material_names)?;
    let file_objects = parts.objects.len();
    add_light_surfaces(&lights, &mut materials, &mut material_names, &mut parts);
    let geometry = Geometry::with_normals(parts.shapes, parts.normals, parts.planes);
    let scene = Scene {
        path: path.to_path_buf(),
        camera,
        lights,
        materials,
        material_names,
        objects: parts.objects,
        file_objects,
        geometry,
        specular_targets: parts.specular_targets,
        planted: Default::default(),
    };
    let diag = cx.scene_size(&scene, top)?;
    read.extend(cx.settings_section(top.get("photons"), "photons", "the photon settings")?);
    read.extend(cx.settings_section(top.get("render"), "render", "the render settings")?);
    read.extend(cx.settings_section(top.get("sppm"), "sppm", "the sppm settings")?);
    let mut settings = crate::settings_table::defaults(diag);
    for (spec, v) in read {
        (spec.set)(&mut settings, v);
    }
    cx.check_spacings(top.get("photons"), &settings.photons.cache)?;
    Ok((scene, settings))
}

/// The surfaces and targets that the scene file's "objects" became.
#[derive(Default)]
struct Parts {
    shapes: Vec<(Shape, Tag)>,
    /// Vertex normals of the smooth triangles, by index into `shapes`.
    normals: Vec<(usize, [Vec3; 3])>,
    planes: Vec<(Plane, Tag)>,
    objects: Vec<ObjectInfo>,
    specular_targets: Vec<SpecularTarget>,
}

/// Area lights are surfaces too: they are seen by the camera and absorb photons. Each
/// gets an emitter material and two triangles after the file's objects.
fn add_light_surfaces(
    lights: &[Light],
    materials: &mut Vec<Material>,
    material_names: &mut Vec<String>,
    parts: &mut Parts,
) {
    let file_objects = parts.objects.len();
    for (k, l) in lights.iter().enumerate() {
        if let Light::Area {
            corner,
            edge_u,
            edge_v,
            radiance,
        } = l
        {
            let material = materials.len() as u32;
            materials.push(Material::Emitter {
                radiance: *radiance,
            });
            material_names.push(format!("light {k}"));
            let tag = Tag {
                object: (file_objects + k) as u32,
                material,
            };
            let (a, b, c, d) = (
                *corner,
                *corner + *edge_u,
                *corner + *edge_u + *edge_v,
                *corner + *edge_v,
            );
            for t in [Triangle::new(a, b, c), Triangle::new(a, c, d)]
                .into_iter()
                .flatten()
            {
                parts.shapes.push((Shape::Triangle(t), tag));
            }
            parts.objects.push(ObjectInfo {
                kind: "area light",
                material,
                primitives: 2,
            });
        } else {
            parts.objects.push(ObjectInfo {
                kind: "point light",
                material: u32::MAX,
                primitives: 0,
            });
        }
    }
}

/// The largest index of refraction accepted (and 1/MAX_IOR the smallest). Real
/// materials lie between 1 and about 4 (germanium); far outside, the squared relative
/// index in the Fresnel and refraction formulas overflows a 32-bit float.
pub const MAX_IOR: f32 = 16.0;

const CAMERA_KEYS: &[&str] = &["eye", "look_at", "up", "fov_deg", "width", "height", "spp"];

/// What one entry of "objects" became.
struct Built {
    kind: &'static str,
    material: u32,
    shapes: Vec<Shape>,
    /// Vertex normals of the smooth triangles, by index into `shapes`.
    normals: Vec<(usize, [Vec3; 3])>,
    plane: Option<Plane>,
    vertices: Vec<Vec3>,
}

struct Ctx<'a> {
    file: &'a Path,
    source: &'a str,
    obj_limit: u64,
}

fn join(path: &str, key: &str) -> String {
    join_key(path, key)
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

mod obj;
mod settings;
mod values;
mod world;

pub use crate::input::locate::shown_name;
pub use obj::{load_obj_limited, MAX_OBJ_BYTES};

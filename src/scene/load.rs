//! Reading a scene file: JSON syntax, then every field checked and converted, with
//! errors of the form `FILE:LINE:COL: FIELD: what is wrong`.

use super::locate::{duplicate_key, join_key, line_col, locate, parse_path, quoted, written_at};
use super::obj::load_obj_limited;
use super::{ObjectInfo, Scene, SpecularTarget, TargetShape};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::geometry::{Aabb, Geometry, Plane, Shape, Sphere, Tag, Triangle};
use crate::light::Light;
use crate::material::{Material, Rgb};
use crate::settings::{
    CacheSettings, Estimator, Filter, Method, PhotonSettings, RenderSettings, Settings,
};
use glam::Vec3;
use serde_json::{Map, Value};
use std::fmt::Display;
use std::path::Path;

/// Default global photons emitted.
pub const DEFAULT_GLOBAL_PHOTONS: u64 = 200_000;
/// Default caustic photons emitted.
pub const DEFAULT_CAUSTIC_PHOTONS: u64 = 100_000;
/// Default maximum global gather radius, as a fraction of the scene's bounding-box diagonal.
pub const DEFAULT_RADIUS_FRACTION: f32 = 0.05;
/// Default maximum caustic gather radius, as a fraction of the scene's diagonal.
pub const DEFAULT_CAUSTIC_RADIUS_FRACTION: f32 = 0.01;
/// Default error bound a of the irradiance cache (Ward et al. 1988 suggest 0.1 to 0.3).
pub const DEFAULT_CACHE_ERROR: f32 = 0.2;
/// Default smallest radius of validity of a cache record, as a fraction of the diagonal.
pub const DEFAULT_CACHE_MIN_SPACING_FRACTION: f32 = 0.005;
/// Default largest radius of validity of a cache record, as a fraction of the diagonal.
pub const DEFAULT_CACHE_MAX_SPACING_FRACTION: f32 = 0.1;

/// Largest scene file read, in bytes. Scene files describe objects and settings; the
/// geometry of big meshes lives in OBJ files, which have their own limit.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// Reads and validates the scene file at `path`.
pub fn load_scene(path: &Path) -> Result<(Scene, Settings)> {
    load_scene_with(path, super::obj::MAX_OBJ_BYTES)
}

/// [`load_scene`], reading OBJ files of at most `obj_limit` bytes (the memory budget's).
pub fn load_scene_with(path: &Path, obj_limit: u64) -> Result<(Scene, Settings)> {
    let bytes = read_limited(path, MAX_SCENE_BYTES, "scene file", "")
        .map_err(|e| Error::input(format!("{}: {e}", shown_path(path))))?;
    // A UTF-8 byte-order mark (some Windows editors write one) is not part of the JSON;
    // positions in messages count from the character after it.
    let bytes = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
        Some(rest) => rest.to_vec(),
        None => bytes,
    };
    let source = String::from_utf8(bytes).map_err(|e| {
        let (line, col) = line_col_bytes(e.as_bytes(), e.utf8_error().valid_up_to());
        Error::input(format!(
            "{}:{line}:{col}: invalid UTF-8 in the scene file",
            shown_path(path)
        ))
    })?;
    parse_scene_with(path, &source, obj_limit)
}

/// Reads at most `limit` bytes of the regular file at `path`, or says why not. Only
/// regular files are opened: a FIFO, a device such as /dev/zero or a folder is refused
/// before it is opened, so a read can neither hang nor grow without bound.
pub fn read_limited(
    path: &Path,
    limit: u64,
    what: &str,
    flag: &str,
) -> std::result::Result<Vec<u8>, String> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read {what}: {e}"))?;
    if !meta.is_file() {
        return Err(format!("cannot read {what}: it is not a regular file"));
    }
    let too_big =
        |n: u64| format!("the {what} is {n} bytes, more than the limit of {limit} bytes{flag}");
    if meta.len() > limit {
        return Err(too_big(meta.len()));
    }
    let f = std::fs::File::open(path).map_err(|e| format!("cannot read {what}: {e}"))?;
    let mut out = Vec::with_capacity(meta.len() as usize);
    f.take(limit.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(|e| format!("cannot read {what}: {e}"))?;
    if out.len() as u64 > limit {
        return Err(too_big(out.len() as u64));
    }
    Ok(out)
}

/// A path for a message, with control characters escaped.
pub fn shown_path(path: &Path) -> String {
    path.display().to_string().escape_debug().to_string()
}

fn line_col_bytes(b: &[u8], offset: usize) -> (usize, usize) {
    line_col(&String::from_utf8_lossy(&b[..offset.min(b.len())]), offset)
}

/// Validates scene text `source`, naming `path` in errors and resolving OBJ paths
/// relative to it. The steps, in order: JSON syntax and duplicate keys, camera,
/// materials, lights, objects, the area lights' surfaces, the values derived from all
/// of them (bounds, default radii), then the photon and render settings.
pub fn parse_scene(path: &Path, source: &str) -> Result<(Scene, Settings)> {
    parse_scene_with(path, source, super::obj::MAX_OBJ_BYTES)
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
        ],
    )?;
    let cam = cx.object(
        cx.get(top, "", "camera")?,
        "camera",
        "the camera",
        CAMERA_KEYS,
    )?;
    let (camera, width, height, spp) = cx.camera(cam)?;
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
    let photons = cx.photons(top.get("photons"), diag)?;
    let render = cx.render(top.get("render"), width, height, spp)?;
    Ok((
        scene,
        Settings {
            photons,
            render,
            sppm: Default::default(),
        },
    ))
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

impl Ctx<'_> {
    fn err(&self, path: &str, msg: impl Display) -> Error {
        let off = locate(self.source, &parse_path(path)).unwrap_or(0);
        let (line, col) = line_col(self.source, off);
        let field = if path.is_empty() { "(top level)" } else { path };
        Error::input(format!(
            "{}:{line}:{col}: {field}: {msg}",
            shown_path(self.file)
        ))
    }

    /// The value at `path` as the file writes it.
    fn written(&self, path: &str) -> String {
        written_at(
            self.source,
            locate(self.source, &parse_path(path)).unwrap_or(0),
        )
    }

    /// The root value, after JSON syntax and a check for repeated keys.
    fn syntax(&self) -> Result<Value> {
        let root: Value = serde_json::from_str(self.source).map_err(|e| {
            let msg = e.to_string();
            let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
            // serde_json counts columns from 1 but says 0 before the first character.
            Error::input(format!(
                "{}:{}:{}: invalid JSON: {msg}",
                shown_path(self.file),
                e.line().max(1),
                e.column().max(1)
            ))
        })?;
        if let Some((off, path)) = duplicate_key(self.source) {
            let (line, col) = line_col(self.source, off);
            let first = locate(self.source, &parse_path(&path)).unwrap_or(0);
            let (l0, c0) = line_col(self.source, first);
            return Err(Error::input(format!(
                "{}:{line}:{col}: {path}: repeats a key already given at line {l0}, column {c0}; each key may appear once",
                shown_path(self.file)
            )));
        }
        Ok(root)
    }

    fn object<'v>(
        &self,
        v: &'v Value,
        path: &str,
        what: &str,
        allowed: &[&str],
    ) -> Result<&'v Map<String, Value>> {
        let m = v.as_object().ok_or_else(|| {
            self.err(
                path,
                format!("expected an object for {what}, found {}", kind_of(v)),
            )
        })?;
        for k in m.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(self.err(
                    &join(path, k),
                    format!(
                        "unknown field {} in {what}; expected one of: {}",
                        quoted(k),
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(m)
    }

    fn get<'v>(&self, m: &'v Map<String, Value>, path: &str, key: &str) -> Result<&'v Value> {
        m.get(key)
            .ok_or_else(|| self.err(path, format!("missing required field `{key}`")))
    }

    fn number(&self, v: &Value, path: &str) -> Result<f32> {
        let x = v
            .as_f64()
            .ok_or_else(|| self.err(path, format!("expected a number, found {}", kind_of(v))))?;
        let f = x as f32;
        if !f.is_finite() {
            return Err(self.err(
                path,
                format!(
                    "{} is too large for a 32-bit number (at most 3.4e38)",
                    self.written(path)
                ),
            ));
        }
        Ok(f)
    }

    fn positive(&self, v: &Value, path: &str) -> Result<f32> {
        let x = self.number(v, path)?;
        if x > 0.0 && x.is_normal() {
            Ok(x)
        } else if v.as_f64().is_some_and(|x| x > 0.0) {
            Err(self.err(
                path,
                format!(
                    "must be positive, got {}, which is too small for a 32-bit number (below 1.2e-38)",
                    self.written(path)
                ),
            ))
        } else {
            Err(self.err(
                path,
                format!("must be positive, got {}", self.written(path)),
            ))
        }
    }

    /// A positive number no larger than `max`.
    fn positive_at_most(&self, v: &Value, path: &str, max: f32, why: &str) -> Result<f32> {
        let x = self.positive(v, path)?;
        if x <= max {
            Ok(x)
        } else {
            Err(self.err(
                path,
                format!("must be at most {max} ({why}), got {}", self.written(path)),
            ))
        }
    }

    fn uint(&self, v: &Value, path: &str, min: u64, max: u64) -> Result<u64> {
        let n = v.as_u64().ok_or_else(|| {
            self.err(
                path,
                format!(
                    "expected a whole number from {min} to {max}, found {}",
                    self.written(path)
                ),
            )
        })?;
        if n < min || n > max {
            return Err(self.err(
                path,
                format!("must be from {min} to {max}, got {}", self.written(path)),
            ));
        }
        Ok(n)
    }

    fn string<'v>(&self, v: &'v Value, path: &str) -> Result<&'v str> {
        v.as_str()
            .ok_or_else(|| self.err(path, format!("expected a string, found {}", kind_of(v))))
    }

    fn vec3(&self, v: &Value, path: &str) -> Result<Vec3> {
        let a = v.as_array().filter(|a| a.len() == 3).ok_or_else(|| {
            self.err(
                path,
                format!("expected a list of 3 numbers, found {}", kind_of(v)),
            )
        })?;
        Ok(Vec3::new(
            self.number(&a[0], &format!("{path}[0]"))?,
            self.number(&a[1], &format!("{path}[1]"))?,
            self.number(&a[2], &format!("{path}[2]"))?,
        ))
    }

    /// A non-negative RGB triple, at most `max` per channel when given.
    fn color(&self, v: &Value, path: &str, max: Option<f32>) -> Result<Rgb> {
        let c = self.vec3(v, path)?;
        for (i, x) in c.to_array().into_iter().enumerate() {
            if x < 0.0 {
                let p = format!("{path}[{i}]");
                return Err(self.err(
                    &p,
                    format!("must not be negative, got {}", self.written(&p)),
                ));
            }
            if let Some(m) = max {
                if x > m {
                    let p = format!("{path}[{i}]");
                    return Err(self.err(
                        &p,
                        format!("must be at most {m} (a surface cannot reflect more than it receives), got {}", self.written(&p)),
                    ));
                }
            }
        }
        Ok(c)
    }

    fn opt<T>(
        &self,
        m: &Map<String, Value>,
        path: &str,
        key: &str,
        default: T,
        f: impl Fn(&Value, &str) -> Result<T>,
    ) -> Result<T> {
        match m.get(key) {
            Some(v) => f(v, &join(path, key)),
            None => Ok(default),
        }
    }

    fn kind<'v>(&self, m: &'v Map<String, Value>, path: &str, allowed: &[&str]) -> Result<&'v str> {
        let t = self.string(self.get(m, path, "type")?, &join(path, "type"))?;
        if allowed.contains(&t) {
            Ok(t)
        } else {
            Err(self.err(
                &join(path, "type"),
                format!(
                    "unknown type {}; expected one of: {}",
                    quoted(t),
                    allowed.join(", ")
                ),
            ))
        }
    }

    fn camera(&self, m: &Map<String, Value>) -> Result<(Camera, u32, u32, u32)> {
        let p = "camera";
        let eye = self.vec3(self.get(m, p, "eye")?, "camera.eye")?;
        let look_at = self.vec3(self.get(m, p, "look_at")?, "camera.look_at")?;
        let up = self.opt(m, p, "up", Vec3::Y, |v, p| self.vec3(v, p))?;
        let fov = self.opt(m, p, "fov_deg", 40.0, |v, p| self.positive(v, p))?;
        if fov >= 180.0 {
            return Err(self.err(
                "camera.fov_deg",
                format!(
                    "must be below 180 degrees, got {}",
                    self.written("camera.fov_deg")
                ),
            ));
        }
        let width = self.opt(m, p, "width", 512, |v, p| self.uint(v, p, 1, 16384))? as u32;
        let height = self.opt(m, p, "height", 512, |v, p| self.uint(v, p, 1, 16384))? as u32;
        let spp = self.opt(m, p, "spp", 1, |v, p| self.uint(v, p, 1, 65536))? as u32;
        if look_at == eye {
            return Err(self.err("camera.look_at", "must differ from camera.eye"));
        }
        if (look_at - eye).try_normalize().is_none() {
            return Err(self.err(
                "camera.look_at",
                "is too close to (or too far from) camera.eye to give a view direction",
            ));
        }
        let camera = Camera::new(eye, look_at, up, fov).ok_or_else(|| {
            self.err(
                "camera.up",
                "must be non-zero and not parallel to the view direction",
            )
        })?;
        Ok((camera, width, height, spp))
    }

    fn material(&self, v: &Value, path: &str) -> Result<Material> {
        let m = self.object(
            v,
            path,
            "a material",
            &[
                "type",
                "albedo",
                "ambient",
                "reflectance",
                "ior",
                "tint",
                "roughness",
            ],
        )?;
        let kind = self.kind(m, path, &["diffuse", "mirror", "glass", "glossy"])?;
        let allowed: &[&str] = match kind {
            "diffuse" => &["type", "albedo", "ambient"],
            "mirror" => &["type", "reflectance"],
            "glossy" => &["type", "albedo", "roughness"],
            _ => &["type", "ior", "tint"],
        };
        self.object(v, path, &format!("a {kind} material"), allowed)?;
        Ok(match kind {
            "diffuse" => Material::Diffuse {
                albedo: self.opt(m, path, "albedo", Rgb::splat(0.8), |v, p| {
                    self.color(v, p, Some(1.0))
                })?,
                ambient: self.opt(m, path, "ambient", Rgb::ZERO, |v, p| self.color(v, p, None))?,
            },
            "mirror" => Material::Mirror {
                reflectance: self.opt(m, path, "reflectance", Rgb::ONE, |v, p| {
                    self.color(v, p, Some(1.0))
                })?,
            },
            "glossy" => Material::Glossy {
                albedo: self.opt(m, path, "albedo", Rgb::splat(0.8), |v, p| {
                    self.color(v, p, Some(1.0))
                })?,
                roughness: self.opt(m, path, "roughness", 0.3, |v, p| {
                    let r = self.number(v, p)?;
                    if (0.01..=1.0).contains(&r) {
                        Ok(r)
                    } else {
                        Err(self.err(p, format!("must lie in [0.01, 1], got {}", self.written(p))))
                    }
                })?,
            },
            _ => Material::Glass {
                ior: self.opt(m, path, "ior", 1.5, |v, p| {
                    let ior = self.positive_at_most(
                        v,
                        p,
                        MAX_IOR,
                        "denser media than any real one turn the Fresnel terms into NaN",
                    )?;
                    if ior < 1.0 / MAX_IOR {
                        return Err(self.err(
                            p,
                            format!(
                                "must be at least 1/{MAX_IOR} = {}, got {}",
                                1.0 / MAX_IOR,
                                self.written(p)
                            ),
                        ));
                    }
                    Ok(ior)
                })?,
                tint: self.opt(m, path, "tint", Rgb::ONE, |v, p| {
                    self.color(v, p, Some(1.0))
                })?,
            },
        })
    }

    fn light(&self, v: &Value, path: &str) -> Result<Light> {
        let m = self.object(
            v,
            path,
            "a light",
            &[
                "type", "position", "power", "corner", "edge_u", "edge_v", "radiance",
            ],
        )?;
        let kind = self.kind(m, path, &["point", "area"])?;
        if kind == "point" {
            self.object(v, path, "a point light", &["type", "position", "power"])?;
            Ok(Light::Point {
                position: self.vec3(self.get(m, path, "position")?, &join(path, "position"))?,
                power: self.opt(m, path, "power", Rgb::splat(100.0), |v, p| {
                    self.color(v, p, None)
                })?,
            })
        } else {
            self.object(
                v,
                path,
                "an area light",
                &["type", "corner", "edge_u", "edge_v", "radiance"],
            )?;
            let l = Light::Area {
                corner: self.vec3(self.get(m, path, "corner")?, &join(path, "corner"))?,
                edge_u: self.vec3(self.get(m, path, "edge_u")?, &join(path, "edge_u"))?,
                edge_v: self.vec3(self.get(m, path, "edge_v")?, &join(path, "edge_v"))?,
                radiance: self.opt(m, path, "radiance", Rgb::ONE, |v, p| self.color(v, p, None))?,
            };
            if !(l.area() > 0.0) || !l.normal().is_finite() {
                return Err(self.err(
                    &join(path, "edge_v"),
                    "the edges must be non-zero and not parallel (the light has no area)",
                ));
            }
            Ok(l)
        }
    }

    fn materials(&self, top: &Map<String, Value>) -> Result<(Vec<Material>, Vec<String>)> {
        let mats = self.get(top, "", "materials")?;
        let mats = mats.as_object().ok_or_else(|| {
            self.err("materials", "expected an object mapping names to materials")
        })?;
        let mut names: Vec<String> = mats.keys().cloned().collect();
        names.sort();
        let mut materials = Vec::new();
        for name in &names {
            materials.push(self.material(&mats[name], &join("materials", name))?);
        }
        Ok((materials, names))
    }

    fn lights(&self, top: &Map<String, Value>) -> Result<Vec<Light>> {
        let lights_v = self.get(top, "", "lights")?;
        let lights_a = lights_v
            .as_array()
            .ok_or_else(|| self.err("lights", "expected a list of lights"))?;
        if lights_a.is_empty() {
            return Err(self.err("lights", "the scene has no lights"));
        }
        let mut lights = Vec::new();
        for (i, l) in lights_a.iter().enumerate() {
            let p = format!("lights[{i}]");
            let light = self.light(l, &p)?;
            // Derived: the power Φ = L A π of an area light can overflow although L and
            // the edges are finite; photons would then carry infinite power.
            let power = light.power();
            if !power.is_finite() {
                let field = if matches!(light, Light::Area { .. }) {
                    "radiance"
                } else {
                    "power"
                };
                return Err(self.err(
                    &join(&p, field),
                    format!("the light's power (radiance × area × π) is {power}, not a finite 32-bit number; lower the radiance or the edges"),
                ));
            }
            lights.push(light);
        }
        let total: Vec3 = lights.iter().map(|l| l.power()).sum();
        if !total.is_finite() {
            return Err(self.err(
                "lights",
                "the lights' total power overflows a 32-bit number",
            ));
        }
        if total.max_element() <= 0.0 {
            return Err(self.err("lights", "the lights emit no power"));
        }
        Ok(lights)
    }

    fn objects(
        &self,
        top: &Map<String, Value>,
        materials: &[Material],
        names: &[String],
    ) -> Result<Parts> {
        let objs = self.get(top, "", "objects")?;
        let objs = objs
            .as_array()
            .ok_or_else(|| self.err("objects", "expected a list of objects"))?;
        let mut parts = Parts::default();
        for (i, o) in objs.iter().enumerate() {
            let p = format!("objects[{i}]");
            let built = self.object_def(o, &p, names)?;
            let tag = Tag {
                object: i as u32,
                material: built.material,
            };
            let specular = materials[built.material as usize].is_specular();
            let mut bounds = Aabb::EMPTY;
            let mut count = 0;
            let mut sphere_target = None;
            let first = parts.shapes.len();
            parts
                .normals
                .extend(built.normals.iter().map(|&(k, n)| (first + k, n)));
            for s in built.shapes {
                bounds = bounds.union(s.bounds());
                if let Shape::Sphere(sp) = s {
                    sphere_target = Some((sp.c, sp.r));
                }
                parts.shapes.push((s, tag));
                count += 1;
            }
            if count > 0 && !bounds.diagonal().is_finite() {
                return Err(self.err(
                    &p,
                    "the object's size overflows a 32-bit number (coordinates or radius near 3.4e38)",
                ));
            }
            if let Some(pl) = built.plane {
                parts.planes.push((pl, tag));
                count += 1;
                if specular {
                    parts.specular_targets.push(SpecularTarget {
                        object: i as u32,
                        shape: TargetShape::Plane {
                            point: pl.point,
                            normal: pl.n,
                        },
                    });
                }
            } else if specular {
                let (center, radius) = sphere_target.unwrap_or_else(|| {
                    let c = bounds.center();
                    (
                        c,
                        built
                            .vertices
                            .iter()
                            .map(|v| (*v - c).length())
                            .fold(0.0, f32::max),
                    )
                });
                parts.specular_targets.push(SpecularTarget {
                    object: i as u32,
                    shape: TargetShape::Sphere {
                        center,
                        // A little slack so rounding never leaves a silhouette outside the cone.
                        radius: radius * 1.0001,
                    },
                });
            }
            parts.objects.push(ObjectInfo {
                kind: built.kind,
                material: built.material,
                primitives: count,
            });
        }
        Ok(parts)
    }

    /// The scene's diagonal, which sizes the default gather radii: finite, and large
    /// enough that 1% of it is a usable radius, or an error naming what to set.
    fn scene_size(&self, scene: &Scene, top: &Map<String, Value>) -> Result<f32> {
        let diag = scene.bounds().diagonal();
        if !diag.is_finite() {
            return Err(self.err(
                "objects",
                format!("the scene's bounding box (objects, lights and eye) has a diagonal of {diag}, which overflows a 32-bit number; bring the coordinates closer to the origin"),
            ));
        }
        let given = |k: &str| {
            top.get("photons")
                .and_then(|p| p.as_object())
                .is_some_and(|p| p.contains_key(k))
        };
        let tiny = !(diag * DEFAULT_CAUSTIC_RADIUS_FRACTION).is_normal();
        for key in ["max_radius", "caustic_max_radius"] {
            if tiny && !given(key) {
                let at = if top.contains_key("photons") {
                    "photons"
                } else {
                    ""
                };
                return Err(self.err(
                    at,
                    format!("photons.{key} is needed: its default is a fraction of the scene's size, but the objects, lights and eye span {diag} (only planes, with the light at the eye?); give photons.{key} in scene units"),
                ));
            }
        }
        Ok(diag)
    }

    fn object_def(&self, v: &Value, path: &str, names: &[String]) -> Result<Built> {
        let m = self.object(
            v,
            path,
            "an object",
            &[
                "type",
                "material",
                "center",
                "radius",
                "point",
                "normal",
                "vertices",
                "obj",
                "scale",
                "translate",
            ],
        )?;
        let kind = self.kind(m, path, &["sphere", "plane", "triangle", "quad", "mesh"])?;
        let (kind, allowed): (&'static str, &[&str]) = match kind {
            "sphere" => ("sphere", &["type", "material", "center", "radius"]),
            "plane" => ("plane", &["type", "material", "point", "normal"]),
            "triangle" => ("triangle", &["type", "material", "vertices"]),
            "quad" => ("quad", &["type", "material", "vertices"]),
            _ => ("mesh", &["type", "material", "obj", "scale", "translate"]),
        };
        self.object(v, path, &format!("a {kind}"), allowed)?;
        let material = self.material_ref(m, path, names)?;
        let mut built = Built {
            kind,
            material,
            shapes: Vec::new(),
            normals: Vec::new(),
            plane: None,
            vertices: Vec::new(),
        };
        match kind {
            "sphere" => self.sphere(m, path, &mut built)?,
            "plane" => self.plane(m, path, &mut built)?,
            "triangle" | "quad" => self.polygon(m, path, &mut built)?,
            _ => self.mesh(m, path, &mut built)?,
        }
        Ok(built)
    }

    /// The index of the material an object names.
    fn material_ref(&self, m: &Map<String, Value>, path: &str, names: &[String]) -> Result<u32> {
        let mp = join(path, "material");
        let mname = self.string(self.get(m, path, "material")?, &mp)?;
        let index = names.iter().position(|n| n == mname).ok_or_else(|| {
            let known = if names.is_empty() {
                "none are defined".to_string()
            } else {
                names
                    .iter()
                    .map(|n| quoted(n))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            self.err(
                &mp,
                format!(
                    "unknown material {}; defined materials: {known}",
                    quoted(mname)
                ),
            )
        })?;
        Ok(index as u32)
    }

    fn sphere(&self, m: &Map<String, Value>, path: &str, built: &mut Built) -> Result<()> {
        let c = self.vec3(self.get(m, path, "center")?, &join(path, "center"))?;
        let r = self.positive(self.get(m, path, "radius")?, &join(path, "radius"))?;
        built.shapes.push(Shape::Sphere(Sphere { c, r }));
        Ok(())
    }

    fn plane(&self, m: &Map<String, Value>, path: &str, built: &mut Built) -> Result<()> {
        let point = self.vec3(self.get(m, path, "point")?, &join(path, "point"))?;
        let np = join(path, "normal");
        let n = self.vec3(self.get(m, path, "normal")?, &np)?;
        let n = n
            .try_normalize()
            .ok_or_else(|| self.err(&np, "must not have zero length"))?;
        built.plane = Some(Plane { point, n });
        Ok(())
    }

    fn polygon(&self, m: &Map<String, Value>, path: &str, built: &mut Built) -> Result<()> {
        let kind = built.kind;
        let want = if kind == "triangle" { 3 } else { 4 };
        let vp = join(path, "vertices");
        let vs = self.get(m, path, "vertices")?;
        let vs = vs
            .as_array()
            .filter(|a| a.len() == want)
            .ok_or_else(|| self.err(&vp, format!("expected a list of {want} points")))?;
        let mut pts = Vec::new();
        for (i, x) in vs.iter().enumerate() {
            pts.push(self.vec3(x, &format!("{vp}[{i}]"))?);
        }
        let tris: &[[usize; 3]] = if want == 3 {
            &[[0, 1, 2]]
        } else {
            &[[0, 1, 2], [0, 2, 3]]
        };
        for t in tris {
            let tri = Triangle::new(pts[t[0]], pts[t[1]], pts[t[2]]).ok_or_else(|| {
                self.err(
                    &vp,
                    format!("the {kind} has no area (its points are collinear or repeated)"),
                )
            })?;
            built.shapes.push(Shape::Triangle(tri));
        }
        built.vertices = pts;
        Ok(())
    }

    fn mesh(&self, m: &Map<String, Value>, path: &str, built: &mut Built) -> Result<()> {
        let op = join(path, "obj");
        let rel = self.string(self.get(m, path, "obj")?, &op)?;
        let scale = self.opt(m, path, "scale", 1.0, |v, p| self.positive(v, p))?;
        let translate = self.opt(m, path, "translate", Vec3::ZERO, |v, p| self.vec3(v, p))?;
        let file = self.file.parent().unwrap_or(Path::new("")).join(rel);
        let tris = load_obj_limited(&file, self.obj_limit).map_err(|e| self.err(&op, e))?;
        for (corners, normals) in tris.iter() {
            let [a, b, c] = corners.map(|v| v * scale + translate);
            if let Some(t) = Triangle::new(a, b, c) {
                // A uniform scale and a translation leave the normals as they are.
                if let Some(n) = normals {
                    built.normals.push((built.shapes.len(), n));
                }
                built.shapes.push(Shape::Triangle(t));
                built.vertices.extend([a, b, c]);
            }
        }
        if built.shapes.is_empty() {
            return Err(self.err(
                &op,
                format!("{} holds no triangle with area", shown_path(&file)),
            ));
        }
        Ok(())
    }

    fn photons(&self, v: Option<&Value>, diag: f32) -> Result<PhotonSettings> {
        let empty = Map::new();
        let p = "photons";
        let m = match v {
            Some(v) => self.object(
                v,
                p,
                "the photon settings",
                &[
                    "global",
                    "caustic",
                    "gather",
                    "caustic_gather",
                    "max_radius",
                    "caustic_max_radius",
                    "final_gather",
                    "seed",
                    "estimator",
                    "filter",
                    "irradiance_cache",
                    "cache_error",
                    "cache_min_spacing",
                    "cache_max_spacing",
                ],
            )?,
            None => &empty,
        };
        let cache = self.cache(m, p, diag)?;
        let count = |v: &Value, p: &str| self.uint(v, p, 0, 100_000_000);
        let n = |v: &Value, p: &str| self.uint(v, p, 1, 100_000).map(|x| x as usize);
        Ok(PhotonSettings {
            global: self.opt(m, p, "global", DEFAULT_GLOBAL_PHOTONS, count)?,
            caustic: self.opt(m, p, "caustic", DEFAULT_CAUSTIC_PHOTONS, count)?,
            gather: self.opt(m, p, "gather", 100, n)?,
            caustic_gather: self.opt(m, p, "caustic_gather", 50, n)?,
            max_radius: self.opt(
                m,
                p,
                "max_radius",
                DEFAULT_RADIUS_FRACTION * diag,
                |v, p| self.positive(v, p),
            )?,
            caustic_max_radius: self.opt(
                m,
                p,
                "caustic_max_radius",
                DEFAULT_CAUSTIC_RADIUS_FRACTION * diag,
                |v, p| self.positive(v, p),
            )?,
            final_gather: self.opt(m, p, "final_gather", 0, |v, p| self.uint(v, p, 0, 4096))?
                as u32,
            seed: self.opt(m, p, "seed", 1, |v, p| self.uint(v, p, 0, u64::MAX))?,
            estimator: self.opt(m, p, "estimator", Estimator::Jensen, |v, p| {
                let s = self.string(v, p)?;
                Estimator::parse(s).ok_or_else(|| {
                    self.err(
                        p,
                        format!(
                            "unknown estimator {}; expected jensen or unbiased",
                            quoted(s)
                        ),
                    )
                })
            })?,
            filter: self.opt(m, p, "filter", Filter::Box, |v, p| {
                let s = self.string(v, p)?;
                Filter::parse(s).ok_or_else(|| {
                    self.err(
                        p,
                        format!(
                            "unknown filter {}; expected none, cone or gaussian",
                            quoted(s)
                        ),
                    )
                })
            })?,
            cache,
        })
    }

    /// The irradiance-cache keys of the "photons" section.
    fn cache(&self, m: &Map<String, Value>, p: &str, diag: f32) -> Result<CacheSettings> {
        let enabled = self.opt(m, p, "irradiance_cache", true, |v, p| {
            v.as_bool()
                .ok_or_else(|| self.err(p, format!("expected true or false, found {}", kind_of(v))))
        })?;
        let error = self.opt(m, p, "cache_error", DEFAULT_CACHE_ERROR, |v, p| {
            let a = self.positive(v, p)?;
            if a > 1.0 {
                return Err(self.err(p, format!("must be at most 1, got {}", self.written(p))));
            }
            Ok(a)
        })?;
        let spacing = |key: &str, fraction: f32| {
            self.opt(m, p, key, fraction * diag, |v, p| self.positive(v, p))
        };
        let min_spacing = spacing("cache_min_spacing", DEFAULT_CACHE_MIN_SPACING_FRACTION)?;
        let max_spacing = spacing("cache_max_spacing", DEFAULT_CACHE_MAX_SPACING_FRACTION)?;
        if min_spacing > max_spacing {
            // The values as written, or the defaults as computed where a key is absent.
            let shown = |key: &str, v: f32| {
                if m.contains_key(key) {
                    self.written(&join(p, key))
                } else {
                    format!("{v} (its default)")
                }
            };
            return Err(self.err(
                &join(p, "cache_min_spacing"),
                format!(
                    "{} is larger than cache_max_spacing {}",
                    shown("cache_min_spacing", min_spacing),
                    shown("cache_max_spacing", max_spacing)
                ),
            ));
        }
        Ok(CacheSettings {
            enabled,
            error,
            min_spacing,
            max_spacing,
        })
    }

    fn render(
        &self,
        v: Option<&Value>,
        width: u32,
        height: u32,
        spp: u32,
    ) -> Result<RenderSettings> {
        let empty = Map::new();
        let p = "render";
        let m = match v {
            Some(v) => self.object(
                v,
                p,
                "the render settings",
                &[
                    "method",
                    "exposure",
                    "max_depth",
                    "shadow_rays",
                    "penumbra_rays",
                    "edge_samples",
                ],
            )?,
            None => &empty,
        };
        Ok(RenderSettings {
            method: self.opt(m, p, "method", Method::Jensen, |v, p| {
                let s = self.string(v, p)?;
                Method::parse(s).ok_or_else(|| {
                    self.err(
                        p,
                        format!(
                            "unknown method {}; expected jensen, seed, seed-as-written, pathtrace or sppm",
                            quoted(s)
                        ),
                    )
                })
            })?,
            exposure: self.opt(m, p, "exposure", 1.0, |v, p| self.positive(v, p))?,
            max_depth: self.opt(m, p, "max_depth", 16, |v, p| self.uint(v, p, 1, 1000))? as u32,
            shadow_rays: self.opt(m, p, "shadow_rays", 16, |v, p| self.uint(v, p, 1, 4096))? as u32,
            penumbra_rays: self.opt(m, p, "penumbra_rays", 64, |v, p| self.uint(v, p, 0, 4096))?
                as u32,
            edge_samples: self.opt(m, p, "edge_samples", 16, |v, p| self.uint(v, p, 0, 4096))?
                as u32,
            width,
            height,
            spp,
        })
    }
}

//! The scene as this program reads it (its own JSON parsing) and ray intersection by brute force.

use super::vector::*;
use serde_json::Value;
use std::f32::consts::PI;
use std::path::Path;

#[derive(Clone, Copy, Debug)]
pub(crate) enum Surface {
    Diffuse {
        albedo: V3,
    },
    Mirror {
        reflectance: V3,
    },
    /// An area light's own quad: it emits `radiance` from its front and absorbs.
    Light {
        radiance: V3,
        front: V3,
    },
}

#[derive(Clone, Debug)]
pub(crate) enum Shape {
    Triangle { a: V3, b: V3, c: V3 },
    Sphere { center: V3, radius: f32 },
    Plane { point: V3, n: V3 },
}

#[derive(Clone, Debug)]
pub(crate) struct Object {
    pub(crate) shape: Shape,
    pub(crate) surface: Surface,
}

#[derive(Clone, Debug)]
pub(crate) enum Emitter {
    Area {
        corner: V3,
        u: V3,
        v: V3,
        n: V3,
        power: V3,
    },
    Point {
        position: V3,
        power: V3,
    },
}

/// A scene as this program understands it.
#[derive(Clone, Debug)]
pub struct Scene {
    pub(crate) objects: Vec<Object>,
    pub(crate) emitters: Vec<Emitter>,
    pub(crate) eye: V3,
    pub(crate) forward: V3,
    pub(crate) right: V3,
    pub(crate) up: V3,
    pub(crate) fov_deg: f32,
    /// The camera's image size in the scene file.
    pub width: u32,
    pub height: u32,
    /// Ray-origin offset: a small fraction of the scene's size.
    pub(crate) eps: f32,
}

pub(crate) fn v3(v: &Value, what: &str) -> V3 {
    let a = v.as_array().unwrap_or_else(|| panic!("{what}: not a list"));
    assert_eq!(a.len(), 3, "{what}: not 3 numbers");
    let f = |i: usize| a[i].as_f64().unwrap_or_else(|| panic!("{what}[{i}]")) as f32;
    [f(0), f(1), f(2)]
}

/// Reads a photonscope scene file (the subset this program supports).
pub fn load(path: &Path) -> Scene {
    let text = std::fs::read_to_string(path).expect("scene file");
    let json: Value = serde_json::from_str(text.trim_start_matches('\u{feff}')).expect("JSON");
    let cam = &json["camera"];
    let eye = v3(&cam["eye"], "eye");
    let look_at = v3(&cam["look_at"], "look_at");
    let up0 = v3(&cam["up"], "up");
    let forward = unit(sub(look_at, eye));
    let right = unit(cross(forward, up0));
    let up = cross(right, forward);
    let mut surfaces = std::collections::HashMap::new();
    for (name, m) in json["materials"].as_object().expect("materials") {
        let s = match m["type"].as_str().expect("material type") {
            "diffuse" => Surface::Diffuse {
                albedo: v3(&m["albedo"], "albedo"),
            },
            "mirror" => Surface::Mirror {
                reflectance: if m.get("reflectance").is_some() {
                    v3(&m["reflectance"], "reflectance")
                } else {
                    [1.0; 3]
                },
            },
            other => panic!("other_mapper: material type {other} is not supported"),
        };
        surfaces.insert(name.clone(), s);
    }
    let mut objects = Vec::new();
    let mut extent = 0.0f32;
    let mut grow = |p: V3| extent = extent.max(p[0].abs()).max(p[1].abs()).max(p[2].abs());
    for o in json["objects"].as_array().expect("objects") {
        let surface = surfaces[o["material"].as_str().expect("material")];
        match o["type"].as_str().expect("object type") {
            "triangle" | "quad" => {
                let vs: Vec<V3> = o["vertices"]
                    .as_array()
                    .expect("vertices")
                    .iter()
                    .map(|v| v3(v, "vertex"))
                    .collect();
                vs.iter().for_each(|&p| grow(p));
                // A polygon is a fan of triangles about its first vertex.
                for k in 1..vs.len() - 1 {
                    objects.push(Object {
                        shape: Shape::Triangle {
                            a: vs[0],
                            b: vs[k],
                            c: vs[k + 1],
                        },
                        surface,
                    });
                }
            }
            "sphere" => {
                let center = v3(&o["center"], "center");
                let radius = o["radius"].as_f64().expect("radius") as f32;
                grow(add(center, [radius; 3]));
                objects.push(Object {
                    shape: Shape::Sphere { center, radius },
                    surface,
                });
            }
            "plane" => objects.push(Object {
                shape: Shape::Plane {
                    point: v3(&o["point"], "point"),
                    n: unit(v3(&o["normal"], "normal")),
                },
                surface,
            }),
            other => panic!("other_mapper: object type {other} is not supported"),
        }
    }
    let mut emitters = Vec::new();
    for l in json["lights"].as_array().expect("lights") {
        match l["type"].as_str().expect("light type") {
            "area" => {
                let corner = v3(&l["corner"], "corner");
                let u = v3(&l["edge_u"], "edge_u");
                let v = v3(&l["edge_v"], "edge_v");
                let radiance = v3(&l["radiance"], "radiance");
                let c = cross(u, v);
                let area = length(c);
                let n = unit(c);
                // Φ = π A L_e for a Lambertian emitter.
                emitters.push(Emitter::Area {
                    corner,
                    u,
                    v,
                    n,
                    power: mul(radiance, PI * area),
                });
                let light = Surface::Light { radiance, front: n };
                let (p1, p2, p3) = (add(corner, u), add(add(corner, u), v), add(corner, v));
                for (b, c) in [(p1, p2), (p2, p3)] {
                    objects.push(Object {
                        shape: Shape::Triangle { a: corner, b, c },
                        surface: light,
                    });
                }
                grow(corner);
            }
            "point" => {
                let position = v3(&l["position"], "position");
                grow(position);
                emitters.push(Emitter::Point {
                    position,
                    power: v3(&l["power"], "power"),
                });
            }
            other => panic!("other_mapper: light type {other} is not supported"),
        }
    }
    Scene {
        objects,
        emitters,
        eye,
        forward,
        right,
        up,
        fov_deg: cam["fov_deg"].as_f64().expect("fov_deg") as f32,
        width: cam["width"].as_u64().expect("width") as u32,
        height: cam["height"].as_u64().expect("height") as u32,
        eps: extent.max(1.0) * 2e-5,
    }
}

pub(crate) struct Hit {
    pub(crate) t: f32,
    pub(crate) p: V3,
    /// The geometric normal, not yet turned to the arriving ray's side.
    pub(crate) n: V3,
    pub(crate) surface: Surface,
}

pub(crate) fn intersect_shape(shape: &Shape, o: V3, d: V3) -> Option<(f32, V3)> {
    match *shape {
        Shape::Triangle { a, b, c } => {
            // Möller and Trumbore (1997).
            let e1 = sub(b, a);
            let e2 = sub(c, a);
            let pv = cross(d, e2);
            let det = dot(e1, pv);
            if det.abs() < 1e-12 {
                return None;
            }
            let inv = 1.0 / det;
            let tv = sub(o, a);
            let u = dot(tv, pv) * inv;
            if !(0.0..=1.0).contains(&u) {
                return None;
            }
            let qv = cross(tv, e1);
            let v = dot(d, qv) * inv;
            if v < 0.0 || u + v > 1.0 {
                return None;
            }
            let t = dot(e2, qv) * inv;
            (t > 0.0).then(|| (t, unit(cross(e1, e2))))
        }
        Shape::Sphere { center, radius } => {
            let oc = sub(o, center);
            let b = dot(oc, d);
            let c = dot(oc, oc) - radius * radius;
            let disc = b * b - c;
            if disc < 0.0 {
                return None;
            }
            let s = disc.sqrt();
            let t = if -b - s > 0.0 { -b - s } else { -b + s };
            (t > 0.0).then(|| (t, unit(sub(add(o, mul(d, t)), center))))
        }
        Shape::Plane { point, n } => {
            let den = dot(d, n);
            if den.abs() < 1e-12 {
                return None;
            }
            let t = dot(sub(point, o), n) / den;
            (t > 0.0).then_some((t, n))
        }
    }
}

impl Scene {
    pub(crate) fn intersect(&self, o: V3, d: V3) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for obj in &self.objects {
            if let Some((t, n)) = intersect_shape(&obj.shape, o, d) {
                if best.as_ref().is_none_or(|b| t < b.t) {
                    best = Some(Hit {
                        t,
                        p: add(o, mul(d, t)),
                        n,
                        surface: obj.surface,
                    });
                }
            }
        }
        best
    }

    /// The camera ray through film point (x, y) in pixels, top row first (the
    /// pinhole camera of the scene format: `fov_deg` is the vertical field of view).
    pub(crate) fn camera_ray(&self, x: f32, y: f32, width: u32, height: u32) -> V3 {
        let tan = (self.fov_deg.to_radians() * 0.5).tan();
        let aspect = width as f32 / height as f32;
        let sx = (2.0 * x / width as f32 - 1.0) * tan * aspect;
        let sy = (1.0 - 2.0 * y / height as f32) * tan;
        unit(add(
            self.forward,
            add(mul(self.right, sx), mul(self.up, sy)),
        ))
    }
}

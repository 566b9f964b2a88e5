//! "Another program": a small photon tracer and path tracer written for the tests
//! without photonscope's code, so that check, dump, explain and serve can be tried on
//! photon maps and images made by independent means.
//!
//! It reads the scene JSON itself (serde_json only), intersects by brute force, draws
//! its own random numbers (SplitMix64) and offers the sampling choices real photon
//! mappers differ in: the Russian-roulette probability, the emission pdf, a hard depth
//! limit, and two classic mistakes (no division by the survival probability, a power
//! scale). Supported: quads, triangles, spheres and planes; diffuse and mirror
//! materials; area and point lights. Anything else is refused with a panic, since this
//! is a test tool and a scene it cannot read is a mistake in the test.
//!
//! Conventions, the ones docs/check.md documents for a photon-map file: a photon's power
//! is in W per *emitted* photon (already divided by the emitted count), positions are
//! in scene units, `wi` points from the surface towards where the photon came from,
//! and `depth` counts the surfaces hit before this one (0: direct light). Every diffuse
//! hit is stored, as in Jensen's global map; the area light is geometry that absorbs.

#![allow(dead_code)]

use serde_json::Value;
use std::f32::consts::PI;
use std::path::Path;

type V3 = [f32; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn mul(a: V3, s: f32) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn hadamard(a: V3, b: V3) -> V3 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}
fn dot(a: V3, b: V3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn length(a: V3) -> f32 {
    dot(a, a).sqrt()
}
fn unit(a: V3) -> V3 {
    mul(a, 1.0 / length(a))
}
fn max3(a: V3) -> f32 {
    a[0].max(a[1]).max(a[2])
}
fn mean3(a: V3) -> f32 {
    (a[0] + a[1] + a[2]) / 3.0
}
fn luminance(a: V3) -> f32 {
    0.2126 * a[0] + 0.7152 * a[1] + 0.0722 * a[2]
}

/// SplitMix64 (Steele, Lea and Flood 2014): a whole generator in a few lines.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x5851_f42d_4c95_7f2d)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

#[derive(Clone, Copy, Debug)]
enum Surface {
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
enum Shape {
    Triangle { a: V3, b: V3, c: V3 },
    Sphere { center: V3, radius: f32 },
    Plane { point: V3, n: V3 },
}

#[derive(Clone, Debug)]
struct Object {
    shape: Shape,
    surface: Surface,
}

#[derive(Clone, Debug)]
enum Emitter {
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
    objects: Vec<Object>,
    emitters: Vec<Emitter>,
    eye: V3,
    forward: V3,
    right: V3,
    up: V3,
    fov_deg: f32,
    /// The camera's image size in the scene file.
    pub width: u32,
    pub height: u32,
    /// Ray-origin offset: a small fraction of the scene's size.
    eps: f32,
}

fn v3(v: &Value, what: &str) -> V3 {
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

struct Hit {
    t: f32,
    p: V3,
    /// The geometric normal, not yet turned to the arriving ray's side.
    n: V3,
    surface: Surface,
}

fn intersect_shape(shape: &Shape, o: V3, d: V3) -> Option<(f32, V3)> {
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
    fn intersect(&self, o: V3, d: V3) -> Option<Hit> {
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
    fn camera_ray(&self, x: f32, y: f32, width: u32, height: u32) -> V3 {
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

/// An orthonormal basis about unit `n` (Duff et al. 2017), as (t, b).
fn basis(n: V3) -> (V3, V3) {
    let sign = if n[2] >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n[2]);
    let b = n[0] * n[1] * a;
    (
        [1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]],
        [b, sign + n[1] * n[1] * a, -n[1]],
    )
}

fn to_world(n: V3, local: V3) -> V3 {
    let (t, b) = basis(n);
    add(add(mul(t, local[0]), mul(b, local[1])), mul(n, local[2]))
}

/// A cosine-distributed direction about `n` (pdf cos θ / π).
fn cosine_about(n: V3, rng: &mut Rng) -> V3 {
    let (u1, u2) = (rng.uniform(), rng.uniform());
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    to_world(
        n,
        [r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt()],
    )
}

/// A uniform direction over the hemisphere about `n` (pdf 1 / 2π), with cos θ.
fn uniform_about(n: V3, rng: &mut Rng) -> (V3, f32) {
    let z = rng.uniform();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * rng.uniform();
    (to_world(n, [r * phi.cos(), r * phi.sin(), z]), z)
}

fn reflect(d: V3, n: V3) -> V3 {
    sub(d, mul(n, 2.0 * dot(d, n)))
}

/// How a surviving photon's probability is chosen at a diffuse (or mirror) hit, for
/// power Φ arriving and reflectance ρ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Roulette {
    /// max(ρΦ) / max(Φ): Jensen's choice, and photonscope's.
    MaxChannel,
    /// The luminance ratio Y(ρΦ) / Y(Φ) (Rec. 709 weights).
    Luminance,
    /// The mean of the channels: mean(ρΦ) / mean(Φ).
    Mean,
    /// A fixed survival probability, whatever the surface.
    Fixed(f32),
}

/// How the lights emit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Emission {
    /// Area lights: cosine-distributed directions, every photon the same power; point
    /// lights: uniform over the sphere. (photonscope's choice.)
    Cosine,
    /// Area lights: uniform over the hemisphere, each photon weighted 2 cos θ; point
    /// lights: directions favouring −y with pdf (1 + ω_y/2)/(4π), weighted by its
    /// inverse over the uniform one.
    Uniform,
}

/// Choices for one photon pass.
#[derive(Clone, Copy, Debug)]
pub struct PhotonOptions {
    /// Photons emitted (over all lights).
    pub emitted: u64,
    pub seed: u64,
    pub roulette: Roulette,
    pub emission: Emission,
    /// Paths are cut after this many surface hits (stored depths are below it).
    pub max_depth: u32,
    /// false plants the mistake: a survivor keeps Φρ instead of Φρ / P.
    pub divide_by_survival: bool,
    /// Every photon's power times this (1: correct).
    pub power_scale: f32,
}

impl Default for PhotonOptions {
    fn default() -> Self {
        PhotonOptions {
            emitted: 20_000,
            seed: 1,
            roulette: Roulette::MaxChannel,
            emission: Emission::Cosine,
            max_depth: u32::MAX,
            divide_by_survival: true,
            power_scale: 1.0,
        }
    }
}

/// One stored photon, in the photon-map file's conventions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    pub p: V3,
    /// W per emitted photon.
    pub power: V3,
    /// Towards where the photon came from.
    pub wi: V3,
    /// The surface normal on the photon's side.
    pub n: V3,
    pub depth: u32,
}

fn survival(roulette: Roulette, rho: V3, power: V3) -> f32 {
    let scattered = hadamard(rho, power);
    let p = match roulette {
        Roulette::MaxChannel => max3(scattered) / max3(power),
        Roulette::Luminance => luminance(scattered) / luminance(power),
        Roulette::Mean => mean3(scattered) / mean3(power),
        Roulette::Fixed(q) => q,
    };
    if p.is_finite() {
        p.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Traces `o.emitted` photons from the scene's lights and returns every photon stored
/// at a diffuse hit, in emission order.
pub fn trace_photons(scene: &Scene, o: &PhotonOptions) -> Vec<Photon> {
    let mut rng = Rng::new(o.seed);
    let weights: Vec<f32> = scene
        .emitters
        .iter()
        .map(|e| match e {
            Emitter::Area { power, .. } | Emitter::Point { power, .. } => {
                power[0] + power[1] + power[2]
            }
        })
        .collect();
    let total: f32 = weights.iter().sum();
    let mut out = Vec::new();
    let n = o.emitted as f32;
    for _ in 0..o.emitted {
        // The light, chosen in proportion to its summed power.
        let mut pick = rng.uniform() * total;
        let mut k = 0;
        while k + 1 < weights.len() && pick >= weights[k] {
            pick -= weights[k];
            k += 1;
        }
        let p_light = weights[k] / total;
        let (origin, dir, mut power) = match scene.emitters[k] {
            Emitter::Area {
                corner,
                u,
                v,
                n: ln,
                power,
            } => {
                let (a, b) = (rng.uniform(), rng.uniform());
                let origin = add(add(corner, mul(u, a)), mul(v, b));
                let share = mul(power, 1.0 / (n * p_light));
                let origin = add(origin, mul(ln, scene.eps));
                match o.emission {
                    Emission::Cosine => (origin, cosine_about(ln, &mut rng), share),
                    Emission::Uniform => {
                        let (d, cos) = uniform_about(ln, &mut rng);
                        // Φ/N · (cos θ / π) / (1 / 2π).
                        (origin, d, mul(share, 2.0 * cos))
                    }
                }
            }
            Emitter::Point { position, power } => {
                let share = mul(power, 1.0 / (n * p_light));
                let phi = 2.0 * PI * rng.uniform();
                let u = rng.uniform();
                let (y, weight) = match o.emission {
                    Emission::Cosine => (1.0 - 2.0 * u, 1.0),
                    Emission::Uniform => {
                        // μ = −ω_y has density (1 − μ/2)/2 on [−1, 1]: its inverse CDF
                        // is μ = 2 − √(9 − 8u).
                        let mu = 2.0 - (9.0 - 8.0 * u).sqrt();
                        (-mu, 1.0 / (1.0 - 0.5 * mu))
                    }
                };
                let r = (1.0 - y * y).max(0.0).sqrt();
                (
                    position,
                    [r * phi.cos(), y, r * phi.sin()],
                    mul(share, weight),
                )
            }
        };
        power = mul(power, o.power_scale);
        let (mut ray_o, mut ray_d) = (origin, dir);
        let mut depth = 0u32;
        while depth < o.max_depth {
            let Some(hit) = scene.intersect(ray_o, ray_d) else {
                break;
            };
            let wi = mul(ray_d, -1.0);
            let n = if dot(hit.n, wi) < 0.0 {
                mul(hit.n, -1.0)
            } else {
                hit.n
            };
            let rho = match hit.surface {
                Surface::Light { .. } => break,
                Surface::Diffuse { albedo } => {
                    out.push(Photon {
                        p: hit.p,
                        power,
                        wi,
                        n,
                        depth,
                    });
                    albedo
                }
                Surface::Mirror { reflectance } => reflectance,
            };
            let p = survival(o.roulette, rho, power);
            if p <= 0.0 || rng.uniform() >= p {
                break;
            }
            let scale = if o.divide_by_survival { 1.0 / p } else { 1.0 };
            power = mul(hadamard(power, rho), scale);
            ray_d = match hit.surface {
                Surface::Mirror { .. } => reflect(ray_d, n),
                _ => cosine_about(n, &mut rng),
            };
            ray_o = add(hit.p, mul(n, scene.eps));
            depth += 1;
        }
    }
    out
}

/// The photons as a photon-map CSV file with its `# emitted: N` line.
pub fn photons_csv(photons: &[Photon], emitted: u64) -> String {
    use std::fmt::Write;
    let mut s = format!("# written by the tests' other photon mapper\n# emitted: {emitted}\n");
    s.push_str("x,y,z,r,g,b,wx,wy,wz,nx,ny,nz,depth\n");
    for p in photons {
        let f = |v: V3| format!("{},{},{}", v[0], v[1], v[2]);
        writeln!(
            s,
            "{},{},{},{},{}",
            f(p.p),
            f(p.power),
            f(p.wi),
            f(p.n),
            p.depth
        )
        .unwrap();
    }
    s
}

/// Choices for one path-traced image.
#[derive(Clone, Copy, Debug)]
pub struct ImageOptions {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel, jittered uniformly over the pixel.
    pub spp: u32,
    pub seed: u64,
    /// At most this many surfaces between the camera and the light (photonscope's
    /// `pathtrace --max-depth`); `u32::MAX` for no limit (Russian roulette ends paths).
    pub max_depth: u32,
}

/// A plain path tracer (no next-event estimation: light counts only when a path hits
/// the emitter's front), so its noise differs from photonscope's. Linear radiance,
/// row-major, top row first.
pub fn path_trace(scene: &Scene, o: &ImageOptions) -> Vec<V3> {
    let mut img = Vec::with_capacity((o.width * o.height) as usize);
    for y in 0..o.height {
        for x in 0..o.width {
            // One generator per pixel: an image does not depend on its size's order.
            let mut rng = Rng::new(
                o.seed ^ ((y as u64) << 32 | x as u64).wrapping_mul(0x2545_f491_4f6c_dd1d),
            );
            let mut sum = [0.0f64; 3];
            for _ in 0..o.spp {
                let d = scene.camera_ray(
                    x as f32 + rng.uniform(),
                    y as f32 + rng.uniform(),
                    o.width,
                    o.height,
                );
                let l = radiance(scene, scene.eye, d, o.max_depth, &mut rng);
                for c in 0..3 {
                    sum[c] += l[c] as f64;
                }
            }
            let s = o.spp as f64;
            img.push([
                (sum[0] / s) as f32,
                (sum[1] / s) as f32,
                (sum[2] / s) as f32,
            ]);
        }
    }
    img
}

fn radiance(scene: &Scene, mut ray_o: V3, mut ray_d: V3, max_depth: u32, rng: &mut Rng) -> V3 {
    let mut beta = [1.0f32; 3];
    let mut l = [0.0f32; 3];
    // Surfaces passed so far.
    let mut surfaces = 0u32;
    while let Some(hit) = scene.intersect(ray_o, ray_d) {
        let wo = mul(ray_d, -1.0);
        let rho = match hit.surface {
            Surface::Light { radiance, front } => {
                if dot(wo, front) > 0.0 {
                    l = add(l, hadamard(beta, radiance));
                }
                break;
            }
            Surface::Diffuse { albedo } => albedo,
            Surface::Mirror { reflectance } => reflectance,
        };
        surfaces += 1;
        if surfaces >= max_depth.saturating_add(1) {
            break;
        }
        let n = if dot(hit.n, wo) < 0.0 {
            mul(hit.n, -1.0)
        } else {
            hit.n
        };
        // f_r cos θ / pdf = ρ for a cosine-sampled Lambertian bounce and for a mirror.
        beta = hadamard(beta, rho);
        ray_d = match hit.surface {
            Surface::Mirror { .. } => reflect(ray_d, n),
            _ => cosine_about(n, rng),
        };
        ray_o = add(hit.p, mul(n, scene.eps));
        if surfaces >= 3 {
            let q = max3(beta).min(0.95);
            if rng.uniform() >= q {
                break;
            }
            beta = mul(beta, 1.0 / q);
        }
    }
    l
}

/// How 8-bit values encode linear radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Encode {
    Linear,
    /// The sRGB transfer curve (IEC 61966-2-1).
    Srgb,
    /// A pure power law v = L^(1/γ).
    Gamma(f32),
}

fn encode8(l: f32, e: Encode) -> u8 {
    let l = l.clamp(0.0, 1.0);
    let v = match e {
        Encode::Linear => l,
        Encode::Srgb => {
            if l <= 0.003_130_8 {
                12.92 * l
            } else {
                1.055 * l.powf(1.0 / 2.4) - 0.055
            }
        }
        Encode::Gamma(g) => l.powf(1.0 / g),
    };
    (v * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8
}

/// Writes a little-endian PFM (rows bottom to top, as the format has them).
pub fn write_pfm(path: &Path, width: u32, height: u32, img: &[V3]) {
    let mut bytes = format!("PF\n{width} {height}\n-1.0\n").into_bytes();
    for y in (0..height).rev() {
        for x in 0..width {
            for c in img[(y * width + x) as usize] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    std::fs::write(path, bytes).expect("write PFM");
}

/// Writes an 8-bit PPM, binary (P6) or ASCII (P3).
pub fn write_ppm(path: &Path, width: u32, height: u32, img: &[V3], e: Encode, ascii: bool) {
    let values = img
        .iter()
        .flat_map(|p| p.iter().map(move |&c| encode8(c, e)));
    let bytes = if ascii {
        let mut s = format!("P3\n# the tests' other renderer\n{width} {height}\n255\n");
        for (i, v) in values.enumerate() {
            s.push_str(&v.to_string());
            s.push(if i % 12 == 11 { '\n' } else { ' ' });
        }
        s.into_bytes()
    } else {
        let mut b = format!("P6\n{width} {height}\n255\n").into_bytes();
        b.extend(values);
        b
    };
    std::fs::write(path, bytes).expect("write PPM");
}

/// The image mirrored left to right.
pub fn mirrored_x(img: &[V3], width: u32, height: u32) -> Vec<V3> {
    (0..height)
        .flat_map(|y| (0..width).rev().map(move |x| img[(y * width + x) as usize]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_file(dir: &Path, json: &str) -> std::path::PathBuf {
        let p = dir.join("scene.json");
        std::fs::write(&p, json).unwrap();
        p
    }

    /// A point light of power Φ at height h over an infinite black-backed plane: the
    /// direct photons carry Φ/2 (the lower hemisphere) whatever the emission pdf, and
    /// the power stored within radius R of the foot is Φ/2 (1 − h/√(h² + R²)).
    #[test]
    fn both_emission_pdfs_give_the_analytic_direct_power() {
        let dir = crate::common::temp_dir("other-mapper-point");
        let path = scene_file(
            &dir,
            r#"{"camera": {"eye": [0, 5, 10], "look_at": [0, 0, 0], "up": [0, 1, 0],
                 "fov_deg": 40, "width": 8, "height": 6},
               "lights": [{"type": "point", "position": [0, 1, 0], "power": [100, 100, 100]}],
               "materials": {"black": {"type": "diffuse", "albedo": [0, 0, 0]}},
               "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "black"}]}"#,
        );
        let scene = load(&path);
        for emission in [Emission::Cosine, Emission::Uniform] {
            let emitted = 200_000;
            let photons = trace_photons(
                &scene,
                &PhotonOptions {
                    emitted,
                    emission,
                    ..Default::default()
                },
            );
            let total: f64 = photons.iter().map(|p| p.power[0] as f64).sum();
            let near: Vec<f64> = photons
                .iter()
                .filter(|p| p.p[0].hypot(p.p[2]) < 1.0)
                .map(|p| p.power[0] as f64)
                .collect();
            let near_sum: f64 = near.iter().sum();
            let expected_near = 50.0 * (1.0 - 1.0 / 2f64.sqrt());
            // Noise: the per-photon sum of squares, 5 standard deviations.
            let sigma = near.iter().map(|x| x * x).sum::<f64>().sqrt();
            let sigma_total = photons
                .iter()
                .map(|p| (p.power[0] as f64).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(
                (total - 50.0).abs() < 5.0 * sigma_total,
                "{emission:?}: total {total} against 50 ± {sigma_total}"
            );
            assert!(
                (near_sum - expected_near).abs() < 5.0 * sigma,
                "{emission:?}: {near_sum} against {expected_near} ± {sigma}"
            );
        }
    }

    /// A pixel that sees the area light reads its radiance L_e.
    #[test]
    fn the_path_tracer_sees_the_light_at_its_radiance() {
        let scene = load(&crate::common::repo().join("scenes/cornell.json"));
        let img = path_trace(
            &scene,
            &ImageOptions {
                width: 64,
                height: 64,
                spp: 4,
                seed: 1,
                max_depth: u32::MAX,
            },
        );
        // The light is at the top centre of the Cornell box's view.
        let px = img[(9 * 64 + 32) as usize];
        assert_eq!(px, [17.0, 12.0, 4.0], "{px:?}");
    }
}

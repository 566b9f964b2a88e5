//! The photon tracer: emission, Russian roulette by the policy asked for, and the photon-map CSV.

use super::scene::*;
use super::vector::*;
use std::f32::consts::PI;

/// An orthonormal basis about unit `n` (Duff et al. 2017), as (t, b).
pub(crate) fn basis(n: V3) -> (V3, V3) {
    let sign = if n[2] >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n[2]);
    let b = n[0] * n[1] * a;
    (
        [1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]],
        [b, sign + n[1] * n[1] * a, -n[1]],
    )
}

pub(crate) fn to_world(n: V3, local: V3) -> V3 {
    let (t, b) = basis(n);
    add(add(mul(t, local[0]), mul(b, local[1])), mul(n, local[2]))
}

/// A cosine-distributed direction about `n` (pdf cos θ / π).
pub(crate) fn cosine_about(n: V3, rng: &mut Rng) -> V3 {
    let (u1, u2) = (rng.uniform(), rng.uniform());
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    to_world(
        n,
        [r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt()],
    )
}

/// A uniform direction over the hemisphere about `n` (pdf 1 / 2π), with cos θ.
pub(crate) fn uniform_about(n: V3, rng: &mut Rng) -> (V3, f32) {
    let z = rng.uniform();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * rng.uniform();
    (to_world(n, [r * phi.cos(), r * phi.sin(), z]), z)
}

pub(crate) fn reflect(d: V3, n: V3) -> V3 {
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

pub(crate) fn survival(roulette: Roulette, rho: V3, power: V3) -> f32 {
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

//! Where photons start: which light emits photon i, and in which direction.
//!
//! Each light gets a contiguous range of the emission indices, its length proportional
//! to the light's power (Jensen, section 5.1.3: "the number of photons emitted by each
//! light should be proportional to its power"), and each of its photons carries
//! Φ_light / N_light.
//!
//! Caustic photons are aimed at the specular objects (Jensen's projection maps, section
//! 5.1.2, in the form of bounding spheres): a photon picks one target, flies in a
//! direction drawn uniformly from the cone that holds the target's bounding sphere, and
//! carries the power of all the light that the cones catch. Where cones overlap, a
//! direction could have been drawn through any of them, so the photon's power divides
//! by the mixture density Σ_k q_k [ω ∈ cone_k] / Ω_k; the estimate is then unbiased
//! for every path that starts towards a specular object.

use crate::light::{Emission, Light};
use crate::rng::Sampler;
use crate::sampling::{uniform_cone, Frame};
use crate::scene::{Scene, SpecularTarget, TargetShape};
use glam::Vec3;
use std::f32::consts::PI;

/// Splits `total` emission indices into contiguous ranges proportional to `weights`
/// (largest remainders get the indices left over by rounding down). Every light with
/// a positive weight gets at least one photon when there are enough to go round, so
/// that no light's power silently vanishes from the maps.
fn ranges(weights: &[f64], total: u64) -> Vec<(u64, u64)> {
    let sum: f64 = weights.iter().sum();
    let mut counts: Vec<u64> = vec![0; weights.len()];
    if sum > 0.0 && total > 0 {
        let share: Vec<f64> = weights.iter().map(|w| w / sum * total as f64).collect();
        let positive = weights.iter().filter(|&&w| w > 0.0).count() as u64;
        for (c, (&s, &w)) in counts.iter_mut().zip(share.iter().zip(weights)) {
            *c = s.floor() as u64;
            if w > 0.0 && *c == 0 && total >= positive {
                *c = 1;
            }
        }
        let mut given: u64 = counts.iter().sum();
        // Hand out what rounding down left, largest remainder first (ties: lower index).
        let mut order: Vec<usize> = (0..weights.len()).filter(|&i| weights[i] > 0.0).collect();
        order.sort_by(|&a, &b| {
            (share[b] - share[b].floor())
                .total_cmp(&(share[a] - share[a].floor()))
                .then(a.cmp(&b))
        });
        for &i in order.iter().cycle().take(order.len() * 2) {
            if given >= total {
                break;
            }
            counts[i] += 1;
            given += 1;
        }
        // Lights raised to one photon can overshoot the total: take back from the largest.
        while given > total {
            let i = (0..counts.len())
                .max_by_key(|&i| (counts[i], std::cmp::Reverse(i)))
                .unwrap_or(0);
            counts[i] -= 1;
            given -= 1;
        }
    }
    let mut start = 0u64;
    counts
        .iter()
        .map(|&c| {
            let r = (start, start + c);
            start += c;
            r
        })
        .collect()
}

fn light_of(ranges: &[(u64, u64)], id: u32) -> Option<usize> {
    ranges
        .iter()
        .position(|&(a, b)| (id as u64) >= a && (id as u64) < b)
}

/// The global pass's emission: every light, all directions.
pub struct GlobalEmitter {
    ranges: Vec<(u64, u64)>,
    total: u64,
}

impl GlobalEmitter {
    /// Distributes `total` photons over the scene's lights by power.
    pub fn new(scene: &Scene, total: u64) -> Self {
        let w: Vec<f64> = scene
            .lights
            .iter()
            .map(|l| l.power().as_dvec3().element_sum() / 3.0)
            .collect();
        GlobalEmitter {
            ranges: ranges(&w, total),
            total,
        }
    }

    /// Photons given to each light.
    pub fn photons_per_light(&self) -> Vec<u64> {
        self.ranges.iter().map(|(a, b)| b - a).collect()
    }

    /// Photon `id`: the light, its share of the photons, and the emission.
    pub fn emit(&self, scene: &Scene, id: u32, s: &mut Sampler) -> Option<(usize, f32, Emission)> {
        let l = light_of(&self.ranges, id)?;
        let (a, b) = self.ranges[l];
        let n = (b - a) as f32;
        let mut e = scene.lights[l].emit(s, 1.0 / n);
        if scene.planted.cube_directions && e.normal == Vec3::ZERO {
            // Planted mistake (the seed's pseudo-code): a uniform point of the cube
            // [-1,1]³, normalised. Its density over directions is π/6 · (1/max|ω_i|)³
            // times the uniform 1/(4π): 0.52 towards the faces, 2.7 towards the corners.
            e.dir = cube_direction(s);
        }
        Some((l, n / self.total as f32, e))
    }
}

/// A direction normalised from a uniform point of the cube [-1,1]³ (the seed's
/// emission, kept only as a planted mistake).
fn cube_direction(s: &mut Sampler) -> Vec3 {
    loop {
        let v = Vec3::new(
            2.0 * s.next_f32() - 1.0,
            2.0 * s.next_f32() - 1.0,
            2.0 * s.next_f32() - 1.0,
        );
        if v.length_squared() > 1e-12 {
            return v.normalize();
        }
    }
}

/// A cone of directions from a point that holds a target.
#[derive(Clone, Copy, Debug)]
struct Cone {
    axis: Vec3,
    cos_max: f32,
}

impl Cone {
    fn solid_angle(&self) -> f32 {
        2.0 * PI * (1.0 - self.cos_max)
    }

    fn contains(&self, w: Vec3) -> bool {
        w.dot(self.axis) >= self.cos_max
    }
}

/// The cone from `x` that holds target `t`; `None` if `x` lies on an infinite plane target.
fn cone(x: Vec3, t: &SpecularTarget) -> Option<Cone> {
    match t.shape {
        TargetShape::Plane { point, normal } => {
            // An infinite plane fills the half of the sphere of directions on its side.
            let side = (point - x).dot(normal).signum();
            ((point - x).dot(normal) != 0.0).then_some(Cone {
                axis: normal * side,
                cos_max: 0.0,
            })
        }
        TargetShape::Sphere { center, radius } => {
            let d = center - x;
            let dist2 = d.length_squared();
            if dist2 <= radius * radius {
                // Inside the bounding sphere: every direction may hit the object.
                return Some(Cone {
                    axis: Vec3::Z,
                    cos_max: -1.0,
                });
            }
            let sin2 = radius * radius / dist2;
            Some(Cone {
                axis: d / dist2.sqrt(),
                cos_max: (1.0 - sin2).max(0.0).sqrt(),
            })
        }
    }
}

/// Whether target `t` lies entirely behind the plane through `x` with normal `n`.
fn behind(x: Vec3, n: Vec3, t: &SpecularTarget) -> bool {
    match t.shape {
        TargetShape::Sphere { center, radius } => n != Vec3::ZERO && (center - x).dot(n) < -radius,
        TargetShape::Plane { .. } => false,
    }
}

/// The caustic pass's emission: photons aimed at the specular objects.
pub struct CausticEmitter {
    targets: Vec<SpecularTarget>,
    /// Per light: the probability q_k of aiming at each target.
    q: Vec<Vec<f32>>,
    ranges: Vec<(u64, u64)>,
    total: u64,
}

impl CausticEmitter {
    /// Aims `total` photons at the scene's specular objects.
    pub fn new(scene: &Scene, total: u64) -> Self {
        let targets = scene.specular_targets.clone();
        let mut q = Vec::new();
        let mut w = Vec::new();
        for l in &scene.lights {
            let x = l.center();
            let n = l.normal();
            let omegas: Vec<f32> = targets
                .iter()
                .map(|t| match cone(x, t) {
                    Some(c) if !behind(x, n, t) => c.solid_angle(),
                    _ => 0.0,
                })
                .collect();
            let sum: f32 = omegas.iter().sum();
            q.push(
                omegas
                    .iter()
                    .map(|o| if sum > 0.0 { o / sum } else { 0.0 })
                    .collect(),
            );
            let reach = if n == Vec3::ZERO {
                (sum / (4.0 * PI)).min(1.0)
            } else {
                (sum / (2.0 * PI)).min(1.0)
            };
            w.push(l.power().as_dvec3().element_sum() / 3.0 * reach as f64);
        }
        CausticEmitter {
            targets,
            q,
            ranges: ranges(&w, total),
            total,
        }
    }

    /// Whether any light sees any specular object.
    pub fn has_targets(&self) -> bool {
        self.ranges.iter().any(|(a, b)| b > a)
    }

    /// Photons given to each light.
    pub fn photons_per_light(&self) -> Vec<u64> {
        self.ranges.iter().map(|(a, b)| b - a).collect()
    }

    /// Photon `id`: the light, its share of the photons, and the emission (`None` when
    /// the direction drawn leaves an area light backwards, which carries no power).
    pub fn emit(&self, scene: &Scene, id: u32, s: &mut Sampler) -> Option<(usize, f32, Emission)> {
        let l = light_of(&self.ranges, id)?;
        let (a, b) = self.ranges[l];
        let n_l = (b - a) as f32;
        let light = &scene.lights[l];
        let q = &self.q[l];
        // Pick the target by q_k.
        let u = s.next_f32();
        let mut acc = 0.0;
        let mut k = q.len() - 1;
        for (j, qj) in q.iter().enumerate() {
            acc += qj;
            if u < acc {
                k = j;
                break;
            }
        }
        let (x, normal) = match light {
            Light::Point { position, .. } => (*position, Vec3::ZERO),
            Light::Area { .. } => {
                let (u, v) = s.next_2d();
                (light.point_at(u, v), light.normal())
            }
        };
        let c = cone(x, &self.targets[k])?;
        let (u1, u2) = s.next_2d();
        let frame = Frame::from_normal(c.axis);
        let dir = frame.to_world(uniform_cone(u1, u2, c.cos_max)).normalize();
        // Mixture density of this direction over all targets.
        let pdf: f32 = self
            .targets
            .iter()
            .zip(q)
            .filter(|(_, &qj)| qj > 0.0)
            .filter_map(|(t, &qj)| {
                cone(x, t)
                    .filter(|cj| cj.contains(dir))
                    .map(|cj| qj / cj.solid_angle())
            })
            .sum();
        if !(pdf > 0.0) {
            return None;
        }
        let power = match light {
            Light::Point { power, .. } => *power / (4.0 * PI) / (n_l * pdf),
            Light::Area { radiance, .. } => {
                let cos = dir.dot(normal);
                if cos <= 0.0 {
                    return None;
                }
                *radiance * (cos * light.area()) / (n_l * pdf)
            }
        };
        Some((
            l,
            n_l / self.total as f32,
            Emission {
                origin: x,
                dir,
                power,
                normal,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::ranges;

    #[test]
    fn ranges_cover_the_total_and_every_light() {
        let r = ranges(&[1000.0, 1.0, 0.0, 500.0], 300);
        assert_eq!(r.last().unwrap().1, 300);
        assert!(r[1].1 > r[1].0, "the weak light gets a photon: {r:?}");
        assert_eq!(r[2].1, r[2].0, "a dark light gets none");
        let n: Vec<u64> = r.iter().map(|(a, b)| b - a).collect();
        assert_eq!(n.iter().sum::<u64>(), 300);
        assert!((n[0] as f64 - 2.0 * n[3] as f64).abs() <= 2.0, "{n:?}");
        assert_eq!(ranges(&[1.0], 7), vec![(0, 7)]);
    }
}

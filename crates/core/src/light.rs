//! Light sources: point lights and one-sided parallelogram area lights.
//!
//! A light answers two questions: where does a photon leave it, in which direction and
//! with which power (the photon pass), and how much light does it send to a given point
//! (direct lighting by shadow rays in the eye pass).

use crate::material::Rgb;
use crate::rng::Sampler;
use crate::sampling::{cosine_hemisphere, uniform_sphere, Frame};
use glam::Vec3;
use std::f32::consts::PI;

/// A light source.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// An isotropic point light of total power `power` (watts per channel).
    Point {
        /// Position.
        position: Vec3,
        /// Total emitted power Φ.
        power: Rgb,
    },
    /// A parallelogram `corner + u·edge_u + v·edge_v`, emitting constant radiance
    /// towards `edge_u × edge_v`.
    Area {
        /// One corner.
        corner: Vec3,
        /// First edge.
        edge_u: Vec3,
        /// Second edge.
        edge_v: Vec3,
        /// Emitted radiance L_e.
        radiance: Rgb,
    },
}

/// A photon leaving a light: origin, unit direction and power.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emission {
    /// Where the photon starts.
    pub origin: Vec3,
    /// Unit direction of travel.
    pub dir: Vec3,
    /// The photon's power, already divided by the number of photons emitted.
    pub power: Rgb,
    /// The surface normal at the origin (zero for point lights).
    pub normal: Vec3,
}

/// A point on a light as seen from a receiver, for a shadow ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// The point on the light.
    pub point: Vec3,
    /// Unit direction from the receiver to the light point.
    pub wi: Vec3,
    /// Distance from the receiver to the light point.
    pub dist: f32,
    /// Irradiance the sample contributes per unit receiver cosine: I/d² for a point
    /// light, L_e·cos θ_l·A/d² for an area light (already divided by the sample density).
    pub weight: Rgb,
}

impl Light {
    /// Total emitted power Φ: the point light's power, π·A·L_e for an area light.
    pub fn power(&self) -> Rgb {
        match self {
            Light::Point { power, .. } => *power,
            Light::Area { radiance, .. } => *radiance * (PI * self.area()),
        }
    }

    /// Area of an area light (zero for a point light).
    pub fn area(&self) -> f32 {
        match self {
            Light::Point { .. } => 0.0,
            Light::Area { edge_u, edge_v, .. } => edge_u.cross(*edge_v).length(),
        }
    }

    /// Unit emitting normal of an area light (zero for a point light).
    pub fn normal(&self) -> Vec3 {
        match self {
            Light::Point { .. } => Vec3::ZERO,
            Light::Area { edge_u, edge_v, .. } => edge_u.cross(*edge_v).normalize(),
        }
    }

    /// A representative position: the point light itself, the area light's centre.
    pub fn center(&self) -> Vec3 {
        match self {
            Light::Point { position, .. } => *position,
            Light::Area {
                corner,
                edge_u,
                edge_v,
                ..
            } => *corner + (*edge_u + *edge_v) * 0.5,
        }
    }

    /// The point at parameters (u, v) ∈ [0,1)² of an area light (the position of a point light).
    pub fn point_at(&self, u: f32, v: f32) -> Vec3 {
        match self {
            Light::Point { position, .. } => *position,
            Light::Area {
                corner,
                edge_u,
                edge_v,
                ..
            } => *corner + *edge_u * u + *edge_v * v,
        }
    }

    /// Emits one photon whose power is this light's share `scale` of its power Φ:
    /// uniformly over the sphere from a point light, cosine-distributed from a uniform
    /// point of an area light (both are Jensen's section 5.1.1 distributions).
    pub fn emit(&self, s: &mut Sampler, scale: f32) -> Emission {
        match self {
            Light::Point { position, power } => {
                // Departure from the seed: it normalises a point drawn in the cube
                // [-1,1]³, which crowds directions towards the cube's corners; uniform
                // sphere sampling gives every direction the same density, as Jensen's
                // rejection sampling does.
                let (u1, u2) = s.next_2d();
                Emission {
                    origin: *position,
                    dir: uniform_sphere(u1, u2),
                    power: *power * scale,
                    normal: Vec3::ZERO,
                }
            }
            Light::Area { .. } => {
                let (u, v) = s.next_2d();
                let (u1, u2) = s.next_2d();
                let n = self.normal();
                Emission {
                    origin: self.point_at(u, v),
                    dir: Frame::from_normal(n).to_world(cosine_hemisphere(u1, u2)),
                    power: self.power() * scale,
                    normal: n,
                }
            }
        }
    }

    /// The light as seen from receiver `p` through the point at (u, v) ∈ [0,1)²
    /// (ignored for point lights); `None` if `p` is behind an area light.
    pub fn sample_towards(&self, p: Vec3, u: f32, v: f32) -> Option<LightSample> {
        let point = self.point_at(u, v);
        let to = point - p;
        let d2 = to.length_squared();
        if !(d2 > 0.0) {
            return None;
        }
        let dist = d2.sqrt();
        let wi = to / dist;
        let weight = match self {
            Light::Point { power, .. } => *power / (4.0 * PI * d2),
            Light::Area { radiance, .. } => {
                let cos_l = -wi.dot(self.normal());
                if cos_l <= 0.0 {
                    return None;
                }
                *radiance * (cos_l * self.area() / d2)
            }
        };
        Some(LightSample {
            point,
            wi,
            dist,
            weight,
        })
    }

    /// Radiance seen when looking at the light from direction `wo` (pointing away from
    /// the light): L_e on the emitting side of an area light, zero otherwise.
    pub fn emitted_towards(&self, wo: Vec3) -> Rgb {
        match self {
            Light::Area { radiance, .. } if wo.dot(self.normal()) > 0.0 => *radiance,
            _ => Rgb::ZERO,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    #[test]
    fn area_light_power_and_emission() {
        let l = Light::Area {
            corner: Vec3::ZERO,
            edge_u: Vec3::X * 2.0,
            edge_v: Vec3::Z * 3.0,
            radiance: Rgb::ONE,
        };
        // edge_u × edge_v = x × z = -y: emits downwards.
        assert!((l.normal() - Vec3::NEG_Y).length() < 1e-6);
        assert!((l.power().x - 6.0 * PI).abs() < 1e-4);
        let mut s = Sampler::new(1, Stream::GlobalPhoton, 0, 0);
        for _ in 0..100 {
            let e = l.emit(&mut s, 0.5);
            assert!(e.dir.y < 0.0 && (e.power.x - 3.0 * PI).abs() < 1e-4);
        }
        assert!(l
            .sample_towards(Vec3::new(1.0, 1.0, 1.0), 0.5, 0.5)
            .is_none());
        let ls = l
            .sample_towards(Vec3::new(1.0, -2.0, 1.5), 0.5, 0.5)
            .unwrap();
        assert!((ls.weight.x - 6.0 / 4.0).abs() < 1e-5);
    }
}

//! Direct illumination by shadow rays (Jensen, section 9.1.1): each point light is one
//! shadow ray, each area light `shadow_rays` rays stratified over its surface.

use crate::geometry::{offset_origin, Normals, Ray};
use crate::light::Light;
use crate::material::{Material, Rgb};
use crate::record::{Event, Recorder};
use crate::rng::Sampler;
use crate::scene::Scene;
use glam::Vec3;

/// A grid of exactly `m` strata, as square as `m` allows: `cols` is the largest divisor
/// of `m` not above √m (a prime `m` gives strips), so that every stratum is sampled once.
pub fn strata(m: u32) -> (u32, u32) {
    let m = m.max(1);
    let mut cols = (m as f32).sqrt() as u32;
    while cols > 1 && !m.is_multiple_of(cols) {
        cols -= 1;
    }
    let cols = cols.max(1);
    (cols, m / cols)
}

/// Reflected radiance at `x` (normals `n` on the viewer's side, a plain unit normal for
/// a flat surface; viewer direction `wo`) due to light arriving straight from the
/// lights, with `rays` shadow rays per area light.
///
/// The cosine and the BRDF use the shading normal; the shadow ray starts off the
/// geometric surface, and a light behind the geometric surface gives nothing even where
/// the shading normal would see it (that light would leak through the surface).
#[allow(clippy::too_many_arguments)]
pub fn direct_light<R: Recorder>(
    scene: &Scene,
    x: Vec3,
    n: impl Into<Normals>,
    wo: Vec3,
    material: &Material,
    rays: u32,
    s: &mut Sampler,
    rec: &mut R,
) -> Rgb {
    let normals: Normals = n.into();
    let (ng, n) = (normals.ng, normals.ns);
    let smooth = normals.is_smooth();
    let origin = offset_origin(x, ng);
    let mut total = Rgb::ZERO;
    for (k, light) in scene.lights.iter().enumerate() {
        let m = match light {
            Light::Point { .. } => 1,
            Light::Area { .. } => rays.max(1),
        };
        // A grid of cols × rows = m strata over the light, jittered within each.
        let (cols, rows) = strata(m);
        let mut sum = Rgb::ZERO;
        let mut visible = 0;
        for j in 0..m {
            let (u1, u2) = s.next_2d();
            let u = ((j % cols) as f32 + u1) / cols as f32;
            let v = ((j / cols) as f32 + u2) / rows as f32;
            let Some(ls) = light.sample_towards(x, u, v) else {
                continue;
            };
            let cos = n.dot(ls.wi);
            if cos <= 0.0 || (smooth && ls.wi.dot(ng) <= 0.0) {
                continue;
            }
            let target = match light {
                Light::Point { .. } => ls.point,
                Light::Area { .. } => offset_origin(ls.point, light.normal()),
            };
            let to = target - origin;
            let dist = to.length();
            let shadow = Ray::new(origin, to / dist);
            let seen = !scene.geometry.occluded(&shadow, dist);
            let contribution = if seen {
                visible += 1;
                material.brdf(ls.wi, wo, n) * ls.weight * (cos / m as f32)
            } else {
                Rgb::ZERO
            };
            sum += contribution;
            if R::ENABLED {
                // What blocks the ray: the nearest surface before the light (asked only
                // when recording; the renderer needs just the any-hit test above).
                let blocker = if seen {
                    None
                } else {
                    scene
                        .geometry
                        .intersect(&shadow, dist)
                        .map(|h| h.tag.object)
                };
                rec.record(Event::ShadowRay {
                    light: k,
                    point: ls.point,
                    cos,
                    visible: seen,
                    blocker,
                    contribution,
                });
            }
        }
        if R::ENABLED {
            rec.record(Event::DirectLight {
                light: k,
                rays: m,
                visible,
                radiance: sum,
            });
        }
        total += sum;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::strata;

    #[test]
    fn strata_cover_exactly_m_cells() {
        for m in 1..100 {
            let (c, r) = strata(m);
            assert_eq!(c * r, m);
            assert!(c <= r);
        }
        assert_eq!(strata(16), (4, 4));
        assert_eq!(strata(12), (3, 4));
    }
}

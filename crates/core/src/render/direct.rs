//! Direct illumination by shadow rays (Jensen, section 9.1.1): each point light is one
//! shadow ray, each area light `shadow_rays` rays stratified over its surface, or
//! `penumbra_rays` where a pilot finds a penumbra.

use super::ShadingPoint;
use crate::geometry::{offset_origin, Normals, Ray};
use crate::light::{Light, LightSample};
use crate::material::Rgb;
use crate::record::{Event, Recorder};
use crate::rng::Sampler;
use crate::scene::Scene;
use crate::settings::RenderSettings;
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

/// How many shadow rays an area light gets at one point: `rays`, or `penumbra` where a
/// pilot finds the point in a penumbra (see [`direct_light`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadowRays {
    /// Rays where the light is wholly visible or wholly hidden (every ray without a pilot).
    pub rays: u32,
    /// Rays where the pilot saw part of the light; no pilot unless this exceeds `rays`.
    pub penumbra: u32,
}

impl ShadowRays {
    /// Always `rays` rays, no pilot.
    pub fn fixed(rays: u32) -> Self {
        Self {
            rays,
            penumbra: rays,
        }
    }

    /// The eye pass's rays: the `shadow_rays` and `penumbra_rays` settings.
    pub fn of(render: &RenderSettings) -> Self {
        Self {
            rays: render.shadow_rays,
            penumbra: render.penumbra_rays,
        }
    }

    /// Whether a pilot decides between the two counts.
    pub fn adaptive(&self) -> bool {
        self.penumbra > self.rays
    }
}

/// Shadow rays of the pilot that looks for a penumbra: one to each corner of the light.
pub const PILOT_SHADOW_RAYS: u32 = PILOT_CORNERS.len() as u32;

/// Where the pilot's rays go on the light, as (u, v): its four corners, 1% inside (a
/// ray to the very corner grazes whatever frames the light, such as the ceiling the
/// Cornell box's lamp is set in). Where an occluder's straight edge hides part of a
/// parallelogram light, the hidden part holds a corner, so the pilot sees the penumbra
/// unless less than a 1% strip is hidden (jittered pilot rays miss thin hidden strips,
/// and the strata such a strip crosses are the noisy ones).
const PILOT_CORNERS: [(f32, f32); 4] = [(0.01, 0.01), (0.99, 0.01), (0.01, 0.99), (0.99, 0.99)];

/// One shadow ray from `x` to the point (u, v) of `light`.
enum Shadow {
    /// The light point is behind the surface (or is `x`): no ray is cast.
    Behind,
    /// The ray was cast: the light sample, the receiver's cosine, and whether it arrived.
    Cast {
        ls: LightSample,
        cos: f32,
        ray: Ray,
        dist: f32,
        seen: bool,
    },
}

/// Casts the shadow ray from `x` (normals `nn`, ray origin `origin`) to `light` at (u, v).
fn shadow_ray(
    scene: &Scene,
    light: &Light,
    x: Vec3,
    nn: Normals,
    origin: Vec3,
    (u, v): (f32, f32),
) -> Shadow {
    let Some(ls) = light.sample_towards(x, u, v) else {
        return Shadow::Behind;
    };
    let cos = nn.ns.dot(ls.wi);
    if cos <= 0.0 || (nn.is_smooth() && ls.wi.dot(nn.ng) <= 0.0) {
        return Shadow::Behind;
    }
    let target = match light {
        Light::Point { .. } => ls.point,
        Light::Area { .. } => offset_origin(ls.point, light.normal()),
    };
    let to = target - origin;
    let dist = to.length();
    let ray = Ray::new(origin, to / dist);
    let seen = !scene.geometry.occluded(&ray, dist);
    Shadow::Cast {
        ls,
        cos,
        ray,
        dist,
        seen,
    }
}

/// The point (u, v) of stratum `j` of a `cols` × `rows` grid, jittered by `s`.
fn jittered(j: u32, (cols, rows): (u32, u32), s: &mut Sampler) -> (f32, f32) {
    let (u1, u2) = s.next_2d();
    (
        ((j % cols) as f32 + u1) / cols as f32,
        ((j / cols) as f32 + u2) / rows as f32,
    )
}

/// Reflected radiance at the point `at` (x, its normals on the viewer's side, viewer
/// direction ω_o, material) due to light arriving straight from the lights: one shadow ray per point light, and per area light `rays.rays` rays
/// stratified over it.
///
/// Adaptive shadow rays (a departure from Jensen's fixed count per area light): when
/// `rays.penumbra` exceeds `rays.rays`, a pilot of
/// [`PILOT_SHADOW_RAYS`] rays first looks at the corners of the area light. If some of
/// them reach it and some do not, `x` is in a penumbra and gets `rays.penumbra` rays;
/// otherwise `rays.rays`. The pilot only chooses the count: its rays are not part of the
/// value, and the jittered rays drawn after it are independent of it, so the estimate
/// stays unbiased whatever the pilot saw. Soft shadows are where few stratified rays are
/// noisiest (a shadow edge crosses a few strata, each of which either sees the light or
/// not); elsewhere every ray agrees and more would add nothing.
///
/// The cosine and the BRDF use the shading normal; the shadow ray starts off the
/// geometric surface, and a light behind the geometric surface gives nothing even where
/// the shading normal would see it (that light would leak through the surface).
pub fn direct_light<R: Recorder>(
    scene: &Scene,
    at: &ShadingPoint,
    rays: ShadowRays,
    s: &mut Sampler,
    rec: &mut R,
) -> Rgb {
    let ShadingPoint {
        x,
        nn,
        wo,
        material,
    } = *at;
    let origin = offset_origin(x, nn.ng);
    let mut total = Rgb::ZERO;
    for (k, light) in scene.lights.iter().enumerate() {
        let (m, pilot) = match light {
            Light::Point { .. } => (1, None),
            Light::Area { .. } if rays.adaptive() => {
                let seen = PILOT_CORNERS
                    .iter()
                    .filter(|&&uv| {
                        matches!(
                            shadow_ray(scene, light, x, nn, origin, uv),
                            Shadow::Cast { seen: true, .. }
                        )
                    })
                    .count() as u32;
                let penumbra = seen > 0 && seen < PILOT_SHADOW_RAYS;
                let m = if penumbra { rays.penumbra } else { rays.rays };
                (m.max(1), Some(seen))
            }
            Light::Area { .. } => (rays.rays.max(1), None),
        };
        // A grid of cols × rows = m strata over the light, jittered within each.
        let grid = strata(m);
        let mut sum = Rgb::ZERO;
        let mut visible = 0;
        for j in 0..m {
            let uv = jittered(j, grid, s);
            let Shadow::Cast {
                ls,
                cos,
                ray,
                dist,
                seen,
            } = shadow_ray(scene, light, x, nn, origin, uv)
            else {
                continue;
            };
            let contribution = if seen {
                visible += 1;
                material.brdf(ls.wi, wo, nn.ns) * ls.weight * (cos / m as f32)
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
                    scene.geometry.intersect(&ray, dist).map(|h| h.tag.object)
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
                pilot: pilot.map(|seen| (PILOT_SHADOW_RAYS, seen)),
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

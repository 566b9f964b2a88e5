//! Direct illumination by shadow rays (Jensen, section 9.1.1): each point light is one
//! shadow ray, each area light `shadow_rays` rays stratified over its surface.

use crate::geometry::{offset_origin, Ray};
use crate::inspect::{Event, Recorder};
use crate::light::Light;
use crate::material::{Material, Rgb};
use crate::rng::Sampler;
use crate::scene::Scene;
use glam::Vec3;

/// Reflected radiance at `x` (unit normal `n` on the viewer's side, viewer direction
/// `wo`) due to light arriving straight from the lights, with `rays` shadow rays per
/// area light.
#[allow(clippy::too_many_arguments)]
pub fn direct_light<R: Recorder>(
    scene: &Scene,
    x: Vec3,
    n: Vec3,
    wo: Vec3,
    material: &Material,
    rays: u32,
    s: &mut Sampler,
    rec: &mut R,
) -> Rgb {
    let origin = offset_origin(x, n);
    let mut total = Rgb::ZERO;
    for (k, light) in scene.lights.iter().enumerate() {
        let m = match light {
            Light::Point { .. } => 1,
            Light::Area { .. } => rays.max(1),
        };
        // A grid of cols × rows strata over the light, jittered within each.
        let cols = (m as f32).sqrt().ceil() as u32;
        let rows = m.div_ceil(cols);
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
            if cos <= 0.0 {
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
                material.brdf(ls.wi, wo) * ls.weight * (cos / m as f32)
            } else {
                Rgb::ZERO
            };
            sum += contribution;
            if R::ENABLED {
                rec.record(Event::ShadowRay {
                    light: k,
                    point: ls.point,
                    cos,
                    visible: seen,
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

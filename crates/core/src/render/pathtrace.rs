//! A plain unbiased path tracer with next-event estimation: the reference that photon
//! mapping approximates (pbrt-v4's `PathIntegrator`, restricted to photonscope's
//! materials).
//!
//! At each diffuse vertex the lights are sampled by shadow rays (one per light and
//! vertex; more samples per pixel average them) and the path continues in a
//! cosine-distributed direction. Light surfaces count only when seen by the camera or
//! through mirrors and glass, since every other path to them was already counted by
//! the shadow rays. Russian roulette ends paths after three bounces.

use super::{direct_light, record_hit, Context, ShadingPoint, ShadowRays};
use crate::geometry::{offset_origin, Ray};
use crate::material::{Material, Rgb};
use crate::record::{Event, Recorder};
use crate::rng::Sampler;
use crate::sampling::{cosine_hemisphere, Frame};

/// Bounces before Russian roulette may end a path.
pub const ROULETTE_AFTER: u32 = 3;

/// Radiance along eye ray `ray`.
pub(crate) fn radiance<R: Recorder>(ctx: &Context, ray: &Ray, s: &mut Sampler, rec: &mut R) -> Rgb {
    let scene = ctx.scene;
    let mut l = Rgb::ZERO;
    let mut beta = Rgb::ONE;
    let mut ray = *ray;
    let mut specular_bounce = true;
    for depth in 0..ctx.settings.render.max_depth {
        let Some(hit) = scene.geometry.intersect(&ray, f32::INFINITY) else {
            if R::ENABLED {
                rec.record(Event::Miss { depth });
            }
            break;
        };
        let wo = -ray.d;
        // The BSDF sees the shading normal ns; the geometric normal ng decides sides,
        // offsets, and which sampled directions leak through the surface (lost).
        let nn = hit.normals(wo);
        let n = nn.ng;
        record_hit(rec, depth, &hit, nn);
        let material = scene.material(hit.tag);
        let dir = match material {
            Material::Emitter { .. } => {
                if specular_bounce {
                    let light = scene.light_of_object(hit.tag.object).unwrap_or(0);
                    let le = scene.lights[light].emitted_towards(wo);
                    if R::ENABLED {
                        rec.record(Event::Emitted {
                            light,
                            radiance: le,
                        });
                    }
                    l += beta * le;
                }
                break;
            }
            Material::Diffuse { albedo, .. } => {
                // Next-event estimation.
                l += beta
                    * direct_light(
                        scene,
                        &ShadingPoint::new(hit.p, nn, wo, material),
                        ShadowRays::fixed(1),
                        s,
                        rec,
                    );
                let (u1, u2) = s.next_2d();
                // f_r cos θ / pdf = (ρ/π) cos θ / (cos θ / π) = ρ.
                beta *= *albedo;
                specular_bounce = false;
                let dir = Frame::from_normal(nn.ns).to_world(cosine_hemisphere(u1, u2));
                if nn.is_smooth() && !nn.above(dir) {
                    // Drawn about ns but below the geometric surface: absorbed.
                    break;
                }
                dir
            }
            Material::Glossy { albedo, .. } => {
                // Every glossy lobe, sharp or rough, is a real BRDF here: next-event
                // estimation with f_r per direction, then a direction drawn from the
                // lobe, β ← β ρ (e + 2)/(e + 1) cos θ. Light surfaces reached next are
                // not counted, since the shadow rays did. Unbiased for any roughness.
                l += beta
                    * direct_light(
                        scene,
                        &ShadingPoint::new(hit.p, nn, wo, material),
                        ShadowRays::fixed(1),
                        s,
                        rec,
                    );
                let lobes = material.specular(wo, nn, true).expect("glossy lobe");
                let chosen = lobes.choose(s);
                beta *= *albedo * chosen.weight;
                specular_bounce = false;
                if beta.max_element() <= 0.0 {
                    break;
                }
                chosen.dir
            }
            Material::Mirror { .. } | Material::Glass { .. } => {
                let front = hit.ng.dot(wo) > 0.0;
                let Some(lobes) = material.specular(wo, nn, front) else {
                    break;
                };
                let chosen = lobes.choose(s);
                // The weight is 1, or 0 for a direction that would leak.
                beta *= material.specular_albedo() * chosen.weight;
                specular_bounce = true;
                if chosen.kind == crate::material::SpecularKind::Refract {
                    beta *= super::jensen::refracted_radiance_scale(material, lobes.exiting);
                }
                chosen.dir
            }
        };
        if R::ENABLED {
            rec.record(Event::PathBounce { depth, beta });
        }
        if depth + 1 >= ROULETTE_AFTER {
            let q = beta.max_element().min(0.95);
            if q <= 0.0 || s.next_f32() >= q {
                break;
            }
            beta /= q;
        }
        let side = if dir.dot(n) > 0.0 { n } else { -n };
        ray = Ray::new(offset_origin(hit.p, side), dir);
    }
    l
}

//! SPPM's eye pass: one path per pixel and iteration, jittered within the pixel,
//! followed through mirrors, glass and sharp glossy lobes (one lobe chosen by
//! [`SpecularLobes::choose`](crate::material::SpecularLobes::choose)) to the first
//! surface that holds photons, where it leaves a *visible point* (Hachisuka and
//! Jensen 2009, section 3: "ray tracing pass").

use crate::geometry::{offset_origin, Normals, Ray, SurfaceHit};
use crate::material::{Material, Rgb};
use crate::record::{Event, Recorder};
use crate::render::{direct_light, record_hit, ShadingPoint, ShadowRays};
use crate::rng::{Sampler, Stream};
use crate::scene::Scene;
use crate::settings::{Settings, SppmDirect};
use glam::Vec3;

/// Where an eye path of one iteration ended: the point whose photons this iteration
/// gathers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisiblePoint {
    /// Position x.
    pub p: Vec3,
    /// Unit normal on the viewer's side.
    pub n: Vec3,
    /// Unit direction towards the viewer.
    pub wo: Vec3,
    /// Path weight β from the camera to here (tints, reflectances, lobe weights).
    pub beta: Rgb,
    /// Index of the surface's material in the scene.
    pub material: u32,
}

/// Traces iteration `iteration`'s eye path through pixel (`x`, `y`): the radiance it
/// found without photons (light surfaces seen through specular chains, and direct
/// light by shadow rays when that is the setting), and the visible point, if the path
/// reached a surface that holds photons.
pub fn trace_visible<R: Recorder>(
    scene: &Scene,
    settings: &Settings,
    x: u32,
    y: u32,
    iteration: u32,
    rec: &mut R,
) -> (Rgb, Option<VisiblePoint>) {
    let r = &settings.render;
    let pixel = y as u64 * r.width as u64 + x as u64;
    let mut s = Sampler::new(
        settings.photons.seed,
        Stream::SppmEye,
        pixel,
        iteration as u64,
    );
    // Every iteration jitters its path within the pixel: the progressive average is
    // then the pixel's integral, anti-aliased, as the 2009 paper's stochastic form wants.
    let (jx, jy) = s.next_2d();
    let mut ray = scene
        .camera
        .ray(x as f32 + jx, y as f32 + jy, r.width, r.height);
    if R::ENABLED {
        rec.record(Event::CameraRay {
            x,
            y,
            sample: iteration,
            ray,
        });
    }
    let mut beta = Rgb::ONE;
    let mut l = Rgb::ZERO;
    for depth in 0..r.max_depth {
        let Some(hit) = scene.geometry.intersect(&ray, f32::INFINITY) else {
            if R::ENABLED {
                rec.record(Event::Miss { depth });
            }
            return (l, None);
        };
        let wo = -ray.d;
        let nn = hit.normals(wo);
        record_hit(rec, depth, &hit, nn);
        let material = scene.material(hit.tag);
        if let Material::Emitter { .. } = material {
            let light = scene.light_of_object(hit.tag.object).unwrap_or(0);
            let le = scene.lights[light].emitted_towards(wo);
            if R::ENABLED {
                rec.record(Event::Emitted {
                    light,
                    radiance: le,
                });
            }
            return (l + beta * le, None);
        }
        if material.stores_photons() {
            if settings.sppm.direct == SppmDirect::ShadowRays {
                l += beta
                    * direct_light(
                        scene,
                        &ShadingPoint::new(hit.p, nn, wo, material),
                        ShadowRays::of(r),
                        &mut s,
                        rec,
                    );
            }
            // The visible point filters photons by, and evaluates the BRDF with, the
            // shading normal, as the photon-map estimate does.
            let vp = VisiblePoint {
                p: hit.p,
                n: nn.ns,
                wo,
                beta,
                material: hit.tag.material,
            };
            return (l, Some(vp));
        }
        // Mirror, glass or a sharp glossy lobe: continue along one chosen lobe.
        let Some((next, weight)) = specular_step(&hit, nn, wo, material, depth, &mut s, rec) else {
            return (l, None);
        };
        ray = next;
        beta *= weight;
        if beta.max_element() <= 0.0 {
            return (l, None);
        }
    }
    if R::ENABLED {
        rec.record(Event::DepthLimit { depth: r.max_depth });
    }
    (l, None)
}

/// The eye path's continuation at a mirror, glass or sharp glossy surface: one lobe
/// chosen, the ray along it (off the side it leaves by) and its weight; `None` when
/// the material offers no lobe.
fn specular_step<R: Recorder>(
    hit: &SurfaceHit,
    nn: Normals,
    wo: Vec3,
    material: &Material,
    depth: u32,
    s: &mut Sampler,
    rec: &mut R,
) -> Option<(Ray, Rgb)> {
    let n = nn.ng;
    let front = hit.ng.dot(wo) > 0.0;
    let lobes = material.specular(wo, nn, front)?;
    let chosen = lobes.choose(s);
    let weight = material.specular_albedo() * chosen.weight;
    let side = if chosen.dir.dot(n) > 0.0 { n } else { -n };
    let ray = Ray::new(offset_origin(hit.p, side), chosen.dir);
    if R::ENABLED {
        rec.record(Event::Specular {
            depth,
            kind: chosen.kind,
            fresnel: lobes.fresnel,
            weight,
            ray,
            glossy: chosen.glossy,
        });
    }
    Some((ray, weight))
}

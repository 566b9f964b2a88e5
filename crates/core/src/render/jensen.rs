//! The eye pass of the photon-mapping methods (Jensen, chapter 9).
//!
//! An eye ray is followed through mirrors and glass until it reaches a diffuse surface.
//! There the jensen method adds direct light (shadow rays), caustics (caustic map) and
//! indirect light (global map without its direct and caustic photons, or final
//! gathering); the seed method reads the whole global map and adds the ambient term.

use super::gather::final_gather;
use super::{direct_light, record_hit, Context, Scratch, ShadowRays};
use crate::geometry::{offset_origin, Normals, Ray, SurfaceHit};
use crate::material::{GlossySample, Material, Rgb};
use crate::photon::{radiance_estimate, radiance_estimate_with, MapKind, PhotonMap};
use crate::record::{Event, Recorder, SpecularKind};
use crate::rng::Sampler;
use crate::settings::Planted;
use glam::Vec3;

/// Glass interfaces at which both the reflected and the refracted ray are followed;
/// deeper ones pick one of them with probability F or 1 − F, so that the work of a ray
/// does not double with every interface.
pub const SPLIT_DEPTH: u32 = 2;

/// Radiance arriving along eye ray `ray` after `depth` specular bounces.
pub(crate) fn eye_radiance<R: Recorder>(
    ctx: &Context,
    ray: &Ray,
    depth: u32,
    s: &mut Sampler,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let scene = ctx.scene;
    let Some(hit) = scene.geometry.intersect(ray, f32::INFINITY) else {
        if R::ENABLED {
            rec.record(Event::Miss { depth });
        }
        return Rgb::ZERO;
    };
    let wo = -ray.d;
    // Both normals on the viewer's side: ns for shading, ng for sides and offsets.
    let n = hit.normals(wo);
    record_hit(rec, depth, &hit, n);
    let material = scene.material(hit.tag);
    match material {
        Material::Emitter { .. } => {
            let light = scene.light_of_object(hit.tag.object).unwrap_or(0);
            let radiance = scene.lights[light].emitted_towards(wo);
            if R::ENABLED {
                rec.record(Event::Emitted { light, radiance });
            }
            radiance
        }
        // Diffuse surfaces and rough glossy ones hold photons: shade them from the maps.
        m if m.stores_photons() => shade_diffuse(ctx, hit.p, n, wo, material, s, scratch, rec),
        // Mirrors, glass and sharp glossy lobes: follow the lobe.
        _ => specular(ctx, &hit, wo, depth, material, s, scratch, rec),
    }
}

#[allow(clippy::too_many_arguments)]
fn specular<R: Recorder>(
    ctx: &Context,
    hit: &SurfaceHit,
    wo: Vec3,
    depth: u32,
    material: &Material,
    s: &mut Sampler,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    if depth + 1 >= ctx.settings.render.max_depth {
        if R::ENABLED {
            rec.record(Event::DepthLimit { depth: depth + 1 });
        }
        return Rgb::ZERO;
    }
    let front = hit.ng.dot(wo) > 0.0;
    let Some(lobes) = material.specular(wo, hit.normals(wo), front) else {
        return Rgb::ZERO;
    };
    // Continuation rays start on the geometric side they leave to.
    let n = hit.facing(wo);
    let tint = material.specular_albedo();
    let follow = |kind: SpecularKind,
                  dir: Vec3,
                  weight: Rgb,
                  glossy: Option<GlossySample>,
                  s: &mut Sampler,
                  scratch: &mut Scratch,
                  rec: &mut R|
     -> Rgb {
        let side = if dir.dot(n) > 0.0 { n } else { -n };
        let ray = Ray::new(offset_origin(hit.p, side), dir);
        if R::ENABLED {
            rec.record(Event::Specular {
                depth,
                kind,
                fresnel: lobes.fresnel,
                weight,
                ray,
                glossy,
            });
        }
        if weight.max_element() <= 0.0 {
            return Rgb::ZERO;
        }
        weight * eye_radiance(ctx, &ray, depth + 1, s, scratch, rec)
    };
    match lobes.refract {
        // Near the camera glass splits the path into both lobes, weighted F and 1 − F
        // (and 0 for a lobe that a shading normal turned through the surface).
        Some(t) if depth < SPLIT_DEPTH => {
            let f = lobes.fresnel;
            let wr = lobes.delta_weight(SpecularKind::Reflect, lobes.reflect);
            let lr = follow(
                SpecularKind::Reflect,
                lobes.reflect,
                tint * (f * wr),
                None,
                s,
                scratch,
                rec,
            );
            let eta2 = refracted_radiance_scale(material, lobes.exiting);
            let wt = lobes.delta_weight(SpecularKind::Refract, t);
            let lt = follow(
                SpecularKind::Refract,
                t,
                tint * ((1.0 - f) * eta2 * wt),
                None,
                s,
                scratch,
                rec,
            );
            lr + lt
        }
        // A mirror, glass past the splitting depth and a sharp glossy lobe: one lobe
        // (weight: the tint, times f_r cos θ / (ρ pdf) for the glossy one).
        _ => {
            let chosen = lobes.choose(s);
            let eta2 = match chosen.kind {
                SpecularKind::Refract => refracted_radiance_scale(material, lobes.exiting),
                _ => 1.0,
            };
            follow(
                chosen.kind,
                chosen.dir,
                tint * (chosen.weight * eta2),
                chosen.glossy,
                s,
                scratch,
                rec,
            )
        }
    }
}

/// The factor by which radiance changes when an eye-side ray is refracted: radiance
/// divided by η² is what is conserved along a ray across an interface (Veach 1997,
/// section 5.2; pbrt-v4 section 9.5.2), so the radiance arriving on the eye's side of
/// index η_eye from the far side of index η_far is (η_eye / η_far)² times the
/// transmitted radiance: (1/ior)² when the eye ray enters the glass, ior² when it
/// leaves. Photons carry flux, which is not concentrated by refraction, and are not
/// scaled (crates/core/src/photon/trace.rs).
#[inline]
pub fn refracted_radiance_scale(material: &Material, exiting: bool) -> f32 {
    match material {
        Material::Glass { ior, .. } => {
            if exiting {
                ior * ior
            } else {
                1.0 / (ior * ior)
            }
        }
        _ => 1.0,
    }
}

/// The radiance leaving diffuse point `x` towards `wo`: direct light, the caustic
/// map's estimate and the indirect light (or, for the seed methods, the global
/// estimate and the material's ambient term), recorded as one `Diffuse` event.
#[allow(clippy::too_many_arguments)]
fn shade_diffuse<R: Recorder>(
    ctx: &Context,
    x: Vec3,
    nn: Normals,
    wo: Vec3,
    material: &Material,
    s: &mut Sampler,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let maps = ctx.maps;
    // The photon estimates filter photons by, and evaluate the BRDF with, the shading
    // normal (crates/core/src/photon/estimate.rs), as do the cache's weights.
    let n = nn.ns;
    let planted = ctx.shading.planted;
    let (direct, caustic, indirect, ambient) = match ctx.shading.eye {
        super::Eye::GlobalMapAndAmbient => {
            let indirect = global_estimate(ctx, x, n, wo, material, scratch, rec);
            let ambient = match material {
                Material::Diffuse { ambient, .. } => *ambient,
                _ => Rgb::ZERO,
            };
            (Rgb::ZERO, Rgb::ZERO, indirect, ambient)
        }
        _ => {
            let direct = direct_light(
                ctx.scene,
                x,
                nn,
                wo,
                material,
                ShadowRays::of(&ctx.settings.render),
                s,
                rec,
            );
            let caustic = estimate(
                &maps.caustic.map,
                MapKind::Caustic,
                x,
                n,
                wo,
                material,
                &ctx.caustic,
                planted,
                scratch,
                rec,
            );
            let indirect = indirect_light(ctx, x, nn, wo, material, s, scratch, rec);
            (direct, caustic, indirect, Rgb::ZERO)
        }
    };
    let total = direct + caustic + indirect + ambient;
    if R::ENABLED {
        rec.record(Event::Diffuse {
            direct,
            caustic,
            indirect,
            ambient,
            total,
        });
    }
    total
}

/// The indirect light at a diffuse point `x` (shading and geometric normals `nn`): final
/// gathering through the irradiance cache (or uncached) when the settings ask for it,
/// otherwise the global map's estimate.
#[allow(clippy::too_many_arguments)]
fn indirect_light<R: Recorder>(
    ctx: &Context,
    x: Vec3,
    nn: Normals,
    wo: Vec3,
    material: &Material,
    s: &mut Sampler,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let n = nn.ns;
    if ctx.settings.photons.final_gather > 0 && !ctx.maps.irradiance.is_empty() {
        // Through the irradiance cache at a Lambertian surface when there is a
        // cache; where no record is in reach (a point no placement pass saw) and
        // at glossy surfaces, an uncached gather.
        let cached = match (&ctx.cache, material) {
            (Some(c), Material::Diffuse { .. }) => c.interpolate(x, n, rec),
            _ => None,
        };
        let indirect = match cached {
            Some(e) => material.diffuse_albedo() * std::f32::consts::FRAC_1_PI * e,
            // An edge pixel's sub-sample looks up, it does not gather
            // (crates/core/src/render/edges.rs): out of the cache's reach, the global map.
            None if scratch.lookup_only() && ctx.cache.is_some() => {
                return global_estimate(ctx, x, n, wo, material, scratch, rec);
            }
            None => final_gather(ctx, x, nn, wo, material, s, scratch, rec),
        };
        if R::ENABLED && R::DETAIL {
            jensen_gather_aside(ctx, x, n, wo, material, scratch, rec);
        }
        indirect
    } else {
        global_estimate(ctx, x, n, wo, material, scratch, rec)
    }
}

/// For the debugger, beside final gathering: the global map's estimate at `x` that
/// `--final-gather 0` would read, recorded as [`Event::JensenGather`]. It draws no
/// random numbers and changes nothing the pixel computes.
fn jensen_gather_aside<R: Recorder>(
    ctx: &Context,
    x: Vec3,
    n: Vec3,
    wo: Vec3,
    material: &Material,
    scratch: &mut Scratch,
    rec: &mut R,
) {
    let mut aside = crate::record::EventLog::default();
    global_estimate(ctx, x, n, wo, material, scratch, &mut aside);
    for e in aside.events {
        if let Event::Gather(g) = e {
            rec.record(Event::JensenGather(g));
        }
    }
}

/// The global map's estimate at `x` with the context's settings and planted mistakes.
#[inline]
fn global_estimate<R: Recorder>(
    ctx: &Context,
    x: Vec3,
    n: Vec3,
    wo: Vec3,
    material: &Material,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let planted = ctx.shading.planted;
    let map = &ctx.maps.global.map;
    estimate(
        map,
        MapKind::Global,
        x,
        n,
        wo,
        material,
        &ctx.global,
        planted,
        scratch,
        rec,
    )
}

/// One photon-map estimate, with the planted mistakes of `planted` applied (the eye
/// pass's estimates, and a final-gather ray's end on a rough glossy surface).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn estimate<R: Recorder>(
    map: &PhotonMap,
    kind: MapKind,
    x: Vec3,
    n: Vec3,
    wo: Vec3,
    material: &Material,
    params: &crate::photon::GatherParams,
    planted: Planted,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    // An empty map estimates nothing; a recorder still hears that it was asked.
    if map.is_empty() && !R::ENABLED {
        return Rgb::ZERO;
    }
    if planted.two_pi_r2 || planted.kd_cos {
        // Planted mistakes (the seed's pseudo-code): f_r = k_d (N·L) per photon, and a
        // division by 2π r², twice the disc's area π r².
        let kd = material.diffuse_albedo();
        let disc = if planted.two_pi_r2 { 2.0 } else { 1.0 };
        return radiance_estimate_with(
            map,
            kind,
            x,
            n,
            params,
            disc,
            &mut scratch.heap,
            rec,
            |wi| {
                if planted.kd_cos {
                    kd * wi.dot(n).max(0.0)
                } else {
                    material.brdf(wi, wo, n)
                }
            },
        );
    }
    radiance_estimate(
        map,
        kind,
        x,
        n,
        wo,
        material,
        params,
        &mut scratch.heap,
        rec,
    )
}

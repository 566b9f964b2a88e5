//! The eye pass of the photon-mapping methods (Jensen, chapter 9).
//!
//! An eye ray is followed through mirrors and glass until it reaches a diffuse surface.
//! There the jensen method adds direct light (shadow rays), caustics (caustic map) and
//! indirect light (global map without its direct and caustic photons, or final
//! gathering); the seed method reads the whole global map and adds the ambient term.

use super::gather::final_gather;
use super::{direct_light, record_hit, Context, Scratch, ShadingPoint, ShadowRays};
use crate::geometry::{offset_origin, Ray, SurfaceHit};
use crate::material::{GlossySample, Material, Rgb};
use crate::photon::{radiance_estimate, radiance_estimate_with, Lookup, MapKind};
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
        m if m.stores_photons() => shade_diffuse(
            ctx,
            &ShadingPoint::new(hit.p, n, wo, material),
            s,
            scratch,
            rec,
        ),
        // Mirrors, glass and sharp glossy lobes: follow the lobe.
        _ => specular(ctx, &hit, wo, depth, s, scratch, rec),
    }
}

/// The radiance the eye ray arriving along `-wo` at the specular `hit` (a mirror, glass,
/// a sharp glossy lobe) after `depth` bounces brings back, by following its lobes.
fn specular<R: Recorder>(
    ctx: &Context,
    hit: &SurfaceHit,
    wo: Vec3,
    depth: u32,
    s: &mut Sampler,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let material = ctx.scene.material(hit.tag);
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

/// The radiance leaving the diffuse point `at` towards ω_o: direct light, the caustic
/// map's estimate and the indirect light (or, for the seed methods, the global
/// estimate and the material's ambient term), recorded as one `Diffuse` event.
fn shade_diffuse<R: Recorder>(
    ctx: &Context,
    at: &ShadingPoint,
    s: &mut Sampler,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let maps = ctx.maps;
    let material = at.material;
    let planted = ctx.shading.planted;
    let (direct, caustic, indirect, ambient) = match ctx.shading.eye {
        super::Eye::GlobalMapAndAmbient => {
            let indirect = global_estimate(ctx, at, scratch, rec);
            let ambient = match material {
                Material::Diffuse { ambient, .. } => *ambient,
                _ => Rgb::ZERO,
            };
            (Rgb::ZERO, Rgb::ZERO, indirect, ambient)
        }
        _ => {
            let direct = direct_light(ctx.scene, at, ShadowRays::of(&ctx.settings.render), s, rec);
            // The photon estimates filter photons by, and evaluate the BRDF with, the
            // shading normal (crates/core/src/photon/estimate.rs), as do the cache's
            // weights.
            let q = Lookup {
                map: &maps.caustic.map,
                kind: MapKind::Caustic,
                x: at.x,
                n: at.n(),
                params: &ctx.caustic,
            };
            let caustic = estimate(&q, at.wo, material, planted, scratch, rec);
            let indirect = indirect_light(ctx, at, s, scratch, rec);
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

/// The indirect light at the diffuse point `at`: final gathering through the
/// irradiance cache (or uncached) when the settings ask for it, otherwise the global
/// map's estimate.
fn indirect_light<R: Recorder>(
    ctx: &Context,
    at: &ShadingPoint,
    s: &mut Sampler,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let (x, n, material) = (at.x, at.n(), at.material);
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
                return global_estimate(ctx, at, scratch, rec);
            }
            None => final_gather(ctx, at, s, scratch, rec),
        };
        if R::ENABLED && R::DETAIL {
            jensen_gather_aside(ctx, at, scratch, rec);
        }
        indirect
    } else {
        global_estimate(ctx, at, scratch, rec)
    }
}

/// For the debugger, beside final gathering: the global map's estimate at `x` that
/// `--final-gather 0` would read, recorded as [`Event::JensenGather`]. It draws no
/// random numbers and changes nothing the pixel computes.
fn jensen_gather_aside<R: Recorder>(
    ctx: &Context,
    at: &ShadingPoint,
    scratch: &mut Scratch,
    rec: &mut R,
) {
    let mut aside = crate::record::EventLog::default();
    global_estimate(ctx, at, scratch, &mut aside);
    for e in aside.events {
        if let Event::Gather(g) = e {
            rec.record(Event::JensenGather(g));
        }
    }
}

/// The global map's estimate at `at` with the context's settings and planted mistakes.
#[inline]
fn global_estimate<R: Recorder>(
    ctx: &Context,
    at: &ShadingPoint,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let q = Lookup {
        map: &ctx.maps.global.map,
        kind: MapKind::Global,
        x: at.x,
        n: at.n(),
        params: &ctx.global,
    };
    estimate(&q, at.wo, at.material, ctx.shading.planted, scratch, rec)
}

/// One photon-map estimate of `q` towards `wo` off `material`, with the planted mistakes
/// of `planted` applied (the eye pass's estimates, and a final-gather ray's end on a
/// rough glossy surface).
#[inline]
pub(super) fn estimate<R: Recorder>(
    q: &Lookup,
    wo: Vec3,
    material: &Material,
    planted: Planted,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let n = q.n;
    // An empty map estimates nothing; a recorder still hears that it was asked.
    if q.map.is_empty() && !R::ENABLED {
        return Rgb::ZERO;
    }
    if planted.two_pi_r2 || planted.kd_cos {
        // Planted mistakes (the seed's pseudo-code): f_r = k_d (N·L) per photon, and a
        // division by 2π r², twice the disc's area π r².
        let kd = material.diffuse_albedo();
        let disc = if planted.two_pi_r2 { 2.0 } else { 1.0 };
        return radiance_estimate_with(q, disc, &mut scratch.heap, rec, |wi| {
            if planted.kd_cos {
                kd * wi.dot(n).max(0.0)
            } else {
                material.brdf(wi, wo, n)
            }
        });
    }
    radiance_estimate(q, wo, material, &mut scratch.heap, rec)
}

//! Final gathering (Jensen, section 9.3.2): the gather rays of a diffuse point, and what
//! one gather ray brings back from where it ends (the precomputed irradiance at the
//! nearest point, one shadow ray per light, and one bounce further when the ray is
//! short).

use super::jensen::refracted_radiance_scale;
use super::{direct_light, Context, Scratch, ShadingPoint, ShadowRays};
use crate::geometry::{offset_origin, Normals, Ray, SurfaceHit};
use crate::material::{Material, Rgb};
use crate::photon::{Lookup, MapKind, Use};
use crate::record::{Event, GatherOutcome, NoRecord, Recorder, SpecularKind, SpecularPasses};
use crate::rng::Sampler;
use crate::sampling::{cosine_hemisphere, Frame};
use glam::Vec3;

/// Indirect light at the point `at` by final gathering (Jensen, section 9.3.2): cosine-distributed
/// rays, stratified over the hemisphere, each bringing back the radiance of the diffuse
/// surface it ends on, read from the precomputed irradiance. At a glossy surface the
/// rays are drawn from its lobe instead (not stratified). The rays are drawn about the
/// shading normal and start off the geometric surface; one that points below the
/// geometric surface is not traced and brings nothing (it would leak).
pub(super) fn final_gather<R: Recorder>(
    ctx: &Context,
    at: &ShadingPoint,
    s: &mut Sampler,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let ShadingPoint {
        x,
        nn,
        wo,
        material,
    } = *at;
    let m = ctx.settings.photons.final_gather;
    let (cols, rows) = super::direct::strata(m);
    let frame = Frame::from_normal(nn.ns);
    let origin = offset_origin(x, nn.ng);
    let smooth = nn.is_smooth();
    let glossy = match material {
        Material::Glossy { .. } => material.specular(wo, nn, true),
        _ => None,
    };
    let mut sum = Rgb::ZERO;
    for j in 0..m {
        let (dir, w) = match &glossy {
            // f_r cos θ / pdf = ρ · weight for a direction drawn from the lobe.
            Some(lobes) => {
                let c = lobes.choose(s);
                (c.dir, c.weight)
            }
            None => {
                let (u1, u2) = s.next_2d();
                let u = ((j % cols) as f32 + u1) / cols as f32;
                let v = ((j / cols) as f32 + u2) / rows as f32;
                let dir = frame.to_world(cosine_hemisphere(u, v));
                (dir, if smooth && !nn.above(dir) { 0.0 } else { 1.0 })
            }
        };
        let g = if w > 0.0 {
            gather_ray(ctx, &Ray::new(origin, dir), Some(nn.ns), s, scratch)
        } else {
            GatherHit::below()
        };
        let (l, end, photon, outcome) = (g.radiance, g.end, g.photon, g.outcome);
        let l = l * w;
        sum += l;
        if R::ENABLED {
            rec.record(Event::FinalGatherRay {
                index: j,
                dir,
                end,
                photon,
                surface: g.surface,
                through: g.through,
                outcome,
                radiance: l,
            });
        }
    }
    // With cosine-distributed directions, f_r L cos θ / pdf = (ρ/π) L π = ρ L.
    let rho = material.diffuse_albedo() + glossy.map_or(Rgb::ZERO, |_| material.specular_albedo());
    let radiance = rho * sum / m as f32;
    if R::ENABLED {
        rec.record(Event::FinalGather { rays: m, radiance });
    }
    radiance
}

/// Where a gather ray went and what it brought back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GatherHit {
    /// Radiance leaving the surface reached, towards the ray (0 if none).
    pub radiance: Rgb,
    /// The diffuse (or rough glossy) point reached, after mirrors and glass.
    pub end: Option<Vec3>,
    /// The irradiance-map point whose value was used.
    pub photon: Option<u32>,
    /// Distance to the first surface the ray hit, whatever it is (infinite for a miss).
    pub first_t: f32,
    /// How it ended (too close to the gathering point's tangent plane for the
    /// precomputed irradiance: one more diffuse bounce was traced instead).
    pub outcome: GatherOutcome,
    /// The object it ended on (diffuse or glossy surface, light, or the mirror or glass
    /// that ended it); none when it escaped.
    pub surface: Option<u32>,
    /// The mirrors and glass it passed through on the way, in order.
    pub through: SpecularPasses,
}

impl GatherHit {
    /// A ray that pointed below the geometric surface and was not traced.
    pub fn below() -> Self {
        GatherHit {
            radiance: Rgb::ZERO,
            end: None,
            photon: None,
            first_t: f32::INFINITY,
            outcome: GatherOutcome::Below,
            surface: None,
            through: SpecularPasses::default(),
        }
    }
}

/// Follows a gather ray through mirrors and glass to a diffuse surface and returns the
/// radiance leaving it towards the ray: the direct light there by one shadow ray per
/// light, plus ρ/π times the irradiance of all but the direct photons precomputed at the
/// nearest irradiance-map point (crates/core/src/photon/irradiance.rs). Light surfaces and misses
/// bring nothing back: the light seen straight from x is its own shadow rays' part.
///
/// `from` is the normal of the gathering point x, when the ray starts there. A ray that
/// ends directly (no mirror or glass on the way) at a height h = t (ω · n_x) above x's
/// tangent plane smaller than the radius r of the irradiance estimate it would read
/// ends within r of the edge where the two surfaces meet (exactly so for perpendicular
/// planes: the distance from the end to that edge is h). There the estimate's disc
/// reaches over the edge onto the other surface, whose photons it refuses by their
/// normals: divided by the whole disc it reads too little light, and divided by the part
/// of the disc on its surface (the precomputed irradiance's coverage correction) it
/// still assumes the light even over that part, where next to a corner it is not.
/// Such a ray is taken one diffuse bounce further instead: the indirect light at its end
/// is ρ times the radiance brought back by one cosine-distributed gather ray from there
/// (read from the precomputed irradiance as usual), plus the caustic map's irradiance
/// for the light that arrives there by mirrors and glass, which a gather ray does not
/// bring back. This is Jensen's remedy for short final-gather rays (section 9.3.2: "if
/// the ray is short, use a more accurate computation"), with the height above the tangent
/// plane in place of the distance, so that grazing rays to far points are not refined.
/// Measured on the Cornell box at 256×256 (examples/equal_time.rs), before the coverage
/// correction existed, uncached final gathering made the top of a wall next to the
/// ceiling 15–20% too dark without it; with the coverage correction alone, the floor and
/// the face of the short block beside their common edge came out over 10% too bright.
///
/// The bounce's own gather ray is refined the same way, up to `SHORT_RAY_LEVELS`
/// bounces in all: in the corner itself (the foot of the short block) the next bounce's
/// ray is short again, and its end, next to the same corner, reads the same blurred
/// estimate.
pub fn gather_ray(
    ctx: &Context,
    ray: &Ray,
    from: Option<Vec3>,
    s: &mut Sampler,
    scratch: &mut Scratch,
) -> GatherHit {
    gather_ray_levels(ctx, ray, from, SHORT_RAY_LEVELS, s, scratch)
}

/// A gather ray's end on a diffuse surface, for [`diffuse_end`].
struct DiffuseEnd<'a> {
    /// The hit.
    hit: &'a SurfaceHit,
    /// The ray that reached it.
    ray: &'a Ray,
    /// Its normals, facing the ray.
    nn: Normals,
    /// The surface's albedo ρ.
    albedo: Rgb,
    /// The normal of the point the gather started from (for the short-ray test).
    from: Option<Vec3>,
    /// Short-ray bounces left.
    levels: u32,
    /// Whether the ray reached it directly (no mirror or glass on the way).
    first: bool,
}

/// The radiance a gather ray brings back from its end on a diffuse surface: one shadow
/// ray per light for the direct light, and the precomputed irradiance at the nearest
/// point (or, when the ray is short, one bounce further: see [`gather_ray`]); with the
/// ray's outcome and the irradiance point used.
fn diffuse_end(
    ctx: &Context,
    end: &DiffuseEnd,
    s: &mut Sampler,
    scratch: &mut Scratch,
) -> (Rgb, GatherOutcome, Option<u32>) {
    let (hit, ray, nn, levels) = (end.hit, end.ray, end.nn, end.levels);
    let wo = -ray.d;
    let found = ctx
        .maps
        .irradiance
        .lookup(hit.p, nn.ns, ctx.global.max_radius, &mut scratch.heap);
    // Direct light by one shadow ray per light (stratified over an area light's single
    // cell); the precomputed irradiance holds the rest.
    let material = ctx.scene.material(hit.tag);
    let mut l = direct_light(
        ctx.scene,
        &ShadingPoint::new(hit.p, nn, wo, material),
        ShadowRays::fixed(1),
        s,
        &mut NoRecord,
    );
    let near_edge = |k: u32| {
        let height = end
            .from
            .map_or(f32::INFINITY, |nx| hit.t * ray.d.dot(nx).abs());
        levels > 0 && end.first && height < ctx.maps.irradiance.radius(k)
    };
    match found {
        Some((k, _)) if near_edge(k) => {
            l += end.albedo * secondary_bounce(ctx, hit.p, nn, levels - 1, s, scratch);
            (l, GatherOutcome::Further, None)
        }
        Some((k, _)) => {
            let e = ctx.maps.irradiance.value(k);
            l += end.albedo * std::f32::consts::FRAC_1_PI * e;
            (l, GatherOutcome::Diffuse, Some(k))
        }
        None => (l, GatherOutcome::Unlit, None),
    }
}

/// How many diffuse bounces a short gather ray may be taken further, one after another
/// (see [`gather_ray`]). Measured at the foot of the short block's front face in the
/// Cornell box, 40 000 gather rays against the path tracer: the gathered radiance was
/// 7.7% too bright with one bounce, 4.4% with two, 1.7% with three, 1.2% with four.
pub const SHORT_RAY_LEVELS: u32 = 3;

/// [`gather_ray`] with `levels` short-ray bounces left.
fn gather_ray_levels(
    ctx: &Context,
    ray: &Ray,
    from: Option<Vec3>,
    levels: u32,
    s: &mut Sampler,
    scratch: &mut Scratch,
) -> GatherHit {
    let scene = ctx.scene;
    let mut ray = *ray;
    let mut weight = Rgb::ONE;
    let mut out = GatherHit {
        radiance: Rgb::ZERO,
        end: None,
        photon: None,
        first_t: f32::INFINITY,
        outcome: GatherOutcome::Escaped,
        surface: None,
        through: SpecularPasses::default(),
    };
    for bounce in 0..ctx.settings.render.max_depth {
        let Some(hit) = scene.geometry.intersect(&ray, f32::INFINITY) else {
            return out;
        };
        if bounce == 0 {
            out.first_t = hit.t;
        }
        let wo = -ray.d;
        let nn = hit.normals(wo);
        let n = nn.ns;
        let material = scene.material(hit.tag);
        out.surface = Some(hit.tag.object);
        match material {
            Material::Diffuse { albedo, .. } => {
                out.end = Some(hit.p);
                let end = DiffuseEnd {
                    hit: &hit,
                    ray: &ray,
                    nn,
                    albedo: *albedo,
                    from,
                    levels,
                    first: bounce == 0,
                };
                let (l, outcome, photon) = diffuse_end(ctx, &end, s, scratch);
                out.outcome = outcome;
                out.photon = photon;
                out.radiance = weight * l;
                return out;
            }
            Material::Emitter { .. } => {
                out.outcome = GatherOutcome::Light;
                return out;
            }
            // A rough glossy surface has no precomputed irradiance (its radiance depends
            // on the direction): estimate it from the global map, BRDF per photon.
            Material::Glossy { .. } if material.stores_photons() => {
                let params = crate::photon::GatherParams {
                    use_photons: Use::All,
                    ..ctx.global
                };
                let q = Lookup {
                    map: &ctx.maps.global.map,
                    kind: MapKind::Global,
                    x: hit.p,
                    n,
                    params: &params,
                };
                let l = super::jensen::estimate(
                    &q,
                    wo,
                    material,
                    ctx.shading.planted,
                    scratch,
                    &mut NoRecord,
                );
                out.end = Some(hit.p);
                out.radiance = weight * l;
                out.outcome = GatherOutcome::Glossy;
                return out;
            }
            _ => {
                let front = hit.ng.dot(wo) > 0.0;
                let Some(lobes) = material.specular(wo, nn, front) else {
                    out.outcome = GatherOutcome::Lost;
                    return out;
                };
                let chosen = lobes.choose(s);
                let dir = chosen.dir;
                weight *= material.specular_albedo() * chosen.weight;
                if chosen.kind == SpecularKind::Refract {
                    weight *= refracted_radiance_scale(material, lobes.exiting);
                }
                if weight.max_element() <= 0.0 {
                    out.outcome = GatherOutcome::Lost;
                    return out;
                }
                out.through.push(hit.tag.object);
                let ng = nn.ng;
                let side = if dir.dot(ng) > 0.0 { ng } else { -ng };
                ray = Ray::new(offset_origin(hit.p, side), dir);
            }
        }
    }
    // The maximum depth was reached in mirrors and glass.
    out.outcome = GatherOutcome::Lost;
    out
}

/// The indirect light arriving at the diffuse point `y` (normals `nn` on the side the
/// gather ray came from), divided by ρ: the radiance brought back by one
/// cosine-distributed gather ray from `y` (with f_r cos θ / pdf = ρ, the ray's radiance
/// alone), plus the caustic map's irradiance at `y` over π (light arriving by mirrors and
/// glass, which a gather ray that reaches a light does not bring back). The ray is drawn
/// about the shading normal and brings nothing if it points below the geometric surface;
/// with `levels` left, it is itself refined when short.
fn secondary_bounce(
    ctx: &Context,
    y: Vec3,
    nn: Normals,
    levels: u32,
    s: &mut Sampler,
    scratch: &mut Scratch,
) -> Rgb {
    let n = nn.ns;
    let (u1, u2) = s.next_2d();
    let dir = Frame::from_normal(n).to_world(cosine_hemisphere(u1, u2));
    let l = if nn.is_smooth() && !nn.above(dir) {
        Rgb::ZERO
    } else {
        gather_ray_levels(
            ctx,
            &Ray::new(offset_origin(y, nn.ng), dir),
            (levels > 0).then_some(n),
            levels,
            s,
            scratch,
        )
        .radiance
    };
    let caustic = &ctx.maps.caustic.map;
    let e_caustic = if caustic.is_empty() {
        Rgb::ZERO
    } else {
        crate::photon::planted_irradiance_estimate(
            caustic,
            y,
            n,
            &ctx.caustic,
            false,
            ctx.shading.planted,
            &mut scratch.heap,
        )
    };
    l + e_caustic * std::f32::consts::FRAC_1_PI
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::build_maps;
    use crate::photon::BuildOptions;
    use crate::progress::Silent;
    use crate::rng::Stream;

    /// At the foot of the Cornell box's short block, where most gather rays end on the
    /// floor beside the block and are short, the radiance they bring back agrees with
    /// the path tracer's along the same rays. Measured: with one short-ray bounce
    /// +9.7% ± 0.7% (a bias the tolerance below rejects), with [`SHORT_RAY_LEVELS`] (3)
    /// +2.2% ± 0.8%. Allowed: 3% (what is left of the estimate's blur at the last level,
    /// and the n-nearest estimate's n/(n − 1)) plus 4 standard errors of the difference.
    #[test]
    fn short_rays_at_the_foot_of_a_block_agree_with_the_path_tracer() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell.json");
        let (scene, mut settings) = crate::load::load_scene(&path).unwrap();
        settings.photons.cache.enabled = false;
        let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
        let ctx = Context::new(&scene, &settings, &maps);
        // The point pixel (174, 239) of a 256 × 256 view sees: on the block's front
        // face, 0.6 units above the floor.
        let eye = scene.camera.ray(174.5, 239.5, 256, 256);
        let hit = scene.geometry.intersect(&eye, f32::INFINITY).unwrap();
        assert!(hit.p.y < 1.0, "{:?}", hit.p);
        let n = hit.normals(-eye.d).ng;
        let frame = Frame::from_normal(n);
        let origin = offset_origin(hit.p, n);
        let mut scratch = Scratch::default();
        let mut s = Sampler::new(7, Stream::Pixel, 1, 2);
        let rays = 160_000;
        let (mut ours, mut theirs, mut d2) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..rays {
            let (u1, u2) = s.next_2d();
            let ray = Ray::new(origin, frame.to_world(cosine_hemisphere(u1, u2)));
            if let Some(h) = scene.geometry.intersect(&ray, f32::INFINITY) {
                if matches!(scene.material(h.tag), Material::Emitter { .. }) {
                    continue; // the light seen from x is its shadow rays' part
                }
            }
            let g = gather_ray(&ctx, &ray, Some(n), &mut s, &mut scratch).radiance;
            let paths = 4;
            let pt = (0..paths)
                .map(|k| {
                    let mut sp = Sampler::new(11, Stream::Pixel, i, k);
                    super::super::pathtrace::radiance(&ctx, &ray, &mut sp, &mut NoRecord)
                        .element_sum() as f64
                })
                .sum::<f64>()
                / paths as f64;
            let a = g.element_sum() as f64;
            ours += a;
            theirs += pt;
            d2 += (a - pt) * (a - pt);
        }
        let k = rays as f64;
        let diff = (ours - theirs) / k;
        let se = ((d2 / k - diff * diff) / (k - 1.0)).sqrt();
        let mean = theirs / k;
        assert!(
            diff.abs() < 0.03 * mean + 4.0 * se,
            "gathered {:.5} vs path traced {:.5} (difference {:+.2}%, standard error {:.2}%)",
            ours / k,
            mean,
            100.0 * diff / mean,
            100.0 * se / mean
        );
    }
}

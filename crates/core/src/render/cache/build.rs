//! Placing the cache's records before the eye pass, in an order that does not depend
//! on threads.
//!
//! Ward et al. make a record whenever a lookup finds none in reach, so their cache
//! depends on the order in which pixels are shaded: with threads, on scheduling.
//! photonscope places records in fixed passes instead:
//!
//! 1. The candidates: the diffuse points of every pixel's eye path through the pixel
//!    centre (the eye pass's own path when `spp` = 1), found through mirrors and glass
//!    wherever the eye pass splits the path into both lobes.
//! 2. Passes from coarse to fine. Pass 0 visits the pixels whose coordinates are
//!    multiples of a stride S; each later pass halves the stride and visits, in three
//!    sub-passes, the new pixels at odd multiples of it in x, in y, and in both.
//! 3. In a (sub-)pass every candidate asks the cache as it stood when the pass began
//!    whether a record reaches it; those that no record reaches make one. The records
//!    are made in parallel and added in candidate order when the pass ends.
//!
//! So the records, and every image made from them, are the same with any number of
//! threads. Two candidates of one pass may both make a record where one would do; the
//! candidates of a pass are 2 × stride pixels apart, so this is rare once the coarse
//! passes have covered the open surfaces.

use super::hemisphere::Strata;
use super::record::{make_record, Site};
use super::IrradianceCache;
use crate::geometry::{offset_origin, Normals, Ray};
use crate::material::{Material, SpecularKind};
use crate::progress::Progress;
use crate::record::NoRecord;
use crate::render::jensen::SPLIT_DEPTH;
use crate::render::{Context, Scratch};
use glam::Vec3;
use rayon::prelude::*;

/// Stride of the first pass, in pixels (smaller for small images).
pub const FIRST_STRIDE: u32 = 16;

/// The diffuse points (point, normals on the viewer's side) of the eye path through the
/// centre of pixel (`x`, `y`), following mirrors and both glass lobes down to the depth
/// where the eye pass stops splitting (deeper points are found by the eye pass alone and
/// gathered there without the cache).
pub fn pixel_points(ctx: &Context, x: u32, y: u32) -> Vec<(Vec3, Normals)> {
    let r = &ctx.settings.render;
    let ray = ctx
        .scene
        .camera
        .ray(x as f32 + 0.5, y as f32 + 0.5, r.width, r.height);
    let mut out = Vec::new();
    follow(ctx, &ray, 0, &mut out);
    out
}

fn follow(ctx: &Context, ray: &Ray, depth: u32, out: &mut Vec<(Vec3, Normals)>) {
    let Some(hit) = ctx.scene.geometry.intersect(ray, f32::INFINITY) else {
        return;
    };
    let wo = -ray.d;
    let nn = hit.normals(wo);
    let n = nn.ng;
    let material = ctx.scene.material(hit.tag);
    match material {
        Material::Diffuse { .. } => out.push((hit.p, nn)),
        // Glossy surfaces are gathered without the cache; their lobes are random.
        Material::Emitter { .. } | Material::Glossy { .. } => {}
        Material::Mirror { .. } | Material::Glass { .. } => {
            if depth + 1 >= ctx.settings.render.max_depth {
                return;
            }
            let front = hit.ng.dot(wo) > 0.0;
            let Some(lobes) = material.specular(wo, nn, front) else {
                return;
            };
            // The same continuation rays as the eye pass (crates/core/src/render/jensen.rs), none
            // along a lobe that a shading normal turned through the surface.
            let mut go = |kind: SpecularKind, dir: Vec3| {
                if !lobes.keeps_side(kind, dir) {
                    return;
                }
                let side = if dir.dot(n) > 0.0 { n } else { -n };
                follow(
                    ctx,
                    &Ray::new(offset_origin(hit.p, side), dir),
                    depth + 1,
                    out,
                );
            };
            match lobes.refract {
                Some(t) if depth < SPLIT_DEPTH => {
                    go(SpecularKind::Reflect, lobes.reflect);
                    go(SpecularKind::Refract, t);
                }
                None => go(SpecularKind::Reflect, lobes.reflect),
                Some(_) => {}
            }
        }
    }
}

/// Whether pixel (`x`, `y`) is visited by the pass of stride `stride` whose sub-pass is
/// `sub` (0: odd multiple in x only, 1: in y only, 2: in both); the first pass
/// (`first`) visits every multiple of its stride.
fn visited(x: u32, y: u32, stride: u32, sub: u32, first: bool) -> bool {
    if !x.is_multiple_of(stride) || !y.is_multiple_of(stride) {
        return false;
    }
    if first {
        return true;
    }
    let (ox, oy) = ((x / stride) % 2 == 1, (y / stride) % 2 == 1);
    match sub {
        0 => ox && !oy,
        1 => !ox && oy,
        _ => ox && oy,
    }
}

/// Places the records of the irradiance cache for the eye pass of `ctx` (see the module
/// documentation for the order).
pub fn build_cache(ctx: &Context, progress: &dyn Progress) -> IrradianceCache {
    let (w, h) = (ctx.settings.render.width, ctx.settings.render.height);
    let c = ctx.settings.photons.cache;
    let strata = Strata::for_rays(ctx.settings.photons.final_gather);
    // 1. Candidates: their bounds and count. A pixel's points are traced again in the
    // pass that visits it (each pixel is visited by one pass) rather than kept for the
    // whole frame: kept, they held about 180 bytes per pixel (a list per pixel), more
    // than the image itself (docs/performance.md, "Memory per pixel").
    let empty = || {
        (
            Vec3::splat(f32::INFINITY),
            Vec3::splat(f32::NEG_INFINITY),
            0u64,
        )
    };
    let (mut lo, mut hi, points) = (0..w * h)
        .into_par_iter()
        .with_min_len(64)
        .map(|i| {
            pixel_points(ctx, i % w, i / w)
                .iter()
                .fold(empty(), |(lo, hi, n), &(p, _)| {
                    (lo.min(p), hi.max(p), n + 1)
                })
        })
        .reduce(empty, |a, b| (a.0.min(b.0), a.1.max(b.1), a.2 + b.2));
    if lo.x > hi.x {
        (lo, hi) = (Vec3::ZERO, Vec3::ZERO);
    }
    let mut cache = IrradianceCache::new(c.error, strata, lo, hi, c.max_spacing);
    cache.stats.pixels = w as u64 * h as u64;
    cache.stats.points = points;
    // 2. Passes from the coarse stride down to 1.
    let mut stride = FIRST_STRIDE;
    while stride > 1 && (stride > w / 4 || stride > h / 4) {
        stride /= 2;
    }
    let mut schedule = vec![(stride, 0, true)];
    let mut s = stride;
    while s > 1 {
        s /= 2;
        schedule.extend([(s, 0, false), (s, 1, false), (s, 2, false)]);
    }
    progress.begin("placing irradiance-cache records", schedule.len() as u64);
    for (pass, &(stride, sub, first)) in schedule.iter().enumerate() {
        if progress.cancelled() {
            break;
        }
        let visits: Vec<u32> = (0..w * h)
            .filter(|&i| visited(i % w, i / w, stride, sub, first))
            .collect();
        // 3. Records where the cache as it stood at the start of the pass reaches none,
        // in candidate order (pixel, then point); only the records made are kept.
        let made: Vec<_> = visits
            .par_iter()
            .with_min_len(8)
            .map_init(Scratch::default, |scratch, &i| {
                let mut records = Vec::new();
                for (k, (p, n)) in pixel_points(ctx, i % w, i / w).into_iter().enumerate() {
                    // A cancelled run (Ctrl-C, a newer run in the debugger) is thrown
                    // away: the records left are skipped.
                    if progress.cancelled() || cache.covers(p, n.ns) {
                        continue;
                    }
                    let site = Site {
                        p,
                        // Ward's weights compare shading normals; rays start off ng.
                        n: n.ns,
                        ng: n.ng,
                        pixel: i,
                        point: k as u32,
                        pass: pass as u32,
                    };
                    records.push(make_record(ctx, site, strata, 0, scratch, &mut NoRecord));
                }
                records
            })
            .flatten_iter()
            .collect();
        let before = cache.records.len();
        for r in made {
            cache.push(r);
        }
        if sub == 0 || first {
            cache.stats.strides.push(stride);
            cache.stats.per_pass.push(0);
        }
        if let Some(last) = cache.stats.per_pass.last_mut() {
            *last += (cache.records.len() - before) as u32;
        }
        progress.advance(1);
    }
    progress.end();
    cache
}

//! Adaptive supersampling of geometric edges: a pixel whose camera rays through its
//! centre and its four corners meet different surfaces (another object, a normal that
//! turns, nothing) is shaded by `edge_samples` sub-samples (16 by default: a 4 × 4
//! grid), one jittered in each cell of a grid over the pixel, instead of one through
//! its centre.
//!
//! One sample per pixel through the centre gives an edge pixel all or nothing of each
//! surface: measured on the Cornell box at 256 × 256 against a path-traced reference
//! averaged over each pixel's area, the row where the floor's front edge crosses the
//! pixels came out black where the reference is a third covered, and one block of a
//! 4 × 4 grid over the image was 2.44 % off. Supersampling only the pixels that straddle
//! an edge resolves them for the price of the few percent of pixels that do. The
//! probes find edges, not shading detail: shadow boundaries and light seen in mirrors
//! stay at one sample (shadow rays already average the penumbra).
//!
//! A sub-sample's final gathering reads the irradiance cache only (a lookup,
//! [`Scratch::lookup_only`]): where no record is in reach it reads the global photon
//! map directly (the estimate of `--final-gather 0`) instead of gathering, so the extra
//! samples cost direct light and a lookup each.

use super::{Context, Scratch};
use crate::geometry::Ray;
use crate::settings::Method;
use glam::Vec3;

/// Cosine below which two probes' normals count as different surfaces (26°): the
/// faces of a box differ by 90°, the triangles of a smooth mesh by a few degrees.
pub const EDGE_COS: f32 = 0.9;

/// What a probe ray met first: the object and its geometric normal, or nothing.
type Probe = Option<(u32, Vec3)>;

fn probe(ctx: &Context, x: f32, y: f32) -> Probe {
    let r = &ctx.settings.render;
    let ray: Ray = ctx.scene.camera.ray(x, y, r.width, r.height);
    ctx.scene
        .geometry
        .intersect(&ray, f32::INFINITY)
        .map(|h| (h.tag.object, h.ng))
}

fn same(a: &Probe, b: &Probe) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some((oa, na)), Some((ob, nb))) => oa == ob && na.dot(*nb).abs() >= EDGE_COS,
        _ => false,
    }
}

/// The number of distinct surfaces that pixel (`x`, `y`)'s five probes (centre and
/// corners) meet, when the pixel is to be supersampled (more than one, jensen, and
/// `edge_samples` above `spp`); `None` otherwise.
pub fn edge_surfaces(ctx: &Context, x: u32, y: u32) -> Option<u32> {
    let r = &ctx.settings.render;
    if r.method != Method::Jensen || r.edge_samples <= r.spp {
        return None;
    }
    let (fx, fy) = (x as f32, y as f32);
    let probes = [
        probe(ctx, fx + 0.5, fy + 0.5),
        probe(ctx, fx, fy),
        probe(ctx, fx + 1.0, fy),
        probe(ctx, fx, fy + 1.0),
        probe(ctx, fx + 1.0, fy + 1.0),
    ];
    let mut distinct: Vec<&Probe> = Vec::with_capacity(5);
    for p in &probes {
        if !distinct.iter().any(|q| same(q, p)) {
            distinct.push(p);
        }
    }
    (distinct.len() > 1).then_some(distinct.len() as u32)
}

/// Where sub-sample `k` of `n` lies within its pixel, given the jitter (`u`, `v`) in
/// [0, 1)²: in cell k of a ⌈√n⌉-wide grid, row by row (cells past n are left empty).
pub fn stratum(k: u32, n: u32, u: f32, v: f32) -> (f32, f32) {
    let side = (n as f32).sqrt().ceil().max(1.0) as u32;
    let rows = n.div_ceil(side);
    (
        ((k % side) as f32 + u) / side as f32,
        ((k / side) as f32 + v) / rows as f32,
    )
}

impl Scratch {
    /// Whether final gathering may only read the irradiance cache (set while an edge
    /// pixel's sub-samples are shaded).
    pub fn lookup_only(&self) -> bool {
        self.lookup_only
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strata_cover_the_pixel_once_each() {
        let n = 16;
        let mut cells = vec![0u32; 16];
        for k in 0..n {
            let (x, y) = stratum(k, n, 0.5, 0.5);
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            cells[(y * 4.0) as usize * 4 + (x * 4.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
        // A count that is not a square: 8 samples in a 3-wide grid of 3 rows.
        let (x, y) = stratum(7, 8, 0.999, 0.999);
        assert!(x < 1.0 && y < 1.0);
    }
}

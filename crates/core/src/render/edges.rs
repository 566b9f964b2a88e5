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
//! A frame's probes are traced once into an [`EdgeMap`] (each pixel corner once for the
//! four pixels that share it): measured on the Cornell box at 512², five probes per
//! pixel cost about as much as the sub-samples they called for.
//!
//! A sub-sample's final gathering reads the irradiance cache only (a lookup,
//! [`Scratch::lookup_only`]): where no record is in reach it reads the global photon
//! map directly (the estimate of `--final-gather 0`) instead of gathering, so the extra
//! samples cost direct light and a lookup each.

use super::{Context, Scratch};
use crate::geometry::Ray;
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

/// Whether pixels are supersampled at edges at all: where the method's shading says so
/// (jensen), with `edge_samples` above `spp`.
fn enabled(ctx: &Context) -> bool {
    let r = &ctx.settings.render;
    ctx.shading.edge_supersamples && r.edge_samples > r.spp
}

/// The number of distinct surfaces among one pixel's five probes (centre, then the
/// four corners), when more than one.
fn distinct(probes: [&Probe; 5]) -> Option<u32> {
    let mut seen: [&Probe; 5] = [probes[0]; 5];
    let mut count = 0;
    for p in probes {
        if !seen[..count].iter().any(|q| same(q, p)) {
            seen[count] = p;
            count += 1;
        }
    }
    (count > 1).then_some(count as u32)
}

/// The number of distinct surfaces that pixel (`x`, `y`)'s five probes (centre and
/// corners) meet, when the pixel is to be supersampled (more than one, jensen, and
/// `edge_samples` above `spp`); `None` otherwise. Reads the frame's `EdgeMap` when
/// the render made one (the same probes, each corner traced once for the four pixels
/// that share it), else traces the five probes.
pub fn edge_surfaces(ctx: &Context, x: u32, y: u32) -> Option<u32> {
    if !enabled(ctx) {
        return None;
    }
    if let Some(Some(map)) = ctx.edges.get() {
        return map.surfaces(x, y);
    }
    let (fx, fy) = (x as f32, y as f32);
    let probes = [
        probe(ctx, fx + 0.5, fy + 0.5),
        probe(ctx, fx, fy),
        probe(ctx, fx + 1.0, fy),
        probe(ctx, fx, fy + 1.0),
        probe(ctx, fx + 1.0, fy + 1.0),
    ];
    distinct([&probes[0], &probes[1], &probes[2], &probes[3], &probes[4]])
}

/// Rows of pixels whose corner probes one task of [`EdgeMap::of`] traces together.
const BAND: u32 = 16;

/// Every pixel's edge decision for a whole frame, from one probe per pixel centre and
/// one per pixel corner: a corner is shared by four pixels, so a frame costs about two
/// probe rays per pixel instead of five (the corners along a band's lower edge are traced
/// again by the next band: 1/16 more). The decisions are those of [`edge_surfaces`]'s
/// own five probes, bit for bit (the corner at x + 1 of pixel x is the ray through
/// `(x + 1) as f32`, the same float), so explain, which probes one pixel, agrees with
/// the render. Half a byte per pixel is kept (the count of surfaces, 2 to 5, or 0),
/// written in place by each band; a band's corners live only while it runs.
pub struct EdgeMap {
    width: u32,
    /// Distinct surfaces per pixel, 0 where the pixel is not supersampled: pixel i
    /// in the low (i even) or high (i odd) four bits of byte i / 2.
    surfaces: Vec<u8>,
}

impl EdgeMap {
    /// The map of `ctx`'s frame (`None` when the settings do not supersample edges).
    pub fn of(ctx: &Context) -> Option<EdgeMap> {
        use rayon::prelude::*;
        if !enabled(ctx) {
            return None;
        }
        let (w, h) = (ctx.settings.render.width, ctx.settings.render.height);
        let mut surfaces = vec![0u8; (w as usize * h as usize).div_ceil(2)];
        // A band's BAND × w pixels (an even number) fill BAND × w / 2 bytes.
        let band_bytes = (BAND as usize * w as usize / 2).max(1);
        surfaces
            .par_chunks_mut(band_bytes)
            .enumerate()
            .for_each(|(band, out)| {
                let band = band as u32;
                let (y0, y1) = (band * BAND, ((band + 1) * BAND).min(h));
                let corners: Vec<Probe> = (0..(y1 - y0 + 1) * (w + 1))
                    .map(|i| probe(ctx, (i % (w + 1)) as f32, (y0 + i / (w + 1)) as f32))
                    .collect();
                let c = |x: u32, y: u32| &corners[((y - y0) * (w + 1) + x) as usize];
                for y in y0..y1 {
                    for x in 0..w {
                        let centre = probe(ctx, x as f32 + 0.5, y as f32 + 0.5);
                        let probes = [&centre, c(x, y), c(x + 1, y), c(x, y + 1), c(x + 1, y + 1)];
                        let n = distinct(probes).map_or(0, |n| n as u8);
                        let j = ((y - y0) * w + x) as usize;
                        out[j / 2] |= n << (4 * (j % 2));
                    }
                }
            });
        Some(EdgeMap { width: w, surfaces })
    }

    /// Pixel (`x`, `y`)'s decision: its distinct surfaces when more than one.
    pub fn surfaces(&self, x: u32, y: u32) -> Option<u32> {
        let i = y as usize * self.width as usize + x as usize;
        match (self.surfaces[i / 2] >> (4 * (i % 2))) & 0xf {
            0 => None,
            n => Some(n as u32),
        }
    }

    /// How many pixels are supersampled.
    pub fn edge_pixels(&self) -> usize {
        self.surfaces
            .iter()
            .map(|&b| (b & 0xf != 0) as usize + (b >> 4 != 0) as usize)
            .sum()
    }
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

    /// The frame's edge map, made from shared corner probes, decides every pixel as
    /// the pixel's own five probes do (explain's), on a frame that is not square.
    #[test]
    fn the_frames_edge_map_is_each_pixels_own_probes() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell.json");
        let (scene, mut settings) = crate::load::load_scene(&path).unwrap();
        settings.render.width = 96;
        // 72 rows: four full bands and one of 8.
        settings.render.height = 72;
        let maps = crate::photon::PhotonMaps::default();
        let ctx = Context::without_cache(&scene, &settings, &maps);
        let map = EdgeMap::of(&ctx).expect("jensen supersamples edges by default");
        for y in 0..72 {
            for x in 0..96 {
                assert_eq!(
                    map.surfaces(x, y),
                    edge_surfaces(&ctx, x, y),
                    "pixel {x},{y}"
                );
            }
        }
        let n = map.edge_pixels();
        assert!(n > 96 && n < 96 * 72 / 4, "{n} edge pixels");
    }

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

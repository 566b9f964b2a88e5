//! The block grid: the image cut into square blocks, each block's mean over its pixels
//! and channels, and the surfaces each block sees.

use photonscope_core::render::Frame;
use photonscope_core::scene::Scene;

/// One block of the grid, in pixels (the last column and row may be narrower).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Block {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width.
    pub w: u32,
    /// Height.
    pub h: u32,
}

/// The blocks of a `width` × `height` image cut into `size` × `size` squares, row by
/// row from the top left. Edge blocks narrower than half a block are merged into their
/// neighbour, so that no block's mean rests on a handful of pixels.
pub fn grid(width: u32, height: u32, size: u32) -> Vec<Block> {
    let (xs, ys) = (cuts(width, size), cuts(height, size));
    ys.iter()
        .flat_map(|&(y, h)| xs.iter().map(move |&(x, w)| Block { x, y, w, h }))
        .collect()
}

/// The columns and rows of [`grid`]'s blocks, without making them.
pub fn grid_size(width: u32, height: u32, size: u32) -> (u32, u32) {
    (
        cuts(width, size).len() as u32,
        cuts(height, size).len() as u32,
    )
}

/// Where the blocks of side `size` start along `n` pixels, and their lengths.
fn cuts(n: u32, size: u32) -> Vec<(u32, u32)> {
    let size = size.clamp(1, n.max(1));
    let mut v: Vec<(u32, u32)> = (0..n.div_ceil(size))
        .map(|i| (i * size, size.min(n - i * size)))
        .collect();
    if v.len() > 1 && v.last().is_some_and(|l| l.1 * 2 < size) {
        let (_, w) = v.pop().unwrap_or((0, 0));
        if let Some(l) = v.last_mut() {
            l.1 += w;
        }
    }
    v
}

/// The mean of `frame` over `block`, per channel.
pub fn block_rgb(frame: &Frame, b: &Block) -> [f64; 3] {
    let mut s = [0.0f64; 3];
    for y in b.y..b.y + b.h {
        for x in b.x..b.x + b.w {
            let p = frame.get(x, y);
            for (c, v) in s.iter_mut().zip(p.to_array()) {
                *c += v as f64;
            }
        }
    }
    let n = (b.w * b.h) as f64;
    s.map(|v| v / n)
}

/// The mean of `frame` over `block`, over its pixels and the three channels: the
/// quantity each block's test compares.
pub fn block_mean(frame: &Frame, b: &Block) -> f64 {
    block_rgb(frame, b).iter().sum::<f64>() / 3.0
}

/// What the camera sees at each pixel centre: (object, material) of the first surface
/// hit, `None` for a miss, row by row from the top left. At Ctrl-C or SIGTERM it stops
/// between rows and leaves the rest `None`: the caller checks the interrupt and throws
/// the result away.
pub fn surfaces_seen(scene: &Scene, width: u32, height: u32) -> Vec<Option<(u32, u32)>> {
    let mut out = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        if photonscope_core::interrupt::requested() {
            out.resize(width as usize * height as usize, None);
            break;
        }
        for x in 0..width {
            let ray = scene
                .camera
                .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
            out.push(
                scene
                    .geometry
                    .intersect(&ray, f32::INFINITY)
                    .map(|h| (h.tag.object, h.tag.material)),
            );
        }
    }
    out
}

/// The surfaces a block covers: (object, material, pixels), most pixels first.
pub fn block_surfaces(seen: &[Option<(u32, u32)>], width: u32, b: &Block) -> Vec<(u32, u32, u32)> {
    let mut counts: Vec<(u32, u32, u32)> = Vec::new();
    for y in b.y..b.y + b.h {
        for x in b.x..b.x + b.w {
            if let Some((o, m)) = seen[(y * width + x) as usize] {
                match counts.iter_mut().find(|c| c.0 == o && c.1 == m) {
                    Some(c) => c.2 += 1,
                    None => counts.push((o, m, 1)),
                }
            }
        }
    }
    counts.sort_by(|a, b| b.2.cmp(&a.2).then(a.0.cmp(&b.0)));
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_covers_every_pixel_once_and_merges_thin_edges() {
        for (w, h, s) in [(64, 48, 16), (70, 50, 16), (5, 3, 16), (33, 17, 8)] {
            let g = grid(w, h, s);
            let mut hits = vec![0u32; (w * h) as usize];
            for b in &g {
                assert!(b.w * 2 >= s.min(w) && b.h * 2 >= s.min(h), "{b:?}");
                for y in b.y..b.y + b.h {
                    for x in b.x..b.x + b.w {
                        hits[(y * w + x) as usize] += 1;
                    }
                }
            }
            assert!(hits.iter().all(|&c| c == 1), "{w}x{h}/{s}");
        }
        // 70 = 16·4 + 6: the 6-pixel column joins the fourth (22 wide).
        assert_eq!(grid(70, 16, 16).last().unwrap().w, 22);
    }
}

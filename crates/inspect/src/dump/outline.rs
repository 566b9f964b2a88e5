//! The scene's edges on a heatmap: where neighbouring pixels' gather points leave one
//! surface for another, so that a map of nearly one colour (count.png, bound.png) still
//! shows the room it is a picture of.

use super::Run;
use photonscope_figure::{Canvas, Color};

/// The edges' colour: dark, apart from every palette's colours at full brightness.
pub const EDGE: Color = Color::rgb(30, 30, 36);

/// The legend's words for the edges.
pub const EDGE_LABEL: &str = "scene edges (the surface's normal or depth changes between pixels)";

/// Cosine of the largest angle between two neighbouring pixels' normals on one surface.
const SAME_NORMAL: f32 = 0.95;

/// Largest height of a neighbour's point above this pixel's tangent plane, as a share of
/// their distance, on one surface (0 on a plane; about half a pixel's angle on a sphere).
const SAME_PLANE: f32 = 0.1;

/// Per render pixel, whether it lies on an edge: its right or lower neighbour is on
/// another surface (normals apart, or the neighbour's point off this pixel's tangent
/// plane), or one of the two has a gather point and the other none.
pub fn edges(run: &Run) -> Vec<bool> {
    let (w, h) = (run.frame.width as usize, run.frame.height as usize);
    let at = |x: usize, y: usize| run.pixels.get(y * w + x).and_then(|p| p.as_ref());
    let apart = |x: usize, y: usize, xx: usize, yy: usize| match (at(x, y), at(xx, yy)) {
        (Some(a), Some(b)) => {
            let d = b.p - a.p;
            a.n.dot(b.n) < SAME_NORMAL || a.n.dot(d).abs() > SAME_PLANE * d.length()
        }
        (None, None) => false,
        _ => true,
    };
    let mut out = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            out[y * w + x] =
                (x + 1 < w && apart(x, y, x + 1, y)) || (y + 1 < h && apart(x, y, x, y + 1));
        }
    }
    out
}

/// Draws `edges` (one per render pixel, `width` to a row) onto `c`, each a `scale` ×
/// `scale` block.
pub fn draw(c: &mut Canvas, edges: &[bool], width: usize, scale: i32) {
    let (w, h) = (c.width() as i32, c.height() as i32);
    c.raster("scene edges", (0, 0, w, h), |c| {
        for (i, _) in edges.iter().enumerate().filter(|(_, e)| **e) {
            let (x, y) = ((i % width) as i32 * scale, (i / width) as i32 * scale);
            c.rect(x, y, scale, scale, EDGE);
        }
    });
}

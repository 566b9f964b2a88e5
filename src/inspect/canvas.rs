//! A drawing surface for the overlays: a tiny-skia pixmap plus the few primitives the
//! stage pictures need (dots, lines, polygons, text, colour maps and colour bars).

use super::font;
use crate::error::Result;
use crate::material::Rgb;
use tiny_skia::{Paint, PathBuilder, Pixmap, PremultipliedColorU8, Stroke, Transform};

/// An opaque RGB image being drawn on.
pub struct Canvas {
    pixmap: Pixmap,
}

/// An 8-bit colour with alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8, pub u8);

impl Color {
    /// Opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Color(r, g, b, 255)
    }

    /// The same colour with alpha `a`.
    pub const fn alpha(self, a: u8) -> Self {
        Color(self.0, self.1, self.2, a)
    }
}

/// White.
pub const WHITE: Color = Color::rgb(255, 255, 255);
/// Near-black background.
pub const BLACK: Color = Color::rgb(12, 12, 16);
/// Grey for "no data".
pub const GREY: Color = Color::rgb(70, 70, 76);

impl Canvas {
    /// A `w` × `h` canvas filled with `bg`; `None` for a zero or huge size.
    pub fn new(w: u32, h: u32, bg: Color) -> Option<Self> {
        let mut pixmap = Pixmap::new(w, h)?;
        pixmap.fill(tiny_skia::Color::from_rgba8(bg.0, bg.1, bg.2, 255));
        Some(Canvas { pixmap })
    }

    /// Width.
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// Height.
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// Copies 8-bit RGB pixels (row-major, same size) in, scaled by `dim` ∈ [0, 1].
    pub fn put_rgb8(&mut self, rgb: &[u8], dim: f32) {
        for (px, c) in self.pixmap.pixels_mut().iter_mut().zip(rgb.chunks_exact(3)) {
            let d = |v: u8| (v as f32 * dim).round() as u8;
            if let Some(p) = PremultipliedColorU8::from_rgba(d(c[0]), d(c[1]), d(c[2]), 255) {
                *px = p;
            }
        }
    }

    /// Blends `c` into pixel (`x`, `y`) (ignored outside the canvas).
    #[inline]
    pub fn blend(&mut self, x: i32, y: i32, c: Color) {
        let (w, h) = (self.width() as i32, self.height() as i32);
        if x < 0 || y < 0 || x >= w || y >= h {
            return;
        }
        let i = (y * w + x) as usize;
        let px = &mut self.pixmap.pixels_mut()[i];
        let a = c.3 as u32;
        let mix = |dst: u8, src: u8| ((src as u32 * a + dst as u32 * (255 - a) + 127) / 255) as u8;
        if let Some(p) = PremultipliedColorU8::from_rgba(
            mix(px.red(), c.0),
            mix(px.green(), c.1),
            mix(px.blue(), c.2),
            255,
        ) {
            *px = p;
        }
    }

    /// A filled square of side 2·`r` + 1 centred on pixel (`x`, `y`).
    pub fn dot(&mut self, x: i32, y: i32, r: i32, c: Color) {
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r + r {
                    self.blend(x + dx, y + dy, c);
                }
            }
        }
    }

    /// A diagonal cross of half-size `r` centred on (`x`, `y`).
    pub fn cross(&mut self, x: i32, y: i32, r: i32, c: Color) {
        for d in -r..=r {
            self.blend(x + d, y + d, c);
            self.blend(x + d, y - d, c);
        }
    }

    /// Fills an axis-aligned rectangle.
    pub fn rect(&mut self, x: i32, y: i32, w: i32, h: i32, c: Color) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.blend(xx, yy, c);
            }
        }
    }

    /// An anti-aliased polyline through `points`, closed if `close`.
    pub fn polyline(&mut self, points: &[(f32, f32)], close: bool, width: f32, c: Color) {
        let mut pb = PathBuilder::new();
        let Some(&(x0, y0)) = points.first() else {
            return;
        };
        pb.move_to(x0, y0);
        for &(x, y) in &points[1..] {
            pb.line_to(x, y);
        }
        if close {
            pb.close();
        }
        let Some(path) = pb.finish() else {
            return;
        };
        let mut paint = Paint::default();
        paint.set_color_rgba8(c.0, c.1, c.2, c.3);
        paint.anti_alias = true;
        let stroke = Stroke {
            width,
            ..Stroke::default()
        };
        self.pixmap
            .stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }

    /// Text in the built-in 5×7 font with its top-left corner at (`x`, `y`), on a dark
    /// box so that it stays legible over any picture.
    pub fn label(&mut self, text: &str, x: i32, y: i32, scale: u32, c: Color) {
        let w = font::text_width(text, scale) as i32;
        let h = (font::HEIGHT * scale) as i32;
        self.rect(x - 2, y - 2, w + 4, h + 4, Color(0, 0, 0, 170));
        font::draw_text(text, x, y, scale, |px, py| self.blend(px, py, c));
    }

    /// A vertical colour bar at the right edge, `map(t)` for t from 0 (bottom) to 1
    /// (top), labelled with `lo` and `hi`, and a title above it.
    pub fn colour_bar(&mut self, map: impl Fn(f32) -> Color, lo: &str, hi: &str, title: &str) {
        let (w, h) = (self.width() as i32, self.height() as i32);
        let bar_w = 14;
        let top = 26;
        let bottom = h - 26;
        let x = w - bar_w - 8;
        for y in top..bottom {
            let t = (bottom - 1 - y) as f32 / (bottom - top - 1).max(1) as f32;
            self.rect(x, y, bar_w, 1, map(t));
        }
        let scale = 1;
        let lw = |s: &str| font::text_width(s, scale) as i32;
        self.label(
            hi,
            (x + bar_w - lw(hi)).min(w - lw(hi) - 3),
            top - 11,
            scale,
            WHITE,
        );
        self.label(
            lo,
            (x + bar_w - lw(lo)).min(w - lw(lo) - 3),
            bottom + 4,
            scale,
            WHITE,
        );
        self.label(title, 4, 4, scale, WHITE);
    }

    /// PNG bytes (8-bit RGB; the canvas is opaque).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        crate::output::encode_png_rgb8(&self.rgb8(), self.width(), self.height())
    }

    /// The pixels as 8-bit RGB, row-major.
    pub fn rgb8(&self) -> Vec<u8> {
        self.pixmap
            .pixels()
            .iter()
            .flat_map(|p| [p.red(), p.green(), p.blue()])
            .collect()
    }
}

/// The viridis colour map (van der Walt and Smith), from 9 of its published control
/// colours, interpolated linearly; t in [0, 1].
pub fn viridis(t: f32) -> Color {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let f = t * (STOPS.len() - 1) as f32;
    let i = (f as usize).min(STOPS.len() - 2);
    let u = f - i as f32;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let l = |x: u8, y: u8| (x as f32 + (y as f32 - x as f32) * u).round() as u8;
    Color::rgb(l(a.0, b.0), l(a.1, b.1), l(a.2, b.2))
}

/// A distinct colour for each kd-tree depth (hues around the colour wheel).
pub fn depth_colour(depth: u32) -> Color {
    const HUES: [(u8, u8, u8); 8] = [
        (255, 80, 80),
        (255, 170, 40),
        (240, 240, 60),
        (90, 230, 90),
        (60, 220, 230),
        (80, 130, 255),
        (190, 100, 255),
        (255, 110, 200),
    ];
    let (r, g, b) = HUES[depth as usize % HUES.len()];
    Color::rgb(r, g, b)
}

/// The colour of a photon with power `power`: its chromaticity at full brightness.
pub fn power_colour(power: Rgb) -> Color {
    let m = power.max_element();
    if !(m > 0.0) {
        return GREY;
    }
    let c = power / m;
    let q = |v: f32| (40.0 + 215.0 * v.clamp(0.0, 1.0)).round() as u8;
    Color::rgb(q(c.x), q(c.y), q(c.z))
}

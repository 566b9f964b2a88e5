//! A drawing surface for the figures: a tiny-skia pixmap, the few primitives the stage
//! pictures need (marks, lines, rectangles, text), and a display list that records what
//! was drawn where in which colour, so that tests can compare drawings as text.

pub use super::color::{Color, BLACK, GREY, WHITE};
use super::display::{DisplayList, MarkKind, Prim};
use super::error::{FigureError, Result};
use super::font;
use super::style::{self, FigureStyle};
use tiny_skia::{Paint, PathBuilder, Pixmap, PremultipliedColorU8, Stroke, Transform};

/// An opaque RGB image being drawn on, with the record of what was drawn.
#[derive(Clone)]
pub struct Canvas {
    pixmap: Pixmap,
    list: DisplayList,
    /// Nesting depth of [`Canvas::raster`]: while above 0, primitives are not recorded.
    quiet: u32,
    /// The type style its text is set in: the thread's style when it was made.
    style: FigureStyle,
}

impl Canvas {
    /// A `w` × `h` canvas filled with `bg`, in the thread's current type style
    /// (`style::current`); `None` for a zero or huge size.
    pub fn new(w: u32, h: u32, bg: Color) -> Option<Self> {
        let mut pixmap = Pixmap::new(w, h)?;
        pixmap.fill(tiny_skia::Color::from_rgba8(bg.0, bg.1, bg.2, 255));
        let mut list = DisplayList::default();
        list.push(Prim::Rect {
            x: 0,
            y: 0,
            w: w as i32,
            h: h as i32,
            colour: bg,
        });
        Some(Canvas {
            pixmap,
            list,
            quiet: 0,
            style: style::current(),
        })
    }

    /// The type style its text is set in.
    pub fn style(&self) -> FigureStyle {
        self.style
    }

    /// The size text asked for at `px` pixels is set at on this canvas (see
    /// [`FigureStyle::type_px`]); a builder measuring its labels measures at this size.
    pub fn type_px(&self, px: f32) -> f32 {
        self.style.type_px(px)
    }

    /// Width.
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// Height.
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// What has been drawn so far.
    pub fn display_list(&self) -> &DisplayList {
        &self.list
    }

    fn record(&mut self, p: Prim) {
        if self.quiet == 0 {
            self.list.push(p);
        }
    }

    /// Draws with `draw` and records it as one raster primitive named `what` covering
    /// (`x`, `y`, `w`, `h`) (for heatmaps and images: one entry, not one per cell).
    pub fn raster(
        &mut self,
        what: &str,
        rect: (i32, i32, i32, i32),
        draw: impl FnOnce(&mut Canvas),
    ) {
        self.quiet += 1;
        draw(self);
        self.quiet -= 1;
        let (x, y, w, h) = rect;
        self.record(Prim::Raster {
            x,
            y,
            w,
            h,
            what: what.to_string(),
        });
    }

    /// Copies 8-bit RGB pixels (row-major, same size) in, scaled by `dim` ∈ [0, 1].
    pub fn put_rgb8(&mut self, rgb: &[u8], dim: f32) {
        for (px, c) in self.pixmap.pixels_mut().iter_mut().zip(rgb.chunks_exact(3)) {
            let d = |v: u8| (v as f32 * dim).round() as u8;
            if let Some(p) = PremultipliedColorU8::from_rgba(d(c[0]), d(c[1]), d(c[2]), 255) {
                *px = p;
            }
        }
        let (w, h) = (self.width() as i32, self.height() as i32);
        self.record(Prim::Raster {
            x: 0,
            y: 0,
            w,
            h,
            what: format!("image dimmed to {dim}"),
        });
    }

    /// Copies `src` in with its top-left corner at (`x`, `y`), recording its primitives there.
    pub fn blit(&mut self, src: &Canvas, x: i32, y: i32) {
        let (w, h) = (self.width() as i32, self.height() as i32);
        let sw = src.width() as i32;
        for (i, p) in src.pixmap.pixels().iter().enumerate() {
            let (px, py) = (x + i as i32 % sw, y + i as i32 / sw);
            if px >= 0 && py >= 0 && px < w && py < h {
                self.pixmap.pixels_mut()[(py * w + px) as usize] = *p;
            }
        }
        if self.quiet == 0 {
            self.list.append_moved(&src.list, x, y);
        }
    }

    /// Blends `c` into pixel (`x`, `y`) (ignored outside the canvas; not recorded).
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

    /// The colour of pixel (`x`, `y`), if inside.
    pub fn pixel(&self, x: i32, y: i32) -> Option<Color> {
        if x < 0 || y < 0 || x >= self.width() as i32 || y >= self.height() as i32 {
            return None;
        }
        let p = self.pixmap.pixels()[(y * self.width() as i32 + x) as usize];
        Some(Color::rgb(p.red(), p.green(), p.blue()))
    }

    /// One mark of kind `kind` and size `r` centred on pixel (`x`, `y`).
    pub fn mark(&mut self, kind: MarkKind, x: i32, y: i32, r: i32, c: Color) {
        match kind {
            MarkKind::Pixel => self.blend(x, y, c),
            MarkKind::Dot => self.disc(x, y, r, c),
            MarkKind::Cross => {
                for t in 0..=r.max(0) / 2 {
                    for d in -r..=r {
                        self.blend(x + d + t, y + d, c);
                        self.blend(x + d + t, y - d, c);
                    }
                }
            }
            MarkKind::Square => self.fill(x - r, y - r, 2 * r + 1, 2 * r + 1, c),
            MarkKind::Ring => {
                let pts: Vec<(f32, f32)> = (0..=24)
                    .map(|i| {
                        let t = i as f32 / 24.0 * std::f32::consts::TAU;
                        (
                            x as f32 + 0.5 + r as f32 * t.cos(),
                            y as f32 + 0.5 + r as f32 * t.sin(),
                        )
                    })
                    .collect();
                self.quiet += 1;
                self.polyline(&pts, true, 1.5, c);
                self.quiet -= 1;
            }
        }
        if self.quiet == 0 {
            self.list.mark(kind, r, c, x, y);
        }
    }

    fn disc(&mut self, x: i32, y: i32, r: i32, c: Color) {
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r + r {
                    self.blend(x + dx, y + dy, c);
                }
            }
        }
    }

    /// A filled disc of radius `r` centred on pixel (`x`, `y`).
    pub fn dot(&mut self, x: i32, y: i32, r: i32, c: Color) {
        self.mark(MarkKind::Dot, x, y, r, c);
    }

    /// A diagonal cross of half-size `r` centred on (`x`, `y`).
    pub fn cross(&mut self, x: i32, y: i32, r: i32, c: Color) {
        self.mark(MarkKind::Cross, x, y, r, c);
    }

    fn fill(&mut self, x: i32, y: i32, w: i32, h: i32, c: Color) {
        let (cw, ch) = (self.width() as i32, self.height() as i32);
        for yy in y.max(0)..(y + h).min(ch) {
            for xx in x.max(0)..(x + w).min(cw) {
                self.blend(xx, yy, c);
            }
        }
    }

    /// Fills an axis-aligned rectangle.
    pub fn rect(&mut self, x: i32, y: i32, w: i32, h: i32, c: Color) {
        self.fill(x, y, w, h, c);
        self.record(Prim::Rect {
            x,
            y,
            w,
            h,
            colour: c,
        });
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
        self.record(Prim::Line {
            points: points.to_vec(),
            closed: close,
            width,
            colour: c,
        });
    }

    /// Text asked for at `px` pixels (set at [`Canvas::type_px`] of it) with its line's
    /// top-left corner at (`x`, `y`).
    pub fn text(&mut self, text: &str, x: f32, y: f32, px: f32, c: Color) {
        let px = self.type_px(px);
        font::draw_text(text, x, y, px, |gx, gy, cov| {
            self.blend(gx, gy, c.alpha((c.3 as f32 * cov).round() as u8));
        });
        self.record(Prim::Text {
            x: x.round() as i32,
            y: y.round() as i32,
            px,
            colour: c,
            text: text.to_string(),
        });
    }

    /// Text in the figure font, `15 × scale` pixels high (or the style's size of it),
    /// with its top-left corner at (`x`, `y`), on a dark box so that it stays legible
    /// over any picture.
    pub fn label(&mut self, text: &str, x: i32, y: i32, scale: u32, c: Color) {
        let px = self.type_px(15.0 * scale.max(1) as f32);
        let w = font::text_width(text, px).ceil() as i32;
        let h = font::line_height(px).ceil() as i32;
        self.rect(x - 3, y - 1, w + 6, h + 2, Color(0, 0, 0, 170));
        self.text(text, x as f32, y as f32, px, c);
    }

    /// PNG bytes (8-bit RGB; the canvas is opaque).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        encode_png_rgb8(&self.rgb8(), self.width(), self.height())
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

/// PNG bytes of an 8-bit RGB image of `w` by `h` pixels, row-major.
pub fn encode_png_rgb8(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    write_png_rgb8(rgb, w, h, &mut out).map_err(|e| FigureError(e.to_string()))?;
    Ok(out)
}

/// [`encode_png_rgb8`] written into `out` (the same bytes); an error of `out` is
/// returned as it came.
pub fn write_png_rgb8(rgb: &[u8], w: u32, h: u32, out: impl std::io::Write) -> std::io::Result<()> {
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(out)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| match e {
            image::ImageError::IoError(e) => e,
            e => std::io::Error::other(format!("cannot encode PNG: {e}")),
        })
}

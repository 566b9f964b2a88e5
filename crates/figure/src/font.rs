//! Text for the figures: DejaVu Sans (Bitstream Vera licence, crates/figure/assets/fonts/), embedded in
//! the binary and rasterized by ab_glyph.
//!
//! ab_glyph computes each glyph's coverage in plain f32 arithmetic with no global state,
//! so the same text gives the same pixels on every thread and every run.

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use std::sync::OnceLock;

/// The font file, DejaVu Sans 2.37 as Debian's fonts-dejavu-core ships it.
static FONT_BYTES: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    // The bytes are compiled in and parsed by a unit test, so this cannot fail at run time.
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("the embedded font parses"))
}

/// The glyphs of `text` at `px` pixels, with the pen position of each from the text's left edge.
fn layout(text: &str, px: f32) -> (Vec<(GlyphId, f32)>, f32) {
    let f = font().as_scaled(PxScale::from(px));
    let mut caret = 0.0;
    let mut prev: Option<GlyphId> = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for ch in text.chars() {
        let id = f.glyph_id(ch);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        glyphs.push((id, caret));
        caret += f.h_advance(id);
        prev = Some(id);
    }
    (glyphs, caret)
}

/// Width in pixels of `text` set at `px` pixels.
pub fn text_width(text: &str, px: f32) -> f32 {
    layout(text, px).1
}

/// Height of a line of text at `px` pixels: ascent plus descent.
pub fn line_height(px: f32) -> f32 {
    let f = font().as_scaled(PxScale::from(px));
    f.ascent() - f.descent()
}

/// Rasterizes `text` at `px` pixels with its line's top-left corner at (`x`, `y`), calling
/// `plot(x, y, coverage)` for every covered pixel (coverage in (0, 1]).
pub fn draw_text(text: &str, x: f32, y: f32, px: f32, mut plot: impl FnMut(i32, i32, f32)) {
    let f = font().as_scaled(PxScale::from(px));
    // Whole-pixel baseline and origin: the same string looks the same wherever it is drawn.
    let (x, baseline) = (x.round(), (y + f.ascent()).round());
    let (glyphs, _) = layout(text, px);
    for (id, dx) in glyphs {
        let g = id.with_scale_and_position(PxScale::from(px), point(x + dx, baseline));
        if let Some(outline) = font().outline_glyph(g) {
            let b = outline.px_bounds();
            outline.draw(|gx, gy, c| {
                if c > 0.0 {
                    plot(
                        b.min.x as i32 + gx as i32,
                        b.min.y as i32 + gy as i32,
                        c.min(1.0),
                    );
                }
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_parses_and_has_the_glyphs_the_figures_use() {
        let f = FontRef::try_from_slice(FONT_BYTES).unwrap();
        for ch in "AZaz09 ×·–−≥≤πΦ²³".chars() {
            assert_ne!(f.glyph_id(ch).0, 0, "no glyph for {ch:?}");
        }
    }

    #[test]
    fn wider_text_is_wider_and_drawing_covers_pixels() {
        assert!(text_width("radius", 16.0) > text_width("r", 16.0));
        assert!(text_width("r", 32.0) > text_width("r", 16.0));
        let mut n = 0;
        draw_text("Hg", 0.0, 0.0, 16.0, |x, y, _| {
            assert!(x >= 0 && y >= 0 && (y as f32) < line_height(16.0) + 1.0);
            n += 1;
        });
        assert!(n > 20);
    }
}

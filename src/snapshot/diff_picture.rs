//! The visual diff of a picture that changed: the recorded picture, the new one and a
//! heat map of where they differ, side by side, with a colour bar and a caption. The
//! snapshot check draws one per changed picture; photonscope's own picture snapshots
//! (tests/snapshots.rs) draw the same.

use super::pictures::PixelDiff;
use image::RgbImage;
use photonscope_core::error::Result;
use photonscope_figure::{
    Canvas, Color, ColourBar, Figure, FigureDescription, Mark, Palette, BLACK, WHITE,
};
use photonscope_inspect::OrInput;

/// The heat map's colour for a pixel that did not change.
pub const IDENTICAL: Color = Color::rgb(110, 110, 110);

/// The pictures (and their difference) a diff figure shows.
pub struct DiffPictures<'a> {
    /// The diff picture's file name.
    pub file: &'a str,
    /// The picture's own name (render.png, ...).
    pub picture: &'a str,
    /// As recorded.
    pub recorded: &'a RgbImage,
    /// As the new run drew it.
    pub new: &'a RgbImage,
    /// Their difference.
    pub diff: &'a PixelDiff,
    /// The figure's second line: where the two pictures come from.
    pub subtitle: String,
    /// A further note (how the picture was judged), if any.
    pub note: Option<String>,
}

/// Side of the smallest panel: small pictures are enlarged by a whole factor to it.
const PANEL_MIN: u32 = 192;
/// Space between panels and above them (for their labels).
const GAP: u32 = 16;
const LABEL: u32 = 28;

/// `img` enlarged `s` times (nearest pixel) as 8-bit RGB.
fn enlarged(img: &RgbImage, s: u32) -> Vec<u8> {
    let (w, h) = img.dimensions();
    let mut out = Vec::with_capacity((w * s * h * s * 3) as usize);
    for y in 0..h * s {
        for x in 0..w * s {
            out.extend_from_slice(&img.get_pixel(x / s, y / s).0);
        }
    }
    out
}

fn panel(rgb: &[u8], w: u32, h: u32) -> Result<Canvas> {
    let mut c = Canvas::new(w, h, BLACK).ok_or_else(|| {
        photonscope_core::Error::input(format!("a diff panel of {w}x{h} pixels cannot be made"))
    })?;
    c.put_rgb8(rgb, 1.0);
    Ok(c)
}

/// The diff figure of `p`.
pub fn diff_figure(p: &DiffPictures) -> Result<Figure> {
    let d = p.diff;
    let (ow, oh) = p.recorded.dimensions();
    let (nw, nh) = p.new.dimensions();
    let big = ow.max(nw).max(oh).max(nh).max(1);
    let s = PANEL_MIN.div_ceil(big).clamp(1, 8);
    let (pw, ph) = (ow.max(nw) * s, oh.max(nh) * s);
    let bar = ColourBar::new(
        "difference",
        "8-bit levels",
        Palette::Viridis,
        0.0,
        d.largest.max(1) as f64,
    );
    let (dw, dh) = d.size;
    let mut heat = RgbImage::new(dw.max(1), dh.max(1));
    for (i, &l) in d.levels.iter().enumerate() {
        let c = if l == 0 {
            IDENTICAL
        } else {
            bar.colour(l as f64)
        };
        heat.put_pixel(i as u32 % dw, i as u32 / dw, image::Rgb([c.0, c.1, c.2]));
    }
    let mut plot = Canvas::new(3 * pw + 2 * GAP, LABEL + ph, BLACK).ok_or_else(|| {
        photonscope_core::Error::input(format!("the diff picture of {} cannot be made", p.picture))
    })?;
    let panels = [
        ("recorded", p.recorded),
        ("new run", p.new),
        ("difference", &heat),
    ];
    for (i, (label, img)) in panels.into_iter().enumerate() {
        let x = i as u32 * (pw + GAP);
        let (w, h) = img.dimensions();
        let c = panel(&enlarged(img, s), w * s, h * s)?;
        plot.raster(
            &format!("{label} picture, {w}x{h} pixels enlarged {s}×"),
            (x as i32, LABEL as i32, (w * s) as i32, (h * s) as i32),
            |pl| pl.blit(&c, x as i32, LABEL as i32),
        );
        plot.text(label, x as f32, 4.0, 15.0, WHITE);
    }
    let mut desc = FigureDescription::new(
        p.file,
        "snapshot",
        format!("{}: recorded, new, and where they differ", p.picture),
        p.subtitle.clone(),
    )
    .entry("pixel identical in both pictures", IDENTICAL, Mark::Area)
    .note(format!(
        "Right: each pixel's largest difference over its three channels, |recorded − new| in the PNG's 8-bit levels (0–255): {} of {} pixels changed, by up to {} levels.",
        d.changed.min(d.pixels),
        d.pixels,
        d.largest
    ));
    if (ow, oh) != (nw, nh) {
        desc = desc.note(format!(
            "The pictures differ in size ({ow}×{oh} recorded, {nw}×{nh} new): the difference covers their common top-left {dw}×{dh} pixels."
        ));
    }
    if s > 1 {
        desc = desc.note(format!(
            "Each panel is enlarged {s} times, one square per pixel."
        ));
    }
    if let Some(n) = &p.note {
        desc = desc.note(n.clone());
    }
    desc.colour_bar = Some(bar);
    Figure::new(desc, &plot).or_input()
}

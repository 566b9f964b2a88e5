//! check.png (the image with its failing blocks outlined) and zscore.png (every block's
//! z-score as a diverging heatmap), drawn from the report with the figure kit.

use super::report::CheckReport;
use super::Reference;
use photonscope_core::error::Result;
use photonscope_core::render::Frame;
use photonscope_figure::{
    okabe_ito, Canvas, ColourBar, Figure, FigureDescription, Mark, Palette, BLACK,
};
use photonscope_inspect::OrInput;

/// The plot is the image scaled up by a whole factor to at least this width.
const MIN_PLOT_WIDTH: u32 = 512;

pub(crate) fn scale_for(w: u32) -> u32 {
    MIN_PLOT_WIDTH.div_ceil(w.max(1)).clamp(1, 16)
}

fn subtitle(r: &CheckReport) -> String {
    let t = &r.test;
    format!(
        "{} · method {} · {} blocks of {} px · K = {} seeds · T = {}% · α = {} (Holm)",
        std::path::Path::new(&r.scene)
            .file_name()
            .map_or(r.scene.clone(), |f| f.to_string_lossy().to_string()),
        r.estimator.method,
        t.columns * t.rows,
        t.block,
        t.seeds,
        100.0 * t.tolerance,
        t.significance
    )
}

/// Outlines the block at (x, y) of size w × h pixels, on a plot `s` times larger, `dx`
/// plot pixels to the right.
fn outline(
    c: &mut Canvas,
    [x, y, w, h]: [u32; 4],
    s: u32,
    width: f32,
    col: photonscope_figure::Color,
    dx: u32,
) {
    let (x0, y0) = ((x * s + dx) as f32 + 1.0, (y * s) as f32 + 1.0);
    let (x1, y1) = (((x + w) * s + dx) as f32 - 1.0, ((y + h) * s) as f32 - 1.0);
    c.polyline(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)], true, width, col);
}

/// The gap between the two pictures of check.png, in plot pixels.
const GAP: u32 = 16;

/// check.png: the (first) image with its failing blocks outlined by sign and notes
/// thinly, and photonscope's mean image beside it with the same outlines, at the same
/// exposure, so that a reader sees what the image should have looked like.
pub fn check_figure(
    r: &CheckReport,
    image: &Frame,
    photonscope: &Frame,
    exposure: f32,
) -> Result<Figure> {
    let (w, h) = (image.width, image.height);
    let s = scale_for(w);
    let pw = 2 * w * s + GAP;
    let mut plot = Canvas::new(pw, h * s, BLACK)
        .ok_or_else(|| photonscope_core::Error::input("the image is too large to draw"))?;
    let (codes, theirs) = (image.to_srgb8(exposure), photonscope.to_srgb8(exposure));
    let mut big = Vec::with_capacity((pw * h * s * 3) as usize);
    for y in 0..h * s {
        for x in 0..pw {
            let (src, px) = match x {
                x if x < w * s => (&codes, x),
                x if x >= w * s + GAP => (&theirs, x - w * s - GAP),
                _ => {
                    big.extend_from_slice(&[0, 0, 0]);
                    continue;
                }
            };
            let i = (((y / s) * w + px / s) * 3) as usize;
            big.extend_from_slice(&src[i..i + 3]);
        }
    }
    plot.put_rgb8(&big, 0.8);
    for dx in [0, w * s + GAP] {
        for b in &r.within_tolerance {
            outline(
                &mut plot,
                [b.x, b.y, b.width, b.height],
                s,
                1.5,
                okabe_ito::YELLOW,
                dx,
            );
        }
        for b in &r.failing {
            let col = if b.z >= 0.0 {
                okabe_ito::VERMILLION
            } else {
                okabe_ito::SKY_BLUE
            };
            outline(&mut plot, [b.x, b.y, b.width, b.height], s, 3.0, col, dx);
        }
    }
    let name = r.images.first().map_or("the image".to_string(), |n| {
        std::path::Path::new(n)
            .file_name()
            .map_or(n.clone(), |f| f.to_string_lossy().to_string())
    });
    // Twice the kit's label size, so that the names stay legible at half size.
    let label_scale = 2;
    plot.label(&name, 8, 6, label_scale, photonscope_figure::WHITE);
    plot.label(
        &format!("photonscope, mean of {} seeds", r.test.seeds),
        (w * s + GAP + 8) as i32,
        6,
        label_scale,
        photonscope_figure::WHITE,
    );
    let verdict = if r.pass { "PASS" } else { "FAIL" };
    let mut d = FigureDescription::new(
        "check.png",
        "check",
        format!(
            "check {verdict}: {} of {} significantly beyond the tolerance (left: the image; right: photonscope)",
            r.failing.len(),
            super::report::count((r.test.columns * r.test.rows) as usize, "block", "blocks")
        ),
        subtitle(r),
    )
    .entry("failing block, too bright", okabe_ito::VERMILLION, Mark::Line)
    .entry("failing block, too dark", okabe_ito::SKY_BLUE, Mark::Line)
    .entry(
        "significantly different, not significantly beyond the tolerance (note)",
        okabe_ito::YELLOW,
        Mark::Line,
    )
    .note(format!(
        "A block fails where Welch's test finds |image − photonscope| > {}% of photonscope at family-wise significance {} after Holm's correction over the blocks.",
        100.0 * r.test.tolerance,
        r.test.significance
    ))
    .note(format!(
        "Mean ratio image / photonscope: R {}, G {}, B {}.",
        r.mean_ratio[0], r.mean_ratio[1], r.mean_ratio[2]
    ));
    if let Some(dg) = &r.diagnosis {
        d = d.note(format!(
            "Diagnosis: {}.",
            dg.mistake
                .as_deref()
                .unwrap_or("no classic mistake matches")
        ));
    }
    Figure::new(d, &plot).or_input()
}

/// zscore.png: each block coloured by its z-score, (image − photonscope) / standard
/// error, on a diverging scale symmetric about 0.
pub fn zscore_figure(r: &CheckReport, reference: &Reference) -> Result<Figure> {
    let (w, h) = (
        reference.settings.render.width,
        reference.settings.render.height,
    );
    let s = scale_for(w);
    let mut plot = Canvas::new(w * s, h * s, BLACK)
        .ok_or_else(|| photonscope_core::Error::input("the image is too large to draw"))?;
    let zmax =
        r.z.iter()
            .map(|z| z.abs())
            .fold(0.0f64, f64::max)
            .clamp(3.0, 12.0)
            .ceil();
    let bar = ColourBar::new(
        "z-score of the block",
        "standard errors",
        Palette::Coolwarm,
        -zmax,
        zmax,
    );
    for (b, &z) in reference.blocks.iter().zip(&r.z) {
        let c = bar.colour(z.clamp(-zmax, zmax));
        plot.rect(
            (b.x * s) as i32,
            (b.y * s) as i32,
            (b.w * s) as i32,
            (b.h * s) as i32,
            c,
        );
    }
    for b in &r.failing {
        outline(&mut plot, [b.x, b.y, b.width, b.height], s, 3.0, BLACK, 0);
    }
    let mut d = FigureDescription::new(
        "zscore.png",
        "check",
        "Block z-scores: red brighter, blue darker than photonscope",
        subtitle(r),
    )
    .entry("failing block", BLACK, Mark::Line)
    .note(format!(
        "z = (image − photonscope) / standard error of the difference. A block fails only where the difference beyond the tolerance T = {}% is significant; a large |z| within it is a note, not a failure.",
        100.0 * r.test.tolerance
    ))
    .note(format!(
        "|z| beyond {zmax} is drawn at the ends of the bar."
    ));
    d.colour_bar = Some(bar);
    Figure::new(d, &plot).or_input()
}

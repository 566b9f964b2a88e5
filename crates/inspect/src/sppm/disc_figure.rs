//! sppm-disc.png, written by `explain --out` under `--method sppm`: one pixel's gather
//! disc over the iterations, every disc on one scale (the first iteration's radius sets
//! it), centred alike and coloured by iteration, so that the shrinking of R reads at a
//! glance. The numbers are the explain model's SPPM view.

use super::SppmPixelView;
use crate::text::sig;
use crate::OrInput;
use photonscope_core::error::{Error, Result};
use photonscope_figure::{
    Canvas, ColourBar, Figure, FigureDescription, Mark, Palette, BLACK, WHITE,
};
use std::f32::consts::PI;

/// Side of the plot, in pixels.
const SIDE: u32 = 560;

/// sppm-disc.png of pixel `pixel`'s SPPM history, or `None` when it has no iteration.
pub fn sppm_disc_figure(s: &SppmPixelView, pixel: [u32; 2], scene: &str) -> Result<Option<Figure>> {
    let its = &s.iterations;
    let (Some(first), Some(last)) = (its.first(), its.last()) else {
        return Ok(None);
    };
    let r_max = its
        .iter()
        .map(|i| i.r_gather.get())
        .fold(0.0, f64::max)
        .max(1e-9);
    let mut c = Canvas::new(SIDE, SIDE, BLACK)
        .ok_or_else(|| Error::input("the disc picture has no size"))?;
    let mid = SIDE as f32 / 2.0;
    let scale = (mid - 30.0) / r_max as f32;
    let bar = ColourBar::new(
        "iteration i",
        &format!("1 … {}", last.iteration),
        Palette::Viridis,
        first.iteration as f64,
        last.iteration as f64,
    );
    // The widest first, so that each later (smaller) disc is drawn over it.
    for it in its {
        let r = it.r_gather.get() as f32 * scale;
        let pts: Vec<(f32, f32)> = (0..120)
            .map(|k| {
                let a = k as f32 / 120.0 * 2.0 * PI;
                (mid + r * a.cos(), mid + r * a.sin())
            })
            .collect();
        let colour = bar.colour(it.iteration as f64);
        c.polyline(&pts, true, if it.visible { 1.5 } else { 0.5 }, colour);
    }
    let label = |c: &mut Canvas, text: &str, r: f32, y_off: f32| {
        c.text(text, mid + 6.0, mid - r - 24.0 + y_off, 20.0, WHITE);
    };
    label(
        &mut c,
        &format!("R_1 = {}", first.r_gather),
        first.r_gather.get() as f32 * scale,
        0.0,
    );
    label(
        &mut c,
        &format!("R_{} = {}", last.iteration, last.r_gather),
        last.r_gather.get() as f32 * scale,
        0.0,
    );
    c.mark(
        photonscope_figure::MarkKind::Cross,
        mid as i32,
        mid as i32,
        5,
        WHITE,
    );
    let gathered: u32 = its.iter().map(|i| i.m).sum();
    let mut d = FigureDescription::new(
        "sppm-disc.png",
        "explain",
        format!("SPPM: pixel ({}, {})'s gather disc over {} iterations", pixel[0], pixel[1], its.len()),
        format!(
            "{scene} · R from {} to {} · {} photons gathered in all · one scale: the first disc spans the plot",
            first.r_gather,
            last.r_gather,
            gathered
        ),
    )
    .entry("the disc R_i of iteration i, coloured by i (thin: no visible point that iteration)", bar.colour(last.iteration as f64), Mark::Line)
    .entry("the pixel's visible point", WHITE, Mark::Marker(photonscope_figure::MarkKind::Cross));
    d.colour_bar = Some(bar);
    d = d.note(s.formula.clone()).note(format!(
        "Plot side {} scene units: every disc drawn at the same scale, centred on the visible point (which may move between iterations with the pixel's jitter).",
        sig(2.0 * (mid as f64) / scale as f64)
    ));
    Ok(Some(Figure::new(d, &c).or_input()?))
}

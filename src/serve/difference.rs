//! The difference layer: |luminance of run A − luminance of run B| at each pixel, for
//! the A/B toggle, drawn by the server as every other layer (the page computes
//! nothing). A re-render with one setting changed differs by much in a few pixels and
//! by little in most, so the colour bar is on a log scale when the differences span
//! more than two decades (the figure kit's rule): from the smallest positive difference,
//! but no lower than 10⁻⁴ of the largest, to the largest; smaller ones and zeros take the
//! bar's bottom colour.

use super::overlay::Overlay;
use super::session::Finished;
use photonscope_core::error::{Error, Result};
use photonscope_figure::{ColourBar, Figure, FigureDescription, Palette};
use photonscope_inspect::OrInput;

/// The lowest end of a log bar, as a share of the largest difference.
const LOG_FLOOR: f64 = 1e-4;

fn luminance(c: glam::Vec3) -> f64 {
    (0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z) as f64
}

/// A run's flags, as the page's title bar gives them.
fn flags(f: &Finished) -> String {
    let t = f.flags.to_flags();
    if t.is_empty() {
        "the scene file's settings".to_string()
    } else {
        t
    }
}

/// The difference layer of `a` (the latest run) and `b` (the one before), at `a`'s view.
pub fn difference(a: &Finished, b: &Finished) -> Result<Overlay> {
    let (fa, fb) = (&a.run.frame, &b.run.frame);
    if (fa.width, fa.height) != (fb.width, fb.height) {
        return Err(Error::input(format!(
            "the difference needs two runs of the same size: run {} is {}x{}, run {} is {}x{}",
            a.id, fa.width, fa.height, b.id, fb.width, fb.height
        )));
    }
    let d: Vec<f64> = fa
        .pixels
        .iter()
        .zip(&fb.pixels)
        .map(|(p, q)| (luminance(*p) - luminance(*q)).abs())
        .collect();
    let hi = d
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let lo_pos = d
        .iter()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let lo = if lo_pos.is_finite() && hi / lo_pos > 100.0 {
        lo_pos.max(hi * LOG_FLOOR)
    } else {
        0.0
    };
    let bar = ColourBar::new(
        "|luminance A − luminance B|",
        "W/(m² sr)",
        Palette::Viridis,
        lo,
        hi,
    );
    let s = a.view.scale();
    let mut c = a.view.blank()?;
    let w = fa.width;
    let mut rgb = vec![0u8; (c.width() * c.height() * 3) as usize];
    for (j, px) in rgb.chunks_exact_mut(3).enumerate() {
        let (x, y) = (j as u32 % c.width() / s, j as u32 / c.width() / s);
        let v = d[(y * w + x) as usize];
        let col = bar.colour(if v.is_finite() { v.max(lo) } else { hi });
        px.copy_from_slice(&[col.0, col.1, col.2]);
    }
    c.put_rgb8(&rgb, 1.0);
    let log = lo > 0.0;
    let mut desc = FigureDescription::new(
        "difference.png",
        "difference",
        format!("Difference of run {} (A) and run {} (B)", a.id, b.id),
        format!("A: {} · B: {}", flags(a), flags(b)),
    );
    desc.colour_bar = Some(bar);
    if log {
        desc = desc.note(format!(
            "Log scale: the differences span more than two decades. Differences below {} (10⁻⁴ of the largest, or the smallest above 0) and zeros take the bar's bottom colour.",
            photonscope_figure::ticks::label(lo)
        ));
    }
    let fig = Figure::new(desc, &c).or_input()?;
    Ok(Overlay {
        png: fig.plot.to_png().or_input()?,
        description: photonscope_inspect::values::to_text(&fig.described()),
    })
}

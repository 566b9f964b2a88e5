//! SPPM's convergence plot: the per-iteration change (and, with a reference, the
//! error) against iterations and CPU time, on log axes.

use crate::OrInput;
use photonscope_core::error::{Error, Result};
use photonscope_core::render::sppm::{IterationStats, SppmRun};
use photonscope_core::settings::Settings;
use photonscope_figure::ticks::label as tick_label;
use photonscope_figure::{Canvas, Color, Figure, FigureDescription, Mark, BLACK, GREY, WHITE};

/// One curve of the convergence plot: (iteration, seconds, value) points, colour, name.
type Series<'a> = (Vec<(f64, f64, f64)>, Color, &'a str);

/// Colour of the error curve (orange) and of the change curve (blue): the
/// Okabe–Ito pair, safe for colour-blind readers.
const ERROR_COL: Color = Color::rgb(230, 159, 0);
const CHANGE_COL: Color = Color::rgb(86, 180, 233);

/// convergence.png: the relative error against the reference (when given) and the
/// change between iterations, against iteration (left) and seconds (right), both on
/// log–log axes, with the −1/3 slope the theory predicts drawn for comparison.
pub fn convergence_plot(run: &SppmRun, settings: &Settings, scene: &str) -> Result<Figure> {
    let geo = Geometry::new();
    let mut c = Canvas::new(1000, geo.height as u32, BLACK)
        .ok_or_else(|| Error::input("cannot draw the convergence plot"))?;
    let q = &settings.sppm;
    let mut d = FigureDescription::new(
        "convergence.png",
        "sppm",
        if run.stats.iter().any(|s| s.error.is_some()) {
            "SPPM convergence: relative RMS error and change per iteration"
        } else {
            "SPPM convergence: change per iteration (no reference, so no error)"
        },
        format!(
            "scene {scene} · {} photons per iteration · α = {:.3} · {} iterations",
            q.photons_per_iteration,
            q.alpha,
            run.stats.len()
        ),
    );
    let series = series_of(run);
    let all_y: Vec<f64> = series
        .iter()
        .flat_map(|s| s.0.iter().map(|p| p.2))
        .collect();
    let (ylo, yhi) = all_y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
            (a.min(y), b.max(y))
        });
    if !ylo.is_finite() {
        c.label("NO ITERATION TO PLOT", 20, geo.height / 2 - 20, 2, WHITE);
        return Figure::new(d, &c).or_input();
    }
    let (ylo, yhi) = (
        10f64.powf(ylo.log10().floor()),
        10f64.powf(yhi.log10().ceil()),
    );
    let last = run.stats.last().map_or(1.0, |s| s.iteration as f64);
    let t_last = run.stats.last().map_or(1.0, |s| s.seconds.max(1e-3));
    let t_first = run.stats.first().map_or(1e-3, |s| s.seconds.max(1e-6));
    let panels = [
        (geo.left, "ITERATION", 1.0f64, last.max(2.0), 0usize),
        (
            geo.left + 500,
            "SECONDS",
            t_first,
            t_last.max(t_first * 2.0),
            1usize,
        ),
    ];
    for (x0, xname, xlo, xhi, which) in panels {
        let p = Panel {
            x0,
            xname,
            x: (xlo, xhi),
            y: (ylo, yhi),
            by_time: which == 1,
        };
        draw_panel(&mut c, &geo, &p, &series, last);
    }
    // Legend with the fitted slopes, in the figure's frame.
    for (pts, col, name) in &series {
        let slope = fitted_slope(pts).map_or("-".into(), |s| format!("{s:.2}").replace('-', "−"));
        d = d.entry(format!("{name} (fitted slope {slope})"), *col, Mark::Line);
    }
    let has_error = series.iter().any(|s| s.1 == ERROR_COL);
    if has_error {
        d = d.entry("slope −1/3 through the error's first point: the rate Hachisuka and Jensen give for α = 2/3", Color::rgb(200, 200, 200), Mark::Line);
    }
    d = d.note(
        "Left: against iterations. Right: against seconds of rendering. Both axes are logarithmic.",
    );
    d = if has_error {
        d.note("Error: RMS over pixels and channels of (image − reference) / RMS of the reference, lights masked (pixels that see a light, and 2 pixels around them, are left out, so that a few edge pixels do not dominate). Change: the same between successive iterations, over every pixel.")
    } else {
        d.note("Change: RMS over pixels and channels of (image_i − image_(i−1)) / RMS of image_i. It is not the error, and its slope is not the −1/3 of the theory's error (which needs a reference: --reference FILE.pfm draws the error and that slope).")
    };
    Figure::new(d, &c).or_input()
}

/// Where the panels' axes and labels go: measured from the labels' type size in the
/// thread's figure style, so that a slide's larger labels keep clear of each other.
struct Geometry {
    /// Left edge of the first panel's axes.
    left: i32,
    /// Top of the axes.
    y0: i32,
    /// Height of the axes.
    ph: i32,
    /// How much the style enlarges the labels' type (1 on screen).
    k: f32,
    /// Below the axes: the tick labels' top, and the axis name's.
    tick_dy: f32,
    name_dy: f32,
    /// The canvas's height.
    height: i32,
}

impl Geometry {
    fn new() -> Geometry {
        let style = photonscope_figure::style::current();
        let k = style.space(1.0, 15.0);
        let lh = photonscope_figure::font::line_height(style.type_px(15.0));
        let (tick_dy, ph) = (9.0 * k, 340);
        let name_dy = tick_dy + lh + 2.0;
        let y0 = (24.0 * k).round() as i32;
        let height = (y0 + ph + (name_dy + lh + 6.0).ceil() as i32).max(420);
        Geometry {
            left: (60.0 * k).round() as i32,
            y0,
            ph,
            k,
            tick_dy,
            name_dy,
            height,
        }
    }
}

/// One log–log panel of the convergence plot.
struct Panel {
    /// Left edge of the axes, in pixels.
    x0: i32,
    /// Name of the horizontal quantity.
    xname: &'static str,
    /// Horizontal range.
    x: (f64, f64),
    /// Vertical range (whole decades).
    y: (f64, f64),
    /// Whether the horizontal axis is seconds (else iterations).
    by_time: bool,
}

/// The curves of the convergence plot: the error against the reference, when there is
/// one, and the change between iterations.
fn series_of(run: &SppmRun) -> Vec<Series<'static>> {
    let mut v = Vec::new();
    let pts = |f: &dyn Fn(&IterationStats) -> Option<f64>| -> Vec<(f64, f64, f64)> {
        run.stats
            .iter()
            .filter_map(|s| {
                f(s).filter(|e| *e > 0.0)
                    .map(|e| (s.iteration as f64, s.seconds.max(1e-6), e))
            })
            .collect()
    };
    let e = pts(&|s| s.error);
    if !e.is_empty() {
        v.push((
            e,
            ERROR_COL,
            "relative RMS error against the reference, lights masked",
        ));
    }
    // The first iteration's change is from a black image: not a change.
    let ch = pts(&|s| (s.iteration > 1).then_some(s.change));
    v.push((
        ch,
        CHANGE_COL,
        "relative RMS change from the previous iteration",
    ));
    v
}

/// Draws one panel: axes, decade grid, ticks, the curves and, against iterations,
/// the −1/3 slope through the first point.
fn draw_panel(c: &mut Canvas, g: &Geometry, p: &Panel, series: &[Series], last: f64) {
    let (pw, ph, y0) = (400i32, g.ph, g.y0);
    let label_px = c.type_px(15.0);
    let width = |t: &str| photonscope_figure::font::text_width(t, label_px).ceil() as i32;
    let (x0, xname, which) = (p.x0, p.xname, if p.by_time { 1 } else { 0 });
    let (lx0, lx1) = (p.x.0.log10(), p.x.1.log10());
    let (xlo, xhi) = p.x;
    let (ly0, ly1) = (p.y.0.log10(), p.y.1.log10());
    let px = |x: f64| x0 as f32 + ((x.log10() - lx0) / (lx1 - lx0)) as f32 * pw as f32;
    let py = |y: f64| (y0 + ph) as f32 - ((y.log10() - ly0) / (ly1 - ly0)) as f32 * ph as f32;
    // Frame and decade grid lines with their labels.
    c.polyline(
        &[
            (x0 as f32, y0 as f32),
            (x0 as f32, (y0 + ph) as f32),
            ((x0 + pw) as f32, (y0 + ph) as f32),
        ],
        false,
        1.0,
        WHITE,
    );
    let mut d = ly0.round() as i32;
    // The lowest decade label, when it sits low enough to reach the seconds axis's
    // labels: the first of them must start right of it.
    let mut low_label_right = i32::MIN;
    while d as f64 <= ly1 + 1e-9 {
        let y = py(10f64.powi(d));
        c.polyline(&[(x0 as f32, y), ((x0 + pw) as f32, y)], false, 1.0, GREY);
        let t = tick_label(10f64.powi(d));
        let lx = x0 - 8 - width(&t);
        c.label(&t, lx, (y - 3.0 * g.k).round() as i32, 1, WHITE);
        if y - 3.0 * g.k + 15.0 * g.k > (y0 + ph) as f32 + g.tick_dy {
            low_label_right = low_label_right.max(x0 - 8);
        }
        d += 1;
    }
    let ticks: Vec<f64> = (-4..7)
        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
        .filter(|&t| t >= xlo * 0.999 && t <= xhi * 1.001)
        .collect();
    // The seconds axis spans what the run measured, so its 1-2-5 ticks can crowd: a
    // label that would touch the one before it, or the lowest decade label beside the
    // axis, is left out (its tick mark stays).
    let mut right = low_label_right;
    for t in ticks {
        let x = px(t);
        c.polyline(
            &[(x, (y0 + ph) as f32), (x, (y0 + ph + 5) as f32)],
            false,
            1.0,
            WHITE,
        );
        let t = tick_label(t);
        let lx = x as i32 - width(&t) / 2;
        if lx < right + (6.0 * g.k).round() as i32 {
            continue;
        }
        right = lx + width(&t);
        c.label(&t, lx, y0 + ph + g.tick_dy.round() as i32, 1, WHITE);
    }
    let name = format!("{xname} (LOG SCALE)");
    c.label(
        &name,
        x0 + pw / 2 - width(&name) / 2,
        y0 + ph + g.name_dy.round() as i32,
        1,
        WHITE,
    );
    if which == 0 {
        // Above the top decade's tick label, which sits at y0.
        let top = (y0 as f32 - 22.0 * g.k).round() as i32;
        c.label("RELATIVE RMS (LOG SCALE)", x0 - 52, top, 1, WHITE);
    }
    for (pts, col, _) in series {
        let line: Vec<(f32, f32)> = pts
            .iter()
            .map(|&(it, t, e)| (px(if which == 0 { it } else { t }), py(e)))
            .collect();
        c.polyline(&line, false, 2.0, *col);
    }
    // The theory's slope −1/3 through the error curve's first point, only against an
    // error: beside the change it would read as SPPM converging faster than theory.
    if which == 0 {
        let error = series.iter().find(|s| s.1 == ERROR_COL);
        if let Some(&(it, _, e)) = error.and_then(|s| s.0.first()) {
            let end = last.max(it * 2.0);
            let e_end = e * (end / it).powf(-1.0 / 3.0);
            c.polyline(
                &[(px(it), py(e)), (px(end), py(e_end))],
                false,
                1.0,
                Color::rgb(200, 200, 200),
            );
        }
    }
}

/// Least-squares slope of log y against log iteration.
fn fitted_slope(pts: &[(f64, f64, f64)]) -> Option<f64> {
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0.ln()).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.2.ln()).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0.ln() - mx) * (p.2.ln() - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0.ln() - mx).powi(2)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

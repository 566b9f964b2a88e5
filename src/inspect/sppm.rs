//! What the debugger shows of progressive photon mapping: the radius, N and τ maps of
//! chosen iterations as heatmaps and JSON, the convergence plot, and one pixel's
//! statistics over the iterations (`explain --pixel`).
//!
//! Everything here reads an [`SppmRun`] or a list of [`PixelStep`]s; nothing
//! re-implements a step of the method.

use super::dump::model::{SppmFile, SppmSettings, SppmSnapshotFile};
use super::json::{obj, to_text, write_model};
use super::text::sig;
use super::values::{c3, d3, sum3, t3, Num, Num3};
use crate::error::{Error, Result};
use crate::figure::ticks::label as tick_label;
use crate::figure::{
    Canvas, Color, ColourBar, Figure, FigureDescription, Mark, Palette, BLACK, GREY, WHITE,
};
use crate::inspect::figures::manifest_entry;
use crate::inspect::ortho::SCENE_UNIT;
use crate::render::sppm::{IterationStats, PixelStep, Snapshot, SppmRun};
use crate::render::Frame;
use crate::settings::Settings;
use serde_json::Value;
use std::path::Path;

/// Reads a reference image written by `photonscope render -o FILE.pfm` (linear float
/// RGB, little-endian, bottom row first), checking its size against `w` × `h`.
///
/// Like every input it is read only when it is a regular file (a FIFO, a device or a
/// folder is refused before it is opened, so the read can neither hang nor grow without
/// bound), and its size is checked against its header before the pixels are read: a
/// file that is missing, unreadable, not a regular file, of another size than its header
/// says, or not a PFM is an input error (exit code 2) naming the file.
pub fn read_reference(path: &Path, w: u32, h: u32) -> Result<Frame> {
    use std::io::Read;
    let shown = crate::scene::shown_path(path);
    let refuse = |why: String| Error::input(format!("--reference {shown}: {why}"));
    let meta = std::fs::metadata(path).map_err(|e| refuse(format!("cannot read it: {e}")))?;
    if !meta.is_file() {
        return Err(refuse(
            "not a regular file (a folder, FIFO or device is never read)".into(),
        ));
    }
    // The header: "PF", width, height, scale, each followed by one whitespace byte; a
    // header longer than 256 bytes is no PFM that photonscope writes.
    let mut file = std::fs::File::open(path).map_err(|e| refuse(format!("cannot read it: {e}")))?;
    let mut head = Vec::with_capacity(256);
    (&mut file)
        .take(256)
        .read_to_end(&mut head)
        .map_err(|e| refuse(format!("cannot read it: {e}")))?;
    let bad = |why: &str| {
        Error::input(format!(
            "{shown}: not a reference image: {why} (write one with `photonscope render -o FILE.pfm`)"
        ))
    };
    let mut fields = Vec::new();
    let mut at = 0;
    while fields.len() < 4 {
        let start = at;
        while at < head.len() && !head[at].is_ascii_whitespace() {
            at += 1;
        }
        if at >= head.len() {
            return Err(bad("the header is cut short"));
        }
        fields.push(String::from_utf8_lossy(&head[start..at]).to_string());
        at += 1;
    }
    if fields[0] != "PF" {
        return Err(bad("it does not start with PF (colour PFM)"));
    }
    let (fw, fh) = match (fields[1].parse::<u32>(), fields[2].parse::<u32>()) {
        (Ok(a), Ok(b)) => (a, b),
        _ => return Err(bad("its width and height are not numbers")),
    };
    if (fw, fh) != (w, h) {
        return Err(Error::input(format!(
            "{shown}: the reference is {fw}x{fh} pixels but the render is {w}x{h}"
        )));
    }
    let n = w as usize * h as usize;
    let expected = at as u64 + n as u64 * 12;
    if meta.len() != expected {
        return Err(bad(&format!(
            "it is {} bytes, but its header says {fw}x{fh} pixels, {expected} bytes with the header",
            meta.len()
        )));
    }
    let mut bytes = head;
    (&mut file)
        .take(expected + 1 - bytes.len() as u64)
        .read_to_end(&mut bytes)
        .map_err(|e| refuse(format!("cannot read it: {e}")))?;
    if bytes.len() as u64 != expected {
        return Err(bad("it changed size while it was read"));
    }
    let little = fields[3].parse::<f32>().is_ok_and(|s| s < 0.0);
    let data = &bytes[at..];
    let mut f = Frame::new(w, h);
    for row in 0..h as usize {
        // The file's first row is the image's bottom row.
        let y = h as usize - 1 - row;
        for x in 0..w as usize {
            let mut c = [0.0f32; 3];
            for (k, v) in c.iter_mut().enumerate() {
                let o = ((row * w as usize + x) * 3 + k) * 4;
                let b = [data[o], data[o + 1], data[o + 2], data[o + 3]];
                *v = if little {
                    f32::from_le_bytes(b)
                } else {
                    f32::from_be_bytes(b)
                };
            }
            if !c.iter().all(|v| v.is_finite()) {
                return Err(bad("it holds a NaN or infinite value"));
            }
            f.pixels[y * w as usize + x] = glam::Vec3::from_array(c);
        }
    }
    Ok(f)
}

/// sppm.json: the settings and every iteration's figures (the convergence plot's data).
pub fn run_json(run: &SppmRun, settings: &Settings, reference: Option<&Path>) -> String {
    model_text(&SppmFile::of(run, settings, reference))
}

/// sppm-iter-K.json: the radius, N and τ of every pixel after iteration K.
pub fn snapshot_json(s: &Snapshot, width: u32, height: u32) -> String {
    model_text(&SppmSnapshotFile::of(s, width, height))
}

/// A model in the dumps' layout.
fn model_text<T: serde::Serialize>(m: &T) -> String {
    let mut out = Vec::new();
    // Writing into memory cannot fail; a model always serialises.
    let _ = write_model(&mut out, m);
    String::from_utf8(out).unwrap_or_default()
}

/// Which map of a snapshot a heatmap shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SnapshotMap {
    /// R.
    Radius,
    /// N.
    Count,
    /// τ (mean of the channels), on a log scale.
    Flux,
}

/// The values of one map of a snapshot, per pixel (`None`: no photon gathered yet).
fn map_values(s: &Snapshot, map: SnapshotMap) -> Vec<Option<f64>> {
    (0..s.radius.len())
        .map(|i| {
            let seen = s.n[i] > 0.0;
            let v = match map {
                SnapshotMap::Radius => s.radius[i] as f64,
                SnapshotMap::Count => s.n[i] as f64,
                SnapshotMap::Flux => s.tau[i].element_sum() as f64 / 3.0,
            };
            (seen && v.is_finite() && v > 0.0).then_some(v)
        })
        .collect()
}

/// The range of one map over all `snapshots`, so that the pictures of one dump share
/// one colour scale and the shrinking of R can be seen side by side.
pub fn shared_range(snapshots: &[Snapshot], map: SnapshotMap) -> (f64, f64) {
    let vals = || snapshots.iter().flat_map(|s| map_values(s, map)).flatten();
    let hi = vals().fold(f64::NEG_INFINITY, f64::max);
    let lo = vals().fold(f64::INFINITY, f64::min);
    if hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 0.0)
    }
}

/// A heatmap of one map of a snapshot, framed by the figure module: the image scaled
/// up to about 512 pixels wide, title, subtitle with the key parameters, colour bar
/// with unit (log when the values span more than two decades) over `range` (the dump's
/// [`shared_range`], stated in the bar's label), and what grey means; the subtitle gives the run's R0, `initial_radius`.
pub fn heatmap(
    s: &Snapshot,
    (width, height): (u32, u32),
    map: SnapshotMap,
    range: (f64, f64),
    scene: &str,
    (settings, initial_radius): (&Settings, f32),
) -> Result<Figure> {
    let scale = (512 / width.max(1)).clamp(1, 16) as i32;
    let mut c = Canvas::new(width * scale as u32, height * scale as u32, BLACK)
        .ok_or_else(|| Error::input("the heatmap would be too large to draw"))?;
    let vals = map_values(s, map);
    let (lo, hi) = range;
    let (stem, label, unit, title) = match map {
        SnapshotMap::Radius => (
            "radius",
            "gather radius R",
            SCENE_UNIT,
            "SPPM gather radius R of each pixel",
        ),
        SnapshotMap::Count => (
            "n",
            "photon count N",
            "photons (α-weighted)",
            "SPPM photon count N of each pixel",
        ),
        SnapshotMap::Flux => (
            "tau",
            "flux τ (mean of RGB)",
            "W",
            "SPPM accumulated flux τ of each pixel",
        ),
    };
    let label = format!("{label}, one scale for every iteration of this dump");
    let bar = ColourBar::new(&label, unit, Palette::Viridis, lo, hi);
    let (w, hh) = (c.width() as i32, c.height() as i32);
    c.raster(&format!("{stem} per pixel"), (0, 0, w, hh), |c| {
        for (i, v) in vals.iter().enumerate() {
            let (x, y) = ((i as u32 % width) as i32, (i as u32 / width) as i32);
            c.rect(
                x * scale,
                y * scale,
                scale,
                scale,
                v.map_or(GREY, |v| bar.colour(v)),
            );
        }
    });
    let q = &settings.sppm;
    let mut d = FigureDescription::new(
        &format!("{stem}-{:04}.png", s.iteration),
        "sppm",
        format!("{title}, after iteration {}", s.iteration),
        format!(
            "scene {scene} · {} photons per iteration · α = {:.3} · initial R = {}",
            q.photons_per_iteration,
            q.alpha,
            sig(initial_radius as f64)
        ),
    )
    .entry(
        "no photon gathered yet (eye paths missed or hit a light)",
        GREY,
        Mark::Area,
    );
    d.colour_bar = Some(bar);
    d = d.note(match map {
        SnapshotMap::Radius => "R shrinks by √((N + αM)/(N + M)) each iteration that finds M photons: fastest where photons are dense.",
        SnapshotMap::Count => "N grows by α M per iteration: the photons kept, at the density of all photons found.",
        SnapshotMap::Flux => "τ is rescaled by R²_new/R²_old each update; the radiance is τ / (π R² · iterations).",
    });
    Ok(Figure::new(d, &c)?)
}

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
    let (w, h) = (1000i32, 420i32);
    let mut c = Canvas::new(w as u32, h as u32, BLACK)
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
        c.label("NO ITERATION TO PLOT", 20, 200, 2, WHITE);
        return Ok(Figure::new(d, &c)?);
    }
    let (ylo, yhi) = (
        10f64.powf(ylo.log10().floor()),
        10f64.powf(yhi.log10().ceil()),
    );
    let last = run.stats.last().map_or(1.0, |s| s.iteration as f64);
    let t_last = run.stats.last().map_or(1.0, |s| s.seconds.max(1e-3));
    let t_first = run.stats.first().map_or(1e-3, |s| s.seconds.max(1e-6));
    let panels = [
        (60, "ITERATION", 1.0f64, last.max(2.0), 0usize),
        (560, "SECONDS", t_first, t_last.max(t_first * 2.0), 1usize),
    ];
    for (x0, xname, xlo, xhi, which) in panels {
        let p = Panel {
            x0,
            xname,
            x: (xlo, xhi),
            y: (ylo, yhi),
            by_time: which == 1,
        };
        draw_panel(&mut c, &p, &series, last);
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
    Ok(Figure::new(d, &c)?)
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
fn draw_panel(c: &mut Canvas, p: &Panel, series: &[Series], last: f64) {
    let (pw, ph, y0) = (400i32, 340i32, 24i32);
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
    while d as f64 <= ly1 + 1e-9 {
        let y = py(10f64.powi(d));
        c.polyline(&[(x0 as f32, y), ((x0 + pw) as f32, y)], false, 1.0, GREY);
        c.label(&tick_label(10f64.powi(d)), x0 - 40, y as i32 - 3, 1, WHITE);
        d += 1;
    }
    let ticks: Vec<f64> = (-4..7)
        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
        .filter(|&t| t >= xlo * 0.999 && t <= xhi * 1.001)
        .collect();
    for t in ticks {
        let x = px(t);
        c.polyline(
            &[(x, (y0 + ph) as f32), (x, (y0 + ph + 5) as f32)],
            false,
            1.0,
            WHITE,
        );
        c.label(&tick_label(t), x as i32 - 8, y0 + ph + 9, 1, WHITE);
    }
    c.label(
        &format!("{xname} (LOG SCALE)"),
        x0 + pw / 2 - 50,
        y0 + ph + 24,
        1,
        WHITE,
    );
    if which == 0 {
        c.label("RELATIVE RMS (LOG SCALE)", x0 - 52, y0 - 14, 1, WHITE);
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

/// One iteration of one SPPM pixel: what it gathered and its statistics after the
/// update (Hachisuka and Jensen 2009).
#[derive(Clone, Debug, serde::Serialize, schemars::JsonSchema)]
pub struct SppmIterationView {
    /// Iterations done (1-based).
    pub iteration: u32,
    /// Whether this iteration's eye path left a visible point.
    pub visible: bool,
    /// The radius R_i this iteration gathered within.
    pub r_gather: Num,
    /// Photons gathered, M_i.
    pub m: u32,
    /// Their flux Φ_i.
    pub phi: Num3,
    /// N_{i+1}.
    pub n: Num,
    /// R_{i+1}.
    pub r: Num,
    /// τ_{i+1}.
    pub tau: Num3,
    /// The pixel's radiance after the update.
    pub radiance: Num3,
}

/// One SPPM pixel over its iterations (explain under `--method sppm`).
#[derive(Clone, Debug, serde::Serialize, schemars::JsonSchema)]
pub struct SppmPixelView {
    /// The update rules, in one line.
    pub formula: String,
    /// Every iteration.
    pub iterations: Vec<SppmIterationView>,
}

impl SppmPixelView {
    /// The view of a pixel's steps.
    pub fn of(steps: &[PixelStep]) -> Self {
        SppmPixelView {
            formula: "N_{i+1} = N_i + α M_i,  R_{i+1} = R_i √((N_i + α M_i)/(N_i + M_i)),  τ_{i+1} = (τ_i + Φ_i) R_{i+1}²/R_i²,  L = direct/i + τ/(π R² i)".to_string(),
            iterations: steps
                .iter()
                .map(|s| SppmIterationView {
                    iteration: s.iteration,
                    visible: s.visible,
                    r_gather: Num::new(s.r_gather),
                    m: s.gathered.m,
                    phi: d3(s.gathered.phi),
                    n: Num::new(s.after.n),
                    r: Num::new(s.after.r),
                    tau: d3(s.after.tau),
                    radiance: c3(s.radiance),
                })
                .collect(),
        }
    }

    /// explain's table of the pixel over the iterations. At most about `rows` rows:
    /// beyond that every k-th iteration is shown, and always the last.
    pub fn table(&self, rows: usize) -> String {
        let mut out = String::new();
        out.push_str("sppm: this pixel over the iterations (Hachisuka and Jensen 2009):\n");
        out.push_str(&format!("  {}\n", self.formula));
        out.push_str("  iter  visible  R_i (gathered within)    M_i  Φ_i (mean of RGB)      N_{i+1}    R_{i+1}   τ_{i+1} (mean)  L (RGB)\n");
        let steps = &self.iterations;
        let k = steps.len().div_ceil(rows.max(1)).max(1);
        for (j, s) in steps.iter().enumerate() {
            if j % k != 0 && j + 1 != steps.len() {
                continue;
            }
            out.push_str(&format!(
                "  {:>4}  {:<7}  {:>21}  {:>5}  {:>17}  {:>11}  {:>9}  {:>14}  {}\n",
                s.iteration,
                if s.visible { "yes" } else { "no" },
                s.r_gather.to_string(),
                s.m,
                sig(sum3(&s.phi) / 3.0),
                s.n.to_string(),
                s.r.to_string(),
                sig(sum3(&s.tau) / 3.0),
                t3(&s.radiance)
            ));
        }
        out
    }
}

/// Every file of an sppm dump, in manifest order: sppm.json and convergence.png, then
/// for each kept iteration K (every `every`-th and the last) sppm-iter-K.json with
/// radius-K.png, n-K.png, tau-K.png and render-K.png, then render.png and
/// manifest.json.
pub fn dump_files(
    scene: &crate::scene::Scene,
    settings: &Settings,
    every: u32,
    reference: Option<(&Path, &Frame)>,
    budget: crate::budget::Budget,
    progress: &dyn crate::progress::Progress,
) -> Result<Vec<(String, Vec<u8>)>> {
    use crate::render::sppm::{render_sppm, SppmOptions};
    let opts = SppmOptions {
        snapshot_every: Some(every.max(1)),
        watch: None,
        reference: reference.map(|r| r.1),
        budget: Some(budget),
        on_iteration: None,
        stop_early: None,
    };
    let run = render_sppm(scene, settings, &opts, progress)?;
    let name = scene
        .path
        .file_name()
        .map_or("scene".to_string(), |n| n.to_string_lossy().to_string());
    let (w, h) = (settings.render.width, settings.render.height);
    let exposure = settings.render.exposure;
    let png = |f: &Frame| crate::output::encode_png_rgb8(&f.to_srgb8(exposure), f.width, f.height);
    let mut files = vec![(
        "sppm.json".to_string(),
        run_json(&run, settings, reference.map(|r| r.0)).into_bytes(),
    )];
    let mut figures = vec![convergence_plot(&run, settings, &name)?];
    let maps = [SnapshotMap::Radius, SnapshotMap::Count, SnapshotMap::Flux];
    let ranges = maps.map(|m| shared_range(&run.snapshots, m));
    for s in &run.snapshots {
        let k = format!("{:04}", s.iteration);
        files.push((
            format!("sppm-iter-{k}.json"),
            snapshot_json(s, w, h).into_bytes(),
        ));
        for (m, range) in maps.iter().zip(ranges) {
            figures.push(heatmap(
                s,
                (w, h),
                *m,
                range,
                &name,
                (settings, run.initial_radius),
            )?);
        }
        files.push((format!("render-{k}.png"), png(&s.frame)?));
    }
    files.push(("render.png".to_string(), png(&run.frame)?));
    let mut list: Vec<Value> = files
        .iter()
        .map(|(n, b)| manifest_entry(n, b.len(), None))
        .collect();
    for f in &figures {
        let png = f.png()?;
        list.push(manifest_entry(
            f.file(),
            png.len(),
            Some(f.description_json()),
        ));
        files.push((f.file().to_string(), png));
    }
    let manifest = obj([
        ("schema_version", Value::from(super::SCHEMA_VERSION)),
        ("scene", Value::from(scene.path.display().to_string())),
        ("settings", super::dump::settings_json(settings)),
        (
            "sppm",
            serde_json::to_value(SppmSettings::of(settings, run.initial_radius))
                .unwrap_or_default(),
        ),
        ("dump_every", Value::from(every.max(1))),
        ("files", Value::Array(list)),
    ]);
    files.push(("manifest.json".to_string(), to_text(&manifest).into_bytes()));
    Ok(files)
}

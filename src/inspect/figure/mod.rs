//! Figures a teacher can put on a slide: ONE style for every picture photonscope draws.
//!
//! A figure is a plot (the data: photons, planes, a heatmap, drawn on a [`Canvas`]) and a
//! [`FigureDescription`] (title, subtitle with the scene, map and key parameters, legend,
//! colour bar, axes, notes). [`Figure::new`] frames the plot with what the description
//! says, so the words on the picture are the words in manifest.json and in the snapshot
//! tests. The canvas records a display list of everything drawn ([`DisplayList`]), which
//! the snapshot tests compare as text.
//!
//! How to make a figure:
//!
//! ```no_run
//! use photonscope::{okabe_ito, Canvas, Figure, FigureDescription, Mark, MarkKind, BLACK};
//! # fn f() -> photonscope::Result<()> {
//! // 1. Draw the data on a plot canvas (dark background; Okabe–Ito colours for
//! //    categories, a ColourBar's colour() for quantities).
//! let mut plot = Canvas::new(512, 384, BLACK).unwrap();
//! plot.dot(100, 100, 3, okabe_ito::ORANGE);
//! // 2. Say what it shows: every colour or mark gets a legend entry.
//! let d = FigureDescription::new("example.png", "photons", "Stored photons", "scene cornell.json · global map · 500 photons")
//!     .map("global")
//!     .entry("direct photon", okabe_ito::ORANGE, Mark::Marker(MarkKind::Dot));
//! // 3. Frame it, then write it (with the others of its set) and its manifest.
//! let fig = Figure::new(d, &plot)?;
//! photonscope::write_set(std::path::Path::new("out"), &[fig], serde_json::json!({}))?;
//! # Ok(()) }
//! ```
//!
//! Orthographic views use [`Ortho`], whose [`Ortho::axes`] goes into the description and
//! gives the frame its ticks in scene units and its scale bar.

pub mod canvas;
pub mod describe;
pub mod display;
pub mod font;
pub mod frame;
pub mod ortho;
pub mod palette;
pub mod ticks;

pub use canvas::{Canvas, Color, BLACK, GREY, WHITE};
pub use describe::{Axes, ColourBar, FigureDescription, Mark};
pub use display::MarkKind;
pub use ortho::{Ortho, AXIS_NAMES, SCENE_UNIT};
pub use palette::{depth_colour, okabe_ito, Palette, NEUTRAL};

use crate::error::{Error, Result};
use crate::inspect::json::{obj, to_text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A finished picture: its description and the framed canvas drawn from it.
#[derive(Clone)]
pub struct Figure {
    /// What the picture says about itself.
    pub description: FigureDescription,
    /// The pixels, with the display list of how they were drawn.
    pub canvas: Canvas,
    /// The plot alone, without the frame: for overlays that must line up with the
    /// picture under them (the browser debugger), which show the description beside it.
    pub plot: Canvas,
    /// Where the plot sits in the figure: left, top, width, height.
    pub plot_rect: [u32; 4],
}

impl Figure {
    /// Frames `plot` with the title, axes, colour bar and legend of `description`.
    pub fn new(description: FigureDescription, plot: &Canvas) -> Result<Figure> {
        let (canvas, plot_rect) = frame::frame(&description, plot).ok_or_else(|| {
            Error::input(format!(
                "the figure {} of {}x{} pixels cannot be made",
                description.file,
                plot.width(),
                plot.height()
            ))
        })?;
        Ok(Figure {
            description,
            canvas,
            plot: plot.clone(),
            plot_rect,
        })
    }

    /// The PNG's file name.
    pub fn file(&self) -> &str {
        &self.description.file
    }

    /// The PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>> {
        self.canvas.to_png()
    }

    /// The description as the manifest carries it (with the picture's size).
    pub fn description_json(&self) -> Value {
        let mut v = self
            .description
            .to_json(self.canvas.width(), self.canvas.height());
        let [x, y, w, h] = self.plot_rect;
        v["plot"] = obj([
            ("left", Value::from(x)),
            ("top", Value::from(y)),
            ("width", Value::from(w)),
            ("height", Value::from(h)),
        ]);
        v
    }

    /// What was drawn, one primitive a line (for snapshot tests).
    pub fn display_text(&self) -> String {
        self.canvas.display_list().to_text()
    }
}

/// The outline of a gather disc (or any circle in a surface's tangent plane): `steps`
/// points of the circle of radius `r` around `p` in the plane spanned by the unit
/// vectors `t` and `b`.
pub fn disc_outline(
    p: glam::Vec3,
    (t, b): (glam::Vec3, glam::Vec3),
    r: f32,
    steps: usize,
) -> Vec<glam::Vec3> {
    (0..steps)
        .map(|i| {
            let a = i as f32 / steps as f32 * std::f32::consts::TAU;
            p + (t * a.cos() + b * a.sin()) * r
        })
        .collect()
}

/// A manifest entry for a file of `bytes` bytes named `name`, with its figure's description.
pub fn manifest_entry(name: &str, bytes: usize, figure: Option<Value>) -> Value {
    let mut o = obj([("name", Value::from(name)), ("bytes", Value::from(bytes))]);
    if let Some(f) = figure {
        o["figure"] = f;
    }
    o
}

/// Encodes `figures` and a manifest.json describing them: `about` (an object of what
/// the set shows: scene, pixel, map, settings) with a `files` list appended. The files
/// are returned in memory, manifest last, for the caller to write.
pub fn encode_set(figures: &[Figure], about: Value) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::with_capacity(figures.len() + 1);
    let mut entries = Vec::with_capacity(figures.len());
    for f in figures {
        let png = f.png()?;
        entries.push(manifest_entry(
            f.file(),
            png.len(),
            Some(f.description_json()),
        ));
        files.push((f.file().to_string(), png));
    }
    let mut manifest = obj([(
        "schema_version",
        Value::from(crate::inspect::dump::SCHEMA_VERSION),
    )]);
    if let Value::Object(m) = about {
        for (k, v) in m {
            manifest[k.as_str()] = v;
        }
    }
    manifest["files"] = Value::Array(entries);
    files.push(("manifest.json".to_string(), to_text(&manifest).into_bytes()));
    Ok(files)
}

/// Writes `figures` and their manifest.json into `dir` (created if needed): every file
/// under a temporary name first, renamed only when all are written, so a failure leaves
/// no half-written file. Returns the paths written, manifest last.
pub fn write_set(dir: &Path, figures: &[Figure], about: Value) -> Result<Vec<PathBuf>> {
    let files = encode_set(figures, about)?;
    write_files(dir, &files)
}

/// Writes named files into `dir` as [`write_set`] does: through an
/// [`crate::output::OutputDir`], so the folder appears complete or not at all.
pub fn write_files(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    let mut out = crate::output::OutputDir::create(dir)?;
    for (name, bytes) in files {
        out.write(name, bytes)?;
    }
    out.commit()?;
    Ok(files.iter().map(|(n, _)| dir.join(n)).collect())
}

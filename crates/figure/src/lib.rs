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
//! use photonscope_figure::{okabe_ito, Canvas, Figure, FigureDescription, Mark, MarkKind, BLACK};
//! # fn f() -> photonscope_figure::Result<()> {
//! // 1. Draw the data on a plot canvas (dark background; Okabe–Ito colours for
//! //    categories, a ColourBar's colour() for quantities).
//! let mut plot = Canvas::new(512, 384, BLACK).unwrap();
//! plot.dot(100, 100, 3, okabe_ito::ORANGE);
//! // 2. Say what it shows: every colour or mark gets a legend entry.
//! let d = FigureDescription::new("example.png", "photons", "Stored photons", "scene cornell.json · global map · 500 photons")
//!     .map("global")
//!     .entry("direct photon", okabe_ito::ORANGE, Mark::Marker(MarkKind::Dot));
//! // 3. Frame it; its PNG and its description (for the manifest) are then one call each
//! //    (the inspect crate's `figures::write_set` writes a set with its manifest).
//! let fig = Figure::new(d, &plot)?;
//! std::fs::write(fig.file(), fig.png()?).unwrap();
//! let _manifest_entry = fig.description_json();
//! # Ok(()) }
//! ```
//!
//! The kit is a layer of its own, the bottom crate of the workspace: it depends on
//! tiny-skia, the font, the PNG encoder and serde (its descriptions' JSON,
//! [`FigureJson`], with its schema), on nothing of photonscope. Scene views built on it
//! (the orthographic kd-tree view, a set of figures written with its manifest) live in
//! the inspect crate.

#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is how this code says "not positive, or NaN"; the lint would hide the NaN case.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod canvas;
pub mod color;
pub mod describe;
pub mod display;
pub mod error;
pub mod font;
pub mod frame;
pub mod model;
pub mod number;
pub mod palette;
pub mod style;
pub mod ticks;

pub use canvas::{Canvas, Color, BLACK, GREY, WHITE};
pub use describe::{Axes, Axis, ColourBar, FigureDescription, Mark};
pub use display::{DisplayList, MarkKind, Prim};
pub use error::{FigureError, Result};
pub use model::FigureJson;
pub use palette::{depth_colour, okabe_ito, Palette, DEPTH_COLOURS, NEUTRAL};
pub use style::{with_style, FigureStyle};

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
            FigureError(format!(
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

    /// The description as the manifest carries it (with the picture's size and
    /// where the plot sits in it).
    pub fn described(&self) -> FigureJson {
        self.description
            .to_model(self.canvas.width(), self.canvas.height(), self.plot_rect)
    }

    /// [`Figure::described`] as a JSON value.
    pub fn description_json(&self) -> serde_json::Value {
        serde_json::to_value(self.described()).unwrap_or_default()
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

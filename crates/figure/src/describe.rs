//! A figure's description as data: title, legend, colour bar and axes. The figure module
//! draws the frame from it, manifest.json carries it for every picture, and snapshot
//! tests compare it, so the words on a picture and the words about it cannot drift apart.

use super::canvas::Color;
use super::display::MarkKind;
use super::palette::Palette;
use super::ticks::{ticks, Scale};

/// Everything a figure says about itself.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureDescription {
    /// The PNG's file name.
    pub file: String,
    /// The first line: what the picture shows.
    pub title: String,
    /// The second line: the scene, the map and the key parameters (n, r, photon counts).
    pub subtitle: String,
    /// The pipeline stage shown ("photons", "kdtree", "gather", "query", "explain").
    pub stage: String,
    /// The photon map shown ("global", "caustic", "both"), if one.
    pub map: Option<String>,
    /// One entry per colour or mark in the plot.
    pub legend: Vec<LegendEntry>,
    /// The colour bar, for a picture whose colours stand for a quantity.
    pub colour_bar: Option<ColourBar>,
    /// The axes, for an orthographic view.
    pub axes: Option<Axes>,
    /// Further lines under the legend: how to read the picture.
    pub notes: Vec<String>,
}

impl FigureDescription {
    /// A description with a title and subtitle and nothing else yet.
    pub fn new(
        file: &str,
        stage: &str,
        title: impl Into<String>,
        subtitle: impl Into<String>,
    ) -> Self {
        FigureDescription {
            file: file.to_string(),
            title: title.into(),
            subtitle: subtitle.into(),
            stage: stage.to_string(),
            map: None,
            legend: Vec::new(),
            colour_bar: None,
            axes: None,
            notes: Vec::new(),
        }
    }

    /// Names the map shown.
    pub fn map(mut self, map: &str) -> Self {
        self.map = Some(map.to_string());
        self
    }

    /// Adds a legend entry.
    pub fn entry(mut self, label: impl Into<String>, colour: Color, mark: Mark) -> Self {
        self.legend.push(LegendEntry {
            label: label.into(),
            colour,
            mark,
        });
        self
    }

    /// Adds a note.
    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }
}

/// How a legend entry's swatch is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A data mark of this kind.
    Marker(MarkKind),
    /// A line (planes, outlines, circles).
    Line,
    /// A filled area (cells, heatmap classes).
    Area,
}

impl Mark {
    /// Its name in the manifest.
    pub fn name(self) -> &'static str {
        match self {
            Mark::Marker(k) => k.name(),
            Mark::Line => "line",
            Mark::Area => "area",
        }
    }
}

/// One legend entry: a swatch and what it stands for.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// What the colour or mark means.
    pub label: String,
    /// Its colour.
    pub colour: Color,
    /// Its shape.
    pub mark: Mark,
}

/// A colour bar: which quantity the colours stand for, in which unit, over which range.
#[derive(Clone, Debug, PartialEq)]
pub struct ColourBar {
    /// The quantity ("gather radius r").
    pub label: String,
    /// Its unit ("scene units", "photons", "W/(m² sr)").
    pub unit: String,
    /// Linear or log.
    pub scale: Scale,
    /// The colour map.
    pub palette: Palette,
    /// The value at the bottom.
    pub min: f64,
    /// The value at the top.
    pub max: f64,
    /// The labelled values, `min` and `max` included.
    pub ticks: Vec<f64>,
}

impl ColourBar {
    /// A bar over [`lo`, `hi`] with the scale the range calls for and nice ticks.
    pub fn new(label: &str, unit: &str, palette: Palette, lo: f64, hi: f64) -> Self {
        let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi >= lo {
            (lo, hi)
        } else {
            (0.0, 0.0)
        };
        let scale = Scale::for_range(lo, hi);
        ColourBar {
            label: label.to_string(),
            unit: unit.to_string(),
            scale,
            palette,
            min: lo,
            max: hi,
            ticks: ticks(lo, hi, scale),
        }
    }

    /// The colour of value `v`.
    pub fn colour(&self, v: f64) -> Color {
        self.palette.at(self.scale.t(v, self.min, self.max))
    }
}

/// One axis of an orthographic view: the scene coordinate along it at the plot's edges.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// "x", "y" or "z".
    pub name: String,
    /// Coordinate at the left (horizontal) or bottom (vertical) edge.
    pub min: f64,
    /// Coordinate at the right or top edge.
    pub max: f64,
    /// The labelled coordinates.
    pub ticks: Vec<f64>,
}

impl Axis {
    /// An axis over [`lo`, `hi`] with nice ticks (the ends are not labelled: they are
    /// rarely round in scene units, and the scale bar gives the size).
    pub fn new(name: &str, lo: f64, hi: f64) -> Self {
        let t = ticks(lo, hi, Scale::Linear);
        let inner = if t.len() > 2 {
            t[1..t.len() - 1].to_vec()
        } else {
            t
        };
        Axis {
            name: name.to_string(),
            min: lo,
            max: hi,
            ticks: inner,
        }
    }
}

/// The axes of an orthographic view and its scale bar.
#[derive(Clone, Debug, PartialEq)]
pub struct Axes {
    /// To the right.
    pub horizontal: Axis,
    /// Upwards.
    pub vertical: Axis,
    /// The unit of both.
    pub unit: String,
    /// Length of the scale bar in scene units.
    pub scale_bar: f64,
    /// Plot pixels the horizontal axis spans from the left, when the plot holds more
    /// than the view (a panel beside it); `None`: the whole width.
    pub width_px: Option<u32>,
}

impl Axes {
    /// Axes over the given ranges, with a scale bar of a round length near a fifth of the width.
    pub fn new(h: Axis, v: Axis, unit: &str) -> Self {
        let span = h.max - h.min;
        let scale_bar = round_length(span / 5.0);
        Axes {
            horizontal: h,
            vertical: v,
            unit: unit.to_string(),
            scale_bar,
            width_px: None,
        }
    }

    /// These axes over the first `px` pixels of the plot's width only.
    pub fn over_width(mut self, px: u32) -> Self {
        self.width_px = Some(px);
        self
    }
}

/// The largest of 1, 2, 5 × 10^k not above `x` (x itself when not positive).
pub fn round_length(x: f64) -> f64 {
    if !(x > 0.0) || !x.is_finite() {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * p)
        .find(|&l| l <= x)
        .unwrap_or(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_bars_are_round() {
        assert_eq!(round_length(111.0), 100.0);
        assert_eq!(round_length(0.37), 0.2);
        assert_eq!(round_length(59.0), 50.0);
    }

    #[test]
    fn a_description_lists_its_file_title_and_legend() {
        let d = FigureDescription::new("a.png", "photons", "Photons", "scene x").entry(
            "direct",
            Color::rgb(1, 2, 3),
            Mark::Marker(MarkKind::Dot),
        );
        let j = serde_json::to_value(d.to_model(10, 20, [0, 0, 10, 20])).unwrap();
        assert_eq!(j["file"], "a.png");
        assert_eq!(j["legend"][0]["colour"], "#010203");
        assert_eq!(j["legend"][0]["mark"], "dot");
        assert!(j.get("colour_bar").is_none());
    }
}

//! A figure's description as JSON, typed: what manifest.json's `files[].figure`,
//! `/api/overlay.json` and `/api/step.json` carry. Floats are rounded as every dump's
//! ([`Rounded`]); a part the figure does not have (map, colour bar, axes) is left out,
//! never null. The JSON Schema in docs/schema/ is generated from these types.

use super::describe::{Axes, Axis, ColourBar, FigureDescription, LegendEntry, Mark};
use super::display::MarkKind;
use super::number::num;
use super::palette::Palette;
use super::ticks::Scale;
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::{Serialize, Serializer};
use std::borrow::Cow;

/// A float of a figure's description, rounded when written as every dump's floats are
/// ([`super::number::num`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rounded(pub f64);

impl Serialize for Rounded {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        num(self.0).serialize(s)
    }
}

impl JsonSchema for Rounded {
    fn schema_name() -> Cow<'static, str> {
        "Rounded".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": format!("A float rounded to {} significant digits; \"NaN\", \"inf\" and \"-inf\" stand for the values JSON numbers cannot hold", super::number::SIGNIFICANT_DIGITS),
            "anyOf": [{ "type": "number" }, { "enum": ["NaN", "inf", "-inf"] }]
        })
    }
}

/// A figure's description as JSON.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FigureJson {
    /// The PNG's file name.
    pub file: String,
    /// The picture's width in pixels.
    pub width: u32,
    /// The picture's height in pixels.
    pub height: u32,
    /// What the picture shows.
    pub title: String,
    /// The scene, the map and the key parameters.
    pub subtitle: String,
    /// The pipeline stage shown.
    pub stage: String,
    /// The photon map shown ("global", "caustic", "both"), if one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "String")]
    pub map: Option<String>,
    /// One entry per colour or mark in the plot.
    pub legend: Vec<LegendJson>,
    /// The colour bar, for a picture whose colours stand for a quantity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "ColourBarJson")]
    pub colour_bar: Option<ColourBarJson>,
    /// The axes, for an orthographic view.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "AxesJson")]
    pub axes: Option<AxesJson>,
    /// How to read the picture.
    pub notes: Vec<String>,
    /// Where the plot sits in the picture.
    pub plot: PlotRect,
}

/// One legend entry.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LegendJson {
    /// What the colour or mark means.
    pub label: String,
    /// Its colour, `#rrggbb` (or `#rrggbbaa` when not opaque).
    #[schemars(pattern(r"^#[0-9a-f]{6}([0-9a-f]{2})?$"))]
    pub colour: String,
    /// Its shape.
    pub mark: Mark,
}

/// A colour bar.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ColourBarJson {
    /// The quantity.
    pub label: String,
    /// Its unit.
    pub unit: String,
    /// Linear or log.
    pub scale: Scale,
    /// The colour map.
    pub palette: Palette,
    /// The value at the bottom.
    pub min: Rounded,
    /// The value at the top.
    pub max: Rounded,
    /// The labelled values.
    pub ticks: Vec<Rounded>,
}

/// The axes of an orthographic view.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AxesJson {
    /// To the right.
    pub horizontal: AxisJson,
    /// Upwards.
    pub vertical: AxisJson,
    /// The unit of both.
    pub unit: String,
    /// Length of the scale bar in scene units.
    pub scale_bar: Rounded,
}

/// One axis.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AxisJson {
    /// "x", "y" or "z".
    pub name: String,
    /// Coordinate at the left or bottom edge.
    pub min: Rounded,
    /// Coordinate at the right or top edge.
    pub max: Rounded,
    /// The labelled coordinates.
    pub ticks: Vec<Rounded>,
}

/// Where the plot sits in the picture, in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlotRect {
    /// From the picture's left edge.
    pub left: u32,
    /// From the picture's top edge.
    pub top: u32,
    /// The plot's width.
    pub width: u32,
    /// The plot's height.
    pub height: u32,
}

fn rounded(v: &[f64]) -> Vec<Rounded> {
    v.iter().map(|&x| Rounded(x)).collect()
}

impl FigureDescription {
    /// As JSON, for a picture of `width` × `height` pixels whose plot is at `plot`
    /// (left, top, width, height).
    pub fn to_model(&self, width: u32, height: u32, plot: [u32; 4]) -> FigureJson {
        let [left, top, w, h] = plot;
        FigureJson {
            file: self.file.clone(),
            width,
            height,
            title: self.title.clone(),
            subtitle: self.subtitle.clone(),
            stage: self.stage.clone(),
            map: self.map.clone(),
            legend: self.legend.iter().map(LegendEntry::to_model).collect(),
            colour_bar: self.colour_bar.as_ref().map(ColourBar::to_model),
            axes: self.axes.as_ref().map(Axes::to_model),
            notes: self.notes.clone(),
            plot: PlotRect {
                left,
                top,
                width: w,
                height: h,
            },
        }
    }
}

impl LegendEntry {
    fn to_model(&self) -> LegendJson {
        LegendJson {
            label: self.label.clone(),
            colour: self.colour.hex(),
            mark: self.mark,
        }
    }
}

impl ColourBar {
    fn to_model(&self) -> ColourBarJson {
        ColourBarJson {
            label: self.label.clone(),
            unit: self.unit.clone(),
            scale: self.scale,
            palette: self.palette,
            min: Rounded(self.min),
            max: Rounded(self.max),
            ticks: rounded(&self.ticks),
        }
    }
}

impl Axes {
    fn to_model(&self) -> AxesJson {
        AxesJson {
            horizontal: self.horizontal.to_model(),
            vertical: self.vertical.to_model(),
            unit: self.unit.clone(),
            scale_bar: Rounded(self.scale_bar),
        }
    }
}

impl Axis {
    fn to_model(&self) -> AxisJson {
        AxisJson {
            name: self.name.clone(),
            min: Rounded(self.min),
            max: Rounded(self.max),
            ticks: rounded(&self.ticks),
        }
    }
}

/// A schema of the names `names`, described by `what`.
fn names_schema(what: &str, names: &[&str]) -> Schema {
    json_schema!({ "description": what, "type": "string", "enum": names })
}

impl Serialize for Mark {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl JsonSchema for Mark {
    fn schema_name() -> Cow<'static, str> {
        "Mark".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        // A new kind of swatch must be listed here: this match stops compiling without it.
        match Mark::Line {
            Mark::Marker(_) | Mark::Line | Mark::Area => {}
        }
        let mut names: Vec<&str> = MarkKind::ALL.iter().map(|k| k.name()).collect();
        names.extend([Mark::Line.name(), Mark::Area.name()]);
        names_schema("How a legend entry's swatch is drawn", &names)
    }
}

impl Serialize for Scale {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl JsonSchema for Scale {
    fn schema_name() -> Cow<'static, str> {
        "Scale".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        // A new scale must be listed here: this match stops compiling without it.
        match Scale::Linear {
            Scale::Linear | Scale::Log => {}
        }
        let names = [Scale::Linear, Scale::Log].map(Scale::name);
        names_schema("How values map to positions along the bar", &names)
    }
}

impl Serialize for Palette {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl JsonSchema for Palette {
    fn schema_name() -> Cow<'static, str> {
        "Palette".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        // A new palette must be listed here: this match stops compiling without it.
        match Palette::Viridis {
            Palette::Viridis | Palette::Cividis | Palette::Coolwarm => {}
        }
        let names = [Palette::Viridis, Palette::Cividis, Palette::Coolwarm].map(Palette::name);
        names_schema("The colour map", &names)
    }
}

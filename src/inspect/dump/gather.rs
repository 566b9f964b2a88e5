//! gather.json and the heatmaps of both maps: each pixel's gather radius, photon count,
//! radiance estimate and the bound that stopped its search.

use super::kdtree::prefix;
use super::photons::thousands;
use super::{Run, View};
use crate::error::Result;
use crate::inspect::figure::ticks::label;
use crate::inspect::figure::{
    okabe_ito, Canvas, Color, ColourBar, Figure, FigureDescription, Mark, Palette, GREY, SCENE_UNIT,
};
use crate::inspect::json::{num, obj, rgb, vec3, write_doc, Doc};
use crate::inspect::pixel_gather::GatherSummary;
use crate::material::Rgb;
use crate::photon::{Bound, MapKind};
use serde_json::Value;

fn pick(run: &Run, map: MapKind) -> Vec<Option<GatherSummary>> {
    run.pixels
        .iter()
        .map(|p| {
            p.as_ref().and_then(|g| match map {
                MapKind::Global => g.global,
                MapKind::Caustic => g.caustic,
            })
        })
        .collect()
}

fn stats(v: impl Iterator<Item = f64> + Clone) -> Value {
    let n = v.clone().count();
    if n == 0 {
        return obj([("min", num(0.0)), ("max", num(0.0)), ("mean", num(0.0))]);
    }
    let (lo, hi) = v
        .clone()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    obj([
        ("min", num(lo)),
        ("max", num(hi)),
        ("mean", num(v.sum::<f64>() / n as f64)),
    ])
}

/// The columns of one map, each streamed from the per-pixel records.
fn map_columns<'a>(run: &'a Run<'a>, map: MapKind) -> Doc<'a> {
    let g = move || {
        run.pixels.iter().map(move |p| {
            p.as_ref().and_then(|g| match map {
                MapKind::Global => g.global,
                MapKind::Caustic => g.caustic,
            })
        })
    };
    let searched = || g().flatten();
    let n = searched().count();
    let by_n = searched().filter(|s| s.bound == Bound::Count).count();
    let summary = obj([
        ("searched", Value::from(n)),
        ("r", stats(searched().map(|s| s.r as f64))),
        ("found", stats(searched().map(|s| s.found as f64))),
        ("bound_n", Value::from(by_n)),
        ("bound_radius", Value::from(n - by_n)),
        (
            "estimate_mean",
            rgb(if n == 0 {
                Rgb::ZERO
            } else {
                searched().map(|s| s.estimate).sum::<Rgb>() / n as f32
            }),
        ),
    ]);
    Doc::object([
        ("summary", summary.into()),
        (
            "r",
            Doc::scalars(g().map(|s| s.map_or(Value::from(0), |s| num(s.r as f64)))),
        ),
        (
            "found",
            Doc::scalars(g().map(|s| Value::from(s.map_or(0, |s| s.found)))),
        ),
        (
            "bound",
            Doc::scalars(g().map(|s| Value::from(s.map_or("none", |s| s.bound.name())))),
        ),
        (
            "estimate",
            Doc::records(g().map(|s| rgb(s.map_or(Rgb::ZERO, |s| s.estimate)))),
        ),
    ])
}

/// gather.json, streamed into `w` one pixel at a time.
pub fn json(run: &Run, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let (width, height) = (run.frame.width, run.frame.height);
    let hits = run.pixels.iter().filter(|p| p.is_some()).count();
    let d = Doc::object([
        ("schema_version", Value::from(super::SCHEMA_VERSION).into()),
        ("width", Value::from(width).into()),
        ("height", Value::from(height).into()),
        (
            "method",
            Value::from(run.settings.render.method.name()).into(),
        ),
        ("sample", Value::from(0).into()),
        (
            "pixel_order",
            Value::from("row-major from the top-left pixel; index = y * width + x").into(),
        ),
        (
            "summary",
            obj([
                ("pixels", Value::from(width as u64 * height as u64)),
                ("diffuse_hits", Value::from(hits)),
            ])
            .into(),
        ),
        (
            "hit",
            Doc::scalars(run.pixels.iter().map(|p| Value::from(p.is_some()))),
        ),
        (
            "position",
            Doc::records(
                run.pixels
                    .iter()
                    .map(|p| vec3(p.as_ref().map_or(glam::Vec3::ZERO, |g| g.p))),
            ),
        ),
        (
            "global_read_directly",
            Value::from(run.global_read_directly).into(),
        ),
        ("global", map_columns(run, MapKind::Global)),
        ("caustic", map_columns(run, MapKind::Caustic)),
    ]);
    write_doc(w, d)
}

/// A quantity of the gathers drawn as a heatmap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The gather radius r.
    Radius,
    /// The number of photons found.
    Count,
    /// The radiance estimate's luminance.
    Estimate,
}

impl Quantity {
    /// Every heatmap quantity.
    pub const ALL: [Quantity; 3] = [Quantity::Radius, Quantity::Count, Quantity::Estimate];

    /// File name stem.
    pub fn stem(self) -> &'static str {
        match self {
            Quantity::Radius => "radius",
            Quantity::Count => "count",
            Quantity::Estimate => "estimate",
        }
    }

    fn value(self, s: &GatherSummary) -> f64 {
        match self {
            Quantity::Radius => s.r as f64,
            Quantity::Count => s.found as f64,
            // Rec. 709 luminance of the RGB estimate.
            Quantity::Estimate => {
                let e = s.estimate;
                (0.2126 * e.x + 0.7152 * e.y + 0.0722 * e.z) as f64
            }
        }
    }
}

/// The gathers' settings for a map's subtitle: n, the maximum radius and the photon count.
fn gather_subtitle(run: &Run, map: MapKind) -> String {
    let p = &run.settings.photons;
    let (n, r, flag) = match map {
        MapKind::Global => (p.gather, p.max_radius, "--gather, --radius"),
        MapKind::Caustic => (
            p.caustic_gather,
            p.caustic_max_radius,
            "--caustic-gather, --caustic-radius",
        ),
    };
    let st = run.stage(map);
    let direct = if map == MapKind::Global && run.global_read_directly {
        " · read directly, as with --final-gather 0 (the image final-gathers instead)"
    } else {
        ""
    };
    format!(
        "{} · {} map: {} photons · n = {n}, maximum radius {} ({flag}){direct}",
        run.scene_name(),
        map.name(),
        thousands(st.stored as u64),
        label(r as f64)
    )
}

/// Paints one colour per render pixel onto `c` (each pixel a `scale` × `scale` block).
fn paint(c: &mut Canvas, what: &str, width: usize, scale: i32, colours: &[Color]) {
    let (w, h) = (c.width() as i32, c.height() as i32);
    c.raster(what, (0, 0, w, h), |c| {
        for (i, &col) in colours.iter().enumerate() {
            let (x, y) = ((i % width) as i32 * scale, (i / width) as i32 * scale);
            c.rect(x, y, scale, scale, col);
        }
    });
}

/// radius.png, count.png, estimate.png (caustic-… for the caustic map): one gather
/// quantity per pixel of the camera view, with a colour bar (log when it spans more
/// than two decades).
pub fn heatmap_figure(run: &Run, view: &View, map: MapKind, q: Quantity) -> Result<Figure> {
    let g = pick(run, map);
    let vals: Vec<Option<f64>> = g.iter().map(|s| s.as_ref().map(|s| q.value(s))).collect();
    let finite = || vals.iter().flatten().copied().filter(|v| v.is_finite());
    let hi = finite().fold(f64::NEG_INFINITY, f64::max);
    let lo = finite().fold(f64::INFINITY, f64::min);
    let lo_pos = finite().filter(|&v| v > 0.0).fold(f64::INFINITY, f64::min);
    let (lo, hi) = if hi.is_finite() { (lo, hi) } else { (0.0, 0.0) };
    // A log bar starts at the smallest positive value; zeros take its bottom colour.
    let zeros = lo <= 0.0 && lo_pos.is_finite() && hi / lo_pos > 100.0;
    let bar_lo = if zeros { lo_pos } else { lo };
    let (label, unit, palette) = match q {
        Quantity::Radius => ("gather radius r", SCENE_UNIT, Palette::Viridis),
        Quantity::Count => ("photons found", "photons", Palette::Viridis),
        Quantity::Estimate => (
            "radiance estimate L (luminance)",
            "W/(unit² sr)",
            Palette::Cividis,
        ),
    };
    let bar = ColourBar::new(label, unit, palette, bar_lo, hi);
    let colours: Vec<Color> = vals
        .iter()
        .map(|v| v.map_or(GREY, |v| bar.colour(v)))
        .collect();
    let mut c = view.blank()?;
    paint(
        &mut c,
        &format!("{} per pixel", q.stem()),
        run.frame.width as usize,
        view.scale() as i32,
        &colours,
    );
    let title = match q {
        Quantity::Radius => format!("Gather radius r at each pixel, {} map", map.name()),
        Quantity::Count => format!("Photons found by each pixel's gather, {} map", map.name()),
        Quantity::Estimate => format!("The {} map's radiance estimate at each pixel", map.name()),
    };
    let mut d = FigureDescription::new(
        &format!("{}{}.png", prefix(map), q.stem()),
        "gather",
        title,
        gather_subtitle(run, map),
    )
    .map(map.name())
    .entry(
        format!("no {}-map gather at this pixel", map.name()),
        GREY,
        Mark::Area,
    );
    d.colour_bar = Some(bar);
    if zeros {
        d = d.note("Pixels whose value is 0 take the bar's bottom colour (a log scale has no 0).");
    }
    if q == Quantity::Estimate {
        d = d.note("The estimate Σ f_r Φ / (π r²) at the eye ray's main diffuse hit, before direct light and other terms.");
    }
    Figure::new(d, &c)
}

/// bound.png (caustic-bound.png): which limit stopped each pixel's search of the map.
pub fn bound_figure(run: &Run, view: &View, map: MapKind) -> Result<Figure> {
    let g = pick(run, map);
    let n_col = okabe_ito::BLUE;
    let r_col = okabe_ito::ORANGE;
    let colours: Vec<Color> = g
        .iter()
        .map(|v| match v {
            Some(v) if v.bound == Bound::Count => n_col,
            Some(_) => r_col,
            None => GREY,
        })
        .collect();
    let mut c = view.blank()?;
    paint(
        &mut c,
        "bound per pixel",
        run.frame.width as usize,
        view.scale() as i32,
        &colours,
    );
    let searched = g.iter().flatten().count();
    let by_n = g
        .iter()
        .flatten()
        .filter(|s| s.bound == Bound::Count)
        .count();
    let share = |k: usize| {
        if searched == 0 {
            "0 %".to_string()
        } else {
            format!("{:.0} %", 100.0 * k as f64 / searched as f64)
        }
    };
    let p = &run.settings.photons;
    let (n, r) = match map {
        MapKind::Global => (p.gather, p.max_radius),
        MapKind::Caustic => (p.caustic_gather, p.caustic_max_radius),
    };
    let d = FigureDescription::new(
        &format!("{}bound.png", prefix(map)),
        "gather",
        format!("What stopped each pixel's search of the {} map", map.name()),
        gather_subtitle(run, map),
    )
    .map(map.name())
    .entry(format!("found n = {n} photons · {}", share(by_n)), n_col, Mark::Area)
    .entry(
        format!("reached the maximum radius {} · {}", label(r as f64), share(searched - by_n)),
        r_col,
        Mark::Area,
    )
    .entry(format!("no {}-map gather", map.name()), GREY, Mark::Area)
    .note("Where the maximum radius stops the search, fewer than n photons were found: the estimate is noisier there.");
    Figure::new(d, &c)
}

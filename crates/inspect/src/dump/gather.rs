//! gather.json and the heatmaps of both maps: each pixel's gather radius, photon count,
//! radiance estimate and the bound that stopped its search.

use super::kdtree::prefix;
use super::model::{gathers_of, GatherFile};
use super::photons::thousands;
use super::{Run, View};
use crate::json::write_model;
use crate::ortho::SCENE_UNIT;
use crate::OrInput;
use photonscope_core::error::Result;
use photonscope_core::photon::{Bound, MapKind};
use photonscope_core::render::pixel_gather::GatherSummary;
use photonscope_figure::ticks::label;
use photonscope_figure::{
    okabe_ito, Canvas, Color, ColourBar, Figure, FigureDescription, Mark, Palette, GREY,
};

/// Each pixel's gather of `map`, read from the run's records as the picture needs them
/// (never copied into a list of its own: a picture holds its canvases, not the data).
pub(crate) fn pick<'a>(
    run: &'a Run<'_>,
    map: MapKind,
) -> impl Iterator<Item = Option<GatherSummary>> + Clone + 'a {
    gathers_of(&run.pixels, map)
}

/// gather.json, streamed into `w` one pixel at a time.
pub fn json(run: &Run, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let file = GatherFile::of(
        &run.pixels,
        (run.frame.width, run.frame.height),
        run.settings.render.method.name(),
        run.global_read_directly,
    );
    write_model(w, &file)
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

    pub(crate) fn value(self, s: &GatherSummary) -> f64 {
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
pub(crate) fn gather_subtitle(run: &Run, map: MapKind) -> String {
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
pub(crate) fn paint(
    c: &mut Canvas,
    what: &str,
    width: usize,
    scale: i32,
    colours: impl Iterator<Item = Color>,
) {
    let (w, h) = (c.width() as i32, c.height() as i32);
    c.raster(what, (0, 0, w, h), |c| {
        for (i, col) in colours.enumerate() {
            let (x, y) = ((i % width) as i32 * scale, (i / width) as i32 * scale);
            c.rect(x, y, scale, scale, col);
        }
    });
}

/// radius.png, count.png, estimate.png (caustic-… for the caustic map): one gather
/// quantity per pixel of the camera view, with a colour bar (log when it spans more
/// than two decades).
pub fn heatmap_figure(run: &Run, view: &View, map: MapKind, q: Quantity) -> Result<Figure> {
    heatmap_in(run, view, map, q, None)
}

/// A heatmap's range: its values' lowest, highest and lowest positive (infinite when
/// there is none).
pub(crate) fn heatmap_range(run: &Run, map: MapKind, q: Quantity) -> (f64, f64, f64) {
    let finite = || {
        pick(run, map)
            .flatten()
            .map(|s| q.value(&s))
            .filter(|v| v.is_finite())
    };
    (
        finite().fold(f64::INFINITY, f64::min),
        finite().fold(f64::NEG_INFINITY, f64::max),
        finite().filter(|&v| v > 0.0).fold(f64::INFINITY, f64::min),
    )
}

/// A heatmap drawn for a comparison: its file name, the words added to its title, and
/// the range shared with the map it is compared with.
pub(crate) struct Shared {
    /// The file's name.
    pub file: String,
    /// Added to the title: "photonscope's map" or "map.csv's map".
    pub whose: String,
    /// (lowest, highest, lowest positive) of both maps' values together.
    pub range: (f64, f64, f64),
}

/// [`heatmap_figure`], on its own range or on one `shared` with another map's.
pub(crate) fn heatmap_in(
    run: &Run,
    view: &View,
    map: MapKind,
    q: Quantity,
    shared: Option<&Shared>,
) -> Result<Figure> {
    let vals = || pick(run, map).map(|s| s.as_ref().map(|s| q.value(s)));
    let (lo, hi, lo_pos) = match shared {
        Some(s) => s.range,
        None => heatmap_range(run, map, q),
    };
    let (lo, hi) = if hi.is_finite() { (lo, hi) } else { (0.0, 0.0) };
    // A log bar starts at the smallest positive value; zeros take its bottom colour.
    let zeros =
        lo <= 0.0 && lo_pos.is_finite() && hi / lo_pos > photonscope_figure::ticks::LOG_SPAN;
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
    let colours = vals().map(|v| v.map_or(GREY, |v| bar.colour(v)));
    let mut c = view.blank()?;
    paint(
        &mut c,
        &format!("{} per pixel", q.stem()),
        run.frame.width as usize,
        view.scale() as i32,
        colours,
    );
    // A map whose pixels mostly share their highest value is one flat colour (a count
    // map wherever n photons were found, a radius map wherever the search reached the
    // maximum radius): the scene's edges show the room.
    let gathered = vals().flatten().count();
    let at_top = vals().flatten().filter(|&v| v == hi).count();
    let mostly_top = gathered > 0 && 2 * at_top > gathered;
    let outlined = q == Quantity::Count || mostly_top;
    if outlined {
        let e = super::outline::edges(run);
        super::outline::draw(&mut c, &e, run.frame.width as usize, view.scale() as i32);
    }
    let title = match q {
        Quantity::Radius => format!("Gather radius r at each pixel, {} map", map.name()),
        Quantity::Count => format!("Photons found by each pixel's gather, {} map", map.name()),
        Quantity::Estimate => format!("The {} map's radiance estimate at each pixel", map.name()),
    };
    let (file, title) = match shared {
        Some(s) => (s.file.clone(), format!("{title} · {}", s.whose)),
        None => (format!("{}{}.png", prefix(map), q.stem()), title),
    };
    let mut d = FigureDescription::new(&file, "gather", title, gather_subtitle(run, map))
        .map(map.name())
        .entry(
            format!("no {}-map gather at this pixel", map.name()),
            GREY,
            Mark::Area,
        );
    if outlined {
        d = d.entry(super::outline::EDGE_LABEL, super::outline::EDGE, Mark::Line);
    }
    d.colour_bar = Some(bar);
    if zeros {
        d = d.note("Pixels whose value is 0 take the bar's bottom colour (a log scale has no 0).");
    }
    if mostly_top && q == Quantity::Radius {
        let p = &run.settings.photons;
        let n = match map {
            MapKind::Global => p.gather,
            MapKind::Caustic => p.caustic_gather,
        };
        d = d.note(format!(
            "At {:.0} % of the pixels the search reached the maximum radius {} (the bar's top colour): fewer than n = {n} photons lie that near, so the map holds little light there.",
            100.0 * at_top as f64 / gathered as f64,
            photonscope_figure::ticks::label(hi)
        ));
    }
    if q == Quantity::Estimate {
        d = d.note("The estimate Σ f_r Φ / (π r²) at the eye ray's main diffuse hit, before direct light and other terms.");
    }
    Figure::new(d, &c).or_input()
}

/// bound.png (caustic-bound.png): which limit stopped each pixel's search of the map.
pub fn bound_figure(run: &Run, view: &View, map: MapKind) -> Result<Figure> {
    let g = pick(run, map);
    let n_col = okabe_ito::BLUE;
    let r_col = okabe_ito::ORANGE;
    let colours = g.clone().map(|v| match v {
        Some(v) if v.bound == Bound::Count => n_col,
        Some(_) => r_col,
        None => GREY,
    });
    let mut c = view.blank()?;
    paint(
        &mut c,
        "bound per pixel",
        run.frame.width as usize,
        view.scale() as i32,
        colours,
    );
    let e = super::outline::edges(run);
    super::outline::draw(&mut c, &e, run.frame.width as usize, view.scale() as i32);
    let searched = g.clone().flatten().count();
    let by_n = g.flatten().filter(|s| s.bound == Bound::Count).count();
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
    .entry(super::outline::EDGE_LABEL, super::outline::EDGE, Mark::Line)
    .note("Where the maximum radius stops the search, fewer than n photons were found: the estimate is noisier there.");
    Figure::new(d, &c).or_input()
}

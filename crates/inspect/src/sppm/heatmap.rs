//! SPPM's per-pixel maps as heatmaps: R, N and τ of one snapshot, on a colour scale
//! shared by every snapshot of a dump (and by the server's SPPM layers).

use crate::ortho::SCENE_UNIT;
use crate::text::sig;
use crate::OrInput;
use photonscope_core::error::{Error, Result};
use photonscope_core::render::sppm::Snapshot;
use photonscope_core::settings::Settings;
use photonscope_figure::{
    Canvas, ColourBar, Figure, FigureDescription, Mark, Palette, BLACK, GREY,
};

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

impl SnapshotMap {
    /// The three maps, in the order the page lists them.
    pub const ALL: [SnapshotMap; 3] = [SnapshotMap::Radius, SnapshotMap::Count, SnapshotMap::Flux];

    /// The name of the server's layer of this map (`sppm-radius.png`, …).
    pub fn layer(self) -> &'static str {
        match self {
            SnapshotMap::Radius => "sppm-radius.png",
            SnapshotMap::Count => "sppm-n.png",
            SnapshotMap::Flux => "sppm-tau.png",
        }
    }

    /// The map whose layer is named `name`.
    pub fn of_layer(name: &str) -> Option<SnapshotMap> {
        Self::ALL.into_iter().find(|m| m.layer() == name)
    }
}

/// The values of one map of a snapshot, per pixel (`None`: no photon gathered yet):
/// the numbers a heatmap's colours stand for.
pub fn map_values(s: &Snapshot, map: SnapshotMap) -> Vec<Option<f64>> {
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
    params: (&Settings, f32),
) -> Result<Figure> {
    let scale = (512 / width.max(1)).clamp(1, 16);
    let spans = "one scale for every iteration of this dump";
    heatmap_scaled(
        s,
        (width, height),
        map,
        (range, spans),
        scene,
        params,
        scale,
    )
}

/// [`heatmap`] with each render pixel drawn as `scale` × `scale` picture pixels (the
/// server's layers use its camera view's scale, so that they lie over the render), and
/// the colour bar's label saying what `range` spans.
pub fn heatmap_scaled(
    s: &Snapshot,
    (width, height): (u32, u32),
    map: SnapshotMap,
    (range, spans): ((f64, f64), &str),
    scene: &str,
    (settings, initial_radius): (&Settings, f32),
    scale: u32,
) -> Result<Figure> {
    let scale = scale.max(1) as i32;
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
    let label = format!("{label}, {spans}");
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
    Figure::new(d, &c).or_input()
}

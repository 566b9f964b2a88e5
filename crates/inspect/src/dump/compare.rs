//! `dump --photon-map FILE --compare`: photonscope's own map beside another program's,
//! stage by stage. The model ([`CompareModel`]) holds each surface's stored power in
//! both maps with the noise bound of the difference, and the sentence naming the
//! surfaces where they disagree most; the figures draw both maps' gathers on one shared
//! scale, their difference, and the difference of stored power per surface cell.

use super::gather::{gather_subtitle, heatmap_in, heatmap_range, paint, pick, Quantity, Shared};
use super::kdtree::prefix;
use super::{photons_figure, DumpOptions, Run, View};
use crate::text::Names;
use crate::values::Num;
use crate::OrInput;
use photonscope_core::error::Result;
use photonscope_core::photon::file::surface_under;
use photonscope_core::photon::{MapKind, TracedPhoton};
use photonscope_figure::{ColourBar, Figure, FigureDescription, Mark, Palette, GREY};
use rayon::prelude::*;
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::BTreeMap;

/// Cells per axis of the grid over the scene that the per-cell power is summed in.
pub const GRID: usize = 8;

/// A difference is named as a disagreement beyond this many noise bounds.
pub const Z_NAMED: f64 = 3.0;

/// The comparison of photonscope's maps with another program's (manifest.json's
/// `compare`).
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CompareModel {
    /// The surfaces where the two maps disagree most, in a sentence (or that they agree
    /// within the noise).
    pub description: String,
    /// Each map compared.
    pub maps: Vec<MapCompare>,
}

/// One map of both programs compared surface by surface.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MapCompare {
    /// `global` or `caustic`.
    pub map: MapKind,
    /// Photons in photonscope's map.
    pub own_stored: usize,
    /// Photons in the other map.
    pub other_stored: usize,
    /// Each surface (an object of the scene, or `none` for photons on no surface),
    /// largest |z| first.
    pub surfaces: Vec<SurfaceCompare>,
}

/// One surface's stored power in both maps.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceCompare {
    /// The object's index; absent for the photons on no surface of the scene.
    pub object: Option<u32>,
    /// The object as the debugger names it.
    pub name: String,
    /// photonscope's photons on it.
    pub own_photons: u64,
    /// The other map's photons on it.
    pub other_photons: u64,
    /// photonscope's stored power on it, W (the mean of r, g, b).
    pub own_power: Num,
    /// The other map's stored power on it, W.
    pub other_power: Num,
    /// other − own, W.
    pub difference: Num,
    /// The difference in percent of photonscope's power (absent where it has none).
    pub relative: Option<Num>,
    /// The noise bound σ of the difference, W: photonscope's per-path variance of the
    /// surface's power, taken for both maps (σ √2).
    pub noise: Num,
    /// difference / noise (absent where the noise is 0).
    pub z: Option<Num>,
}

/// Per surface: photons, power and the per-path sum of squares.
#[derive(Clone, Copy, Default)]
struct Books {
    photons: u64,
    power: f64,
    squares: f64,
}

/// The object under each photon (a short ray back along −ω_i), in parallel.
fn objects(run: &Run, photons: &[TracedPhoton]) -> Vec<Option<u32>> {
    photons
        .par_iter()
        .map(|p| surface_under(run.scene, p.p, p.wi).map(|u| u.0))
        .collect()
}

fn mean(p: &TracedPhoton) -> f64 {
    p.power.as_dvec3().element_sum() / 3.0
}

/// Each surface's books over `photons`; photons of one path (one `id`) are summed
/// before they are squared, so the square is the path's.
fn books(photons: &[TracedPhoton], objects: &[Option<u32>]) -> BTreeMap<Option<u32>, Books> {
    let mut paths: BTreeMap<(Option<u32>, u32), f64> = BTreeMap::new();
    let mut out: BTreeMap<Option<u32>, Books> = BTreeMap::new();
    for (p, o) in photons.iter().zip(objects) {
        let b = out.entry(*o).or_default();
        b.photons += 1;
        b.power += mean(p);
        *paths.entry((*o, p.id)).or_default() += mean(p);
    }
    for ((o, _), s) in paths {
        out.entry(o).or_default().squares += s * s;
    }
    out
}

/// The comparison of `map` between `own` (photonscope's run) and `other`.
fn map_compare(own: &Run, other: &Run, map: MapKind, names: &Names) -> MapCompare {
    let (a, b) = (own.stage(map), other.stage(map));
    let oa = objects(own, &a.pass.photons);
    let ob = objects(other, &b.pass.photons);
    let ba = books(&a.pass.photons, &oa);
    let bb = books(&b.pass.photons, &ob);
    let n = a.pass.emitted.max(1) as f64;
    let mut keys: Vec<Option<u32>> = ba.keys().chain(bb.keys()).copied().collect();
    keys.sort();
    keys.dedup();
    let mut surfaces: Vec<SurfaceCompare> = keys
        .into_iter()
        .map(|o| {
            let x = ba.get(&o).copied().unwrap_or_default();
            let y = bb.get(&o).copied().unwrap_or_default();
            let var = (x.squares - x.power * x.power / n).max(0.0);
            let noise = (2.0 * var).sqrt();
            let d = y.power - x.power;
            SurfaceCompare {
                object: o,
                name: o.map_or_else(|| "no surface".to_string(), |o| names.object(o)),
                own_photons: x.photons,
                other_photons: y.photons,
                own_power: Num::new(x.power),
                other_power: Num::new(y.power),
                difference: Num::new(d),
                relative: (x.power > 0.0).then(|| Num::new(100.0 * d / x.power)),
                noise: Num::new(noise),
                z: (noise > 0.0).then(|| Num::new(d / noise)),
            }
        })
        .collect();
    let key = |s: &SurfaceCompare| {
        s.z.map_or(
            if s.difference.get() != 0.0 {
                f64::INFINITY
            } else {
                0.0
            },
            |z| z.get().abs(),
        )
    };
    // Largest |z| first; ties by object, so the order is the same on every run.
    surfaces.sort_by(|p, q| key(q).total_cmp(&key(p)).then(p.object.cmp(&q.object)));
    MapCompare {
        map,
        own_stored: a.stored,
        other_stored: b.stored,
        surfaces,
    }
}

/// The maps compared: the global map, and the caustic map when either holds photons.
fn compared_maps(own: &Run, other: &Run) -> Vec<MapKind> {
    let mut v = vec![MapKind::Global];
    if own.maps.caustic.stored > 0 || other.maps.caustic.stored > 0 {
        v.push(MapKind::Caustic);
    }
    v
}

/// The model of the comparison of `other`'s maps with `own`'s.
pub fn model(own: &Run, other: &Run) -> CompareModel {
    let names = Names::for_run(own.scene, &own.maps, own.settings);
    let maps: Vec<MapCompare> = compared_maps(own, other)
        .into_iter()
        .map(|m| map_compare(own, other, m, &names))
        .collect();
    let whose = other
        .origin
        .as_ref()
        .map_or_else(|| "the other map".to_string(), |o| o.name.clone());
    let mut named = Vec::new();
    for m in &maps {
        for s in m.surfaces.iter().take(3) {
            let z = s.z.map_or(f64::INFINITY, |z| z.get());
            if z.abs() < Z_NAMED {
                continue;
            }
            let rel = s
                .relative
                .map_or(String::new(), |r| format!("{:+.0} %, ", r.get()));
            let z = s.z.map_or("no noise in photonscope's".to_string(), |z| {
                format!("z = {:+.1}", z.get())
            });
            named.push(format!(
                "{} map, {}: {} W in {whose} against photonscope's {} W ({rel}{z})",
                m.map, s.name, s.other_power, s.own_power
            ));
        }
    }
    let description = if named.is_empty() {
        let worst = maps
            .iter()
            .flat_map(|m| m.surfaces.first().map(|s| (m, s)))
            .next();
        match worst {
            Some((m, s)) => format!(
                "{whose} and photonscope's maps agree within {Z_NAMED} noise bounds on every surface; the largest difference is on the {} map's {} ({})",
                m.map,
                s.name,
                s.z.map_or("no noise".to_string(), |z| format!("z = {:+.1}", z.get()))
            ),
            None => format!("neither {whose} nor photonscope's maps hold a photon"),
        }
    } else {
        format!(
            "the surfaces where {whose} and photonscope's maps disagree most (beyond {Z_NAMED} noise bounds): {}",
            named.join("; ")
        )
    };
    CompareModel { description, maps }
}

/// The compared figures' file names for `map`, quantity `stem`, and `side`.
fn file(map: MapKind, stem: &str, side: &str) -> String {
    format!("compare-{}{stem}-{side}.png", prefix(map))
}

/// The figures of the comparison, in the manifest's order: per map drawn, photonscope's
/// photons and kd-tree over the view (own-photons.png, own-kdtree.png beside the other
/// map's photons.png and kdtree.png), each gather quantity of both maps on one shared
/// scale with the difference, and the stored power per surface cell.
pub fn figures(
    own: &Run,
    own_view: &View,
    other: &Run,
    other_view: &View,
    opts: &DumpOptions,
) -> Result<Vec<Figure>> {
    let mut out = Vec::new();
    if opts.stages.photons {
        let mut f = photons_figure(own, own_view, opts)?;
        f.description.file = "own-photons.png".into();
        out.push(f);
    }
    let maps: Vec<MapKind> = compared_maps(own, other)
        .into_iter()
        .filter(|&m| opts.maps.has(m))
        .collect();
    if opts.stages.kdtree {
        for &m in &maps {
            let mut f = super::kdtree_perspective_figure(own, own_view, opts, m)?;
            f.description.file = format!("own-{}kdtree.png", prefix(m));
            out.push(f);
        }
    }
    if opts.stages.gather {
        let whose = other.origin.as_ref().map_or_else(
            || "the other map".to_string(),
            |o| format!("{}'s map", o.name),
        );
        for &m in &maps {
            for q in Quantity::ALL {
                let (a, b) = (heatmap_range(own, m, q), heatmap_range(other, m, q));
                // A log bar's low end at the decade below the smallest positive value,
                // so that its end label does not crowd the tick next to it.
                let lo_pos = a.2.min(b.2);
                let lo_pos = if lo_pos.is_finite() && lo_pos > 0.0 {
                    10f64.powf(lo_pos.log10().floor())
                } else {
                    lo_pos
                };
                let (lo, hi) = (a.0.min(b.0), a.1.max(b.1));
                let lo = if lo > 0.0 && hi / lo > 100.0 {
                    10f64.powf(lo.log10().floor())
                } else {
                    lo
                };
                let range = (lo, hi, lo_pos);
                let own_fig = Shared {
                    file: file(m, q.stem(), "own"),
                    whose: "photonscope's map, on the scale shared with the other map".into(),
                    range,
                };
                let other_fig = Shared {
                    file: file(m, q.stem(), "other"),
                    whose: format!("{whose}, on the scale shared with photonscope's"),
                    range,
                };
                out.push(heatmap_in(own, own_view, m, q, Some(&own_fig))?);
                out.push(heatmap_in(other, other_view, m, q, Some(&other_fig))?);
                out.push(difference_figure(own, other, other_view, m, q, &whose)?);
            }
        }
        for &m in &maps {
            out.push(cells_figure(own, other, other_view, m, &whose)?);
        }
    }
    Ok(out)
}

/// compare-radius-difference.png (and count, estimate): the other map's gather minus
/// photonscope's at each pixel, on a diverging scale symmetric about 0.
fn difference_figure(
    own: &Run,
    other: &Run,
    view: &View,
    map: MapKind,
    q: Quantity,
    whose: &str,
) -> Result<Figure> {
    let diffs: Vec<Option<f64>> = pick(own, map)
        .zip(pick(other, map))
        .map(|(a, b)| match (a, b) {
            (Some(a), Some(b)) => Some(q.value(&b) - q.value(&a)).filter(|d| d.is_finite()),
            _ => None,
        })
        .collect();
    let m = diffs.iter().flatten().fold(0.0f64, |m, d| m.max(d.abs()));
    let (label, unit) = match q {
        Quantity::Radius => ("difference of r", crate::ortho::SCENE_UNIT),
        Quantity::Count => ("difference of photons found", "photons"),
        Quantity::Estimate => ("difference of L (luminance)", "W/(unit² sr)"),
    };
    let bar = ColourBar::new(label, unit, Palette::Coolwarm, -m, m);
    let mut c = view.blank()?;
    paint(
        &mut c,
        &format!("{} difference per pixel", q.stem()),
        other.frame.width as usize,
        view.scale() as i32,
        diffs.iter().map(|d| d.map_or(GREY, |d| bar.colour(d))),
    );
    let what = match q {
        Quantity::Radius => "gather radius r",
        Quantity::Count => "photons found",
        Quantity::Estimate => "radiance estimate",
    };
    let mut d = FigureDescription::new(
        &file(map, q.stem(), "difference"),
        "gather",
        format!(
            "{} at each pixel, {} map: {whose} minus photonscope's",
            capitalised(what),
            map.name()
        ),
        gather_subtitle(other, map),
    )
    .map(map.name())
    .entry(
        "no gather at this pixel in one of the maps",
        GREY,
        Mark::Area,
    )
    .note("Red where the other map's value is larger, blue where photonscope's is; both gathers are made at the same point, the pixel's main diffuse hit.");
    d.colour_bar = Some(bar);
    Figure::new(d, &c).or_input()
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or_else(String::new, |f| f.to_uppercase().chain(c).collect())
}

/// The cell of the grid over the scene's geometry that `p` lies in.
fn cell(run: &Run, p: glam::Vec3) -> usize {
    let b = run.scene.geometry.bounds();
    let e = b.extent().max(glam::Vec3::splat(1e-6));
    let t = ((p - b.min) / e * GRID as f32)
        .clamp(glam::Vec3::ZERO, glam::Vec3::splat(GRID as f32 - 1.0));
    (t.x as usize * GRID + t.y as usize) * GRID + t.z as usize
}

/// Stored power per (surface, cell).
fn cell_power(run: &Run, map: MapKind) -> BTreeMap<(Option<u32>, usize), f64> {
    let photons = &run.stage(map).pass.photons;
    let objs = objects(run, photons);
    let mut out = BTreeMap::new();
    for (p, o) in photons.iter().zip(objs) {
        *out.entry((o, cell(run, p.p))).or_insert(0.0) += mean(p);
    }
    out
}

/// compare-cells.png (compare-caustic-cells.png): at each pixel, the stored power of
/// the surface cell the pixel sees, the other map's against photonscope's, in percent.
fn cells_figure(own: &Run, other: &Run, view: &View, map: MapKind, whose: &str) -> Result<Figure> {
    let (a, b) = (cell_power(own, map), cell_power(other, map));
    let rel: Vec<Option<f64>> = own
        .pixels
        .par_iter()
        .map(|px| {
            let px = px.as_ref()?;
            let o = surface_under(own.scene, px.p, px.n).map(|u| u.0);
            let k = (o, cell(own, px.p));
            let x = a.get(&k).copied().unwrap_or(0.0);
            let y = b.get(&k).copied().unwrap_or(0.0);
            (x > 0.0).then(|| (100.0 * (y - x) / x).clamp(-100.0, 100.0))
        })
        .collect();
    let bar = ColourBar::new(
        "stored power of the cell: other − photonscope's",
        "% of photonscope's",
        Palette::Coolwarm,
        -100.0,
        100.0,
    );
    let mut c = view.blank()?;
    paint(
        &mut c,
        "cell power difference per pixel",
        other.frame.width as usize,
        view.scale() as i32,
        rel.iter().map(|d| d.map_or(GREY, |d| bar.colour(d))),
    );
    let mut d = FigureDescription::new(
        &format!("compare-{}cells.png", prefix(map)),
        "gather",
        format!(
            "Stored power per surface cell, {} map: {whose} against photonscope's",
            map.name()
        ),
        format!(
            "{} · surfaces cut into an {GRID}×{GRID}×{GRID} grid over the scene",
            other.scene_name()
        ),
    )
    .map(map.name())
    .entry(
        "no photonscope photon in the cell, or no diffuse hit",
        GREY,
        Mark::Area,
    )
    .note("Each pixel shows the cell of the surface it sees: red where the other map stores more power there, blue where it stores less; beyond ±100 % the colour stays at the end of the bar.");
    d.colour_bar = Some(bar);
    Figure::new(d, &c).or_input()
}

//! The pictures the page shows over the render. The stage overlays are `dump`'s own
//! pictures ([`view_figure`]'s plots); the marks of one pixel's gather, one photon's path and
//! one step of a kd-tree search are drawn here from the recorded events of `explain`,
//! `trace` and `query`, with the same canvas, camera view and orthographic views.

use super::session::Finished;
use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_core::photon::MapKind;
use photonscope_core::record::{Decision, Event};
use photonscope_figure::canvas::{Canvas, Color, WHITE};
use photonscope_inspect::answers::{search_in_order, QueryAt};
use photonscope_inspect::dump::{view_figure, DumpOptions, Stages};
use photonscope_inspect::explain::explain_pixel_keeping;
use photonscope_inspect::query::figure::step_figure;
use photonscope_inspect::query::SearchOrder;
use photonscope_inspect::trace::trace_one;
use photonscope_inspect::OrInput;
use std::sync::Arc;

/// The overlays a page may ask for, by the name of their dump file.
pub const VIEW_PICTURES: [&str; 14] = [
    "photons.png",
    "kdtree.png",
    "radius.png",
    "count.png",
    "estimate.png",
    "bound.png",
    "caustic-kdtree.png",
    "caustic-radius.png",
    "caustic-count.png",
    "caustic-estimate.png",
    "caustic-bound.png",
    "sppm-radius.png",
    "sppm-n.png",
    "sppm-tau.png",
];

/// Deepest kd-tree level the slider offers, as `dump --depth` allows.
pub const MAX_DEPTH: u32 = 16;

/// One drawn overlay: the plot's PNG and the figure's description (title, legend,
/// colour bar) that the page shows beside it.
pub struct Overlay {
    /// The plot alone, at the view's size.
    pub png: Vec<u8>,
    /// The figure's description as manifest.json carries it.
    pub description: String,
}

/// One of `dump`'s pictures of run `f`, drawn once and then kept while it is one of the
/// [`photonscope_core::estimate::OVERLAYS_KEPT`] drawn most recently.
pub fn view_overlay(f: &Finished, name: &str, depth: u32) -> Result<Arc<Overlay>> {
    let key = (
        name.to_string(),
        if name.ends_with("kdtree.png") {
            depth
        } else {
            0
        },
    );
    if let Some((_, o)) = f.overlays.lock().unwrap().iter().find(|(k, _)| *k == key) {
        return Ok(o.clone());
    }
    let opts = DumpOptions {
        stages: Stages::ALL,
        depth,
        ..DumpOptions::default()
    };
    let fig = view_figure(&f.run, &f.view, &opts, name)
        .ok_or_else(|| Error::input(format!("there is no overlay `{name}`")))??;
    let o = Arc::new(Overlay {
        png: fig.plot.to_png().or_input()?,
        description: photonscope_inspect::values::to_text(&fig.described()),
    });
    // Kept within the memory the run's estimate counts for them (the oldest goes).
    let mut kept = f.overlays.lock().unwrap();
    if !kept.iter().any(|(k, _)| *k == key) {
        kept.push((key, o.clone()));
    }
    if kept.len() > photonscope_core::estimate::OVERLAYS_KEPT as usize {
        kept.remove(0);
    }
    Ok(o)
}

/// The canvas for marks: the dimmed render for a picture that stands alone (with its
/// legend), plain black for the page, where [`marks_png`] makes the black transparent.
fn marks_canvas(f: &Finished, legend: bool) -> Result<Canvas> {
    if legend {
        return f.view.canvas();
    }
    let (w, h) = (f.run.frame.width, f.run.frame.height);
    let s = f.view.scale();
    Canvas::new(w * s, h * s, Color::rgb(0, 0, 0)).ok_or_else(|| {
        Error::input(format!(
            "marks of {}x{} pixels cannot be made",
            w * s,
            h * s
        ))
    })
}

/// The marks as PNG: for the page (`legend` false) with the black background made
/// transparent and every mark opaque, so that the page lays them over any layer with no
/// blending (a blend would change the marks' colours: orange over blue turned pink).
fn marks_png(c: &Canvas, legend: bool) -> Result<Vec<u8>> {
    if legend {
        return c.to_png().or_input();
    }
    let rgba: Vec<u8> = c
        .rgb8()
        .chunks_exact(3)
        .flat_map(|p| {
            let a = if p == [0, 0, 0] { 0 } else { 255 };
            [p[0], p[1], p[2], a]
        })
        .collect();
    super::png::encode(&rgba, c.width(), c.height(), true)
}

/// Colour of the global map's gathered photons.
const GLOBAL_MARK: Color = Color::rgb(255, 220, 60);
/// Colour of the caustic map's gathered photons.
const CAUSTIC_MARK: Color = Color::rgb(90, 200, 255);
/// Colour of the photons of Jensen's gather beside final gathering (not in the pixel).
const JENSEN_ASIDE_MARK: Color = Color::rgb(235, 120, 255);
/// The marks' colours by kind: global, caustic, Jensen's gather beside final gathering.
const MARK_KINDS: [Color; 3] = [GLOBAL_MARK, CAUSTIC_MARK, JENSEN_ASIDE_MARK];

fn circle(f: &Finished, p: Vec3, n: Vec3, r: f32) -> Option<Vec<(f32, f32)>> {
    // Two tangents of the surface at p: the gather disc lies in the surface's plane.
    let t = n.any_orthonormal_vector();
    let b = n.cross(t);
    (0..=64)
        .map(|i| {
            let a = i as f32 / 64.0 * std::f32::consts::TAU;
            let q = p + r * (a.cos() * t + a.sin() * b);
            f.view.project(q).map(|(x, y, _)| (x, y))
        })
        .collect()
}

/// A marks picture and its legend: the legend is drawn on the standalone picture and
/// served as JSON for the page's legend beside it (`/api/gather.json`,
/// `/api/path.json`), so its words and colours are the picture's.
pub struct Marks {
    /// The picture.
    pub png: Vec<u8>,
    /// What its colours mean.
    pub legend: MarksLegend,
}

/// The title and the colour of each kind of mark in a marks picture.
pub struct MarksLegend {
    /// What the picture shows.
    pub title: String,
    /// Each kind of mark: its words and its colour.
    pub entries: Vec<(String, Color)>,
}

impl MarksLegend {
    /// As the page reads it: `{title, legend: [{label, colour}]}`, the entries in the
    /// form of a figure description's legend.
    pub fn to_model(&self) -> super::api::LegendAnswer {
        super::api::LegendAnswer {
            title: self.title.clone(),
            legend: self
                .entries
                .iter()
                .map(|(label, c)| super::api::LegendLine {
                    label: label.clone(),
                    colour: c.hex(),
                })
                .collect(),
        }
    }

    /// Draws the legend at the bottom of `c`, its last line `above` pixels above the
    /// bottom edge: the title, then one entry a line.
    fn draw(&self, c: &mut Canvas, above: i32) {
        let bottom = c.height() as i32 - above;
        let lines = self.entries.len() as i32;
        c.label(&self.title, 6, bottom - 12 * lines, 1, WHITE);
        for (k, (label, col)) in self.entries.iter().enumerate() {
            c.label(label, 6, bottom - 12 * (lines - 1 - k as i32), 1, *col);
        }
    }
}

/// The gathers of pixel (`x`, `y`)'s first sample: each gather disc of radius r in its
/// surface's plane, and the photons it used; over the dimmed render with its legend, or
/// on black for the page, which shows the legend beside the picture. Where final
/// gathering answers the pixel's indirect light, the global map's gather at the same
/// point (what `--final-gather 0` would read, `Event::JensenGather`) is drawn in its own
/// colour and named as not part of the pixel. A kind of mark the pixel has none of gets
/// no legend line.
pub fn gather_marks(f: &Finished, x: u32, y: u32, legend: bool) -> Result<Marks> {
    let run = &f.run;
    let ctx = f.context();
    let e = explain_pixel_keeping(&ctx, x, y, Some(0));
    let mut c = marks_canvas(f, legend)?;
    let s = f.view.scale() as f32;
    // Photons drawn of each kind: the global map's, the caustic map's, Jensen's gather
    // beside final gathering.
    let mut counts = [0usize; 3];
    for ev in e.samples.first().into_iter().flatten() {
        let (g, k) = match ev {
            Event::Gather(g) if g.map == MapKind::Global => (g, 0),
            Event::Gather(g) => (g, 1),
            Event::JensenGather(g) => (g, 2),
            _ => continue,
        };
        let col = MARK_KINDS[k];
        let map = &run.maps.stage(g.map).map;
        for ph in &g.photons {
            if let Some((px, py, _)) = f.view.project(map.get(ph.index).position()) {
                c.dot(px as i32, py as i32, (s / 3.0).max(1.0) as i32, col);
            }
        }
        counts[k] += g.photons.len();
        if let Some(pts) = circle(f, g.p, g.n, g.r) {
            c.polyline(&pts, false, 1.5, col);
        }
    }
    let (px, py) = ((x as f32 + 0.5) * s, (y as f32 + 0.5) * s);
    c.cross(px as i32, py as i32, (2.0 * s).max(5.0) as i32, WHITE);
    let words = [
        format!(
            "{} global photons used, and the gather disc of radius r",
            counts[0]
        ),
        format!("{} caustic photons used, and their disc", counts[1]),
        format!(
            "{} photons of Jensen's gather, and its disc (--final-gather 0; not in the pixel)",
            counts[2]
        ),
    ];
    let entries = words
        .into_iter()
        .zip(MARK_KINDS)
        .zip(counts)
        .filter(|(_, n)| *n > 0)
        .map(|(entry, _)| entry)
        .collect::<Vec<_>>();
    let title = if entries.is_empty() {
        format!("pixel {x},{y}: sample 0 gathers no photons (cross: the pixel)")
    } else {
        format!("pixel {x},{y}: the gathers of sample 0 (cross: the pixel)")
    };
    let about = MarksLegend { title, entries };
    if legend {
        // At the bottom, clear of the stage pictures' own legend at the top.
        about.draw(&mut c, 28);
    }
    Ok(Marks {
        png: marks_png(&c, legend)?,
        legend: about,
    })
}

/// Colour of a photon's emission point.
const LIGHT_MARK: Color = Color::rgb(255, 255, 140);

/// Colour of a bounce by what Russian roulette decided there.
fn decision_colour(d: Option<Decision>) -> Color {
    match d {
        Some(Decision::Diffuse) => Color::rgb(255, 170, 60),
        Some(Decision::Specular) => Color::rgb(90, 200, 255),
        Some(Decision::Absorb) => Color::rgb(230, 70, 70),
        None => Color::rgb(200, 200, 200),
    }
}

/// Photon `id`'s path from its light, each bounce coloured by Russian roulette's
/// decision there; over the dimmed render with its legend, or on black for the page.
pub fn photon_path(f: &Finished, map: MapKind, id: u32, legend: bool) -> Result<Marks> {
    let run = &f.run;
    let life = trace_one(
        run.scene,
        &run.maps.stage(map).pass,
        id,
        run.settings.photons.seed,
    );
    // Vertices: the emission point, then each hit with the decision taken there.
    let mut points: Vec<(Vec3, Option<Decision>)> = Vec::new();
    for ev in &life.events {
        match ev {
            Event::PhotonEmitted { origin, .. } => points.push((*origin, None)),
            Event::PhotonHit { p, .. } => points.push((*p, None)),
            Event::PhotonRoulette { decision, .. } => {
                if let Some(last) = points.last_mut() {
                    last.1 = Some(*decision);
                }
            }
            _ => {}
        }
    }
    let mut c = marks_canvas(f, legend)?;
    let proj: Vec<Option<(f32, f32)>> = points
        .iter()
        .map(|(p, _)| f.view.project(*p).map(|(x, y, _)| (x, y)))
        .collect();
    for w in proj.windows(2) {
        if let (Some(a), Some(b)) = (w[0], w[1]) {
            c.polyline(&[a, b], false, 1.5, WHITE);
        }
    }
    for (k, (q, (_, d))) in proj.iter().zip(&points).enumerate() {
        if let Some((x, y)) = q {
            let col = if k == 0 {
                LIGHT_MARK
            } else {
                decision_colour(*d)
            };
            c.dot(*x as i32, *y as i32, 3, col);
        }
    }
    let about = MarksLegend {
        title: format!(
            "photon {id} of the {} pass: {} bounces",
            map.name(),
            points.len().saturating_sub(1)
        ),
        // The kinds of vertex this path has, each once, in the order of a life.
        entries: std::iter::once(("emitted at the light", LIGHT_MARK))
            .chain(
                [
                    ("diffuse bounce", Decision::Diffuse),
                    ("specular bounce", Decision::Specular),
                    ("absorbed", Decision::Absorb),
                ]
                .into_iter()
                .filter(|(_, d)| points.iter().skip(1).any(|(_, e)| *e == Some(*d)))
                .map(|(name, d)| (name, decision_colour(Some(d)))),
            )
            .map(|(name, c)| (name.to_string(), c))
            .collect(),
    };
    if legend {
        // Above the gather marks' legend, clear of the stage pictures' at the top.
        about.draw(&mut c, 76);
    }
    Ok(Marks {
        png: marks_png(&c, legend)?,
        legend: about,
    })
}

/// The stored photon of map `map` drawn nearest to overlay pixel (`px`, `py`), within
/// `reach` pixels: its emission index. Photons hidden from the camera are skipped.
pub fn photon_at(f: &Finished, map: MapKind, px: f32, py: f32, reach: f32) -> Option<u32> {
    let run = &f.run;
    let mut best: Option<(f32, u32)> = None;
    for p in &run.maps.stage(map).pass.photons {
        let Some((x, y, _)) = f.view.project(p.p) else {
            continue;
        };
        let d2 = (x - px).powi(2) + (y - py).powi(2);
        if d2 <= reach * reach
            && best.is_none_or(|(b, _)| d2 < b)
            && photonscope_inspect::dump::visible(run, p.p)
        {
            best = Some((d2, p.id));
        }
    }
    best.map(|(_, id)| id)
}

/// Pixel (`x`, `y`)'s search in map `map` after its first `k` steps, along `plane`
/// ("xy", "xz" or "yz"): `query --steps`'s picture of one step.
pub fn search_step(
    f: &Finished,
    map: MapKind,
    (x, y): (u32, u32),
    k: usize,
    plane: &str,
    order: SearchOrder,
    legend: bool,
) -> Result<Vec<u8>> {
    let axes = match plane {
        "xy" => (0, 1),
        "xz" => (0, 2),
        "yz" => (1, 2),
        _ => {
            return Err(Error::input(format!(
                "`{plane}` is not one of the planes xy, xz, yz"
            )))
        }
    };
    let fig = search_step_figure(f, map, (x, y), k, axes, order)?;
    if legend {
        return super::png::canvas(&fig.canvas);
    }
    // For the page, which shows the legend beside the picture from step.json: the
    // same picture framed without its legend entries.
    let mut d = fig.description.clone();
    d.legend.clear();
    super::png::canvas(
        &photonscope_figure::Figure::new(d, &fig.plot)
            .or_input()?
            .canvas,
    )
}

/// The description of that picture (title, legend with its colours, notes), as the
/// manifests carry it: the page's legend of the step view is drawn from it.
pub fn search_step_description(
    f: &Finished,
    map: MapKind,
    xy: (u32, u32),
    k: usize,
    order: SearchOrder,
) -> Result<String> {
    let fig = search_step_figure(f, map, xy, k, (0, 2), order)?;
    Ok(photonscope_inspect::values::to_text(&fig.described()))
}

fn search_step_figure(
    f: &Finished,
    map: MapKind,
    (x, y): (u32, u32),
    k: usize,
    axes: (usize, usize),
    order: SearchOrder,
) -> Result<photonscope_figure::Figure> {
    let run = &f.run;
    let ctx = f.context();
    let q = search_in_order(&ctx, map, QueryAt::Pixel(x, y), order)?;
    step_figure(&q, run.maps.stage(map), &run.scene_name(), k, axes)
}

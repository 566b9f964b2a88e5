//! The pictures of one photon's life (`trace --out DIR`): its path over the render
//! (trace-render.png) and seen from above (trace-top.png), each bounce numbered and
//! labelled with Russian roulette's decision there and the ξ drawn for it; the notes
//! give each roulette's sentences — ξ against P_d and P_s, the power before and after. Every number is the trace model's
//! ([`TraceAnswer`]): the figure reads its events and recomputes nothing.

use super::model::{LifeEvent, TraceAnswer};
use crate::dump::View;
use crate::ortho::{Ortho, AXIS_NAMES};
use crate::plan::Plan;
use crate::values::Num3;
use crate::OrInput;
use glam::Vec3;
use photonscope_core::error::Result;
use photonscope_core::record::Decision;
use photonscope_figure::{
    okabe_ito, Canvas, Color, Figure, FigureDescription, Mark, MarkKind, WHITE,
};

const EMITTED: Color = okabe_ito::YELLOW;
const DIFFUSE: Color = okabe_ito::ORANGE;
const SPECULAR: Color = okabe_ito::SKY_BLUE;
const ABSORBED: Color = okabe_ito::VERMILLION;
const UNDECIDED: Color = Color::rgb(200, 200, 200);
const PATH: Color = Color(255, 255, 255, 210);
const STORED: Color = okabe_ito::BLUISH_GREEN;
const LABEL_PX: f32 = 16.0;

/// One vertex of the path: where it is, and what the model says happened there.
struct Vertex {
    p: Vec3,
    /// Whether this is the emission point (else a hit).
    emitted: bool,
    /// The hit's bounce number (the first hit is bounce 0, as the text numbers it).
    bounce: u32,
    decision: Option<Decision>,
    /// The label beside the vertex: the decision and the ξ drawn for it.
    label: String,
    /// The model's sentences of the roulette there (ξ against the probabilities, the
    /// power before and after).
    roulette: Vec<String>,
    stored: bool,
}

fn vec(v: &Num3) -> Vec3 {
    Vec3::new(v[0].get() as f32, v[1].get() as f32, v[2].get() as f32)
}

/// The path's vertices, read from the model's events.
fn vertices(a: &TraceAnswer) -> Vec<Vertex> {
    let mut out: Vec<Vertex> = Vec::new();
    for step in &a.events {
        match &step.data {
            LifeEvent::Emitted { origin, .. } => out.push(Vertex {
                p: vec(origin),
                emitted: true,
                bounce: 0,
                decision: None,
                label: "light".into(),
                roulette: Vec::new(),
                stored: false,
            }),
            LifeEvent::Hit { bounce, point, .. } => out.push(Vertex {
                p: vec(point),
                emitted: false,
                bounce: *bounce,
                decision: None,
                label: format!("bounce {bounce}"),
                roulette: Vec::new(),
                stored: false,
            }),
            LifeEvent::Stored { .. } => {
                if let Some(v) = out.last_mut() {
                    v.stored = true;
                }
            }
            LifeEvent::Roulette { xi, decision, .. } => {
                if let Some(v) = out.last_mut() {
                    v.decision = Some(*decision);
                    v.label = format!("{}: ξ {xi} → {decision}", v.bounce);
                    v.roulette = step.text.iter().map(|t| t.trim().to_string()).collect();
                }
            }
            LifeEvent::Escaped { .. } | LifeEvent::Ended { .. } => {}
        }
    }
    out
}

fn colour(v: &Vertex) -> Color {
    match (v.emitted, v.decision) {
        (true, _) => EMITTED,
        (_, Some(Decision::Diffuse)) => DIFFUSE,
        (_, Some(Decision::Specular)) => SPECULAR,
        (_, Some(Decision::Absorb)) => ABSORBED,
        (_, None) => UNDECIDED,
    }
}

/// Draws the path on `c` through the vertices' projections `pts` (`None`: not in
/// view), each vertex numbered by its bounce with its decision beside it.
fn draw_path(c: &mut Canvas, vs: &[Vertex], pts: &[Option<(f32, f32)>]) {
    for w in pts.windows(2) {
        if let (Some(a), Some(b)) = (w[0], w[1]) {
            c.polyline(&[a, b], false, 2.0, PATH);
        }
    }
    let (cw, ch) = (c.width() as f32, c.height() as f32);
    let px = c.type_px(LABEL_PX);
    let lh = photonscope_figure::font::line_height(px);
    // The label boxes placed so far: a label that would cover one moves down a line
    // at a time until it is clear (vertices close in the picture keep legible labels).
    let mut placed: Vec<(f32, f32, f32, f32)> = Vec::new();
    for (v, q) in vs.iter().zip(pts) {
        let Some((x, y)) = *q else { continue };
        let (xi, yi) = (x.round() as i32, y.round() as i32);
        if v.stored {
            c.mark(MarkKind::Ring, xi, yi, 9, STORED);
        }
        c.mark(MarkKind::Dot, xi, yi, 5, colour(v));
        let label = &v.label;
        let tw = photonscope_figure::font::text_width(label, px);
        let lx = (x + 9.0).min(cw - tw - 2.0).max(2.0);
        let mut ly = (y - px - 6.0).clamp(2.0, ch - px - 2.0);
        let covers = |ly: f32, b: &(f32, f32, f32, f32)| {
            lx < b.2 && b.0 < lx + tw && ly < b.3 && b.1 < ly + lh
        };
        for _ in 0..vs.len() {
            if !placed.iter().any(|b| covers(ly, b)) || ly + 2.0 * lh > ch {
                break;
            }
            ly += lh + 2.0;
        }
        placed.push((lx, ly, lx + tw, ly + lh));
        c.rect(
            lx as i32 - 2,
            ly as i32,
            tw.ceil() as i32 + 4,
            px as i32 + 4,
            Color(0, 0, 0, 170),
        );
        c.text(label, lx, ly, px, WHITE);
    }
}

/// The words both pictures share: legend, and one note per bounce with its roulette.
fn describe(
    a: &TraceAnswer,
    vs: &[Vertex],
    file: &str,
    title: String,
    scene: &str,
) -> FigureDescription {
    let mut d = FigureDescription::new(
        file,
        "trace",
        title,
        format!(
            "{scene} · {} map's pass of {} photons · photon {} · {} bounces",
            a.map,
            a.emitted,
            a.emission,
            vs.iter().filter(|v| !v.emitted).count()
        ),
    )
    .map(a.map.name())
    .entry("emitted at the light", EMITTED, Mark::Marker(MarkKind::Dot))
    .entry(
        "bounce: roulette chose diffuse",
        DIFFUSE,
        Mark::Marker(MarkKind::Dot),
    )
    .entry(
        "bounce: roulette chose specular",
        SPECULAR,
        Mark::Marker(MarkKind::Dot),
    )
    .entry(
        "bounce: roulette absorbed it",
        ABSORBED,
        Mark::Marker(MarkKind::Dot),
    )
    .entry(
        "last hit, no roulette (ended)",
        UNDECIDED,
        Mark::Marker(MarkKind::Dot),
    )
    .entry(
        "stored in a map there",
        STORED,
        Mark::Marker(MarkKind::Ring),
    )
    .entry("the path", PATH, Mark::Line);
    for v in vs.iter().filter(|v| !v.roulette.is_empty()) {
        d = d.note(format!("bounce {}: {}", v.bounce, v.roulette.join("; ")));
    }
    for step in &a.events {
        if let LifeEvent::Escaped { .. } | LifeEvent::Ended { .. } = step.data {
            for t in &step.text {
                d = d.note(t.trim().to_string());
            }
        }
    }
    d
}

/// trace-render.png: the path over the run's render, through its camera.
fn over_render(a: &TraceAnswer, vs: &[Vertex], view: &View, scene: &str) -> Result<Figure> {
    let mut c = view.canvas()?;
    let pts: Vec<_> = vs
        .iter()
        .map(|v| view.project(v.p).map(|(x, y, _)| (x, y)))
        .collect();
    draw_path(&mut c, vs, &pts);
    let d = describe(
        a,
        vs,
        "trace-render.png",
        format!(
            "Photon {} of the {} pass, over the render",
            a.emission, a.map
        ),
        scene,
    )
    .note("Vertices outside the camera's view are left out; the top view shows them all.");
    Figure::new(d, &c).or_input()
}

/// The colour of the scene's outline under a top view.
const PLAN: Color = Color::rgb(120, 120, 130);

/// trace-top.png: the path seen from above (looking down y), over the scene's outline.
fn top_view(a: &TraceAnswer, vs: &[Vertex], plan: &Plan, scene: &str) -> Result<Figure> {
    let mut all = plan.bounds;
    for v in vs {
        all.min = all.min.min(v.p);
        all.max = all.max.max(v.p);
    }
    let mut o = Ortho::with_size(all, 0, 2, 640)?;
    for &(p, q) in &plan.edges {
        let pts = [o.to(p), o.to(q)];
        o.canvas.polyline(&pts, false, 1.0, PLAN);
    }
    for &(c, r) in &plan.spheres {
        let (x, y) = o.to(c);
        let r = o.scale(r);
        let pts: Vec<(f32, f32)> = (0..72)
            .map(|i| {
                let t = i as f32 / 72.0 * std::f32::consts::TAU;
                (x + r * t.cos(), y + r * t.sin())
            })
            .collect();
        o.canvas.polyline(&pts, true, 1.0, PLAN);
    }
    let pts: Vec<_> = vs.iter().map(|v| Some(o.to(v.p))).collect();
    draw_path(&mut o.canvas, vs, &pts);
    let mut d = describe(
        a,
        vs,
        "trace-top.png",
        format!(
            "Photon {} of the {} pass, seen from above (along {})",
            a.emission, a.map, AXIS_NAMES[1]
        ),
        scene,
    )
    .note("Grey lines: the scene's surfaces seen from above (their edges and the spheres' outlines); walls seen edge-on are lines, the floor and ceiling the outer square.");
    d.axes = Some(o.axes());
    Figure::new(d, &o.canvas).or_input()
}

/// The two pictures of photon `a`'s life.
pub fn trace_figures(
    a: &TraceAnswer,
    view: &View,
    plan: &Plan,
    scene: &str,
) -> Result<Vec<Figure>> {
    let vs = vertices(a);
    Ok(vec![
        over_render(a, &vs, view, scene)?,
        top_view(a, &vs, plan, scene)?,
    ])
}

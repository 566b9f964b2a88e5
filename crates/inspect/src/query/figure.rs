//! The pictures of one kd-tree search (`query --out`, `query --steps`).
//!
//! query-xy/xz/yz.png look at the search from the three axes, zoomed to the region it
//! can reach (the maximum radius around the query point), with an inset that places that
//! region in the whole map. query-step-NN.png replay the recorded steps (the search the
//! renderer runs, or the book's order when asked; the title says which) in groups, so that
//! no search makes more than [`MAX_FRAMES`] pictures, and query-steps-sheet.png puts them
//! side by side. Every picture is drawn from the recorded steps: nothing is searched again.

use super::tree::{
    draw_tree, TreeLayout, TREE_CURRENT, TREE_DEFERRED, TREE_LATER, TREE_PRUNED, TREE_VISITED,
};
use super::{Query, QueryAnswer, Step};
use crate::dump::settings_json;
use crate::figures::encode_set;
use crate::ortho::{Ortho, AXIS_NAMES};
use crate::set_manifest::{version, QueryCommand, QuerySet};
use crate::text::{plural, sig, v3};
use crate::values::v3 as num3;
use crate::OrInput;
use glam::Vec3;
use photonscope_core::error::Result;
use photonscope_core::geometry::Aabb;
use photonscope_core::photon::{Consider, MapStage, NodeInfo};
use photonscope_core::settings::Settings;
use photonscope_figure::{
    okabe_ito, Axes, Canvas, Color, Figure, FigureDescription, Mark, MarkKind, GREY, WHITE,
};

/// Most step pictures one search makes.
pub const MAX_FRAMES: usize = 48;

const VISITED: Color = okabe_ito::BLUISH_GREEN;
const PRUNED: Color = okabe_ito::BLUE;
const HELD: Color = okabe_ito::YELLOW;
const EVICTED: Color = okabe_ito::VERMILLION;
const REFUSED: Color = okabe_ito::REDDISH_PURPLE;
const QUERY: Color = okabe_ito::ORANGE;
const BACKGROUND: Color = Color(150, 150, 150, 120);

/// What a search has done after its first `to` steps; `from..to` are the newest.
#[derive(Default)]
struct State {
    visited: Vec<(u32, bool)>,
    pruned: Vec<(u32, bool)>,
    /// Tested photons: node, outcome, whether in the newest steps.
    tested: Vec<(u32, Consider, bool)>,
    /// Far children kept for later and not yet taken up or pruned.
    deferred: Vec<u32>,
    r2: f32,
}

impl State {
    fn replay(q: &Query, from: usize, to: usize) -> State {
        let mut s = State {
            r2: q.max_radius * q.max_radius,
            ..State::default()
        };
        for (i, step) in q.steps[..to].iter().enumerate() {
            let new = i >= from;
            let taken = match *step {
                Step::Visit { node, .. } => {
                    s.visited.push((node, new));
                    node
                }
                Step::Prune { node, .. } => {
                    s.pruned.push((node, new));
                    node
                }
                Step::Consider {
                    node, outcome, r2, ..
                } => {
                    s.tested.push((node, outcome, new));
                    s.r2 = r2;
                    node
                }
                Step::Defer { node, .. } => {
                    s.deferred.push(node);
                    continue;
                }
                Step::Scan { node } | Step::Resume { node, .. } => node,
            };
            s.deferred.retain(|&d| d != taken);
        }
        s
    }

    /// Whether photon `node` is in the heap after these steps.
    fn held(&self) -> Vec<u32> {
        let mut held: Vec<u32> = Vec::new();
        for &(node, outcome, _) in &self.tested {
            match outcome {
                Consider::Inserted => held.push(node),
                Consider::Evicting(e) => {
                    held.retain(|&h| h != e.index);
                    held.push(node);
                }
                _ => {}
            }
        }
        held
    }
}

/// The region shown: the found radius r around the point, with room (a search that
/// stopped at r far inside the maximum radius would otherwise be a dot under the
/// cross); the maximum radius is drawn where it fits and named where it does not.
fn region(q: &Query) -> Aabb {
    let r = q.found.r2.sqrt();
    let shown = if r > 0.0 { 1.6 * r } else { 1.2 * q.max_radius };
    let half = Vec3::splat(shown.max(1e-3));
    Aabb {
        min: q.p - half,
        max: q.p + half,
    }
}

/// The search drawn on `o` after the steps of `state`.
fn draw(o: &mut Ortho, q: &Query, stage: &MapStage, nodes: &[NodeInfo], state: &State) {
    let reach = region(q);
    for ph in stage.map.photons() {
        let p = ph.position();
        if (p - q.p).abs().cmple(reach.max - q.p).all() {
            o.photon(p, BACKGROUND);
        }
    }
    // Cells are boxes: only where they cut the plane through the query point that the
    // view looks at (others would cover the whole view in projection).
    let (a, b) = o.axis_pair();
    let c = 3 - a - b;
    let cuts = |cell: &Aabb| cell.min[c] <= q.p[c] && q.p[c] <= cell.max[c];
    for &(node, new) in &state.pruned {
        if let Some(n) = nodes.get(node as usize).filter(|n| cuts(&n.cell)) {
            o.fill_cell(&n.cell, PRUNED.alpha(if new { 120 } else { 40 }));
        }
    }
    for &(node, new) in &state.visited {
        let n = &nodes[node as usize];
        if cuts(&n.cell) {
            o.cell(
                &n.cell,
                if new { 2.5 } else { 1.0 },
                VISITED.alpha(if new { 255 } else { 150 }),
            );
        }
    }
    let held = state.held();
    for &(node, outcome, new) in &state.tested {
        let (x, y) = o.to(stage.map.get(node).position());
        let r = if new { 4 } else { 2 };
        let (kind, colour) = match outcome {
            Consider::Outside => (MarkKind::Ring, GREY.alpha(255)),
            Consider::Rejected(_) => (MarkKind::Cross, REFUSED),
            Consider::Inserted | Consider::Evicting(_) if held.contains(&node) => {
                (MarkKind::Dot, HELD)
            }
            _ => (MarkKind::Cross, EVICTED),
        };
        if outcome == Consider::Outside && !new {
            continue;
        }
        o.canvas
            .mark(kind, x.round() as i32, y.round() as i32, r, colour);
    }
    let (x, y) = o.to(q.p);
    circle(
        o,
        x,
        y,
        o.scale(q.max_radius),
        1.0,
        Color::rgb(160, 160, 170),
    );
    circle(o, x, y, o.scale(state.r2.sqrt()), 2.0, WHITE);
    // The words need about 300 pixels: a contact sheet's small tile leaves them out
    // (they were cut to "aximum radius 40.00 reache") and its note says it instead.
    if radius_beyond_view(o, q) && o.canvas.width() >= LABEL_WIDTH {
        o.canvas.label(
            &format!(
                "maximum radius {} reaches beyond this view",
                sig(q.max_radius as f64)
            ),
            6,
            6,
            1,
            Color::rgb(200, 200, 210),
        );
    }
    o.canvas.mark(
        MarkKind::Cross,
        x.round() as i32,
        y.round() as i32,
        6,
        QUERY,
    );
}

/// Narrowest plot that the "maximum radius … reaches beyond this view" label fits.
const LABEL_WIDTH: u32 = 360;

/// Whether the maximum radius's circle reaches past the plot's edges.
fn radius_beyond_view(o: &Ortho, q: &Query) -> bool {
    let edge = (o.canvas.width().min(o.canvas.height()) as f32) / 2.0;
    o.scale(q.max_radius) > edge
}

fn circle(o: &mut Ortho, x: f32, y: f32, r: f32, width: f32, c: Color) {
    let pts: Vec<(f32, f32)> = (0..96)
        .map(|i| {
            let t = i as f32 / 96.0 * std::f32::consts::TAU;
            (x + r * t.cos(), y + r * t.sin())
        })
        .collect();
    o.canvas.polyline(&pts, true, width, c);
}

/// The whole map small, with the zoomed region outlined.
fn locator(q: &Query, stage: &MapStage, a: usize, b: usize) -> Result<Canvas> {
    let mut o = Ortho::with_size(stage.map.bounds(), a, b, 150)?;
    for ph in stage.map.photons() {
        o.photon(ph.position(), Color(170, 170, 180, 40));
    }
    o.cell(&region(q), 2.0, QUERY);
    let (w, h) = (o.canvas.width() as f32, o.canvas.height() as f32);
    o.canvas.polyline(
        &[
            (0.5, 0.5),
            (w - 0.5, 0.5),
            (w - 0.5, h - 0.5),
            (0.5, h - 0.5),
        ],
        true,
        1.0,
        WHITE,
    );
    o.canvas.text("whole map", 4.0, 2.0, 13.0, WHITE);
    Ok(o.canvas)
}

/// The legend and the words every search picture shares.
fn describe(
    q: &Query,
    stage: &MapStage,
    file: &str,
    title: String,
    scene_name: &str,
) -> FigureDescription {
    let r = q.found.r2.sqrt();
    FigureDescription::new(
        file,
        "query",
        title,
        format!(
            "{scene_name} · {} map of {} · query point {} · n = {}, maximum radius {} · found {}, r = {} · {}",
            q.map.name(),
            plural(stage.map.len() as u64, "photon"),
            v3(q.p),
            q.n,
            sig(q.max_radius as f64),
            q.found.count,
            sig(r as f64),
            q.order.describe()
        ),
    )
    .map(q.map.name())
    .entry("query point", QUERY, Mark::Marker(MarkKind::Cross))
    .entry("search radius r (white), maximum radius (grey)", WHITE, Mark::Line)
    .entry("cell of a node visited (where it cuts the query's plane)", VISITED, Mark::Line)
    .entry("cell of a subtree pruned", PRUNED, Mark::Area)
    .entry("photon held in the heap", HELD, Mark::Marker(MarkKind::Dot))
    .entry("photon evicted by a nearer one", EVICTED, Mark::Marker(MarkKind::Cross))
    .entry("photon refused (behind / other surface / class)", REFUSED, Mark::Marker(MarkKind::Cross))
    .entry("photon tested, farther than r", GREY.alpha(255), Mark::Marker(MarkKind::Ring))
    .entry("other photons near the query (within the shown slab)", BACKGROUND, Mark::Marker(MarkKind::Pixel))
}

/// query-xy.png, query-xz.png and query-yz.png: the whole search from three sides.
fn overviews(
    q: &Query,
    stage: &MapStage,
    nodes: &[NodeInfo],
    scene_name: &str,
) -> Result<Vec<Figure>> {
    let state = State::replay(q, q.steps.len(), q.steps.len());
    let mut figs = Vec::new();
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let file = format!("query-{}{}.png", AXIS_NAMES[a], AXIS_NAMES[b]);
        let mut o = Ortho::with_size(region(q), a, b, 512)?;
        draw(&mut o, q, stage, nodes, &state);
        let inset = locator(q, stage, a, b)?;
        let x = o.canvas.width() as i32 - inset.width() as i32 - 6;
        o.canvas.blit(&inset, x, 6);
        let mut d = describe(
            q,
            stage,
            &file,
            format!(
                "One kd-tree search in the {} map, seen along {}",
                q.map.name(),
                AXIS_NAMES[3 - a - b]
            ),
            scene_name,
        );
        d.axes = Some(o.axes());
        let c = q.counts();
        d = d.note(format!(
            "Zoomed to 1.6 times the found radius r around the query (the orange box in the inset; the grey circle is the maximum radius where it fits). {} tested, {} held, {} evicted, {} pruned.",
            plural(c.tested as u64, "photon"),
            c.inserted - c.evicted,
            c.evicted,
            plural(c.pruned as u64, "subtree")
        ));
        figs.push(Figure::new(d, &o.canvas).or_input()?);
    }
    Ok(figs)
}

/// Groups the steps into at most MAX_FRAMES frames of about equal size, each starting,
/// where it can, at a node entered or a subtree pruned.
pub fn frames(steps: &[Step]) -> Vec<(usize, usize)> {
    let target = steps.len().div_ceil(MAX_FRAMES).max(1);
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=steps.len() {
        let len = i - start;
        let boundary = i == steps.len()
            || matches!(
                steps[i],
                Step::Visit { .. } | Step::Prune { .. } | Step::Scan { .. }
            );
        if i == steps.len() || (len >= target && boundary) || len >= 2 * target {
            out.push((start, i));
            start = i;
        }
    }
    // Equal groups of `target` can be cut late by the wait for a boundary: merge the
    // smallest neighbours until the count fits.
    while out.len() > MAX_FRAMES {
        let k = (0..out.len() - 1)
            .min_by_key(|&k| out[k + 1].1 - out[k].0)
            .unwrap_or(0);
        out[k].1 = out[k + 1].1;
        out.remove(k + 1);
    }
    out
}

/// The view for the step pictures: looking along the axis nearest the surface normal.
fn step_axes(q: &Query) -> (usize, usize) {
    let n = q.normal.unwrap_or(Vec3::Y).abs();
    if n.x >= n.y && n.x >= n.z {
        (2, 1)
    } else if n.y >= n.z {
        (0, 2)
    } else {
        (0, 1)
    }
}

/// What the steps `from..to` did, as lines (the first few) for the picture's notes:
/// the model's sentences of those steps.
fn frame_notes(q: &Query, stage: &MapStage, from: usize, to: usize) -> Vec<String> {
    let views = super::step_views(q, stage.map.len());
    let mut lines = Vec::new();
    let shown = to.saturating_sub(from);
    for v in views.iter().skip(from).take(shown.min(4)) {
        lines.push(v.text.trim().to_string());
    }
    if shown > 4 {
        lines.push(format!(
            "… and {} more (query's text lists every step)",
            plural((shown - 4) as u64, "step")
        ));
    }
    lines
}

/// Gap between the spatial view and the tree view.
const TREE_GAP: u32 = 8;

/// The spatial view `o` with the tree view after steps `from..to` beside it, and the
/// axes of the spatial view alone.
fn with_tree(
    o: &Ortho,
    q: &Query,
    layout: &TreeLayout,
    from: usize,
    to: usize,
) -> Result<(Canvas, Axes)> {
    let (w, h) = (o.canvas.width(), o.canvas.height());
    let tree = draw_tree(q, layout, from, to, (w, h))
        .ok_or_else(|| photonscope_core::Error::input("the tree view has no size"))?;
    let mut c = Canvas::new(2 * w + TREE_GAP, h, Color::rgb(40, 40, 46))
        .ok_or_else(|| photonscope_core::Error::input("the step picture has no size"))?;
    c.blit(&o.canvas, 0, 0);
    c.blit(&tree, (w + TREE_GAP) as i32, 0);
    Ok((c, o.axes().over_width(w)))
}

/// The legend entries of the tree view.
fn tree_legend(d: FigureDescription) -> FigureDescription {
    d.entry(
        "tree: node entered or its photon tested",
        TREE_VISITED,
        Mark::Marker(MarkKind::Dot),
    )
    .entry(
        "tree: subtree pruned (its root)",
        TREE_PRUNED,
        Mark::Marker(MarkKind::Square),
    )
    .entry(
        "tree: far child deferred, waiting",
        TREE_DEFERRED,
        Mark::Marker(MarkKind::Dot),
    )
    .entry(
        "tree: reached in a later step",
        TREE_LATER,
        Mark::Marker(MarkKind::Dot),
    )
    .entry(
        "tree: this picture's steps (current)",
        TREE_CURRENT,
        Mark::Marker(MarkKind::Ring),
    )
}

/// query-step-NN.png and query-steps-sheet.png.
fn step_figures(
    q: &Query,
    stage: &MapStage,
    nodes: &[NodeInfo],
    scene_name: &str,
    per_step: bool,
) -> Result<Vec<Figure>> {
    let (a, b) = step_axes(q);
    let groups = if per_step {
        (0..q.steps.len()).map(|i| (i, i + 1)).collect()
    } else {
        frames(&q.steps)
    };
    let layout = TreeLayout::of(q);
    let mut figs = Vec::new();
    let mut tiles = Vec::new();
    let mut beyond = false;
    for (k, &(from, to)) in groups.iter().enumerate() {
        let state = State::replay(q, from, to);
        let file = if groups.len() >= 100 {
            format!("query-step-{:03}.png", k + 1)
        } else {
            format!("query-step-{:02}.png", k + 1)
        };
        let mut o = Ortho::with_size(region(q), a, b, 512)?;
        draw(&mut o, q, stage, nodes, &state);
        let (plot, axes) = with_tree(&o, q, &layout, from, to)?;
        let mut tile = Ortho::with_size(region(q), a, b, 200)?;
        draw(&mut tile, q, stage, nodes, &state);
        beyond |= radius_beyond_view(&tile, q);
        tiles.push(tile.canvas);
        let title = if to == from + 1 {
            format!(
                "Search step {} of {}: r = {}",
                to,
                q.steps.len(),
                sig(state.r2.sqrt() as f64)
            )
        } else {
            format!(
                "Search step {}/{} (steps {}–{} of {}): r = {}",
                k + 1,
                groups.len(),
                from + 1,
                to,
                q.steps.len(),
                sig(state.r2.sqrt() as f64)
            )
        };
        let mut d = tree_legend(describe(q, stage, &file, title, scene_name));
        d.axes = Some(axes);
        d = d.note("Left, the search in space; right, the same steps in the kd-tree. Thick outlines, large marks, dark blue cells and ringed tree nodes: this picture's steps. Thin and small: the steps before.");
        for line in frame_notes(q, stage, from, to) {
            d = d.note(line);
        }
        figs.push(Figure::new(d, &plot).or_input()?);
    }
    figs.push(sheet(q, stage, tiles, beyond, scene_name)?);
    Ok(figs)
}

/// The search after its first `k` steps along axes `a` (right) and `b` (up), step `k`
/// drawn thick: one frame of the browser debugger's step view, drawn as
/// `step_figures` draws each of its pictures.
pub fn step_figure(
    q: &Query,
    stage: &MapStage,
    scene_name: &str,
    k: usize,
    (a, b): (usize, usize),
) -> Result<Figure> {
    let k = k.min(q.steps.len());
    let nodes = stage.map.nodes();
    let state = State::replay(q, k.saturating_sub(1), k);
    let file = format!("query-step-{k}.png");
    let mut o = Ortho::with_size(region(q), a, b, 512)?;
    draw(&mut o, q, stage, &nodes, &state);
    let (plot, axes) = with_tree(&o, q, &TreeLayout::of(q), k.saturating_sub(1), k)?;
    let mut d = describe(
        q,
        stage,
        &file,
        format!(
            "Search step {k} of {}: r = {}",
            q.steps.len(),
            sig(state.r2.sqrt() as f64)
        ),
        scene_name,
    );
    d = tree_legend(d);
    d.axes = Some(axes);
    d = d.note(
        "Left, the search in space; right, the same steps in the kd-tree. Thick outline, large mark, dark blue cell, ringed tree node: this step. Thin and small: the steps before.",
    );
    if k > 0 {
        for line in frame_notes(q, stage, k - 1, k) {
            d = d.note(line);
        }
    }
    Figure::new(d, &plot).or_input()
}

/// All step pictures in one grid.
fn sheet(
    q: &Query,
    stage: &MapStage,
    tiles: Vec<Canvas>,
    beyond: bool,
    scene_name: &str,
) -> Result<Figure> {
    let n = tiles.len().max(1) as u32;
    let cols = n.min(6);
    let rows = n.div_ceil(cols);
    let (tw, th) = tiles.first().map_or((1, 1), |t| (t.width(), t.height()));
    let gap = 6;
    let mut c = Canvas::new(
        cols * (tw + gap) - gap,
        rows * (th + gap) - gap,
        Color::rgb(40, 40, 46),
    )
    .ok_or_else(|| photonscope_core::Error::input("the contact sheet has no size"))?;
    for (i, t) in tiles.iter().enumerate() {
        let (x, y) = (
            (i as u32 % cols * (tw + gap)) as i32,
            (i as u32 / cols * (th + gap)) as i32,
        );
        c.blit(t, x, y);
        c.label(&format!("{}", i + 1), x + 5, y + 3, 1, WHITE);
    }
    let d = describe(
        q,
        stage,
        "query-steps-sheet.png",
        format!("One kd-tree search step by step: {} pictures, read left to right", tiles.len()),
        scene_name,
    )
    .note("Each tile is one query-step-NN.png: the search after that picture's steps, its own steps drawn thick.");
    let d = if beyond {
        d.note(format!(
            "The maximum radius {} reaches beyond the tiles' view: its grey circle is out of the picture.",
            sig(q.max_radius as f64)
        ))
    } else {
        d
    };
    Figure::new(d, &c).or_input()
}

/// Which step pictures `query --out` draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepPictures {
    /// None: the three overviews only.
    None,
    /// The steps in at most [`MAX_FRAMES`] groups (`--steps`).
    Grouped,
    /// One picture per step (`--steps --per-step`), for searches of at most
    /// `MAX_PER_STEP` steps.
    PerStep,
}

/// Most steps a search may have for `--per-step` to draw one picture each.
pub const MAX_PER_STEP: usize = 150;

/// The search's pictures: the three overviews, and the step pictures asked for with
/// their contact sheet.
pub fn query_figures(
    q: &Query,
    stage: &MapStage,
    scene_name: &str,
    steps: StepPictures,
) -> Result<Vec<Figure>> {
    let nodes = stage.map.nodes();
    let mut figs = overviews(q, stage, &nodes, scene_name)?;
    if steps == StepPictures::PerStep && q.steps.len() > MAX_PER_STEP {
        return Err(photonscope_core::Error::input(format!(
            "--per-step draws one picture per step for searches of at most {MAX_PER_STEP} steps; this one has {}: search a smaller map (e.g. --photons 500 --gather 8) or leave out --per-step for grouped steps",
            q.steps.len()
        )));
    }
    if steps != StepPictures::None && !q.steps.is_empty() {
        figs.extend(step_figures(
            q,
            stage,
            &nodes,
            scene_name,
            steps == StepPictures::PerStep,
        )?);
    }
    Ok(figs)
}

/// The pictures and their manifest.json, as named files (manifest last): what
/// `query --out` writes.
pub fn query_files(
    q: &Query,
    model: &QueryAnswer,
    stage: &MapStage,
    scene: &std::path::Path,
    settings: &Settings,
    steps: StepPictures,
) -> Result<Vec<(String, Vec<u8>)>> {
    let scene_name = scene
        .file_name()
        .map_or_else(|| "scene".to_string(), |n| n.to_string_lossy().into_owned());
    let figs = query_figures(q, stage, &scene_name, steps)?;
    let about = QuerySet {
        photonscope_version: version(),
        command: QueryCommand::Query,
        scene: scene.display().to_string(),
        map: q.map,
        order: q.order,
        point: num3(q.p),
        steps: model.steps.len(),
        step_pictures: match steps {
            StepPictures::None => 0,
            StepPictures::Grouped => frames(&q.steps).len(),
            StepPictures::PerStep => q.steps.len(),
        },
        settings: settings_json(settings),
    };
    encode_set(&figs, about)
}

//! kdtree.json and the kd-tree pictures: splitting planes over the camera view and
//! the classic orthographic views of cells and photons.

use super::model::{Axis, KdtreeFile, TreeDump};
use super::photons::thousands;
use super::{DumpOptions, Run, View};
use crate::json::write_model;
use crate::ortho::{Ortho, AXIS_NAMES};
use crate::text::sig;
use crate::OrInput;
use glam::Vec3;
use photonscope_core::error::Result;
use photonscope_core::geometry::Aabb;
use photonscope_core::photon::{MapKind, MapStage, NodeInfo};
use photonscope_figure::{
    depth_colour, Canvas, Color, Figure, FigureDescription, Mark, MarkKind, BLACK, NEUTRAL, WHITE,
};

/// The name of a split axis: "x", "y", "z", or "leaf" for `None`.
pub fn axis_name(a: Option<u8>) -> &'static str {
    Axis::of(a).name()
}

/// kdtree.json, streamed into `w` (its node listing is made one node at a time).
pub fn json(run: &Run, opts: &DumpOptions, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let (global, caustic) = (run.maps.global.map.nodes(), run.maps.caustic.map.nodes());
    let file = KdtreeFile {
        schema_version: super::SCHEMA_VERSION,
        layout: "left-balanced implicit heap: node i has children 2i+1 and 2i+2".to_string(),
        global: TreeDump::of(&run.maps.global, &global, opts.dump_limit),
        caustic: TreeDump::of(&run.maps.caustic, &caustic, opts.dump_limit),
    };
    write_model(w, &file)
}

/// The rectangle where `node`'s splitting plane crosses its cell.
fn plane_corners(n: &NodeInfo) -> Option<[Vec3; 4]> {
    let a = n.axis? as usize;
    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
    let mut corners = [Vec3::ZERO; 4];
    for (k, (ub, uc)) in [(0, 0), (1, 0), (1, 1), (0, 1)].into_iter().enumerate() {
        let mut p = Vec3::ZERO;
        p[a] = n.split;
        p[b] = if ub == 0 {
            n.cell.min[b]
        } else {
            n.cell.max[b]
        };
        p[c] = if uc == 0 {
            n.cell.min[c]
        } else {
            n.cell.max[c]
        };
        corners[k] = p;
    }
    Some(corners)
}

/// The prefix of a map's picture names: "" for the global map, "caustic-" for the caustic map.
pub fn prefix(map: MapKind) -> &'static str {
    match map {
        MapKind::Global => "",
        MapKind::Caustic => "caustic-",
    }
}

/// Levels the tree has.
fn tree_depth(nodes: &[NodeInfo]) -> u32 {
    nodes.iter().map(|n| n.depth + 1).max().unwrap_or(0)
}

/// One legend entry per level drawn, with its number of planes and their axes.
fn level_entries(mut d: FigureDescription, nodes: &[NodeInfo], levels: u32) -> FigureDescription {
    for l in 0..levels {
        let at: Vec<&NodeInfo> = nodes
            .iter()
            .filter(|n| n.depth == l && n.axis.is_some())
            .collect();
        if at.is_empty() {
            continue;
        }
        let mut axes: Vec<&str> = at.iter().map(|n| axis_name(n.axis)).collect();
        axes.sort_unstable();
        axes.dedup();
        d = d.entry(
            format!(
                "level {l}: {} plane{} ({})",
                at.len(),
                if at.len() == 1 { "" } else { "s" },
                axes.join(", ")
            ),
            depth_colour(l),
            Mark::Line,
        );
    }
    d
}

/// The subtitle of a kd-tree figure.
fn tree_subtitle(run: &Run, m: &MapStage, map: MapKind, depth: u32) -> String {
    let n = m.map.len();
    let least = usize::BITS - n.leading_zeros();
    format!(
        "{} · {} map: {} photons, {} levels{}",
        run.scene_name(),
        map.name(),
        thousands(n as u64),
        depth,
        if depth == least {
            " (balanced: ⌊log2 n⌋ + 1)".to_string()
        } else {
            format!(" (a balanced tree has {least})")
        }
    )
}

/// Levels the perspective picture draws: more is a tangle on the camera view.
pub const PERSPECTIVE_LEVELS: u32 = 4;

/// kdtree.png (caustic-kdtree.png for the caustic map): the splitting planes of the
/// map's top levels, clipped to their cells and projected onto the camera view. At most
/// `PERSPECTIVE_LEVELS` levels: each level is drawn thinner and fainter than its parent.
pub fn kdtree_perspective_figure(
    run: &Run,
    view: &View,
    opts: &DumpOptions,
    map: MapKind,
) -> Result<Figure> {
    let mut c = view.canvas()?;
    let m = run.stage(map);
    let nodes = m.map.nodes();
    let depth = tree_depth(&nodes);
    let levels = opts.depth.min(PERSPECTIVE_LEVELS).min(depth);
    for l in (0..levels).rev() {
        for n in nodes.iter().filter(|n| n.depth == l) {
            let Some(corners) = plane_corners(n) else {
                continue;
            };
            let pts: Option<Vec<(f32, f32)>> = corners
                .iter()
                .map(|p| view.project(*p).map(|(x, y, _)| (x, y)))
                .collect();
            if let Some(pts) = pts {
                let w = 3.5 - 0.7 * l as f32;
                let a = [255, 230, 190, 150][l.min(3) as usize];
                c.polyline(&pts, true, w, depth_colour(l).alpha(a));
            }
        }
    }
    let mut d = FigureDescription::new(
        &format!("{}kdtree.png", prefix(map)),
        "kdtree",
        format!(
            "Splitting planes of the {} map's kd-tree, top {levels} levels",
            map.name()
        ),
        tree_subtitle(run, m, map, depth),
    )
    .map(map.name());
    d = level_entries(d, &nodes, levels);
    d = d.note(
        "Each plane is drawn where it cuts its node's cell; a deeper level subdivides the cells of the level above.",
    );
    if depth > levels {
        d = d.note(format!(
            "The tree has {depth} levels; the orthographic views and --steps show more of them."
        ));
    }
    Figure::new(d, &c).or_input()
}

/// The box an orthographic kd-tree view shows, and how many photons lie outside it: the
/// map's photons, or the scene when the map is empty. Photons on an unbounded plane can
/// land thousands of times farther out than the rest (the seed scene's floor), and a view
/// of all of them shows a dot in a corner; so where along some axis the photons reach
/// more than twice as far as the scene's objects, lights and camera (grown by half their
/// size), the view keeps to the latter.
fn view_bounds(run: &Run, m: &MapStage) -> (Aabb, usize) {
    if m.map.is_empty() {
        return (run.scene.bounds(), 0);
    }
    let all = m.map.bounds();
    let scene = run.scene.bounds().with_point(run.scene.camera.eye);
    let grow = 0.5 * scene.extent().max_element();
    let (lo, hi) = (scene.min - Vec3::splat(grow), scene.max + Vec3::splat(grow));
    if (0..3).all(|i| all.max[i] - all.min[i] <= 2.0 * (hi[i] - lo[i])) {
        return (all, 0);
    }
    // Clipped along every axis alike, so that the view keeps the scene's proportions.
    let core = Aabb {
        min: all.min.max(lo),
        max: all.max.min(hi),
    };
    let inside = |p: Vec3| (0..3).all(|i| p[i] >= core.min[i] && p[i] <= core.max[i]);
    let outside = m
        .map
        .photons()
        .iter()
        .filter(|p| !inside(p.position()))
        .count();
    (core, outside)
}

/// The note of a view that leaves `outside` photons out (none when it shows them all).
fn outside_note(d: FigureDescription, outside: usize) -> FigureDescription {
    if outside == 0 {
        return d;
    }
    d.note(format!(
        "{outside} photons lie outside this view (far out on an unbounded plane) and are not drawn: the view keeps to the scene's objects, lights and camera."
    ))
}

/// What a level picture emphasises.
struct Levels {
    /// Levels drawn (0 ..= last).
    last: u32,
    /// Node photons drawn large and split values labelled up to this level.
    labelled: u32,
}

/// Draws photons in neutral grey, the planes of levels 0 ..= `lv.last` (deeper first so
/// that the top splits stay on top, the last level thickest), and the node photons of
/// the levels up to `lv.labelled` large, with their split values.
fn draw_tree(o: &mut Ortho, m: &MapStage, nodes: &[NodeInfo], lv: &Levels, highlight_last: bool) {
    let small = o.canvas.width() < 400;
    for p in m.map.photons() {
        let (x, y) = o.to(p.position());
        o.canvas
            .mark(MarkKind::Dot, x as i32, y as i32, 1, NEUTRAL.alpha(150));
    }
    for l in (0..=lv.last).rev() {
        let current = highlight_last && l == lv.last;
        let w = if current {
            3.0
        } else {
            (2.6 - 0.3 * l as f32).max(0.8)
        };
        for n in nodes.iter().filter(|n| n.depth == l) {
            o.split(n, w, depth_colour(l));
        }
    }
    let (a, b) = o.axis_pair();
    let width = o.canvas.width() as i32;
    // Label boxes placed so far: a label that would overlap one is left out.
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
    for n in nodes.iter().filter(|n| n.depth <= lv.labelled.min(lv.last)) {
        let p = m.map.get(n.index).position();
        let (x, y) = o.to(p);
        let (x, y) = (x as i32, y as i32);
        let r = if n.depth == lv.last && highlight_last {
            5
        } else {
            4
        };
        o.canvas.mark(MarkKind::Dot, x, y, r + 1, WHITE);
        o.canvas.mark(MarkKind::Dot, x, y, r, depth_colour(n.depth));
        // Split values on the top three levels, where the labels fit; a plane that
        // faces the view (split along the viewing axis) is not drawn, and its level
        // is named in the figure's note instead of labelled here.
        let Some(ax) = n.axis.filter(|_| n.depth <= 2 && !small) else {
            continue;
        };
        if ax as usize != a && ax as usize != b {
            continue;
        }
        let text = format!("{} = {}", AXIS_NAMES[ax as usize], sig(n.split as f64));
        let px = o.canvas.type_px(15.0);
        let tw = photonscope_figure::font::text_width(&text, px) as i32 + 8;
        // The label's box: 22 px high for 15-px text, higher as the style enlarges it.
        let th = o.canvas.style().space(22.0, 15.0).round() as i32;
        let ly = (y - th).max(3);
        let spots = [x + 10, x - 10 - tw];
        let free = |lx: i32| {
            lx >= 0
                && lx + tw <= width - 4
                && !placed.iter().any(|&(px, py, pw, ph)| {
                    lx < px + pw && px < lx + tw && ly < py + ph && py < ly + th
                })
        };
        if let Some(&lx) = spots.iter().find(|&&lx| free(lx)) {
            placed.push((lx, ly, tw, th));
            o.canvas.label(&text, lx, ly, 1, depth_colour(n.depth));
        }
    }
}

/// kdtree-xy.png (axes x, y), kdtree-xz.png, kdtree-yz.png (caustic-… for the caustic
/// map): an orthographic view of the map along the remaining axis, photons in neutral
/// grey, the split lines of the top `opts.depth` levels coloured by level.
pub fn kdtree_orthographic_figure(
    run: &Run,
    opts: &DumpOptions,
    map: MapKind,
    a: usize,
    b: usize,
) -> Result<Figure> {
    let m = run.stage(map);
    let nodes = m.map.nodes();
    let depth = tree_depth(&nodes);
    let levels = opts.depth.min(depth);
    let (bounds, outside) = view_bounds(run, m);
    let mut o = Ortho::new(bounds, a, b)?;
    let lv = Levels {
        last: levels.saturating_sub(1),
        labelled: 1,
    };
    if levels > 0 {
        draw_tree(&mut o, m, &nodes, &lv, false);
    }
    let along = AXIS_NAMES[3 - a - b];
    let mut d = FigureDescription::new(
        &format!(
            "{}kdtree-{}{}.png",
            prefix(map),
            AXIS_NAMES[a],
            AXIS_NAMES[b]
        ),
        "kdtree",
        format!(
            "kd-tree of the {} map seen along {along}: top {levels} levels",
            map.name()
        ),
        tree_subtitle(run, m, map, depth),
    )
    .map(map.name());
    d.axes = Some(o.axes());
    d = level_entries(d, &nodes, levels);
    d = d
        .entry("photon", NEUTRAL, Mark::Marker(MarkKind::Dot))
        .entry("node photon of levels 0–1 (its split value labelled)", WHITE, Mark::Marker(MarkKind::Dot))
        .note(format!(
            "{} Each node splits its cell along the cell's longest axis at the photon that leaves its left subtree complete, as a left-balanced tree needs (Jensen 2001, §6.3): the median only where the cell holds 2^k − 1 photons.",
            face_on_note(&nodes, levels.saturating_sub(1), 3 - a - b)
        ));
    d = outside_note(d, outside);
    Figure::new(d, &o.canvas).or_input()
}

/// The two axes of the view that shows most of the top levels' planes: the one axis
/// left out is the one the fewest of them split.
fn step_axes(nodes: &[NodeInfo], levels: u32) -> (usize, usize) {
    // Each node weighs 4^-depth: the root's plane counts most, then level 1's two, …
    let weight = |ax: u8| -> f64 {
        nodes
            .iter()
            .filter(|n| n.depth < levels && n.axis == Some(ax))
            .map(|n| 0.25f64.powi(n.depth as i32))
            .sum()
    };
    let w = [weight(0), weight(1), weight(2)];
    let mut least = 2;
    for ax in [1, 0] {
        if w[ax] < w[least] {
            least = ax;
        }
    }
    match least {
        0 => (2, 1),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// Most levels `--steps` draws (level 10 has 1,024 planes).
pub const MAX_STEP_LEVELS: u32 = 11;

/// kdtree-steps-level-K.png for every level K of the map's tree (caustic-… for the
/// caustic map), and kdtree-steps-sheet.png with all of them in one grid: the tree built
/// level by level, each picture adding the planes of one level to those above it.
pub fn kdtree_step_figures(run: &Run, opts: &DumpOptions, map: MapKind) -> Result<Vec<Figure>> {
    let _ = opts;
    let m = run.stage(map);
    let nodes = m.map.nodes();
    let depth = tree_depth(&nodes).min(MAX_STEP_LEVELS);
    let (a, b) = step_axes(&nodes, depth.min(4));
    let (bounds, outside) = view_bounds(run, m);
    let along = AXIS_NAMES[3 - a - b];
    let pre = prefix(map);
    let mut figs = Vec::new();
    let mut tiles = Vec::new();
    for l in 0..depth {
        let lv = Levels {
            last: l,
            labelled: l.min(3),
        };
        let mut o = Ortho::new(bounds, a, b)?;
        draw_tree(&mut o, m, &nodes, &lv, true);
        let mut tile = Ortho::with_size(bounds, a, b, 300)?;
        draw_tree(&mut tile, m, &nodes, &lv, true);
        tiles.push(tile.canvas);
        let planes = nodes
            .iter()
            .filter(|n| n.depth == l && n.axis.is_some())
            .count();
        let mut d = FigureDescription::new(
            &format!("{pre}kdtree-steps-level-{l}.png"),
            "kdtree",
            if planes == 0 {
                format!("{} map's kd-tree, level {l}: the leaves", cap(map.name()))
            } else {
                format!(
                    "{} map's kd-tree, level {l}: {} new plane{}",
                    cap(map.name()),
                    planes,
                    if planes == 1 { "" } else { "s" }
                )
            },
            format!(
                "{} · levels 0–{} · seen along {along}",
                tree_subtitle(run, m, map, tree_depth(&nodes)),
                depth - 1
            ),
        )
        .map(map.name());
        d.axes = Some(o.axes());
        d = level_entries(d, &nodes, l + 1);
        d = d
            .entry("photon", NEUTRAL, Mark::Marker(MarkKind::Dot))
            .entry(
                format!(
                    "node photon, levels 0–{}: its cell's split photon, on its plane",
                    l.min(3)
                ),
                WHITE,
                Mark::Marker(MarkKind::Dot),
            )
            .note(step_note(l, planes, nodes.len()))
            .note(face_on_note(&nodes, l, 3 - a - b));
        d = outside_note(d, outside);
        figs.push(Figure::new(d, &o.canvas).or_input()?);
    }
    figs.push(contact_sheet(run, m, map, &nodes, tiles, along, outside)?);
    Ok(figs)
}

fn step_note(l: u32, planes: usize, n: usize) -> String {
    if planes == 0 {
        "The nodes of the last level have no children: they split nothing.".to_string()
    } else if l == 0 {
        let left = photonscope_core::photon::left_subtree_size(n);
        format!(
            "The root's photon is not the median: in a left-balanced tree (every level full but the last, filled from the left) the left subtree of {n} photons holds {left}, so the root is the photon with {left} below it and {} above along the box's longest axis; its plane splits the box in two cells.",
            n.saturating_sub(left + 1)
        )
    } else {
        format!(
            "Each of the {planes} cells made by the levels above is split along its longest axis at the photon that leaves its left subtree complete (the median only where a cell holds 2^k − 1 photons)."
        )
    }
}

/// Which of levels 0 ..= `last` have planes facing a view along axis `along` (splits
/// along it), which the view cannot draw as lines.
fn face_on_note(nodes: &[NodeInfo], last: u32, along: usize) -> String {
    let per_level: Vec<String> = (0..=last)
        .filter_map(|l| {
            let k = nodes
                .iter()
                .filter(|n| n.depth == l && n.axis == Some(along as u8))
                .count();
            (k > 0).then(|| format!("{k} at level {l}"))
        })
        .collect();
    let axis = AXIS_NAMES[along];
    if per_level.is_empty() {
        format!("No node of these levels splits along {axis}, the axis this view looks along: every plane is drawn.")
    } else {
        format!(
            "Not drawn: the planes of the nodes that split along {axis}, which face this view ({}).",
            per_level.join(", ")
        )
    }
}

fn contact_sheet(
    run: &Run,
    m: &MapStage,
    map: MapKind,
    nodes: &[NodeInfo],
    tiles: Vec<Canvas>,
    along: &str,
    outside: usize,
) -> Result<Figure> {
    let n = tiles.len().max(1) as u32;
    let cols = n.min(4);
    let rows = n.div_ceil(cols);
    let (tw, th) = tiles.first().map_or((1, 1), |t| (t.width(), t.height()));
    let gap = 8;
    let mut sheet = Canvas::new(
        cols * (tw + gap) - gap,
        rows * (th + gap) - gap,
        Color::rgb(40, 40, 46),
    )
    .ok_or_else(|| photonscope_core::error::Error::input("the contact sheet has no size"))?;
    for (i, t) in tiles.iter().enumerate() {
        let (cx, cy) = (i as u32 % cols, i as u32 / cols);
        let (x, y) = ((cx * (tw + gap)) as i32, (cy * (th + gap)) as i32);
        sheet.blit(t, x, y);
        sheet.label(&format!("level {i}"), x + 6, y + 4, 1, WHITE);
    }
    let depth = tree_depth(nodes);
    let mut d = FigureDescription::new(
        &format!("{}kdtree-steps-sheet.png", prefix(map)),
        "kdtree",
        format!("Building the {} map's kd-tree level by level", map.name()),
        format!("{} · seen along {along}", tree_subtitle(run, m, map, depth)),
    )
    .map(map.name());
    d = level_entries(d, nodes, n);
    d = d
        .entry("photon", NEUTRAL, Mark::Marker(MarkKind::Dot))
        .entry("node photon of levels 0–3", WHITE, Mark::Marker(MarkKind::Dot))
        .note("Read left to right, top to bottom: each tile adds one level's planes (drawn thickest) to those above it.");
    d = outside_note(d, outside);
    let _ = BLACK;
    Figure::new(d, &sheet).or_input()
}

/// `s` with a capital first letter.
fn cap(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| {
        f.to_uppercase().collect::<String>() + c.as_str()
    })
}

//! The tree view of a search's step pictures: the part of the kd-tree the whole search
//! reaches, drawn as a binary tree (root on top, one row per depth, nodes left to right
//! in the tree's in-order), each node marked by what the steps so far did to it —
//! entered or tested, pruned, deferred and waiting, or not reached yet — and the nodes of
//! the picture's own steps ringed as current. The layout is the whole search's, so it
//! stays put from one step picture to the next.

use super::{Query, Step};
use photonscope_core::photon::depth_of;
use photonscope_figure::{okabe_ito, Canvas, Color, MarkKind, BLACK, WHITE};
use std::collections::{BTreeMap, BTreeSet};

/// A node entered, or whose photon was tested.
pub const TREE_VISITED: Color = okabe_ito::BLUISH_GREEN;
/// The root of a subtree skipped.
pub const TREE_PRUNED: Color = okabe_ito::BLUE;
/// A far child kept for later and not yet taken up.
pub const TREE_DEFERRED: Color = okabe_ito::SKY_BLUE;
/// A node the search reaches in a later step.
pub const TREE_LATER: Color = Color(110, 110, 120, 255);
/// The ring around the nodes of the picture's own steps.
pub const TREE_CURRENT: Color = WHITE;

/// Size of the tree view's words and node numbers.
const TEXT_PX: f32 = 20.0;

/// Where each node the search reaches is drawn: in-order rank and depth.
pub struct TreeLayout {
    /// Node → (in-order rank, depth).
    place: BTreeMap<u32, (usize, u32)>,
    deepest: u32,
}

impl TreeLayout {
    /// The layout of every node any step of `q` names, with its ancestors.
    pub fn of(q: &Query) -> TreeLayout {
        let mut shown = BTreeSet::new();
        for s in &q.steps {
            let mut node = step_node(s);
            shown.insert(node);
            while node > 0 {
                node = (node - 1) / 2;
                shown.insert(node);
            }
        }
        let mut place = BTreeMap::new();
        let mut rank = 0;
        if !shown.is_empty() {
            in_order(0, &shown, &mut rank, &mut place);
        }
        let deepest = place.values().map(|&(_, d)| d).max().unwrap_or(0);
        TreeLayout { place, deepest }
    }

    /// Number of nodes drawn.
    pub fn len(&self) -> usize {
        self.place.len()
    }

    /// Whether no node is drawn.
    pub fn is_empty(&self) -> bool {
        self.place.is_empty()
    }
}

/// Ranks the shown nodes of the subtree of `node` in in-order (left, node, right).
fn in_order(
    node: u32,
    shown: &BTreeSet<u32>,
    rank: &mut usize,
    place: &mut BTreeMap<u32, (usize, u32)>,
) {
    let left = 2 * node + 1;
    if shown.contains(&left) {
        in_order(left, shown, rank, place);
    }
    place.insert(node, (*rank, depth_of(node as usize)));
    *rank += 1;
    let right = 2 * node + 2;
    if shown.contains(&right) {
        in_order(right, shown, rank, place);
    }
}

/// The node a step concerns.
fn step_node(s: &Step) -> u32 {
    match *s {
        Step::Visit { node, .. }
        | Step::Defer { node, .. }
        | Step::Resume { node, .. }
        | Step::Prune { node, .. }
        | Step::Scan { node }
        | Step::Consider { node, .. } => node,
    }
}

/// What the first `to` steps did to each node: the latest state wins, except that a
/// node entered or tested stays visited.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mark {
    Visited,
    Pruned,
    Deferred,
}

fn marks(q: &Query, to: usize) -> BTreeMap<u32, Mark> {
    let mut m = BTreeMap::new();
    for s in &q.steps[..to] {
        let node = step_node(s);
        let new = match s {
            Step::Defer { .. } => Mark::Deferred,
            Step::Prune { .. } => Mark::Pruned,
            // Taken up: no longer waiting; what happens in it next says the rest.
            Step::Resume { .. } => {
                m.remove(&node);
                continue;
            }
            _ => Mark::Visited,
        };
        if m.get(&node) != Some(&Mark::Visited) {
            m.insert(node, new);
        }
    }
    m
}

/// The tree view after the first `to` steps of `q`, steps `from..to` current, on a
/// canvas of `w` × `h` pixels.
pub fn draw_tree(
    q: &Query,
    layout: &TreeLayout,
    from: usize,
    to: usize,
    (w, h): (u32, u32),
) -> Option<Canvas> {
    let mut c = Canvas::new(w, h, BLACK)?;
    // The text's size in the figure's style: the layout below is measured at it.
    let text_px = c.type_px(TEXT_PX);
    c.text(
        "the kd-tree as the search walks it (depth ↓)",
        8.0,
        4.0,
        text_px,
        WHITE,
    );
    if layout.is_empty() {
        return Some(c);
    }
    let top = 2.0 * text_px + 12.0;
    let (mx, my) = (12.0, 14.0);
    let cols = layout.len().max(2) as f32 - 1.0;
    let rows = layout.deepest.max(1) as f32;
    let at = |rank: usize, depth: u32| {
        (
            mx + rank as f32 / cols * (w as f32 - 2.0 * mx),
            top + depth as f32 / rows * (h as f32 - top - my),
        )
    };
    let to = to.min(q.steps.len());
    let m = marks(q, to);
    let current: BTreeSet<u32> = q.steps[from.min(to)..to].iter().map(step_node).collect();
    // Edges first, under the nodes: brighter where the search has gone.
    for (&node, &(rank, depth)) in &layout.place {
        if node == 0 {
            continue;
        }
        let parent = (node - 1) / 2;
        if let Some(&(pr, pd)) = layout.place.get(&parent) {
            let colour = if m.contains_key(&node) {
                Color(170, 170, 180, 255)
            } else {
                Color(80, 80, 90, 255)
            };
            c.polyline(&[at(pr, pd), at(rank, depth)], false, 1.0, colour);
        }
    }
    let spacing = (w as f32 - 2.0 * mx) / cols.max(1.0);
    let r = (spacing / 2.0).clamp(1.0, 5.0).round() as i32;
    // Node numbers only where the widest fits between neighbours.
    let widest = layout.place.keys().last().map_or(0.0, |n| {
        photonscope_figure::font::text_width(&n.to_string(), text_px)
    });
    let labelled = 2.0 * spacing >= widest + 4.0;
    for (&node, &(rank, depth)) in &layout.place {
        let (x, y) = at(rank, depth);
        let (xi, yi) = (x.round() as i32, y.round() as i32);
        let (kind, colour) = match m.get(&node) {
            Some(Mark::Visited) => (MarkKind::Dot, TREE_VISITED),
            Some(Mark::Pruned) => (MarkKind::Square, TREE_PRUNED),
            Some(Mark::Deferred) => (MarkKind::Dot, TREE_DEFERRED),
            None => (MarkKind::Dot, TREE_LATER),
        };
        c.mark(kind, xi, yi, r, colour);
        // Every other in-order rank is a row apart from its neighbours, so numbers
        // alternate above and below the node.
        if labelled {
            let dy = if rank % 2 == 0 { -text_px - 4.0 } else { 4.0 };
            c.text(
                &node.to_string(),
                x + r as f32 + 2.0,
                y + dy,
                text_px,
                WHITE,
            );
        }
    }
    for node in &current {
        if let Some(&(rank, depth)) = layout.place.get(node) {
            let (x, y) = at(rank, depth);
            c.mark(
                MarkKind::Ring,
                x.round() as i32,
                y.round() as i32,
                r + 4,
                TREE_CURRENT,
            );
            // The current node is numbered even where the others cannot be (not a
            // group's many, whose numbers would fall on each other).
            if !labelled && current.len() <= 2 {
                let t = node.to_string();
                let tw = photonscope_figure::font::text_width(&t, text_px);
                let lx = (x + r as f32 + 6.0).min(w as f32 - tw - 2.0);
                c.text(&t, lx, y - text_px - 6.0, text_px, WHITE);
            }
        }
    }
    Some(c)
}

//! `query`: one kd-tree search, step by step — every node visited, every subtree
//! pruned with the numbers that pruned it, every heap insert and eviction — run by the
//! renderer's own `PhotonMap::locate` with a recorder attached.

use super::dump::{axis_name, Ortho};
use super::json::{num, obj, vec3};
use super::text::{sig, v3, Names};
use crate::error::Result;
use crate::inspect::canvas::{Color, WHITE};
use crate::photon::{
    admit, Consider, Found, MapKind, MapStage, NearestHeap, Neighbor, SearchRecorder, Use,
};
use glam::Vec3;
use serde_json::Value;
use std::fmt::Write;

/// One step of a search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// An interior node entered.
    Visit {
        /// Heap index.
        node: u32,
        /// Depth.
        depth: u32,
        /// Split axis.
        axis: u8,
        /// Split coordinate.
        split: f32,
        /// Query coordinate minus split.
        delta: f32,
        /// Whether the left child is searched first.
        left_first: bool,
    },
    /// A subtree skipped.
    Prune {
        /// Root of the skipped subtree.
        node: u32,
        /// Squared distance from the query to the splitting plane.
        delta2: f32,
        /// The squared radius it was compared with.
        r2: f32,
    },
    /// A photon tested.
    Consider {
        /// Heap index.
        node: u32,
        /// Squared distance.
        d2: f32,
        /// What happened.
        outcome: Consider,
        /// Squared radius after the test.
        r2: f32,
    },
}

/// Keeps every step.
#[derive(Clone, Debug, Default)]
pub struct SearchLog {
    /// The steps, in order.
    pub steps: Vec<Step>,
}

impl SearchRecorder for SearchLog {
    const ENABLED: bool = true;
    fn visit(&mut self, node: u32, depth: u32, axis: u8, split: f32, delta: f32, left_first: bool) {
        self.steps.push(Step::Visit {
            node,
            depth,
            axis,
            split,
            delta,
            left_first,
        });
    }
    fn prune(&mut self, node: u32, delta2: f32, r2: f32) {
        self.steps.push(Step::Prune { node, delta2, r2 });
    }
    fn consider(&mut self, node: u32, d2: f32, outcome: Consider, r2: f32) {
        self.steps.push(Step::Consider {
            node,
            d2,
            outcome,
            r2,
        });
    }
}

/// A recorded search.
pub struct Query {
    /// Map searched.
    pub map: MapKind,
    /// Query point.
    pub p: Vec3,
    /// Query normal, when photons are tested against a surface.
    pub normal: Option<Vec3>,
    /// Photons wanted.
    pub n: usize,
    /// Maximum radius.
    pub max_radius: f32,
    /// Which photons may be used.
    pub use_photons: Use,
    /// The steps.
    pub steps: Vec<Step>,
    /// The outcome.
    pub found: Found,
    /// The photons found, nearest first.
    pub photons: Vec<Neighbor>,
}

/// Runs one recorded search in `stage`'s map.
pub fn run_query(
    stage: &MapStage,
    map: MapKind,
    p: Vec3,
    normal: Option<Vec3>,
    n: usize,
    max_radius: f32,
    use_photons: Use,
) -> Query {
    let mut log = SearchLog::default();
    let mut heap = NearestHeap::new();
    let found = stage.map.locate(
        p,
        n,
        max_radius * max_radius,
        |ph| normal.and_then(|nn| admit(ph, nn, use_photons)),
        &mut heap,
        &mut log,
    );
    Query {
        map,
        p,
        normal,
        n,
        max_radius,
        use_photons,
        steps: log.steps,
        found,
        photons: heap.sorted(),
    }
}

fn subtree_size(node: u32, len: usize) -> usize {
    // Count the nodes of the complete-tree subtree rooted at `node`.
    let (mut lo, mut hi, mut count) = (node as usize, node as usize, 0usize);
    while lo < len {
        count += hi.min(len - 1) - lo + 1;
        lo = 2 * lo + 1;
        hi = 2 * hi + 2;
    }
    count
}

/// The search as text.
pub fn to_text(q: &Query, stage: &MapStage, names: &Names) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "search of the {} map ({} photons) for the n = {} nearest photons to {} within radius {}{}",
        q.map.name(),
        stage.map.len(),
        q.n,
        v3(q.p),
        sig(q.max_radius as f64),
        match q.normal {
            Some(n) => format!(
                ", surface normal {} (photons from behind or from other surfaces are refused)",
                v3(n)
            ),
            None => String::new(),
        }
    );
    let _ = writeln!(
        out,
        "the search radius starts at the maximum: r² = {}",
        sig((q.max_radius * q.max_radius) as f64)
    );
    let mut held = 0usize;
    let mut at = 0u32;
    for s in &q.steps {
        match *s {
            Step::Visit {
                node,
                depth,
                axis,
                split,
                delta,
                left_first,
            } => {
                at = depth;
                let (near, far) = if left_first {
                    (2 * node + 1, 2 * node + 2)
                } else {
                    (2 * node + 2, 2 * node + 1)
                };
                let _ = writeln!(
                    out,
                    "{}node {node} (depth {depth}): splits {} at {}; query {} − split = {} → search node {near} first, keep node {far} for later with plane distance² {}",
                    "  ".repeat(depth.min(30) as usize),
                    axis_name(Some(axis)),
                    sig(split as f64),
                    axis_name(Some(axis)),
                    sig(delta as f64),
                    sig((delta * delta) as f64)
                );
            }
            Step::Prune { node, delta2, r2 } => {
                let _ = writeln!(
                    out,
                    "  prune node {node} and its subtree of {} photon{}: plane distance² {} ≥ r² {}",
                    subtree_size(node, stage.map.len()),
                    if subtree_size(node, stage.map.len()) == 1 { "" } else { "s" },
                    sig(delta2 as f64),
                    sig(r2 as f64)
                );
            }
            Step::Consider {
                node,
                d2,
                outcome,
                r2,
            } => {
                let what = match outcome {
                    Consider::Outside => continue,
                    Consider::Rejected(why) => format!("refused ({})", why.name()),
                    Consider::Inserted => {
                        held += 1;
                        if held == q.n {
                            format!("inserted; the heap is full, so r² shrinks to the farthest held: {}", sig(r2 as f64))
                        } else {
                            format!("inserted ({held} held)")
                        }
                    }
                    Consider::Evicting(e) => format!(
                        "inserted, evicting photon at node {} (d² {}); r² is now {}",
                        e.index,
                        sig(e.d2 as f64),
                        sig(r2 as f64)
                    ),
                };
                let _ = writeln!(
                    out,
                    "{}  photon at node {node}: d² = {} → {what}",
                    "  ".repeat(at.min(30) as usize),
                    sig(d2 as f64)
                );
            }
        }
    }
    let outside = q
        .steps
        .iter()
        .filter(|s| {
            matches!(
                s,
                Step::Consider {
                    outcome: Consider::Outside,
                    ..
                }
            )
        })
        .count();
    let visits = q
        .steps
        .iter()
        .filter(|s| matches!(s, Step::Consider { .. }))
        .count();
    let prunes = q
        .steps
        .iter()
        .filter(|s| matches!(s, Step::Prune { .. }))
        .count();
    let _ = writeln!(
        out,
        "\n{visits} photons tested ({outside} farther than the radius at the time), {prunes} subtrees pruned, {} of {} photons never looked at",
        stage.map.len().saturating_sub(visits),
        stage.map.len()
    );
    let _ = writeln!(
        out,
        "result: {} photons, r = {} ({})",
        q.found.count,
        sig(q.found.r2.sqrt() as f64),
        if q.found.bound == crate::photon::Bound::Count {
            "n reached"
        } else {
            "maximum radius reached"
        }
    );
    let _ = writeln!(
        out,
        "  {:>4} {:>8} {:>8} {:>9} {:>10}  position",
        "rank", "node", "photon", "emission", "distance"
    );
    for (i, nb) in q.photons.iter().enumerate() {
        let (stored, emission) = names.photon(q.map, nb.index);
        let _ = writeln!(
            out,
            "  {:>4} {:>8} {:>8} {:>9} {:>10}  {}",
            i + 1,
            nb.index,
            stored,
            emission,
            sig(nb.d2.sqrt() as f64),
            v3(stage.map.get(nb.index).position())
        );
    }
    out
}

/// The search as JSON.
pub fn to_json(q: &Query, names: &Names) -> Value {
    let steps: Vec<Value> = q
        .steps
        .iter()
        .map(|s| match *s {
            Step::Visit {
                node,
                depth,
                axis,
                split,
                delta,
                left_first,
            } => obj([
                ("step", Value::from("visit")),
                ("node", Value::from(node)),
                ("depth", Value::from(depth)),
                ("axis", Value::from(axis_name(Some(axis)))),
                ("split", num(split as f64)),
                ("delta", num(delta as f64)),
                (
                    "first",
                    Value::from(if left_first {
                        2 * node + 1
                    } else {
                        2 * node + 2
                    }),
                ),
            ]),
            Step::Prune { node, delta2, r2 } => obj([
                ("step", Value::from("prune")),
                ("node", Value::from(node)),
                ("plane_distance2", num(delta2 as f64)),
                ("r2", num(r2 as f64)),
            ]),
            Step::Consider {
                node,
                d2,
                outcome,
                r2,
            } => {
                let (what, evicted) = match outcome {
                    Consider::Outside => ("outside".to_string(), -1i64),
                    Consider::Rejected(w) => (format!("rejected_{}", w.name()), -1),
                    Consider::Inserted => ("inserted".to_string(), -1),
                    Consider::Evicting(e) => ("inserted_evicting".to_string(), e.index as i64),
                };
                obj([
                    ("step", Value::from("consider")),
                    ("node", Value::from(node)),
                    ("d2", num(d2 as f64)),
                    ("outcome", Value::from(what)),
                    ("evicted", Value::from(evicted)),
                    ("r2", num(r2 as f64)),
                ])
            }
        })
        .collect();
    let photons: Vec<Value> = q
        .photons
        .iter()
        .map(|nb| {
            let (stored, emission) = names.photon(q.map, nb.index);
            obj([
                ("node", Value::from(nb.index)),
                ("photon", Value::from(stored)),
                ("emission", Value::from(emission)),
                ("distance", num(nb.d2.sqrt() as f64)),
            ])
        })
        .collect();
    obj([
        ("schema_version", Value::from(super::dump::SCHEMA_VERSION)),
        ("map", Value::from(q.map.name())),
        ("point", vec3(q.p)),
        ("has_normal", Value::from(q.normal.is_some())),
        ("normal", vec3(q.normal.unwrap_or_default())),
        ("n", Value::from(q.n)),
        ("max_radius", num(q.max_radius as f64)),
        (
            "uses",
            Value::from(if q.use_photons == Use::IndirectOnly {
                "indirect photons only"
            } else {
                "all photons"
            }),
        ),
        ("r", num(q.found.r2.sqrt() as f64)),
        ("found", Value::from(q.found.count)),
        ("bound", Value::from(q.found.bound.name())),
        ("steps", Value::Array(steps)),
        ("photons", Value::Array(photons)),
    ])
}

/// query-xy.png, query-xz.png, query-yz.png: the search over the orthographic kd-tree
/// views: cells of visited nodes outlined, pruned subtrees shaded, found photons bright.
pub fn pictures(q: &Query, stage: &MapStage) -> Result<Vec<(String, Vec<u8>)>> {
    let nodes = stage.map.nodes();
    let bounds = stage.map.bounds();
    let mut files = Vec::new();
    for (name, a, b) in [
        ("query-xy.png", 0, 1),
        ("query-xz.png", 0, 2),
        ("query-yz.png", 1, 2),
    ] {
        let mut o = Ortho::new(bounds, a, b)?;
        for ph in stage.map.photons() {
            o.photon(ph.position(), Color(120, 120, 130, 90));
        }
        for s in &q.steps {
            if let Step::Prune { node, .. } = s {
                o.fill_cell(&nodes[*node as usize].cell, Color(230, 60, 60, 40));
            }
        }
        for s in &q.steps {
            if let Step::Visit { node, .. } = s {
                o.cell(&nodes[*node as usize].cell, 1.0, Color(90, 220, 120, 160));
            }
        }
        for nb in &q.photons {
            let (x, y) = o.to(stage.map.get(nb.index).position());
            o.canvas
                .dot(x as i32, y as i32, 1, Color::rgb(255, 240, 80));
        }
        let (x, y) = o.to(q.p);
        o.canvas.cross(x as i32, y as i32, 5, WHITE);
        let r = o.scale(q.found.r2.sqrt());
        let circle: Vec<(f32, f32)> = (0..=64)
            .map(|i| {
                let t = i as f32 / 64.0 * std::f32::consts::TAU;
                (x + r * t.cos(), y + r * t.sin())
            })
            .collect();
        o.canvas.polyline(&circle, false, 1.2, WHITE);
        o.canvas.label(
            &format!(
                "KD-TREE SEARCH: {} PHOTONS FOUND, R = {}",
                q.found.count,
                sig(q.found.r2.sqrt() as f64)
            ),
            6,
            6,
            1,
            WHITE,
        );
        o.canvas.label(
            "GREEN: CELLS VISITED   RED: SUBTREES PRUNED   YELLOW: FOUND",
            6,
            18,
            1,
            WHITE,
        );
        o.axes();
        files.push((name.to_string(), o.canvas.to_png()?));
    }
    Ok(files)
}

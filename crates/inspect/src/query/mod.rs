//! `query`: one photon search step by step. [`search`] records the renderer's own
//! kd-tree search; [`answer`] turns it into the [`QueryAnswer`] model once, with every
//! step's sentence; the text, the JSON, the step pictures and the page render it.
//! Under SPPM the search shown is SPPM's own ([`sppm_answer`]).

pub mod figure;
pub mod model;
pub mod outcome;
pub mod search;
mod sppm;
pub mod tree;

pub use model::{Counts, FoundPhoton, QueryAnswer, StepData, StepView};
pub use search::{run_query, run_query_in_order, subtree_size, Query, SearchOrder, Step};
pub use sppm::sppm_answer;

use crate::dump::model::Axis;
use crate::text::{count_of, plural, Names};
use crate::values::{t3, v3, Num};
use outcome::TestOutcome;
use photonscope_core::photon::{depth_of, Bound, Consider, MapStage, Use};
use std::fmt::Write;

/// The model of a recorded kd-tree search in `stage`'s map.
pub fn answer(q: &Query, stage: &MapStage, names: &Names, method: &str) -> QueryAnswer {
    let len = stage.map.len();
    let steps = step_views(q, len);
    let photons = q
        .photons
        .iter()
        .map(|nb| {
            let (stored, emission) = names.photon(q.map, nb.index);
            FoundPhoton {
                node: nb.index,
                photon: stored,
                emission,
                distance: Num::new(nb.d2.sqrt()),
                position: v3(stage.map.get(nb.index).position()),
                trace: names.trace_command(q.map, emission),
            }
        })
        .collect();
    let mut a = QueryAnswer {
        schema_version: crate::SCHEMA_VERSION,
        scene: names.scene.path.display().to_string(),
        pixel: None,
        method: method.to_string(),
        map: q.map,
        order: q.order,
        point: v3(q.p),
        has_normal: q.normal.is_some(),
        normal: v3(q.normal.unwrap_or_default()),
        n: q.n,
        max_radius: Num::new(q.max_radius),
        uses: uses_name(q.use_photons).to_string(),
        r: Num::new(q.found.r2.sqrt()),
        found: q.found.count,
        bound: q.found.bound,
        evicted: 0,
        counts: counts(&steps, len),
        header: Vec::new(),
        steps,
        result: Vec::new(),
        photons,
        photon_map: None,
    };
    a.evicted = a.counts.evicted;
    a.header = header(&a, len, q.order);
    a.result = result(&a, len, names);
    if len == 0 {
        a.result.push(format!(
            "the {} map is empty{}",
            a.map,
            stage
                .note
                .clone()
                .map(|n| format!(": {n}"))
                .unwrap_or_default()
        ));
    }
    a
}

/// The model's steps of a recorded search in a map of `len` photons, each with its
/// sentence (what the text, the JSON and the step pictures' notes show).
pub fn step_views(q: &Query, len: usize) -> Vec<StepView> {
    let mut held = 0usize;
    q.steps
        .iter()
        .map(|s| step_view(q, s, len, &mut held))
        .collect()
}

/// "indirect photons only" or "all photons".
pub(crate) fn uses_name(u: Use) -> &'static str {
    if u == Use::IndirectOnly {
        "indirect photons only"
    } else {
        "all photons"
    }
}

/// The counts of a search's steps.
pub(crate) fn counts(steps: &[StepView], len: usize) -> Counts {
    let mut c = Counts::default();
    for s in steps {
        match &s.data {
            StepData::Visit { .. } => c.visits += 1,
            StepData::Prune { .. } => c.pruned += 1,
            StepData::Defer { .. } => c.deferred += 1,
            StepData::Resume { .. } => c.resumed += 1,
            StepData::Scan { .. } => c.scanned += 1,
            StepData::Consider { outcome, .. } => {
                c.tested += 1;
                match outcome {
                    TestOutcome::Outside => c.outside += 1,
                    TestOutcome::Inserted => c.inserted += 1,
                    TestOutcome::InsertedEvicting => {
                        c.inserted += 1;
                        c.evicted += 1;
                    }
                    TestOutcome::RejectedBehind
                    | TestOutcome::RejectedNormal
                    | TestOutcome::RejectedExcluded => c.refused += 1,
                }
            }
        }
    }
    c.never_looked_at = len.saturating_sub(c.tested);
    c
}

/// What is searched for, and in which order.
fn header(a: &QueryAnswer, len: usize, order: SearchOrder) -> Vec<String> {
    vec![
        format!(
            "search of the {} map ({}) for the n = {} nearest photons to {} within radius {}{}",
            a.map,
            plural(len as u64, "photon"),
            a.n,
            t3(&a.point),
            a.max_radius,
            if a.has_normal {
                format!(
                    ", surface normal {} (photons from behind or from other surfaces are refused)",
                    t3(&a.normal)
                )
            } else {
                String::new()
            }
        ),
        format!(
            "order: {} (--order {} shows the other; both find the same photons)",
            order.describe(),
            match order {
                SearchOrder::Book => "renderer",
                SearchOrder::Renderer | SearchOrder::SppmGrid => "book",
            }
        ),
        format!(
            "the search radius starts at the maximum: r² = {}{}",
            Num::new(a.max_radius.get() * a.max_radius.get()),
            match order {
                SearchOrder::Book => " (the book's d²)",
                SearchOrder::Renderer | SearchOrder::SppmGrid => "",
            }
        ),
    ]
}

/// One step's data and sentence; `held` counts the photons held so far.
fn step_view(q: &Query, s: &Step, len: usize, held: &mut usize) -> StepView {
    let bound = match q.order {
        SearchOrder::Renderer | SearchOrder::SppmGrid => "cell distance²",
        SearchOrder::Book => "plane distance²",
    };
    // The book calls the squared search radius d².
    let radius2 = match q.order {
        SearchOrder::Renderer | SearchOrder::SppmGrid => "r²",
        SearchOrder::Book => "d²",
    };
    let with_parent = |node: u32| match q.order {
        SearchOrder::Renderer if node > 0 => format!(" with node {}'s photon", (node - 1) / 2),
        _ => String::new(),
    };
    let (data, node, text) = match *s {
        Step::Visit {
            node,
            depth,
            axis,
            split,
            delta,
            left_first,
        } => {
            let (data, text) = visit_view(node, depth, axis, split, delta, left_first);
            (data, node, text)
        }
        Step::Defer { node, d2 } => {
            let d2 = Num::new(d2);
            let text = match q.order {
                SearchOrder::Book => format!(
                    "node {node}, on the far side (plane distance² {d2}), waits until the near child's subtree is searched"
                ),
                _ => format!("keep node {node}{} for later: {bound} {d2}", with_parent(node)),
            };
            (StepData::Defer { node, d2 }, node, text)
        }
        Step::Resume { node, delta2, r2 } => {
            let (b, r2, photons) = (Num::new(delta2), Num::new(r2), subtree_size(node, len));
            let text = format!(
                "back to the far child, node {node} ({}): {bound} {b} < d² {r2}, so it is searched",
                plural(photons as u64, "photon")
            );
            let data = StepData::Resume {
                node,
                photons,
                bound_d2: b,
                r2,
            };
            (data, node, text)
        }
        Step::Prune { node, delta2, r2 } => {
            let (b, r2, photons) = (Num::new(delta2), Num::new(r2), subtree_size(node, len));
            let text = format!(
                "prune node {node} and its subtree of {}{}: {bound} {b} ≥ {radius2} {r2}",
                plural(photons as u64, "photon"),
                with_parent(node)
            );
            let data = StepData::Prune {
                node,
                photons,
                bound_d2: b,
                r2,
            };
            (data, node, text)
        }
        Step::Scan { node } => {
            let photons = subtree_size(node, len);
            let text = format!(
                "read the subtree of node {node} ({}) level by level",
                plural(photons as u64, "photon")
            );
            (StepData::Scan { node, photons }, node, text)
        }
        Step::Consider {
            node,
            d2,
            outcome,
            r2,
        } => {
            let (data, text) = consider_view(node, d2, outcome, r2, q.n, held);
            (data, node, text)
        }
    };
    StepView {
        data,
        indent: depth_of(node as usize).min(30),
        text,
    }
}

/// A node visit's data and sentence: its splitting plane, the query's side of it and
/// the child searched first.
fn visit_view(
    node: u32,
    depth: u32,
    axis: u8,
    split: f32,
    delta: f32,
    left_first: bool,
) -> (StepData, String) {
    let first = if left_first {
        2 * node + 1
    } else {
        2 * node + 2
    };
    let (axis, split, delta) = (Axis::of(Some(axis)), Num::new(split), Num::new(delta));
    let text = format!(
        "node {node} (depth {depth}): splits {axis} at {split}; query {axis} − split = {delta} → node {first} first"
    );
    let data = StepData::Visit {
        node,
        depth,
        axis,
        split,
        delta,
        first,
    };
    (data, text)
}

/// A photon test's data and sentence.
pub(crate) fn consider_view(
    node: u32,
    d2: f32,
    outcome: Consider,
    r2: f32,
    n: usize,
    held: &mut usize,
) -> (StepData, String) {
    let (d2, r2) = (Num::new(d2), Num::new(r2));
    let (evicted, what) = match outcome {
        Consider::Outside => (-1, format!("not closer than r (r² = {r2})")),
        Consider::Rejected(why) => (-1, format!("refused ({})", why.name())),
        Consider::Inserted => {
            *held += 1;
            let what = if *held == n {
                format!("inserted; the heap is full, so r² shrinks to the farthest held: {r2}")
            } else {
                format!("inserted ({held} held)")
            };
            (-1, what)
        }
        Consider::Evicting(e) => (
            e.index as i64,
            format!(
                "inserted, evicting photon at node {} (d² {}); r² is now {r2}",
                e.index,
                Num::new(e.d2)
            ),
        ),
    };
    let text = format!("  photon at node {node}: d² = {d2} → {what}");
    let data = StepData::Consider {
        node,
        d2,
        outcome: TestOutcome::of(outcome),
        evicted,
        r2,
    };
    (data, text)
}

/// The totals and the photons found.
fn result(a: &QueryAnswer, len: usize, names: &Names) -> Vec<String> {
    let c = &a.counts;
    let mut out = vec![
        String::new(),
        format!(
            "{} ({} farther than the radius at the time, {} refused), {} taken into the heap ({} pushed out later), {} pruned, {} deferred{}, {} of {} never looked at",
            count_of(c.tested as u64, "photon tested", "photons tested"),
            c.outside,
            c.refused,
            c.inserted,
            c.evicted,
            plural(c.pruned as u64, "subtree"),
            c.deferred,
            if a.order == SearchOrder::Book {
                format!(" ({} searched after all)", c.resumed)
            } else {
                String::new()
            },
            c.never_looked_at,
            len
        ),
        format!(
            "result: {}, r = {} ({})",
            plural(a.found as u64, "photon"),
            a.r,
            if a.bound == Bound::Count {
                "n reached"
            } else {
                "maximum radius reached"
            }
        ),
    ];
    out.push(
        format!(
            "  {:>4} {:>8} {:>8} {:>9} {:>10}  {:<34}  {}",
            "rank",
            "node",
            "photon",
            "emission",
            "distance",
            "position",
            names.trace_column()
        )
        .trim_end()
        .to_string(),
    );
    for (i, p) in a.photons.iter().enumerate() {
        out.push(
            format!(
                "  {:>4} {:>8} {:>8} {:>9} {:>10}  {:<34}  {}",
                i + 1,
                p.node,
                p.photon,
                p.emission,
                p.distance.to_string(),
                t3(&p.position),
                p.trace
                    .strip_prefix(names.trace.as_str())
                    .map_or(p.trace.as_str(), str::trim)
            )
            .trim_end()
            .to_string(),
        );
    }
    if !a.photons.is_empty() {
        out.push(names.trace_note());
    }
    out
}

/// The search as text: the header, every step (a run of three or more consecutive
/// tests farther than r folded into one counted line, in the book's order only a run
/// at one depth), the result.
pub fn to_text(a: &QueryAnswer) -> String {
    let mut out = String::new();
    for l in &a.header {
        let _ = writeln!(out, "{l}");
    }
    let outside = |s: &StepView| matches!(&s.data, StepData::Consider { outcome, .. } if *outcome == TestOutcome::Outside);
    let mut i = 0;
    while i < a.steps.len() {
        let s = &a.steps[i];
        // In the book's order the indentation is the recursion (a node's photon is
        // tested after its children), so a folded run keeps to one depth there.
        let any_depth = a.order != SearchOrder::Book;
        let run = a.steps[i..]
            .iter()
            .take_while(|t| outside(t) && (any_depth || t.indent == s.indent))
            .count();
        if run >= 3 {
            let nodes: Vec<String> = a.steps[i..i + run]
                .iter()
                .map(|s| match &s.data {
                    StepData::Consider { node, .. } => node.to_string(),
                    _ => String::new(),
                })
                .collect();
            let _ = writeln!(
                out,
                "{}  {} photons tested not closer than r: nodes {} (--json lists each)",
                "  ".repeat(s.indent as usize),
                run,
                nodes.join(", ")
            );
            i += run;
            continue;
        }
        let _ = writeln!(out, "{}{}", "  ".repeat(s.indent as usize), s.text);
        i += 1;
    }
    for l in &a.result {
        let _ = writeln!(out, "{l}");
    }
    out
}

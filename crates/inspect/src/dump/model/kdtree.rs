//! kdtree.json's model: each map's balanced kd-tree, its shape, its top levels with
//! the photons on each side of every split, and its nodes in heap order.

use super::stride;
use crate::json::Listing;
use crate::values::{v3, Num, Num3};
use photonscope_core::geometry::Aabb;
use photonscope_core::photon::{MapStage, NodeInfo};
use schemars::JsonSchema;
use serde::Serialize;

/// Levels whose nodes kdtree.json details with their photon counts on each side.
pub const DETAILED_LEVELS: u32 = 4;

/// kdtree.json.
#[derive(Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KdtreeFile<'a> {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// How the heap is laid out.
    pub layout: String,
    /// The global map's tree.
    pub global: TreeDump<'a>,
    /// The caustic map's tree.
    pub caustic: TreeDump<'a>,
}

/// One map's tree.
#[derive(Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TreeDump<'a> {
    /// Its shape and size.
    #[serde(flatten)]
    pub summary: TreeSummary,
    /// Which nodes are listed, in words.
    pub listing: String,
    /// Nodes listed.
    pub listed: usize,
    /// The nodes of the top `DETAILED_LEVELS` levels, with the photons on each side.
    pub top_levels: Vec<TopNode>,
    /// The listed nodes, in heap order.
    pub heap: Listing<'a, NodeRecord>,
}

/// A tree's size, depth, and how balanced it is.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TreeSummary {
    /// Nodes (one per stored photon).
    pub nodes: usize,
    /// Levels.
    pub depth: u32,
    /// The least depth any binary tree of this many nodes has, ⌊log2 n⌋ + 1.
    pub optimal_depth: u32,
    /// Nodes without children.
    pub leaves: usize,
    /// The shallowest leaf's depth (the root is 0).
    pub min_leaf_depth: u32,
    /// The deepest leaf's depth.
    pub max_leaf_depth: u32,
    /// Nodes below the root's splitting plane (its left subtree).
    pub root_left_subtree: usize,
    /// Nodes above it (its right subtree).
    pub root_right_subtree: usize,
    /// Nodes at each depth.
    pub nodes_per_level: Vec<u64>,
    /// Splits along each axis.
    pub splits_per_axis: AxisCounts,
    /// Bytes one stored photon takes in the tree.
    pub bytes_per_photon: usize,
    /// Bytes the tree takes.
    pub memory_bytes: usize,
    /// The box around every photon.
    pub bounds: Cell,
}

/// A count per axis.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AxisCounts {
    /// Along x.
    pub x: usize,
    /// Along y.
    pub y: usize,
    /// Along z.
    pub z: usize,
}

/// An axis-aligned box.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Cell {
    /// Its least corner.
    pub min: Num3,
    /// Its greatest corner.
    pub max: Num3,
}

/// A node's split axis.
#[derive(Serialize, serde::Deserialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Split by a plane x = split.
    X,
    /// Split by a plane y = split.
    Y,
    /// Split by a plane z = split.
    Z,
    /// No children: splits nothing.
    Leaf,
}

/// One node of the heap.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NodeRecord {
    /// Its heap index (children 2i + 1 and 2i + 2).
    pub index: u32,
    /// Its depth (the root is 0).
    pub depth: u32,
    /// Its split axis.
    pub axis: Axis,
    /// The photon's coordinate along the axis, the splitting plane (0 for a leaf).
    pub split: Num,
    /// The stored index (emission order) of its photon; -1 for none.
    pub photon: i64,
    /// The region of space its subtree covers.
    pub cell: Cell,
}

/// A node of the top levels, with the photons on each side of its plane.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TopNode {
    /// Its heap index.
    pub index: u32,
    /// Its depth.
    pub depth: u32,
    /// Its split axis.
    pub axis: Axis,
    /// Its splitting plane's coordinate (0 for a leaf).
    pub split: Num,
    /// The stored index of its photon; -1 for none.
    pub photon: i64,
    /// Photons in its subtree, its own included.
    pub photons_in_cell: usize,
    /// Photons in its left subtree (below the plane).
    pub photons_below: usize,
    /// Photons in its right subtree (above the plane).
    pub photons_above: usize,
}

impl Axis {
    /// The axis of `a` (`None`: a leaf).
    pub fn of(a: Option<u8>) -> Self {
        match a {
            Some(0) => Axis::X,
            Some(1) => Axis::Y,
            Some(2) => Axis::Z,
            _ => Axis::Leaf,
        }
    }

    /// Its name: "x", "y", "z" or "leaf".
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::Leaf => "leaf",
        }
    }
}

impl std::fmt::Display for Axis {
    /// Its name, as the JSON and the text write it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Cell {
    /// The cell of box `c`.
    pub fn of(c: &Aabb) -> Self {
        Cell {
            min: v3(c.min),
            max: v3(c.max),
        }
    }
}

/// A node's split value; a leaf splits nothing, so its split is written as 0.
fn split_of(n: &NodeInfo) -> Num {
    Num::new(if n.axis.is_some() { n.split } else { 0.0 })
}

/// The stored index of the photon at heap index `i`, or -1.
fn photon_at(m: &MapStage, i: usize) -> i64 {
    m.order.get(i).map_or(-1, |&p| p as i64)
}

impl NodeRecord {
    /// The record of node `n` of map stage `m`.
    pub fn of(m: &MapStage, n: &NodeInfo) -> Self {
        NodeRecord {
            index: n.index,
            depth: n.depth,
            axis: Axis::of(n.axis),
            split: split_of(n),
            photon: photon_at(m, n.index as usize),
            cell: Cell::of(&n.cell),
        }
    }
}

/// The number of nodes in each node's subtree (heap layout: children 2i + 1, 2i + 2).
pub fn subtree_sizes(n: usize) -> Vec<usize> {
    let mut size = vec![1usize; n];
    for i in (0..n).rev() {
        for c in [2 * i + 1, 2 * i + 2] {
            if c < n {
                size[i] += size[c];
            }
        }
    }
    size
}

impl TreeSummary {
    /// The summary of map stage `m`'s tree, whose nodes are `nodes`.
    pub fn of(m: &MapStage, nodes: &[NodeInfo]) -> Self {
        let n = nodes.len();
        // The depth measured on the nodes, against the least depth any binary tree of n
        // nodes can have, ⌊log2 n⌋ + 1: equal for a balanced tree.
        let depth = nodes.iter().map(|x| x.depth + 1).max().unwrap_or(0);
        let mut levels = vec![0u64; depth as usize];
        let (mut min_leaf, mut max_leaf, mut leaves) = (u32::MAX, 0, 0);
        for node in nodes {
            levels[node.depth as usize] += 1;
            if node.axis.is_none() {
                leaves += 1;
                min_leaf = min_leaf.min(node.depth);
                max_leaf = max_leaf.max(node.depth);
            }
        }
        let root_left = photonscope_core::photon::left_subtree_size(n);
        let axes = [0u8, 1, 2].map(|a| nodes.iter().filter(|x| x.axis == Some(a)).count());
        TreeSummary {
            nodes: n,
            depth,
            optimal_depth: usize::BITS - n.leading_zeros(),
            leaves,
            min_leaf_depth: if leaves > 0 { min_leaf } else { 0 },
            max_leaf_depth: max_leaf,
            root_left_subtree: root_left,
            root_right_subtree: n.saturating_sub(root_left + 1),
            nodes_per_level: levels,
            splits_per_axis: AxisCounts {
                x: axes[0],
                y: axes[1],
                z: axes[2],
            },
            bytes_per_photon: std::mem::size_of::<photonscope_core::photon::Photon>(),
            memory_bytes: m.map.memory_bytes(),
            bounds: Cell::of(&m.map.bounds()),
        }
    }
}

/// The nodes of the top `DETAILED_LEVELS` levels: axis, split, and the photons on
/// each side, so that the median choice can be followed.
pub fn top_levels(m: &MapStage, nodes: &[NodeInfo]) -> Vec<TopNode> {
    let size = subtree_sizes(nodes.len());
    let at = |i: usize| size.get(i).copied().unwrap_or(0);
    nodes
        .iter()
        .filter(|n| n.depth < DETAILED_LEVELS)
        .map(|n| {
            let i = n.index as usize;
            TopNode {
                index: n.index,
                depth: n.depth,
                axis: Axis::of(n.axis),
                split: split_of(n),
                photon: photon_at(m, i),
                photons_in_cell: at(i),
                photons_below: at(2 * i + 1),
                photons_above: at(2 * i + 2),
            }
        })
        .collect()
}

impl<'a> TreeDump<'a> {
    /// The dump of map stage `m`'s tree (nodes `nodes`), listing at most `dump_limit`
    /// nodes.
    pub fn of(m: &'a MapStage, nodes: &'a [NodeInfo], dump_limit: usize) -> Self {
        let every = stride(nodes.len(), dump_limit);
        // Heap order is breadth-first: when the tree has more than dump_limit nodes, the
        // first ones listed are its top levels, complete.
        let listed = nodes.len().min(dump_limit);
        TreeDump {
            summary: TreeSummary::of(m, nodes),
            listing: if every == 1 {
                "all nodes, in heap order".to_string()
            } else {
                format!("the first {listed} nodes in heap order (the top levels); the tree has more than dump_limit")
            },
            listed,
            top_levels: top_levels(m, nodes),
            heap: Listing::new(nodes[..listed].iter().map(move |n| NodeRecord::of(m, n))),
        }
    }
}

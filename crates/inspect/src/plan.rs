//! The scene's outline seen along one axis: the edges of its surfaces and the outlines
//! of its spheres, projected onto the plot's plane. The backdrop of a top view, so that
//! a photon's path is drawn in the room it crossed rather than in an empty box.

use glam::Vec3;
use photonscope_core::geometry::{Aabb, Shape};
use photonscope_core::scene::Scene;
use std::collections::HashMap;

/// Cosine of the smallest angle between two triangles of one object whose shared edge
/// is drawn: a quad's diagonal (the same plane on both sides) is not an edge of the
/// scene, a box's corner is.
const FEATURE: f32 = 0.866;

/// The outline of a scene.
#[derive(Clone, Debug, Default)]
pub struct Plan {
    /// The scene's bounding box.
    pub bounds: Aabb,
    /// Edges, as their two ends in scene coordinates.
    pub edges: Vec<(Vec3, Vec3)>,
    /// Spheres, as centre and radius.
    pub spheres: Vec<(Vec3, f32)>,
}

impl Plan {
    /// The outline of `scene`: every triangle edge that is an object's boundary or a
    /// fold between its faces (more than 30°), and every sphere. Planes, which have no
    /// edges, are left out.
    pub fn of(scene: &Scene) -> Plan {
        // Edge key: the two ends' bits, smaller first, per object.
        type Key = (u32, [u32; 3], [u32; 3]);
        let bits = |v: Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
        let mut seen: HashMap<Key, (Vec3, Vec3, Vec3, u32)> = HashMap::new();
        let mut order: Vec<Key> = Vec::new();
        let mut spheres = Vec::new();
        for (shape, tag) in scene.geometry.shapes() {
            match shape {
                Shape::Sphere(s) => spheres.push((s.c, s.r)),
                Shape::Triangle(t) => {
                    let v = [t.p0, t.p0 + t.e1, t.p0 + t.e2];
                    let n = t.normal();
                    for (a, b) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
                        let (ka, kb) = (bits(a), bits(b));
                        let key = if ka <= kb {
                            (tag.object, ka, kb)
                        } else {
                            (tag.object, kb, ka)
                        };
                        match seen.get_mut(&key) {
                            Some(e) => {
                                // A second triangle on this edge: a fold if the faces turn.
                                if e.2.dot(n).abs() >= FEATURE {
                                    e.3 = u32::MAX;
                                } else {
                                    e.3 += 1;
                                }
                            }
                            None => {
                                seen.insert(key, (a, b, n, 1));
                                order.push(key);
                            }
                        }
                    }
                }
            }
        }
        let edges = order
            .iter()
            .filter_map(|k| seen.get(k))
            .filter(|e| e.3 != u32::MAX)
            .map(|e| (e.0, e.1))
            .collect();
        Plan {
            bounds: scene.bounds(),
            edges,
            spheres,
        }
    }
}

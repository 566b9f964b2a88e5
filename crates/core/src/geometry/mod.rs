//! Rays and the surfaces they hit: spheres, infinite planes, triangles, and the BVH that
//! finds the nearest of them.
//!
//! [`Geometry`] holds every surface of a scene. Finite primitives (spheres, triangles)
//! live in a bounding volume hierarchy; infinite planes cannot be bounded and are tested
//! one by one after it. Triangles of a smooth mesh keep their vertex normals beside the
//! BVH, and a hit on one carries the interpolated shading normal next to the geometric
//! one ([`SurfaceHit`], [`Normals`]).

mod aabb;
mod bvh;
mod offset;
mod plane;
mod ray;
mod sphere;
mod triangle;

pub use aabb::Aabb;
pub use bvh::Bvh;
pub use offset::offset_origin;
pub use plane::Plane;
pub use ray::Ray;
pub use sphere::Sphere;
pub use triangle::Triangle;

use glam::Vec3;

/// One finite surface the BVH can hold.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// A sphere, hit from outside and from inside.
    Sphere(Sphere),
    /// A triangle, hit from both sides.
    Triangle(Triangle),
}

impl Shape {
    /// The shape's bounding box.
    pub fn bounds(&self) -> Aabb {
        match self {
            Shape::Sphere(s) => s.bounds(),
            Shape::Triangle(t) => t.bounds(),
        }
    }

    /// The nearest intersection with `t` in (0, `t_max`): its distance and unit
    /// geometric normal (outward for spheres, by winding for triangles) and point.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec3, Vec3)> {
        match self {
            Shape::Sphere(s) => s.intersect(ray, t_max),
            Shape::Triangle(t) => t.intersect(ray, t_max),
        }
    }
}

/// Which scene object and material a primitive belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tag {
    /// Index of the scene object (in the scene file's "objects" list, or past its end for
    /// the surfaces of area lights).
    pub object: u32,
    /// Index of the material.
    pub material: u32,
}

/// What a ray hit.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// Distance along the ray (in units of the ray direction's length).
    pub t: f32,
    /// The point hit, reconstructed on the surface.
    pub p: Vec3,
    /// The unit geometric normal as the primitive defines it (not flipped to the ray).
    pub ng: Vec3,
    /// The unit shading normal: the vertex normals of a smooth mesh triangle
    /// interpolated at the hit and turned to `ng`'s side; `ng` itself for every other
    /// surface (spheres, planes, flat triangles), bit for bit.
    pub ns: Vec3,
    /// The object and material hit.
    pub tag: Tag,
}

impl SurfaceHit {
    /// The normal turned to face the side the direction `wo` points to (two-sided
    /// surfaces: the side the ray came from).
    #[inline]
    pub fn facing(&self, wo: Vec3) -> Vec3 {
        if self.ng.dot(wo) < 0.0 {
            -self.ng
        } else {
            self.ng
        }
    }

    /// Whether the hit has a shading normal of its own (a smooth mesh triangle).
    #[inline]
    pub fn is_smooth(&self) -> bool {
        self.ns != self.ng
    }

    /// Both normals turned to the side `wo` points to (see [`Normals`]).
    #[inline]
    pub fn normals(&self, wo: Vec3) -> Normals {
        let ng = self.facing(wo);
        if !self.is_smooth() {
            return Normals { ng, ns: ng };
        }
        let ns = if ng == self.ng { self.ns } else { -self.ns };
        // Near a silhouette `wo` can lie above the surface but below the interpolated
        // normal's hemisphere; no shading frame about ns sees it, so the hit is shaded
        // flat there (a choice: pbrt would shade it black).
        let ns = if ns.dot(wo) > 0.0 { ns } else { ng };
        Normals { ng, ns }
    }
}

/// The two normals of a surface point, both on the side of a given direction (the
/// viewer's, or the one a photon came from).
///
/// With smooth shading (Phong normal interpolation) the geometric normal `ng` and the
/// shading normal `ns` differ. photonscope follows the usual practice (Veach 1997,
/// chapter 5.3; pbrt-v4 section 10.1.1): `ns` is what the BSDF sees (cosine terms,
/// sampling frames, mirror and refraction directions, the photon filter and the
/// irradiance cache's weights), while `ng` decides which side of the surface a
/// direction is on (front or back, entering or leaving glass), where a new ray starts
/// (offsets) and which directions are lost: a direction that the shading frame allows
/// but that points below the geometric surface would leak light through it, and
/// carries nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normals {
    /// Unit geometric normal on the chosen side.
    pub ng: Vec3,
    /// Unit shading normal on the same side (equal to `ng` on flat surfaces).
    pub ns: Vec3,
}

impl Normals {
    /// Both normals equal to `n`: a flat surface.
    #[inline]
    pub fn flat(n: Vec3) -> Self {
        Normals { ng: n, ns: n }
    }

    /// Whether the shading normal differs from the geometric one.
    #[inline]
    pub fn is_smooth(&self) -> bool {
        self.ns != self.ng
    }

    /// Whether direction `d` leaves on the chosen side of the geometric surface.
    #[inline]
    pub fn above(&self, d: Vec3) -> bool {
        d.dot(self.ng) > 0.0
    }

    /// The shading normal when it differs from the geometric one (for explain, trace
    /// and the dumps, which show it only then).
    #[inline]
    pub fn shading(&self) -> Option<Vec3> {
        self.is_smooth().then_some(self.ns)
    }
}

impl From<Vec3> for Normals {
    fn from(n: Vec3) -> Self {
        Normals::flat(n)
    }
}

/// The unit shading normal of triangle `tri` with vertex normals `vn` at point `p` on
/// it: the barycentric interpolation b0 n0 + b1 n1 + b2 n2, normalised, and turned to
/// the side of the triangle's geometric normal `ng` when it points the other way; `ng`
/// where the interpolation vanishes.
#[inline]
pub fn interpolate_normal(tri: &Triangle, vn: &[Vec3; 3], p: Vec3, ng: Vec3) -> Vec3 {
    let [b0, b1, b2] = tri.barycentric(p);
    let [b0, b1, b2] = [b0.clamp(0.0, 1.0), b1.clamp(0.0, 1.0), b2.clamp(0.0, 1.0)];
    match (vn[0] * b0 + vn[1] * b1 + vn[2] * b2).try_normalize() {
        Some(ns) if ns.dot(ng) < 0.0 => -ns,
        Some(ns) => ns,
        None => ng,
    }
}

/// All surfaces of a scene, ready for ray queries.
#[derive(Clone, Debug)]
pub struct Geometry {
    shapes: Vec<Shape>,
    tags: Vec<Tag>,
    /// Per shape, in BVH order: the index into `vertex_normals` of a smooth triangle, or
    /// [`FLAT`]. Empty when no shape is smooth.
    shading: Vec<u32>,
    /// Vertex normals of the smooth triangles.
    vertex_normals: Vec<[Vec3; 3]>,
    bvh: Bvh,
    planes: Vec<(Plane, Tag)>,
}

/// The shading index of a shape without vertex normals.
const FLAT: u32 = u32::MAX;

impl Geometry {
    /// Builds the BVH over `shapes` (with matching `tags`) and keeps `planes` aside.
    pub fn new(shapes: Vec<(Shape, Tag)>, planes: Vec<(Plane, Tag)>) -> Self {
        Self::with_normals(shapes, Vec::new(), planes)
    }

    /// [`Geometry::new`] with vertex normals: `normals` pairs the index of a triangle in
    /// `shapes` with the unit normals of its three vertices (smooth shading); the other
    /// shapes are flat.
    pub fn with_normals(
        shapes: Vec<(Shape, Tag)>,
        normals: Vec<(usize, [Vec3; 3])>,
        planes: Vec<(Plane, Tag)>,
    ) -> Self {
        let (shapes, tags): (Vec<Shape>, Vec<Tag>) = shapes.into_iter().unzip();
        let (bvh, order) = Bvh::build(&shapes);
        let shading = if normals.is_empty() {
            Vec::new()
        } else {
            let mut by_shape = vec![FLAT; shapes.len()];
            for (k, (i, _)) in normals.iter().enumerate() {
                if let Some(slot) = by_shape.get_mut(*i) {
                    *slot = k as u32;
                }
            }
            order.iter().map(|&i| by_shape[i as usize]).collect()
        };
        let vertex_normals = normals.into_iter().map(|(_, n)| n).collect();
        let shapes: Vec<Shape> = order.iter().map(|&i| shapes[i as usize]).collect();
        let tags: Vec<Tag> = order.iter().map(|&i| tags[i as usize]).collect();
        Geometry {
            shapes,
            tags,
            shading,
            vertex_normals,
            bvh,
            planes,
        }
    }

    /// Number of triangles with vertex normals (smooth shading).
    pub fn smooth_count(&self) -> usize {
        self.vertex_normals.len()
    }

    /// Bounds of the finite primitives (empty when there are only planes).
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// The finite primitives with their tags (in the BVH's order), for pictures that
    /// draw the scene's outline.
    pub fn shapes(&self) -> impl Iterator<Item = (&Shape, Tag)> + '_ {
        self.shapes.iter().zip(self.tags.iter().copied())
    }

    /// Number of finite primitives in the BVH.
    pub fn primitive_count(&self) -> usize {
        self.shapes.len()
    }

    /// Number of BVH nodes.
    pub fn bvh_node_count(&self) -> usize {
        self.bvh.node_count()
    }

    /// The nearest surface along `ray` closer than `t_max`.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let mut best: Option<(f32, Vec3, Vec3, Tag, usize)> = None;
        let mut t_best = t_max;
        if let Some((i, t, n, p)) = self.bvh.intersect(&self.shapes, ray, t_best) {
            t_best = t;
            best = Some((t, p, n, self.tags[i], i));
        }
        for (plane, tag) in &self.planes {
            if let Some((t, n, p)) = plane.intersect(ray, t_best) {
                t_best = t;
                best = Some((t, p, n, *tag, usize::MAX));
            }
        }
        best.map(|(t, p, ng, tag, i)| SurfaceHit {
            t,
            p,
            ng,
            ns: self.shading_normal(i, p, ng),
            tag,
        })
    }

    /// The shading normal of shape `i` (in BVH order; `usize::MAX` for a plane) at its
    /// point `p` with geometric normal `ng`.
    #[inline]
    fn shading_normal(&self, i: usize, p: Vec3, ng: Vec3) -> Vec3 {
        let k = self.shading.get(i).copied().unwrap_or(FLAT);
        match (self.shapes.get(i), self.vertex_normals.get(k as usize)) {
            (Some(Shape::Triangle(tri)), Some(vn)) => interpolate_normal(tri, vn, p, ng),
            _ => ng,
        }
    }

    /// Whether any surface lies along `ray` closer than `t_max`.
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.planes
            .iter()
            .any(|(plane, _)| plane.intersect(ray, t_max).is_some())
            || self.bvh.occluded(&self.shapes, ray, t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tag() -> Tag {
        Tag {
            object: 0,
            material: 0,
        }
    }

    #[test]
    fn shading_normal_at_a_vertex_is_that_vertex_normal() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let tri = Triangle::new(a, b, c).unwrap();
        let vn = [
            Vec3::new(-0.3, -0.3, 1.0).normalize(),
            Vec3::new(0.5, 0.0, 1.0).normalize(),
            Vec3::new(0.0, 0.6, 1.0).normalize(),
        ];
        for (k, p) in [a, b, c].into_iter().enumerate() {
            let ns = interpolate_normal(&tri, &vn, p, tri.normal());
            assert!(
                (ns - vn[k]).length() < 1e-6,
                "vertex {k}: {ns} vs {}",
                vn[k]
            );
        }
        // Halfway along an edge: the normalised mean of its two ends.
        let ns = interpolate_normal(&tri, &vn, (a + b) * 0.5, tri.normal());
        assert!((ns - (vn[0] + vn[1]).normalize()).length() < 1e-6);
    }

    #[test]
    fn shading_normal_is_turned_to_the_geometric_side() {
        // Winding gives +z, the vertex normals say −z (tilted): ns is turned to +z.
        let tri = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
        let down = Vec3::new(0.2, 0.0, -1.0).normalize();
        let ns = interpolate_normal(&tri, &[down; 3], Vec3::new(0.2, 0.2, 0.0), Vec3::Z);
        assert!((ns + down).length() < 1e-6 && ns.z > 0.0);
        // Opposite normals cancel at the middle of their edge: ng is used.
        let ns = interpolate_normal(
            &tri,
            &[Vec3::X, Vec3::NEG_X, Vec3::Z],
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::Z,
        );
        assert_eq!(ns, Vec3::Z);
    }

    #[test]
    fn hits_carry_both_normals_and_flat_shapes_only_one() {
        let tri = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
        let flat = Triangle::new(
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
        )
        .unwrap();
        let tilt = Vec3::new(0.6, 0.0, 0.8);
        let g = Geometry::with_normals(
            vec![
                (Shape::Triangle(tri), tag()),
                (Shape::Triangle(flat), tag()),
            ],
            vec![(0, [tilt; 3])],
            Vec::new(),
        );
        assert_eq!(g.smooth_count(), 1);
        let down = Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z);
        let hit = g.intersect(&down, f32::INFINITY).unwrap();
        assert!(hit.is_smooth() && (hit.ns - tilt).length() < 1e-6 && hit.ng == Vec3::Z);
        // Seen from below, both normals turn to −z's side together.
        let n = hit.normals(Vec3::NEG_Z);
        assert_eq!(n.ng, Vec3::NEG_Z);
        assert!((n.ns + tilt).length() < 1e-6);
        // A viewer above ng but below ns's hemisphere is shaded flat.
        let grazing = Vec3::new(-0.9, 0.0, 0.1).normalize();
        assert_eq!(hit.normals(grazing), Normals::flat(Vec3::Z));
        // The flat triangle under it: ns is ng, bit for bit.
        let under = Ray::new(Vec3::new(0.2, 0.2, -0.5), Vec3::NEG_Z);
        let hit = g.intersect(&under, f32::INFINITY).unwrap();
        assert!(!hit.is_smooth() && hit.ns == hit.ng);
        assert_eq!(hit.normals(Vec3::Z), Normals::flat(Vec3::Z));
    }
}

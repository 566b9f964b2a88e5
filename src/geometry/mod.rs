//! Rays and the surfaces they hit: spheres, infinite planes, triangles, and the BVH that
//! finds the nearest of them.
//!
//! [`Geometry`] holds every surface of a scene. Finite primitives (spheres, triangles)
//! live in a bounding volume hierarchy; infinite planes cannot be bounded and are tested
//! one by one after it.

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
}

/// All surfaces of a scene, ready for ray queries.
#[derive(Clone, Debug)]
pub struct Geometry {
    shapes: Vec<Shape>,
    tags: Vec<Tag>,
    bvh: Bvh,
    planes: Vec<(Plane, Tag)>,
}

impl Geometry {
    /// Builds the BVH over `shapes` (with matching `tags`) and keeps `planes` aside.
    pub fn new(shapes: Vec<(Shape, Tag)>, planes: Vec<(Plane, Tag)>) -> Self {
        let (shapes, tags): (Vec<Shape>, Vec<Tag>) = shapes.into_iter().unzip();
        let (bvh, order) = Bvh::build(&shapes);
        let shapes: Vec<Shape> = order.iter().map(|&i| shapes[i as usize]).collect();
        let tags: Vec<Tag> = order.iter().map(|&i| tags[i as usize]).collect();
        Geometry {
            shapes,
            tags,
            bvh,
            planes,
        }
    }

    /// Bounds of the finite primitives (empty when there are only planes).
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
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
        let mut best: Option<(f32, Vec3, Vec3, Tag)> = None;
        let mut t_best = t_max;
        if let Some((i, t, n, p)) = self.bvh.intersect(&self.shapes, ray, t_best) {
            t_best = t;
            best = Some((t, p, n, self.tags[i]));
        }
        for (plane, tag) in &self.planes {
            if let Some((t, n, p)) = plane.intersect(ray, t_best) {
                t_best = t;
                best = Some((t, p, n, *tag));
            }
        }
        best.map(|(t, p, ng, tag)| SurfaceHit { t, p, ng, tag })
    }

    /// Whether any surface lies along `ray` closer than `t_max`.
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.planes
            .iter()
            .any(|(plane, _)| plane.intersect(ray, t_max).is_some())
            || self.bvh.occluded(&self.shapes, ray, t_max)
    }
}

//! Scenes: what the scene file describes, loaded, validated and ready to render.
//!
//! A [`Scene`] is immutable once loaded: geometry with its BVH, materials, lights and
//! camera. The image size, photon counts and the other knobs that the command line may
//! override live beside it in [`Settings`](crate::settings::Settings).

mod load;
pub mod locate;
mod obj;

pub use crate::input::shown_path;
pub use load::{load_scene, load_scene_with, parse_scene};
pub use obj::{load_obj_limited, MAX_OBJ_BYTES};

use crate::camera::Camera;
use crate::geometry::{Aabb, Geometry, Tag};
use crate::light::Light;
use crate::material::Material;
use glam::Vec3;
use std::path::PathBuf;

/// One entry of the scene file's "objects" list, as the debugger names it.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectInfo {
    /// "sphere", "plane", "triangle", "quad", "mesh", or "area light" for a light's surface.
    pub kind: &'static str,
    /// Index into [`Scene::materials`].
    pub material: u32,
    /// Number of primitives the object became (triangles for quads and meshes).
    pub primitives: usize,
}

/// The region that holds a specular object, which caustic photons are aimed at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TargetShape {
    /// A bounding sphere (finite objects).
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
    /// An infinite plane, which fills half of the directions from any point off it.
    Plane {
        /// A point on the plane.
        point: Vec3,
        /// Unit normal.
        normal: Vec3,
    },
}

/// A specular object as a target for caustic photons (Jensen's projection map, in its
/// bounding-sphere form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularTarget {
    /// Object index.
    pub object: u32,
    /// Its bounding region.
    pub shape: TargetShape,
}

/// A loaded scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file it was loaded from.
    pub path: PathBuf,
    /// The camera.
    pub camera: Camera,
    /// Light sources, in file order.
    pub lights: Vec<Light>,
    /// Materials, in name order, followed by one emitter per area light.
    pub materials: Vec<Material>,
    /// Names of [`Scene::materials`] ("light N" for the emitters).
    pub material_names: Vec<String>,
    /// The file's objects, followed by one entry per area light.
    pub objects: Vec<ObjectInfo>,
    /// Number of entries of [`Scene::objects`] that came from the file's "objects".
    pub file_objects: usize,
    /// All surfaces.
    pub geometry: Geometry,
    /// Bounding spheres of the specular objects.
    pub specular_targets: Vec<SpecularTarget>,
    /// Mistakes planted on purpose in the photon pass and the estimates (none in a
    /// loaded scene; `photonscope check`'s tests and measurements set them).
    pub planted: crate::settings::Planted,
}

impl Scene {
    /// The material of a hit.
    #[inline]
    pub fn material(&self, tag: Tag) -> &Material {
        &self.materials[tag.material as usize]
    }

    /// The light whose surface an object is, if it is one.
    pub fn light_of_object(&self, object: u32) -> Option<usize> {
        (object as usize).checked_sub(self.file_objects)
    }

    /// Bounds of the finite geometry together with the lights and the eye, used to size
    /// default radii and orthographic views.
    pub fn bounds(&self) -> Aabb {
        let mut b = self.geometry.bounds();
        for l in &self.lights {
            b = b.with_point(l.center());
        }
        if b.extent().max_element() <= 0.0 {
            // Only planes and a point light: let the eye give the scene its size.
            b = b.with_point(self.camera.eye);
        }
        b
    }

    /// Total emitted power of all lights (per channel).
    pub fn total_power(&self) -> Vec3 {
        self.lights.iter().map(|l| l.power()).sum()
    }
}

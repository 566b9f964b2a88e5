//! The point a shading function is asked about: where it is, its normals, the direction
//! towards the viewer and what the surface is made of. Direct light, the diffuse
//! shading of the eye pass, the indirect light and final gathering take it whole.

use crate::geometry::Normals;
use crate::material::Material;
use glam::Vec3;

/// A surface point x seen from direction `wo`, with its normals on the viewer's side.
#[derive(Clone, Copy, Debug)]
pub struct ShadingPoint<'a> {
    /// The point x.
    pub x: Vec3,
    /// Shading and geometric normals, both on the viewer's side: `ns` for the cosine and
    /// the BRDF, `ng` for sides and ray offsets.
    pub nn: Normals,
    /// The unit direction ω_o from x towards the viewer.
    pub wo: Vec3,
    /// The surface's material.
    pub material: &'a Material,
}

impl<'a> ShadingPoint<'a> {
    /// The point `x` with normals `n` (one normal: a flat surface), seen from `wo`.
    #[inline]
    pub fn new(x: Vec3, n: impl Into<Normals>, wo: Vec3, material: &'a Material) -> Self {
        ShadingPoint {
            x,
            nn: n.into(),
            wo,
            material,
        }
    }

    /// The shading normal, which the photon estimates and the BRDF use.
    #[inline]
    pub fn n(&self) -> Vec3 {
        self.nn.ns
    }
}

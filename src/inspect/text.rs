//! Number and vector formatting shared by the debugger's text output, and the names
//! of scene objects and photons as the debugger prints them.

use crate::material::Rgb;
use crate::photon::{MapKind, PhotonMaps};
use crate::scene::Scene;
use glam::Vec3;

/// A number with 4 significant digits, without exponent for everyday magnitudes.
pub fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return if x.is_nan() {
            "NaN".into()
        } else if x == 0.0 {
            "0".into()
        } else {
            format!("{x}")
        };
    }
    let mag = x.abs().log10().floor() as i32;
    if (-3..6).contains(&mag) {
        let decimals = (3 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// A vector as `(x, y, z)` with 4 significant digits each.
pub fn v3(v: Vec3) -> String {
    format!(
        "({}, {}, {})",
        sig(v.x as f64),
        sig(v.y as f64),
        sig(v.z as f64)
    )
}

/// A colour as `(r, g, b)`.
pub fn c3(c: Rgb) -> String {
    v3(c)
}

/// Names of things in a scene and its photon maps.
pub struct Names<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The maps (built with their traced photons kept).
    pub maps: &'a PhotonMaps,
}

impl Names<'_> {
    /// "object 3 (quad, material white)" or "light 0 (area light)".
    pub fn object(&self, object: u32) -> String {
        if let Some(l) = self.scene.light_of_object(object) {
            return format!("light {l} (area light surface)");
        }
        let o = &self.scene.objects[object as usize];
        format!(
            "object {object} ({}, material {})",
            o.kind,
            self.material(o.material)
        )
    }

    /// A material's name.
    pub fn material(&self, m: u32) -> String {
        self.scene
            .material_names
            .get(m as usize)
            .cloned()
            .unwrap_or_else(|| format!("#{m}"))
    }

    /// (stored index, emission index) of the photon at heap index `heap` of `map`.
    pub fn photon(&self, map: MapKind, heap: u32) -> (u32, u32) {
        let stage = match map {
            MapKind::Global => &self.maps.global,
            MapKind::Caustic => &self.maps.caustic,
        };
        let stored = stage.order.get(heap as usize).copied().unwrap_or(u32::MAX);
        let emission = stage
            .pass
            .photons
            .get(stored as usize)
            .map_or(u32::MAX, |p| p.id);
        (stored, emission)
    }
}

//! Jensen's two-pass method (Jensen 2001, chapter 9): shadow rays, specular recursion,
//! the caustic map, and the indirect light from the global map, read directly or
//! through final gathering.

use super::{photon_shading, Method};
use crate::photon::Use;
use crate::render::{Eye, Shading};
use crate::scene::Scene;
use crate::settings::{MethodName, Planted};

/// The name of [`Jensen`].
pub const NAME: MethodName = MethodName::registered("jensen");

/// Jensen's method.
pub struct Jensen;

impl Method for Jensen {
    fn name(&self) -> MethodName {
        NAME
    }

    fn summary(&self) -> &'static str {
        "Jensen's two-pass method: shadow rays, specular recursion, the caustic map, and final gathering (or the global map read directly)"
    }

    fn shading(&self, scene: &Scene) -> Shading {
        // The global map's direct photons are left out: shadow rays count direct light.
        photon_shading(
            scene,
            Eye::Jensen,
            true,
            Use::IndirectOnly,
            true,
            Planted::default(),
        )
    }

    fn reads_global_map(&self) -> bool {
        true
    }

    fn reads_caustic_map(&self) -> bool {
        true
    }
}

//! An unbiased path tracer with next-event estimation: the reference the photon
//! mappers are measured against. It reads no photon map.

use super::Method;
use crate::photon::Use;
use crate::render::{Eye, Shading};
use crate::scene::Scene;
use crate::settings::MethodName;

/// The path tracer.
pub struct Pathtrace;

impl Method for Pathtrace {
    fn name(&self) -> MethodName {
        MethodName::registered("pathtrace")
    }

    fn summary(&self) -> &'static str {
        "an unbiased path tracer with next-event estimation: the reference"
    }

    fn shading(&self, scene: &Scene) -> Shading {
        Shading {
            eye: Eye::PathTrace,
            final_gathers: false,
            global_photons: Use::All,
            edge_supersamples: false,
            planted: scene.planted,
        }
    }

    fn reads_global_map(&self) -> bool {
        false
    }

    fn reads_caustic_map(&self) -> bool {
        false
    }
}

//! The CS 580 seed's method: the global map read straight at the first diffuse hit
//! (direct photons included), plus the material's ambient term; and the same with the
//! seed's pseudo-code followed exactly, mistakes included.

use super::{photon_shading, Method};
use crate::photon::Use;
use crate::render::{Eye, Shading};
use crate::scene::Scene;
use crate::settings::{MethodName, Planted};

/// The seed's method.
pub struct Seed;

impl Method for Seed {
    fn name(&self) -> MethodName {
        MethodName::registered("seed")
    }

    fn summary(&self) -> &'static str {
        "the CS 580 seed's method: the global map read straight at the first diffuse hit, plus the material's ambient term"
    }

    fn shading(&self, scene: &Scene) -> Shading {
        seed_shading(scene, self.planted())
    }

    fn reads_global_map(&self) -> bool {
        true
    }

    fn reads_caustic_map(&self) -> bool {
        false
    }
}

/// The seed's pseudo-code as written: photon directions normalised from the cube
/// [-1,1]³, f_r = k_d (N·L) and a division by 2π r² ([`Planted::seed_as_written`]).
pub struct SeedAsWritten;

impl Method for SeedAsWritten {
    fn name(&self) -> MethodName {
        MethodName::registered("seed-as-written")
    }

    fn summary(&self) -> &'static str {
        "the seed's pseudo-code exactly as written (2π r², f_r = k_d (N·L), directions from the cube): what `photonscope check` diagnoses by name"
    }

    fn shading(&self, scene: &Scene) -> Shading {
        seed_shading(scene, self.planted())
    }

    fn reads_global_map(&self) -> bool {
        true
    }

    fn reads_caustic_map(&self) -> bool {
        false
    }

    fn planted(&self) -> Planted {
        Planted::seed_as_written()
    }
}

/// Both seed methods' shading: every photon of the global map, no final gathering, no
/// edge supersampling.
fn seed_shading(scene: &Scene, planted: Planted) -> Shading {
    photon_shading(
        scene,
        Eye::GlobalMapAndAmbient,
        false,
        Use::All,
        false,
        planted,
    )
}

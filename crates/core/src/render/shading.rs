//! What the eye pass computes, as a render method sets it up.
//!
//! The eye pass never asks which method it runs: a method's implementation
//! (`crate::method`) says what its pixels are as a [`Shading`], and the eye pass reads
//! that. So the passes below the registry hold no list of methods.

use crate::photon::Use;
use crate::settings::Planted;

/// The eye path a pixel sample follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Eye {
    /// Jensen's split at a diffuse hit: direct light by shadow rays, the caustic map,
    /// and the indirect light from the global map (read directly or through final
    /// gathering); mirrors and glass followed by recursion.
    Jensen,
    /// The CS 580 seed's: the global map read straight at the first diffuse hit (its
    /// direct photons included), plus the material's ambient term.
    GlobalMapAndAmbient,
    /// A path tracer with next-event estimation.
    PathTrace,
    /// One iteration of stochastic progressive photon mapping: the eye path to its
    /// visible point, with the light found there without photons (the photons' part
    /// needs every pixel, so the frame is the method's own).
    SppmVisible,
}

/// What the eye pass of one method computes: its eye path and what that path reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shading {
    /// The eye path.
    pub eye: Eye,
    /// Whether it final-gathers where `--final-gather` is above 0 (through the
    /// irradiance cache when that is on).
    pub final_gathers: bool,
    /// Which photons the global map's estimate uses.
    pub global_photons: Use,
    /// Whether pixels that a geometric edge crosses are supersampled
    /// (`--edge-samples`): the eye paths whose sub-samples cost a cache lookup, not a
    /// gather.
    pub edge_supersamples: bool,
    /// The classic mistakes planted in the estimates: the scene's and the method's
    /// own (`seed-as-written` plants the seed's three).
    pub planted: Planted,
}

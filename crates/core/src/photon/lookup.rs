//! The question one photon-map estimate answers: which map is read, at which point and
//! facing which way, and with which gather settings (n, the largest radius, the
//! estimator and the filter). The estimates in estimate.rs take it whole.

use super::estimate::GatherParams;
use super::kdtree::PhotonMap;
use crate::record::MapKind;
use glam::Vec3;

/// One estimate's question: map `map` (which is the `kind` map) read at `x`, whose unit
/// normal `n` is on the viewer's side, with the gather settings `params`.
#[derive(Clone, Copy, Debug)]
pub struct Lookup<'a> {
    /// The map searched.
    pub map: &'a PhotonMap,
    /// Which map it is (for the records).
    pub kind: MapKind,
    /// The point x the estimate is made at.
    pub x: Vec3,
    /// The unit normal at x on the viewer's side: photons behind it or from surfaces
    /// facing elsewhere are refused, and the BRDF is evaluated about it.
    pub n: Vec3,
    /// n, the largest radius, the estimator and the filter.
    pub params: &'a GatherParams,
}

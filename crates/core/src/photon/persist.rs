//! The photon maps as bytes and back, bit for bit (the run cache keeps them so): both
//! maps' balanced heaps, the traced photons and heap order that debugging runs keep,
//! the ledgers, the precomputed irradiance and the stage times. Maps of another
//! program's photons (`origin`) are never kept: [`PhotonMaps::take`] gives photonscope's
//! own.
//!
//! Each struct is written by destructuring it, so that a field added to it is a compile
//! error here until it is written too.

use super::irradiance::IrradianceMap;
use super::point_grid::PointGrid;
use super::trace::{LightLedger, PhotonAnomalies, PhotonPass, TracedPhoton};
use super::{MapStage, PhotonMap, PhotonMaps};
use crate::persist::{Persist, Reader, Writer};
use crate::record::{MapKind, PhotonFlags};
use glam::{DVec3, Vec3};
use std::time::Duration;

impl Persist for PhotonMaps {
    fn put(&self, w: &mut Writer) {
        let PhotonMaps {
            global,
            caustic,
            irradiance,
            irradiance_time,
            origin: _,
        } = self;
        global.put(w);
        caustic.put(w);
        irradiance.put(w);
        irradiance_time.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(PhotonMaps {
            global: MapStage::take(r)?,
            caustic: MapStage::take(r)?,
            irradiance: IrradianceMap::take(r)?,
            irradiance_time: Duration::take(r)?,
            origin: None,
        })
    }
}

impl Persist for MapStage {
    fn put(&self, w: &mut Writer) {
        let MapStage {
            pass,
            stored,
            stored_power,
            map,
            order,
            trace_time,
            balance_time,
            note,
        } = self;
        pass.put(w);
        stored.put(w);
        stored_power.put(w);
        map.put(w);
        order.put(w);
        trace_time.put(w);
        balance_time.put(w);
        note.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(MapStage {
            pass: PhotonPass::take(r)?,
            stored: usize::take(r)?,
            stored_power: DVec3::take(r)?,
            map: PhotonMap::take(r)?,
            order: Vec::take(r)?,
            trace_time: Duration::take(r)?,
            balance_time: Duration::take(r)?,
            note: Persist::take(r)?,
        })
    }
}

impl Persist for PhotonPass {
    fn put(&self, w: &mut Writer) {
        let PhotonPass {
            kind,
            emitted,
            photons,
            ledger,
            anomalies,
            empty_reason,
            over_limit,
        } = self;
        kind.put(w);
        emitted.put(w);
        photons.put(w);
        ledger.put(w);
        anomalies.put(w);
        empty_reason.put(w);
        over_limit.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(PhotonPass {
            kind: MapKind::take(r)?,
            emitted: u64::take(r)?,
            photons: Vec::take(r)?,
            ledger: Vec::take(r)?,
            anomalies: PhotonAnomalies::take(r)?,
            empty_reason: Persist::take(r)?,
            over_limit: Persist::take(r)?,
        })
    }
}

/// The one place a traced photon becomes bytes: a field added to [`TracedPhoton`] is
/// one edit here (both halves fail to compile until it is written and read).
impl Persist for TracedPhoton {
    fn put(&self, w: &mut Writer) {
        let TracedPhoton {
            id,
            p,
            power,
            wi,
            n,
            depth,
            light,
            flags,
        } = self;
        id.put(w);
        [*p, *power, *wi, *n].put(w);
        depth.put(w);
        light.put(w);
        flags.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let id = u32::take(r)?;
        let [p, power, wi, n] = <[Vec3; 4]>::take(r)?;
        Some(TracedPhoton {
            id,
            p,
            power,
            wi,
            n,
            depth: u8::take(r)?,
            light: u16::take(r)?,
            flags: PhotonFlags::take(r)?,
        })
    }
}

impl Persist for LightLedger {
    fn put(&self, w: &mut Writer) {
        let LightLedger {
            photons,
            emitted,
            absorbed,
            escaped,
            truncated,
            roulette_deaths,
            escaped_count,
            balance_sq,
        } = self;
        photons.put(w);
        emitted.put(w);
        absorbed.put(w);
        escaped.put(w);
        truncated.put(w);
        roulette_deaths.put(w);
        escaped_count.put(w);
        balance_sq.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(LightLedger {
            photons: u64::take(r)?,
            emitted: DVec3::take(r)?,
            absorbed: Vec::take(r)?,
            escaped: DVec3::take(r)?,
            truncated: DVec3::take(r)?,
            roulette_deaths: Vec::take(r)?,
            escaped_count: u64::take(r)?,
            balance_sq: f64::take(r)?,
        })
    }
}

impl Persist for PhotonAnomalies {
    fn put(&self, w: &mut Writer) {
        self.count.put(w);
        self.first.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(PhotonAnomalies {
            count: u64::take(r)?,
            first: Persist::take(r)?,
        })
    }
}

impl Persist for IrradianceMap {
    fn put(&self, w: &mut Writer) {
        let IrradianceMap {
            map,
            irradiance,
            radius,
            first_radius,
            grid,
            grid_lookup,
        } = self;
        map.put(w);
        irradiance.put(w);
        radius.put(w);
        first_radius.put(w);
        grid.put(w);
        grid_lookup.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(IrradianceMap {
            map: PhotonMap::take(r)?,
            irradiance: Vec::take(r)?,
            radius: Vec::take(r)?,
            first_radius: f32::take(r)?,
            grid: PointGrid::take(r)?,
            grid_lookup: bool::take(r)?,
        })
    }
}

impl Persist for MapKind {
    fn put(&self, w: &mut Writer) {
        (*self == MapKind::Caustic).put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(if bool::take(r)? {
            MapKind::Caustic
        } else {
            MapKind::Global
        })
    }
}

impl Persist for PhotonFlags {
    fn put(&self, w: &mut Writer) {
        let PhotonFlags { direct, caustic } = self;
        [*direct, *caustic].put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let [direct, caustic] = <[bool; 2]>::take(r)?;
        Some(PhotonFlags { direct, caustic })
    }
}

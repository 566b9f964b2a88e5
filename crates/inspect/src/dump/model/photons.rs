//! photons.json's model: the stored photons of both maps, with each map's books.

use crate::json::Listing;
use crate::values::{c3, d3, v3, Num3};
use photonscope_core::photon::{MapStage, TracedPhoton};
use schemars::JsonSchema;
use serde::Serialize;

/// photons.json.
#[derive(Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PhotonsFile<'a> {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// Significant digits kept for every float.
    pub float_digits: usize,
    /// The global photon map.
    pub global: MapPhotons<'a>,
    /// The caustic photon map.
    pub caustic: MapPhotons<'a>,
}

/// One map's books and its listed photons.
#[derive(Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MapPhotons<'a> {
    /// Photons emitted by the lights for this map.
    pub emitted: u64,
    /// Photons stored (one per diffuse hit, over all bounces).
    pub stored: usize,
    /// The sum of the stored photons' powers Φ.
    pub stored_power: Num3,
    /// Stored photons that came straight from a light (depth 0).
    pub stored_direct: usize,
    /// Stored photons whose path went through a specular surface only (L S+ D).
    pub stored_caustic: usize,
    /// Photons emitted by each light, in the scene's light order.
    pub emitted_per_light: Vec<u64>,
    /// What was unusual in this pass (empty when nothing was).
    pub note: String,
    /// The largest number of photons listed (--dump-limit).
    pub dump_limit: usize,
    /// Every k-th stored photon is listed.
    pub every: usize,
    /// Photons listed.
    pub listed: usize,
    /// Which photons are listed, in words.
    pub listing: String,
    /// The listed photons, in emission order.
    pub photons: Listing<'a, PhotonRecord>,
}

/// One stored photon.
#[derive(Serialize, serde::Deserialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhotonRecord {
    /// Its index among the map's stored photons (emission order).
    pub id: usize,
    /// The emission index of the photon whose path stored it (`trace --photon`).
    pub emission: u32,
    /// Where it landed.
    pub position: Num3,
    /// Its power Φ.
    pub power: Num3,
    /// The unit direction it came from, ω_i.
    pub wi: Num3,
    /// The surface normal on the side it arrived.
    pub normal: Num3,
    /// Bounces between the light and this hit (0: direct).
    pub depth: u8,
    /// The index of the light that emitted it.
    pub light: u16,
    /// Its classes.
    pub flags: Vec<PhotonFlag>,
}

/// A class a stored photon belongs to.
#[derive(Serialize, serde::Deserialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PhotonFlag {
    /// It came straight from a light.
    Direct,
    /// Its path went through a specular surface only.
    Caustic,
}

impl PhotonRecord {
    /// The record of stored photon `id`.
    pub fn of(id: usize, p: &TracedPhoton) -> Self {
        let mut flags = Vec::new();
        if p.flags.direct {
            flags.push(PhotonFlag::Direct);
        }
        if p.flags.caustic {
            flags.push(PhotonFlag::Caustic);
        }
        PhotonRecord {
            id,
            emission: p.id,
            position: v3(p.p),
            power: c3(p.power),
            wi: v3(p.wi),
            normal: v3(p.n),
            depth: p.depth,
            light: p.light,
            flags,
        }
    }
}

/// The stride that keeps at most `limit` of `n` items.
pub fn stride(n: usize, limit: usize) -> usize {
    if n <= limit || limit == 0 {
        1
    } else {
        n.div_ceil(limit)
    }
}

impl<'a> MapPhotons<'a> {
    /// The books of map stage `m` and every `stride`-th of its photons, at most
    /// `dump_limit` of them.
    pub fn of(m: &'a MapStage, emitted_per_light: Vec<u64>, dump_limit: usize) -> Self {
        let photons = &m.pass.photons;
        let every = stride(photons.len(), dump_limit);
        MapPhotons {
            emitted: m.pass.emitted,
            stored: m.stored,
            stored_power: d3(m.stored_power),
            stored_direct: photons.iter().filter(|p| p.flags.direct).count(),
            stored_caustic: photons.iter().filter(|p| p.flags.caustic).count(),
            emitted_per_light,
            note: m.note.clone().unwrap_or_default(),
            dump_limit,
            every,
            listed: photons.len().div_ceil(every),
            listing: if every == 1 {
                "all stored photons, in emission order".to_string()
            } else {
                format!("every k-th stored photon with k = {every}, in emission order (more than dump_limit are stored)")
            },
            photons: Listing::new(
                photons
                    .iter()
                    .enumerate()
                    .step_by(every)
                    .map(|(i, p)| PhotonRecord::of(i, p)),
            ),
        }
    }
}

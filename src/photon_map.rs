//! `--photon-map FILE` of check, explain, query, dump and serve: the method must read a
//! photon map, and the file is read within the memory budget.

use photonscope_core::budget::{human, Budget};
use photonscope_core::error::{Error, Result};
use photonscope_core::input::shown_path;
use photonscope_core::method::{get, METHODS};
use photonscope_core::photon::file::{PhotonFile, PhotonFileReader};
use photonscope_core::scene::Scene;
use photonscope_core::settings::MethodName;
use std::path::Path;

/// Refuses `--photon-map` under a method that reads no photon map (the registry's
/// `reads_global_map` and `reads_caustic_map`); `purpose` ends the sentence ("has
/// nothing to replace").
pub fn refuse_without_a_map(method: MethodName, purpose: &str) -> Result<()> {
    let reads =
        |m: &dyn photonscope_core::method::Method| m.reads_global_map() || m.reads_caustic_map();
    if reads(get(method)) {
        return Ok(());
    }
    let readers: Vec<&str> = METHODS
        .iter()
        .filter(|m| reads(**m))
        .map(|m| m.name().name())
        .collect();
    Err(Error::input(format!(
        "--method {} reads no photon map, so --photon-map {purpose}; use a method that reads one ({})",
        method.name(),
        readers.join(", ")
    )))
}

/// Reads the photon file at `path` for `scene`, within `budget`: `reserved` bytes set
/// aside, `per_photon` bytes for each photon the command holds. The file's photon count
/// is estimated first, and a file that cannot fit is refused before it is read (exit
/// code 2, with the estimate); reading then stops at the budget's photon count.
pub fn read_within(
    path: &Path,
    scene: &Scene,
    budget: Budget,
    reserved: u64,
    per_photon: u64,
) -> Result<PhotonFile> {
    let reader = PhotonFileReader::open(path)?;
    let e = reader.estimate().clone();
    budget.check(
        &format!(
            "reading the photon map {} ({}, about {} photons: {})",
            shown_path(path),
            human(e.bytes),
            e.photons,
            e.how
        ),
        reserved
            .saturating_add(e.parse_bytes)
            .saturating_add(e.photons.saturating_mul(per_photon)),
        "give a photon map of fewer photons",
    )?;
    let max = budget
        .bytes
        .saturating_sub(reserved.saturating_add(e.parse_bytes))
        / per_photon.max(1);
    reader.read(scene, max)
}

/// Another program's photon maps from the file at `path`, balanced by photonscope's
/// kd-tree, read within `budget` with `reserved` bytes set aside (the frame's), each
/// photon held as a debugging run's ([`photonscope_core::budget::BYTES_PER_KEPT_PHOTON`]).
/// The maps keep the file's provenance (`PhotonMaps::origin`).
pub fn maps_within(
    path: &Path,
    scene: &Scene,
    budget: Budget,
    reserved: u64,
) -> Result<photonscope_core::photon::PhotonMaps> {
    let file = read_within(
        path,
        scene,
        budget,
        reserved,
        photonscope_core::budget::BYTES_PER_KEPT_PHOTON,
    )?;
    photonscope_core::photon::file::maps_from_file(file)
}

/// Another program's photon file at `path` for `scene`, read within `budget` with
/// `reserved` bytes set aside: the server keeps the file's photons and balances them
/// anew for every run, so each photon is counted twice a debugging run's
/// ([`photonscope_core::budget::BYTES_PER_KEPT_PHOTON`]).
pub fn read_photon_map(
    path: &Path,
    scene: &Scene,
    budget: Budget,
    reserved: u64,
) -> Result<PhotonFile> {
    read_within(
        path,
        scene,
        budget,
        reserved,
        photonscope_core::budget::BYTES_PER_KEPT_PHOTON.saturating_mul(2),
    )
}

//! `--photon-map FILE` of check and explain: the method must read a photon map, and the
//! file is read within the memory budget.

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

/// explain's line about the file it read: which file, how many photons, which of
/// photonscope's maps they replace under `method`.
pub fn replaced(file: &PhotonFile, method: MethodName) -> String {
    let i = get(method);
    let (g, c) = (file.global.photons.len(), file.caustic.photons.len());
    let emitted = |e: Option<u64>| e.map_or(String::new(), |n| format!(", {n} emitted"));
    let mut parts = Vec::new();
    if i.reads_global_map() {
        parts.push(format!(
            "{g} photons in place of photonscope's global map{}",
            emitted(file.global.emitted)
        ));
    }
    if i.reads_caustic_map() {
        parts.push(format!(
            "{c} in place of its caustic map{}",
            emitted(file.caustic.emitted)
        ));
    } else if c > 0 {
        parts.push(format!(
            "its {c} caustic photons unused (--method {} reads no caustic map)",
            method.name()
        ));
    }
    let n = (g + c) as u64;
    let k = file.carries;
    let carried: Vec<String> = [
        (k.normals, "normals"),
        (k.depth, "depths"),
        (k.maps, "map names"),
    ]
    .into_iter()
    .filter(|&(m, _)| m > 0)
    .map(|(m, what)| {
        if m == n {
            what.to_string()
        } else {
            format!("{what} for {m}")
        }
    })
    .collect();
    let with = if carried.is_empty() {
        String::new()
    } else {
        format!(", with {}", carried.join(", "))
    };
    format!(
        "photon map {} ({}{with}): {}",
        shown_path(&file.path),
        file.format.name(),
        parts.join("; ")
    )
}

//! The memory budget: how much a run may allocate (`--max-memory`, or what the system
//! has available), and the photon records' sizes it is counted in. What a run holds is
//! estimated against it in `crate::estimate`.
//!
//! Big allocations in photonscope scale with inputs that a scene file or a flag sets:
//! the frame and a dump's per-pixel records with the image size, the photon maps with
//! the photons stored (which in a closed scene can be many per photon emitted), a mesh
//! with its OBJ file. Each is estimated against the budget before it is made: `--max-memory`,
//! or by default the memory the system says is available (MemAvailable in
//! /proc/meminfo, less when a cgroup limit is lower). A run that would exceed it stops
//! with exit code 2 and a message naming the size, the estimate and the flag to change.

use crate::error::{Error, Result};
use crate::photon::{Photon, PhotonMaps, PhotonPass, TracedPhoton};

/// Budget used when the system does not say how much memory is available.
pub const FALLBACK_BYTES: u64 = 8 << 30;

/// Bytes held per stored photon at the peak of a pass: the traced record twice (chunk
/// results and the pass's list while they are joined), the compact record twice
/// (before and after balancing), its heap-order index and its precomputed irradiance.
pub const BYTES_PER_STORED_PHOTON: u64 = 2 * std::mem::size_of::<TracedPhoton>() as u64
    + 2 * std::mem::size_of::<Photon>() as u64
    + 4
    + 12;

/// Bytes held per stored photon by a debugging run (dump, explain, trace, query, the
/// browser debugger), which keeps the traced photons after balancing and finds their
/// heap order through a hash table of their records: [`BYTES_PER_STORED_PHOTON`], the
/// kept traced record, and the table's entry (key, list and its index, about 64 bytes).
pub const BYTES_PER_KEPT_PHOTON: u64 =
    BYTES_PER_STORED_PHOTON + std::mem::size_of::<TracedPhoton>() as u64 + 64;

/// Bytes held per photon of one SPPM iteration: the traced record twice (chunk results
/// and the joined list) and the photon grid's hash key, bucket start and order.
pub const BYTES_PER_SPPM_PHOTON: u64 = 2 * std::mem::size_of::<TracedPhoton>() as u64 + 8 + 8 + 4;

/// Bytes of mesh data (triangles, their vertices, BVH nodes) per byte of OBJ text, at
/// worst: a face line of 6 bytes (`f 1 2 3`) becomes about 100 bytes of triangle, BVH
/// and vertex records.
pub const BYTES_PER_OBJ_BYTE: u64 = 16;

/// How much memory a run may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Bytes.
    pub bytes: u64,
    /// Whether `--max-memory` set it (otherwise the system's available memory did).
    pub from_flag: bool,
}

impl Budget {
    /// `--max-memory` when given, otherwise what the system has available; when both
    /// are known, the smaller (a flag cannot lift a cgroup's or a resource limit).
    pub fn new(max_memory: Option<u64>) -> Self {
        let system = available();
        match (max_memory, system) {
            (Some(bytes), Some(have)) if have < bytes => Budget {
                bytes: have,
                from_flag: false,
            },
            (Some(bytes), _) => Budget {
                bytes,
                from_flag: true,
            },
            (None, have) => Budget {
                bytes: have.unwrap_or(FALLBACK_BYTES),
                from_flag: false,
            },
        }
    }

    /// No limit (library use and tests).
    pub const UNLIMITED: Budget = Budget {
        bytes: u64::MAX,
        from_flag: true,
    };

    fn describe(&self) -> String {
        if self.from_flag {
            format!("the --max-memory limit of {}", human(self.bytes))
        } else {
            format!(
                "the {} of memory available (MemAvailable, the cgroup's limit and the process's resource limits; --max-memory lowers it)",
                human(self.bytes)
            )
        }
    }

    /// Refuses (exit code 2) when `estimate` bytes for `what` exceed the budget; `change`
    /// says which input to change ("lower --width and --height").
    pub fn check(&self, what: &str, estimate: u64, change: &str) -> Result<()> {
        if estimate <= self.bytes {
            return Ok(());
        }
        Err(Error::input(format!(
            "{what} needs about {} of memory, more than {}; {change}, or raise --max-memory",
            human(estimate),
            self.describe()
        )))
    }

    /// The most photons the maps may store once `reserved` bytes are set aside.
    pub fn photon_limit(&self, reserved: u64) -> u64 {
        self.bytes.saturating_sub(reserved) / BYTES_PER_STORED_PHOTON
    }

    /// The most photons a debugging run's maps may store (their traced photons kept,
    /// `BYTES_PER_KEPT_PHOTON` each) once `reserved` bytes are set aside.
    pub fn photon_limit_kept(&self, reserved: u64) -> u64 {
        self.bytes.saturating_sub(reserved) / BYTES_PER_KEPT_PHOTON
    }

    /// The most photons one SPPM iteration may store (`BYTES_PER_SPPM_PHOTON` each)
    /// once `reserved` bytes are set aside.
    pub fn photon_limit_traced(&self, reserved: u64) -> u64 {
        self.bytes.saturating_sub(reserved) / BYTES_PER_SPPM_PHOTON
    }

    /// An error if a photon pass stopped at the budget's photon limit.
    pub fn check_maps(&self, maps: &PhotonMaps) -> Result<()> {
        self.check_pass(&maps.global.pass, "--photons")?;
        self.check_pass(&maps.caustic.pass, "--caustic-photons")
    }

    /// An error if `pass` stopped at the budget's photon limit; `flag` sets its photon
    /// count.
    pub fn check_pass(&self, pass: &PhotonPass, flag: &str) -> Result<()> {
        if let Some(limit) = pass.over_limit {
            let what = if flag == "--photons-per-iteration" {
                format!("an sppm iteration ({} photons emitted)", pass.emitted)
            } else {
                format!(
                    "the {} photon pass ({} photons emitted)",
                    pass.kind.name(),
                    pass.emitted
                )
            };
            return Err(Error::input(format!(
                "{what} would store more than {limit} photons, more than fits {}; emit fewer photons ({flag}), or raise --max-memory",
                self.describe()
            )));
        }
        Ok(())
    }
}

/// Photons traced to estimate how many photons a pass stores per photon emitted.
pub const PROBE_PHOTONS: u64 = 1024;

/// Photons stored per photon emitted by a pass of `emitted` photons for `kind`,
/// estimated from [`PROBE_PHOTONS`] photons spread evenly over the emission indices
/// (so over every light). A closed scene of white walls stores tens; an open one less
/// than one. Deterministic: the probe traces the pass's own photons.
pub fn stores_per_photon(
    scene: &crate::scene::Scene,
    kind: crate::photon::MapKind,
    emitted: u64,
    seed: u64,
) -> f64 {
    use crate::photon::{
        trace_photon, Emitters, LightLedger, MapKind, PassSource, PhotonAnomalies,
    };
    if emitted == 0 || (kind == MapKind::Caustic && scene.specular_targets.is_empty()) {
        return 0.0;
    }
    let emitters = Emitters::new(scene, kind, emitted);
    let n = emitted.min(PROBE_PHOTONS);
    let mut out = Vec::new();
    let mut ledger = vec![LightLedger::default(); scene.lights.len()];
    let mut anomalies = PhotonAnomalies::default();
    let mut stored = 0u64;
    for k in 0..n {
        let id = (k as u128 * emitted as u128 / n as u128) as u32;
        trace_photon(
            &PassSource {
                scene,
                emitters: &emitters,
                kind,
                seed,
            },
            id,
            &mut out,
            &mut ledger,
            &mut anomalies,
            &mut crate::record::NoRecord,
        );
        stored += out.len() as u64;
        out.clear();
    }
    stored as f64 / n as f64
}

/// What the system has available: MemAvailable, or a cgroup's remaining limit if lower,
/// or what the process's own resource limits leave (`ulimit -v`, `ulimit -d`: the
/// address space or data size it may still map) if lower still.
pub fn available() -> Option<u64> {
    let mut have = meminfo_and_cgroup();
    if let Some(left) = rlimit_left() {
        have = Some(have.map_or(left, |h| h.min(left)));
    }
    have
}

/// What the address-space and data-size limits of this process leave it (from
/// /proc/self/limits and /proc/self/status); `None` when neither is set.
fn rlimit_left() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let soft = |name: &str| -> Option<u64> {
        let line = limits.lines().find(|l| l.starts_with(name))?;
        line[name.len()..].split_whitespace().next()?.parse().ok()
    };
    let used = |key: &str| -> u64 {
        status
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .map_or(0, |kb| kb * 1024)
    };
    let left = [
        soft("Max address space").map(|l| l.saturating_sub(used("VmSize:"))),
        soft("Max data size").map(|l| l.saturating_sub(used("VmData:"))),
    ];
    left.into_iter().flatten().min()
}

fn meminfo_and_cgroup() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb: u64 = meminfo
        .lines()
        .find_map(|l| l.strip_prefix("MemAvailable:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    let mut bytes = kb * 1024;
    let read = |p: &str| std::fs::read_to_string(p).ok()?.trim().parse::<u64>().ok();
    if let (Some(max), Some(cur)) = (
        read("/sys/fs/cgroup/memory.max"),
        read("/sys/fs/cgroup/memory.current"),
    ) {
        bytes = bytes.min(max.saturating_sub(cur));
    }
    Some(bytes)
}

/// A byte count as people write it: 812 MiB, 2.0 GiB.
pub fn human(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// Parses a size flag: a number of bytes with an optional K, M, G or T suffix (powers of
/// 1024), as in `512M` or `2G`.
pub fn parse_size(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim();
    let (num, mult) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let m = match c.to_ascii_uppercase() {
                'K' => 1u64 << 10,
                'M' => 1 << 20,
                'G' => 1 << 30,
                'T' => 1 << 40,
                _ => return Err(format!("`{s}`: the unit must be K, M, G or T")),
            };
            (&t[..i], m)
        }
        _ => (t, 1),
    };
    let x: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size such as 512M or 2G"))?;
    let bytes = x * mult as f64;
    if !(1.0..1.8e19).contains(&bytes) {
        return Err(format!("`{s}` is not a size from 1 byte to 16 EiB"));
    }
    Ok(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("1.5k"), Ok(1536));
        assert_eq!(parse_size("100"), Ok(100));
        assert!(
            parse_size("0").is_err() && parse_size("2X").is_err() && parse_size("nan").is_err()
        );
        assert_eq!(human(3 << 29), "1.5 GiB");
    }
}

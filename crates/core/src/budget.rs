//! The memory budget: what a run may allocate, estimated before it allocates.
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
use crate::settings::Settings;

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

    /// The largest OBJ file that fits the budget.
    pub fn obj_limit(&self) -> u64 {
        (self.bytes / BYTES_PER_OBJ_BYTE).min(crate::load::MAX_OBJ_BYTES)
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

/// What a command keeps of a run, for [`Budget::check_run`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holds {
    /// `render`: the frame and the maps the method reads.
    Render,
    /// `dump` and `trace --out`: both maps with their traced photons, the frame, a
    /// record per pixel and the pictures ([`dump_bytes`]; for sppm: the kept
    /// iterations' statistics and files, [`sppm_dump_bytes`]).
    Dump,
    /// `explain`, `trace`, `query`: both maps with their traced photons and the frame.
    Debug,
    /// The browser debugger's run: what `dump` holds, render.png and the overlays kept
    /// ([`serve_bytes`]).
    Serve,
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
    use crate::photon::{trace_photon, Emitters, LightLedger, MapKind, PhotonAnomalies};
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
            scene,
            &emitters,
            kind,
            id,
            seed,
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

impl Budget {
    /// Refuses (exit code 2), before anything large is allocated, a run whose estimate
    /// exceeds the budget: the pixels' share for what `holds` keeps, and the photons the
    /// maps (or one SPPM iteration) would store, from `stores_per_photon`. render,
    /// dump, explain, trace, query and the browser debugger all check here, with the
    /// same estimate; the photon passes then stop at the budget's photon limit as the
    /// photons accrue (the estimate can be off where a probe of a thousand photons
    /// misses a rare long path).
    pub fn check_run(
        &self,
        scene: &crate::scene::Scene,
        settings: &Settings,
        holds: Holds,
    ) -> Result<()> {
        self.check_run_holding(scene, settings, holds, 0)
    }

    /// [`Budget::check_run`] for a caller that keeps `held` bytes of its own beside the
    /// run (check's images and statistics, a photon file's photons).
    pub fn check_run_holding(
        &self,
        scene: &crate::scene::Scene,
        settings: &Settings,
        holds: Holds,
        held: u64,
    ) -> Result<()> {
        use crate::photon::MapKind;
        let (w, h) = (settings.render.width, settings.render.height);
        let method = settings.render.method;
        let p = &settings.photons;
        let m = crate::method::get(method);
        if m.renders_whole_frames() && holds != Holds::Debug {
            let every = (settings.sppm.iterations / 4).max(1);
            let pixels = match holds {
                Holds::Dump => sppm_dump_bytes(settings, every, false),
                Holds::Serve => serve_bytes(settings),
                _ => sppm_bytes(settings, None),
            };
            let pixels = pixels.saturating_add(held);
            self.check(
                &format!("sppm over {w}x{h} pixels"),
                pixels,
                "lower --width and --height",
            )?;
            let per = settings.sppm.photons_per_iteration;
            let rate = stores_per_photon(scene, MapKind::Global, per, p.seed);
            let photons = (rate * per as f64) as u64;
            return self.check(
                &format!(
                    "an sppm iteration of {per} photons (storing about {photons}, {} per photon emitted)",
                    sig2(rate)
                ),
                pixels.saturating_add(photons.saturating_mul(BYTES_PER_SPPM_PHOTON)),
                "emit fewer photons per iteration (--photons-per-iteration)",
            );
        }
        let (reserved, per_photon, all_maps) = match holds {
            Holds::Render => (frame_bytes(settings), BYTES_PER_STORED_PHOTON, false),
            Holds::Debug => (frame_bytes(settings), BYTES_PER_KEPT_PHOTON, true),
            Holds::Dump => (dump_bytes(settings), BYTES_PER_KEPT_PHOTON, true),
            Holds::Serve => (serve_bytes(settings), BYTES_PER_KEPT_PHOTON, true),
        };
        let reserved = reserved.saturating_add(held);
        self.check(
            &format!("a run of {w}x{h} pixels"),
            reserved,
            "lower --width and --height",
        )?;
        let global = all_maps || m.reads_global_map();
        let caustic = all_maps || m.reads_caustic_map();
        let rate_g = if global {
            stores_per_photon(scene, MapKind::Global, p.global, p.seed)
        } else {
            0.0
        };
        let rate_c = if caustic {
            stores_per_photon(scene, MapKind::Caustic, p.caustic, p.seed)
        } else {
            0.0
        };
        let stored = (rate_g * p.global as f64 + rate_c * p.caustic as f64) as u64;
        self.check(
            &format!(
                "storing the photon maps (the global photon pass: {} photons emitted, about {} stored each; the caustic photon pass: {} emitted, about {} each; about {stored} stored photons in all)",
                p.global,
                sig2(rate_g),
                p.caustic,
                sig2(rate_c)
            ),
            reserved.saturating_add(stored.saturating_mul(per_photon)),
            "emit fewer photons (--photons, --caustic-photons)",
        )
    }
}

impl Budget {
    /// `photonscope check`: refuses (exit code 2), before any image is read or anything
    /// rendered, a check whose estimate exceeds the budget. It keeps `held` bytes from
    /// the first image to the report (the images' mean frame and block means,
    /// photonscope's sums, each block's statistics), `peak` bytes more at its largest
    /// moment outside the renders (`peak_is`: reading the largest image, drawing the
    /// figures), and renders photonscope's seeds and the diagnosis's mistakes one at a
    /// time, each estimated as [`Budget::check_run`] estimates `render`'s, beside `held`.
    pub fn check_check(
        &self,
        scene: &crate::scene::Scene,
        settings: &Settings,
        held: u64,
        peak: u64,
        peak_is: &str,
    ) -> Result<()> {
        let (w, h) = (settings.render.width, settings.render.height);
        self.check(
            &format!(
                "check at {w}x{h} pixels (the images' and photonscope's block statistics and mean frames, {} held throughout, and {peak_is})",
                human(held)
            ),
            held.saturating_add(peak),
            "lower --width and --height or --seeds, or raise --block",
        )?;
        self.check_run_holding(scene, settings, Holds::Render, held)
    }
}

/// Two significant digits, for the estimate's rates.
fn sig2(x: f64) -> String {
    if x >= 10.0 {
        format!("{x:.0}")
    } else if x >= 1.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}

/// Bytes per pixel of the frame: linear RGB radiance, three `f32`. The eye pass writes
/// its rows into the frame in place; it is the only full-size image a render holds.
pub const FRAME_BYTES_PER_PIXEL: u64 = 12;

/// Bytes per pixel the eye pass holds besides the frame, at most: the edge map (half a
/// byte per pixel, `render::edges::EdgeMap`) and the irradiance cache's list of the
/// pixels one placement pass visits (a `u32` for at most a quarter of them: 1 byte per
/// pixel). The cache's records are per record, not per pixel.
pub const EYE_PASS_BYTES_PER_PIXEL: u64 = 2;

/// Bytes per pixel of the largest image encoder, PNG's, at worst: the 8-bit codes it
/// takes (3) and the compressed stream it holds before writing it (at most the codes
/// stored uncompressed with a filter byte per row: under 4). PPM, PFM and OpenEXR are
/// written from the frame row by row (`output::encode_image_to`).
pub const ENCODER_BYTES_PER_PIXEL: u64 = 3 + 4;

/// Bytes `render` holds per pixel, at most: the frame, the eye pass's edge map and
/// cache pass, and the encoder. Measured (docs/performance.md, "Memory per pixel"):
/// about 17 bytes per pixel on the Cornell box, whose PNG compresses to about a byte
/// per pixel; this bound is the worst case (an image that does not compress).
pub fn frame_bytes(settings: &Settings) -> u64 {
    pixels(settings)
        .saturating_mul(FRAME_BYTES_PER_PIXEL + EYE_PASS_BYTES_PER_PIXEL + ENCODER_BYTES_PER_PIXEL)
}

/// Bytes a picture the debugger draws over the image holds while it is made, per pixel
/// of its plot: the plot's RGBA canvas (4), the framed picture's canvas with its title,
/// legend and colour bar (at most twice the plot's area: 8), its 8-bit copy for the
/// encoder (6), the compressed PNG (under 8) and the canvas's display list. Measured:
/// about 31 bytes per plot pixel for each picture being drawn (dump of the Cornell box
/// at 1024², two threads; docs/performance.md, "Memory per pixel"), counted as 40.
pub const PICTURE_BYTES_PER_PIXEL: u64 = 40;

/// Pixels of the view the debugger's pictures are drawn on: the image enlarged to at
/// least [`crate::render::MIN_VIEW_SIDE`] on its longer side.
fn view_pixels(settings: &Settings) -> u64 {
    let r = &settings.render;
    let s = crate::render::view_scale(r.width, r.height) as u64;
    pixels(settings).saturating_mul(s * s)
}

/// Bytes a dump (and `trace --out`, which draws over a dump's run) holds per pixel, at
/// most: what `render` holds ([`frame_bytes`]); the per-pixel gather record; the frame
/// of the second eye pass that reads the global map directly (under final gathering;
/// its gathers update the records in place); the view the pictures are drawn on (the
/// 8-bit render and its enlargement); and the pictures drawn at once, one per thread,
/// each written as soon as it is made.
pub fn dump_bytes(settings: &Settings) -> u64 {
    let record = std::mem::size_of::<Option<crate::render::pixel_gather::PixelGather>>() as u64;
    let threads = rayon::current_num_threads() as u64;
    frame_bytes(settings)
        .saturating_add(pixels(settings).saturating_mul(record + FRAME_BYTES_PER_PIXEL + 3))
        .saturating_add(view_pixels(settings).saturating_mul(3 + threads * PICTURE_BYTES_PER_PIXEL))
}

/// Overlays the browser debugger keeps drawn per run (the most recent ones).
pub const OVERLAYS_KEPT: u64 = 8;

/// Bytes one run of the browser debugger holds, at most: what `dump` holds
/// ([`dump_bytes`]), its render.png (under 4 bytes per pixel), the overlays it keeps
/// drawn ([`OVERLAYS_KEPT`] PNGs of the view, under 4 bytes per view pixel each) and,
/// under SPPM, what its render holds with the last iteration's R, N and τ kept for the
/// SPPM layers ([`crate::method::render_frame_keeping`]).
pub fn serve_bytes(settings: &Settings) -> u64 {
    let sppm = if crate::method::get(settings.render.method).renders_whole_frames() {
        sppm_bytes(settings, Some(crate::method::SPPM_KEEP_LAST))
    } else {
        0
    };
    dump_bytes(settings)
        .saturating_add(pixels(settings).saturating_mul(4))
        .saturating_add(view_pixels(settings).saturating_mul(OVERLAYS_KEPT * 4))
        .saturating_add(sppm)
}

/// Bytes an SPPM render holds besides its photons, at most: per pixel its statistics,
/// the disc it last found whole, the iteration's eye path and gather, the radii sorted
/// for the photon grid, the current and previous images, the light mask of an error
/// measured against a reference, and the encoder; with `snapshot_every` (dump, the
/// browser debugger) the radius, N, τ and image of each kept iteration.
pub fn sppm_bytes(settings: &Settings, snapshot_every: Option<u32>) -> u64 {
    use crate::render::sppm::{IterationGather, SppmPixel, VisiblePoint, WholeDisc};
    use std::mem::size_of;
    let per_pixel = (size_of::<SppmPixel>()
        + size_of::<WholeDisc>()
        + size_of::<(crate::material::Rgb, Option<VisiblePoint>)>()
        + size_of::<IterationGather>()) as u64
        + 4
        + 2 * FRAME_BYTES_PER_PIXEL
        + 2
        + ENCODER_BYTES_PER_PIXEL;
    pixels(settings).saturating_mul(per_pixel).saturating_add(
        pixels(settings)
            .saturating_mul(SNAPSHOT_BYTES_PER_PIXEL)
            .saturating_mul(sppm_snapshots(settings, snapshot_every)),
    )
}

/// Bytes per pixel of one kept SPPM iteration: R, N, τ and the image.
pub const SNAPSHOT_BYTES_PER_PIXEL: u64 = 4 + 4 + 12 + 12;

/// The iterations an SPPM run keeps with `snapshot_every`: every K-th and the last.
fn sppm_snapshots(settings: &Settings, snapshot_every: Option<u32>) -> u64 {
    snapshot_every.map_or(0, |e| (settings.sppm.iterations / e.max(1)) as u64 + 1)
}

/// Bytes an SPPM dump holds, at most: the render's ([`sppm_bytes`]) and, for each kept
/// iteration, the files made of it before they are written: its JSON (R, N and τ of
/// every pixel as text, at most 64 bytes a pixel), its render's PNG (under 4 bytes a
/// pixel) and its three heatmaps' PNGs over the view (framed: under 8 bytes a view
/// pixel each); with `reference`, the reference image.
pub fn sppm_dump_bytes(settings: &Settings, every: u32, reference: bool) -> u64 {
    let kept = sppm_snapshots(settings, Some(every));
    let files = pixels(settings)
        .saturating_mul(64 + 4)
        .saturating_add(view_pixels(settings).saturating_mul(3 * 8))
        .saturating_mul(kept);
    sppm_bytes(settings, Some(every))
        .saturating_add(files)
        .saturating_add(pixels(settings).saturating_mul(FRAME_BYTES_PER_PIXEL * reference as u64))
}

fn pixels(settings: &Settings) -> u64 {
    settings.render.width as u64 * settings.render.height as u64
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

//! The memory a run holds, estimated before it starts: what each command keeps per
//! pixel and the photons its maps (or one SPPM iteration) would store, checked against
//! the [`Budget`] (`--max-memory`, or what the system has available). render, dump,
//! explain, trace, query, check and the browser debugger all refuse here, with the same
//! estimate, before anything large is allocated.

use crate::budget::{
    human, stores_per_photon, Budget, BYTES_PER_KEPT_PHOTON, BYTES_PER_OBJ_BYTE,
    BYTES_PER_SPPM_PHOTON, BYTES_PER_STORED_PHOTON,
};
use crate::error::Result;
use crate::render::memory::{frame_bytes, pixels, FRAME_BYTES_PER_PIXEL};
use crate::render::sppm::memory::{sppm_bytes, sppm_snapshots};
use crate::settings::Settings;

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

impl Budget {
    /// The largest OBJ file that fits the budget.
    pub fn obj_limit(&self) -> u64 {
        (self.bytes / BYTES_PER_OBJ_BYTE).min(crate::load::MAX_OBJ_BYTES)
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

//! What an SPPM render holds per pixel besides its photons, estimated before it is
//! allocated.

use super::{IterationGather, SppmPixel, VisiblePoint, WholeDisc};
use crate::render::memory::{pixels, ENCODER_BYTES_PER_PIXEL, FRAME_BYTES_PER_PIXEL};
use crate::settings::Settings;

/// Bytes an SPPM render holds besides its photons, at most: per pixel its statistics,
/// the disc it last found whole, the iteration's eye path and gather, the radii sorted
/// for the photon grid, the current and previous images, the light mask of an error
/// measured against a reference, and the encoder; with `snapshot_every` (dump, the
/// browser debugger) the radius, N, τ and image of each kept iteration.
pub fn sppm_bytes(settings: &Settings, snapshot_every: Option<u32>) -> u64 {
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
pub fn sppm_snapshots(settings: &Settings, snapshot_every: Option<u32>) -> u64 {
    snapshot_every.map_or(0, |e| (settings.sppm.iterations / e.max(1)) as u64 + 1)
}

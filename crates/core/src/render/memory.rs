//! What the eye pass holds per pixel: the frame, the eye pass's own buffers and the
//! image encoder, estimated before they are allocated (the memory budget,
//! `crate::estimate`, adds them up).

use crate::settings::Settings;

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
/// written from the frame row by row (`crate::output::encode_image_to`).
pub const ENCODER_BYTES_PER_PIXEL: u64 = 3 + 4;

/// Bytes `render` holds per pixel, at most: the frame, the eye pass's edge map and
/// cache pass, and the encoder. Measured (docs/performance.md, "Memory per pixel"):
/// about 17 bytes per pixel on the Cornell box, whose PNG compresses to about a byte
/// per pixel; this bound is the worst case (an image that does not compress).
pub fn frame_bytes(settings: &Settings) -> u64 {
    pixels(settings)
        .saturating_mul(FRAME_BYTES_PER_PIXEL + EYE_PASS_BYTES_PER_PIXEL + ENCODER_BYTES_PER_PIXEL)
}

/// The pixels of `settings`' image.
pub fn pixels(settings: &Settings) -> u64 {
    settings.render.width as u64 * settings.render.height as u64
}

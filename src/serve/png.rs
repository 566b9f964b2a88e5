//! PNG encoding for the page's pictures: the same pixels as the figure kit's files, with
//! the encoder's fast compression. The files `dump` and `explain --out` write are
//! compressed well, once; a click's pictures are sent once over the loopback, where
//! drawing time is what the user waits for (fast compression takes a third of the time
//! for pictures about twice as large).

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};
use photonscope_core::error::{Error, Result};
use photonscope_figure::Canvas;

/// `pixels` (8-bit RGB, or RGBA with `alpha`) of a `w` × `h` picture as PNG.
pub fn encode(pixels: &[u8], w: u32, h: u32, alpha: bool) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    let colour = if alpha {
        ExtendedColorType::Rgba8
    } else {
        ExtendedColorType::Rgb8
    };
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Sub)
        .write_image(pixels, w, h, colour)
        .map_err(|e| Error::input(format!("cannot encode the picture: {e}")))?;
    Ok(out)
}

/// A canvas as PNG.
pub fn canvas(c: &Canvas) -> Result<Vec<u8>> {
    encode(&c.rgb8(), c.width(), c.height(), false)
}

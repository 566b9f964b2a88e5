//! Image files, chosen by extension, and atomic writes.
//!
//! | extension | content |
//! |---|---|
//! | `.png` | 8-bit sRGB after exposure |
//! | `.ppm` | binary P6, 8-bit sRGB after exposure (the seed's format) |
//! | `.pfm` | linear 32-bit float radiance, little-endian, bottom row first as the format defines |
//! | `.exr` | linear 32-bit float radiance (OpenEXR) |
//!
//! Every file is written to a temporary name in the same folder and renamed over the
//! output name only when complete, so a failed or interrupted run never leaves a
//! partial file under the name asked for.

use crate::error::{Error, Result};
use crate::render::Frame;
use std::io::Write;
use std::path::{Path, PathBuf};

/// An image file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// 8-bit sRGB PNG.
    Png,
    /// Binary PPM (P6).
    Ppm,
    /// Portable float map.
    Pfm,
    /// OpenEXR, 32-bit float.
    Exr,
}

impl ImageFormat {
    /// The format for `path`'s extension, or an error naming the ones supported.
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(ImageFormat::Png),
            Some("ppm") => Ok(ImageFormat::Ppm),
            Some("pfm") => Ok(ImageFormat::Pfm),
            Some("exr") => Ok(ImageFormat::Exr),
            _ => Err(Error::input(format!(
                "{}: unknown image extension; use .png, .ppm, .pfm or .exr",
                path.display()
            ))),
        }
    }
}

/// Checks, before any work is done, that `path` can be written: a known extension and
/// an existing folder.
pub fn check_output(path: &Path) -> Result<ImageFormat> {
    let format = ImageFormat::from_path(path)?;
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(Error::io(
            path,
            "write",
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("folder {} does not exist", dir.display()),
            ),
        ));
    }
    Ok(format)
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Encodes `frame` in the format of `path`'s extension.
pub fn encode_image(frame: &Frame, format: ImageFormat, exposure: f32) -> Result<Vec<u8>> {
    let (w, h) = (frame.width, frame.height);
    match format {
        ImageFormat::Png => encode_png_rgb8(&frame.to_srgb8(exposure), w, h),
        ImageFormat::Ppm => {
            let mut out = format!("P6\n{w} {h}\n255\n").into_bytes();
            out.extend(frame.to_srgb8(exposure));
            Ok(out)
        }
        ImageFormat::Pfm => {
            let mut out = format!("PF\n{w} {h}\n-1.0\n").into_bytes();
            out.reserve(frame.pixels.len() * 12);
            for y in (0..h).rev() {
                for x in 0..w {
                    for c in frame.get(x, y).to_array() {
                        out.extend_from_slice(&c.to_le_bytes());
                    }
                }
            }
            Ok(out)
        }
        ImageFormat::Exr => {
            let data: Vec<f32> = frame.pixels.iter().flat_map(|p| p.to_array()).collect();
            let img = image::Rgb32FImage::from_raw(w, h, data)
                .ok_or_else(|| Error::input("internal: frame size does not match its pixels"))?;
            let mut buf = std::io::Cursor::new(Vec::new());
            img.write_to(&mut buf, image::ImageFormat::OpenExr)
                .map_err(|e| Error::input(format!("cannot encode OpenEXR: {e}")))?;
            Ok(buf.into_inner())
        }
    }
}

/// PNG bytes of 8-bit RGB pixels.
pub fn encode_png_rgb8(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::input(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

/// Writes `frame` to `path`, atomically, in the format its extension names.
pub fn write_image(path: &Path, frame: &Frame, exposure: f32) -> Result<()> {
    let format = ImageFormat::from_path(path)?;
    write_atomic(path, &encode_image(frame, format, exposure)?)
}

/// Writes `bytes` to a temporary file next to `path`, syncs it and renames it to `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_name(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, "write", e)
    })
}

/// The temporary name used while `path` is being written.
pub fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    parent_dir(path).join(format!(".{name}.partial-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Rgb;

    #[test]
    fn pfm_is_bottom_row_first() {
        let mut f = Frame::new(1, 2);
        f.pixels[0] = Rgb::new(1.0, 2.0, 3.0); // top
        f.pixels[1] = Rgb::new(4.0, 5.0, 6.0); // bottom
        let b = encode_image(&f, ImageFormat::Pfm, 1.0).unwrap();
        let header = b"PF\n1 2\n-1.0\n".len();
        let first = f32::from_le_bytes(b[header..header + 4].try_into().unwrap());
        assert_eq!(first, 4.0);
    }

    #[test]
    fn unknown_extension_is_an_input_error() {
        assert_eq!(
            ImageFormat::from_path(Path::new("a.jpg"))
                .unwrap_err()
                .exit_code(),
            2
        );
    }
}

//! The other renderer's images: linear PFM and OpenEXR, or 8-bit sRGB PPM and PNG.
//!
//! An 8-bit image has lost its radiance to rounding and clipping; check then compares it
//! with photonscope's frames put through the same sRGB encoding (with the same exposure)
//! and decoded back, so that rounding and clipping are on both sides of the test and
//! their noise is in photonscope's variance as well as in the image's.

use photonscope_core::error::{Error, Result};
use photonscope_core::material::Rgb;
use photonscope_core::render::Frame;
use std::path::Path;

/// How an image stores radiance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Encoding {
    /// Linear floats (PFM, OpenEXR): radiance as it is.
    Linear,
    /// 8-bit sRGB (PPM, PNG), after an exposure scale: rounded and clipped at 1.
    Srgb8,
}

/// An image read from a file, as linear radiance (8-bit ones decoded and divided by the
/// exposure).
#[derive(Clone, Debug)]
pub struct InputImage {
    /// The radiance, top row first.
    pub frame: Frame,
    /// What the file stored.
    pub encoding: Encoding,
}

/// The linear value of an sRGB code `c`, before an exposure scale.
pub fn srgb8_to_linear(c: u8) -> f32 {
    let s = c as f32 / 255.0;
    if s <= 0.040_45 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// `frame` as an 8-bit sRGB file with `exposure` would hold it, decoded back to radiance.
pub fn quantised(frame: &Frame, exposure: f32) -> Frame {
    let codes = frame.to_srgb8(exposure);
    let mut out = Frame::new(frame.width, frame.height);
    for (p, c) in out.pixels.iter_mut().zip(codes.chunks_exact(3)) {
        *p = Rgb::new(
            srgb8_to_linear(c[0]),
            srgb8_to_linear(c[1]),
            srgb8_to_linear(c[2]),
        ) / exposure;
    }
    out
}

/// Reads `path` (.pfm, .exr, .ppm or .png); 8-bit images are decoded with `exposure`.
pub fn read_image(path: &Path, exposure: f32) -> Result<InputImage> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, "read", e))?;
    let bad = |why: String| Error::input(format!("{}: {why}", path.display()));
    let (frame, encoding) =
        match ext.as_deref() {
            Some("pfm") => (read_pfm(&bytes).map_err(bad)?, Encoding::Linear),
            Some("ppm") => (
                decode8(read_ppm(&bytes).map_err(bad)?, exposure),
                Encoding::Srgb8,
            ),
            Some("exr") => (read_exr(&bytes).map_err(bad)?, Encoding::Linear),
            Some("png") => (
                decode8(read_png(&bytes).map_err(bad)?, exposure),
                Encoding::Srgb8,
            ),
            _ => return Err(bad(
                "unknown image extension; check reads .pfm, .exr (linear), .ppm, .png (8-bit sRGB)"
                    .into(),
            )),
        };
    if let Some((i, p)) = frame
        .pixels
        .iter()
        .enumerate()
        .find(|(_, p)| !(p.is_finite() && p.min_element() >= 0.0))
    {
        let w = frame.width as usize;
        return Err(bad(format!(
            "pixel {},{} is {:?}: radiance must be finite and not negative",
            i % w,
            i / w,
            p.to_array()
        )));
    }
    Ok(InputImage { frame, encoding })
}

type Rgb8 = (u32, u32, Vec<u8>);

fn decode8((w, h, codes): Rgb8, exposure: f32) -> Frame {
    let mut f = Frame::new(w, h);
    for (p, c) in f.pixels.iter_mut().zip(codes.chunks_exact(3)) {
        *p = Rgb::new(
            srgb8_to_linear(c[0]),
            srgb8_to_linear(c[1]),
            srgb8_to_linear(c[2]),
        ) / exposure;
    }
    f
}

/// The header fields of a PNM-style file: `n` whitespace-separated tokens (comments
/// from `#` to the end of a line skipped) and the offset after the single whitespace
/// byte that ends the last one.
fn header(bytes: &[u8], n: usize) -> std::result::Result<(Vec<String>, usize), String> {
    let mut fields = Vec::new();
    let mut at = 0;
    while fields.len() < n {
        while at < bytes.len() && (bytes[at].is_ascii_whitespace() || bytes[at] == b'#') {
            if bytes[at] == b'#' {
                while at < bytes.len() && bytes[at] != b'\n' {
                    at += 1;
                }
            } else {
                at += 1;
            }
        }
        let start = at;
        while at < bytes.len() && !bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        if at >= bytes.len() {
            return Err("the header is cut short".into());
        }
        fields.push(String::from_utf8_lossy(&bytes[start..at]).to_string());
        at += 1;
    }
    Ok((fields, at))
}

fn size(w: &str, h: &str) -> std::result::Result<(u32, u32), String> {
    match (w.parse::<u32>(), h.parse::<u32>()) {
        (Ok(a), Ok(b)) if a > 0 && b > 0 && a <= 16384 && b <= 16384 => Ok((a, b)),
        _ => Err(format!(
            "the size {w}x{h} in the header is not 1 to 16384 pixels a side"
        )),
    }
}

fn read_pfm(bytes: &[u8]) -> std::result::Result<Frame, String> {
    let (f, at) = header(bytes, 4)?;
    let channels = match f[0].as_str() {
        "PF" => 3,
        "Pf" => 1,
        _ => return Err("not a PFM file: it does not start with PF or Pf".into()),
    };
    let (w, h) = size(&f[1], &f[2])?;
    let scale: f32 = f[3]
        .parse()
        .map_err(|_| format!("the scale `{}` in the header is not a number", f[3]))?;
    let little = scale < 0.0;
    let n = w as usize * h as usize * channels;
    let data = &bytes[at..];
    if data.len() < n * 4 {
        return Err(format!(
            "the header says {w}x{h} pixels but the file holds only {} bytes of them",
            data.len()
        ));
    }
    let mut frame = Frame::new(w, h);
    for (i, c) in data[..n * 4].chunks_exact(4).enumerate() {
        let b = [c[0], c[1], c[2], c[3]];
        let v = if little {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        };
        let px = i / channels;
        // PFM rows run from the bottom of the picture up.
        let (x, y) = (px % w as usize, h as usize - 1 - px / w as usize);
        let p = &mut frame.pixels[y * w as usize + x];
        if channels == 1 {
            *p = Rgb::splat(v);
        } else {
            p[i % 3] = v;
        }
    }
    Ok(frame)
}

fn read_ppm(bytes: &[u8]) -> std::result::Result<Rgb8, String> {
    let (f, at) = header(bytes, 4)?;
    if f[0] != "P6" {
        return Err(format!(
            "not a binary PPM (P6) file: it starts with `{}`",
            f[0]
        ));
    }
    let (w, h) = size(&f[1], &f[2])?;
    if f[3] != "255" {
        return Err(format!(
            "its maximum value is {}, check reads 8-bit PPM (255) only; write PFM or EXR for more",
            f[3]
        ));
    }
    let n = w as usize * h as usize * 3;
    if bytes.len() < at + n {
        return Err(format!(
            "the header says {w}x{h} pixels but the file holds only {} bytes of them",
            bytes.len() - at
        ));
    }
    Ok((w, h, bytes[at..at + n].to_vec()))
}

fn read_png(bytes: &[u8]) -> std::result::Result<Rgb8, String> {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .map_err(|e| format!("not a readable PNG: {e}"))?;
    use image::DynamicImage as D;
    match &img {
        D::ImageRgb8(_) | D::ImageRgba8(_) | D::ImageLuma8(_) | D::ImageLumaA8(_) => {}
        _ => {
            return Err(
                "a PNG of more than 8 bits per channel: check reads 8-bit PNG; write PFM or EXR for more"
                    .into(),
            )
        }
    }
    let rgb = img.to_rgb8();
    Ok((rgb.width(), rgb.height(), rgb.into_raw()))
}

fn read_exr(bytes: &[u8]) -> std::result::Result<Frame, String> {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::OpenExr)
        .map_err(|e| format!("not a readable OpenEXR file: {e}"))?;
    let rgb = img.to_rgb32f();
    let (w, h) = size(&rgb.width().to_string(), &rgb.height().to_string())?;
    let mut frame = Frame::new(w, h);
    for (p, c) in frame.pixels.iter_mut().zip(rgb.as_raw().chunks_exact(3)) {
        *p = Rgb::new(c[0], c[1], c[2]);
    }
    Ok(frame)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decoding_inverts_the_encoder_at_every_code() {
        for c in 0..=255u8 {
            assert_eq!(
                photonscope_core::render::linear_to_srgb8(srgb8_to_linear(c)),
                c
            );
        }
    }

    #[test]
    fn pfm_rows_run_bottom_up_in_both_byte_orders() {
        let mut f = Frame::new(2, 2);
        f.pixels[1] = Rgb::new(1.0, 2.0, 3.0); // top right
        let le = photonscope_core::output::encode_image(
            &f,
            photonscope_core::output::ImageFormat::Pfm,
            1.0,
        )
        .unwrap();
        assert_eq!(read_pfm(&le).unwrap().pixels, f.pixels);
        let mut be = b"PF\n2 2\n1.0\n".to_vec();
        for y in (0..2).rev() {
            for x in 0..2 {
                for c in f.pixels[y * 2 + x].to_array() {
                    be.extend_from_slice(&c.to_be_bytes());
                }
            }
        }
        assert_eq!(read_pfm(&be).unwrap().pixels, f.pixels);
        assert!(read_pfm(&be[..20]).unwrap_err().contains("holds only"));
    }
}

//! The other renderer's images: linear PFM and OpenEXR, or 8-bit PPM (binary P6 or
//! ASCII P3) and PNG in the encoding `--encoding` names (src/check/encoding.rs; sRGB by
//! default).

use photonscope_core::error::{Error, Result};
use photonscope_core::input::{pnm, shown_path, shown_value, InputFile, Watched};
use photonscope_core::material::Rgb;
use photonscope_core::render::Frame;
use std::path::Path;

pub use super::encoding::{Encoding, EncodingChoice};

/// An image read from a file, as linear radiance (8-bit ones decoded and divided by the
/// exposure).
#[derive(Clone, Debug)]
pub struct InputImage {
    /// The radiance, top row first.
    pub frame: Frame,
    /// What the file stored.
    pub encoding: Encoding,
}

/// `frame` as an 8-bit sRGB file with `exposure` would hold it, decoded back to radiance.
pub fn quantised(frame: &Frame, exposure: f32) -> Frame {
    Encoding::Srgb8.round_trip(frame, exposure)
}

/// The largest width and height of an image check reads.
pub const MAX_SIDE: u32 = 16384;

/// Reads `path` (.pfm, .exr, .ppm or .png); 8-bit images are decoded with `exposure`.
///
/// The file is read as every input is ([`photonscope_core::input::InputFile`]): a regular file only,
/// its size checked before its pixels are read. A PFM or PPM must be exactly as long as
/// its header says; a PNG or OpenEXR file at most `compressed_limit` bytes for the size
/// its header gives. Missing, unreadable, not a regular file, too large or not an image:
/// an input error (exit code 2) naming the file. Ctrl-C stops the read and the decoding.
pub fn read_image(path: &Path, exposure: f32) -> Result<InputImage> {
    read_image_as(path, exposure, None)
}

/// [`read_image`] with 8-bit images decoded as `choice` says (sRGB when `None`). A
/// `choice` other than linear for a float image is refused: its values are radiance.
pub fn read_image_as(
    path: &Path,
    exposure: f32,
    choice: Option<EncodingChoice>,
) -> Result<InputImage> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let bad = |why: String| Error::input(format!("{}: {why}", shown_path(path)));
    // A FIFO or a device is refused as such, whatever its name.
    let file = InputFile::open(path, "image")?;
    if !matches!(ext.as_deref(), Some("pfm" | "ppm" | "exr" | "png")) {
        return Err(bad(
            "unknown image extension; check reads .pfm, .exr (linear), .ppm, .png (8-bit sRGB, or as --encoding says)"
                .into(),
        ));
    }
    let eight = choice.unwrap_or(EncodingChoice::Srgb).eight_bit();
    if matches!(ext.as_deref(), Some("pfm" | "exr"))
        && choice.is_some_and(|c| c != EncodingChoice::Linear)
    {
        return Err(bad(format!(
            "--encoding {} is for 8-bit images (.ppm, .png); this file holds linear floats, read as they are",
            eight.flag()
        )));
    }
    let (frame, encoding) = match ext.as_deref() {
        Some("pfm") => (read_pfm(file)?, Encoding::Linear),
        Some("ppm") => (decode8(read_ppm(file)?, eight, exposure), eight),
        Some("exr") => (
            read_exr(&read_compressed(
                file,
                image::ImageFormat::OpenExr,
                "OpenEXR file",
            )?)
            .map_err(bad)?,
            Encoding::Linear,
        ),
        _ => (
            decode8(
                read_png(&read_compressed(file, image::ImageFormat::Png, "PNG")?).map_err(bad)?,
                eight,
                exposure,
            ),
            eight,
        ),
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

/// The most bytes a PNG or OpenEXR file of `w` × `h` pixels may hold: 64 bytes a pixel
/// (sixteen 32-bit channels; a 16-bit RGBA PNG needs 8, stored uncompressed), a byte a
/// row, and 1 MiB of header and other chunks.
pub fn compressed_limit(w: u32, h: u32) -> u64 {
    64 * w as u64 * h as u64 + h as u64 + (1 << 20)
}

/// A compressed image's header decoded, its size in pixels checked ([`MAX_SIDE`]) and
/// the file's size against [`compressed_limit`], then the file decoded, watching
/// Ctrl-C as it reads.
fn read_compressed(
    mut file: InputFile,
    format: image::ImageFormat,
    kind: &str,
) -> Result<image::DynamicImage> {
    use std::io::Cursor;
    let limits = || {
        let mut l = image::Limits::default();
        l.max_image_width = Some(MAX_SIDE);
        l.max_image_height = Some(MAX_SIDE);
        l
    };
    let unreadable = |file: &InputFile, e: image::ImageError| {
        if photonscope_core::interrupt::requested() {
            return Error::Interrupted;
        }
        file.refuse(format!("not a readable {kind}: {e}"))
    };
    let mut head = Vec::new();
    file.fill(&mut head, 1 << 20)?;
    let mut r = image::ImageReader::with_format(Cursor::new(&head), format);
    r.limits(limits());
    let (w, h) = r.into_dimensions().map_err(|e| unreadable(&file, e))?;
    file.check_limit(
        compressed_limit(w, h),
        &format!(" for its {w}x{h} pixels (64 bytes a pixel and 1 MiB)"),
    )?;
    let mut bytes = head;
    file.fill(&mut bytes, file.len().saturating_add(1))?;
    let mut r = image::ImageReader::with_format(Watched::new(Cursor::new(bytes)), format);
    r.limits(limits());
    r.decode().map_err(|e| unreadable(&file, e))
}

type Rgb8 = (u32, u32, Vec<u8>);

fn decode8((w, h, codes): Rgb8, encoding: Encoding, exposure: f32) -> Frame {
    encoding.decode_frame(w, h, &codes, exposure)
}

fn read_pfm(file: InputFile) -> Result<Frame> {
    let p = pnm::read(file, 4, "PFM image", "", |f| pnm::pfm_bytes(f, MAX_SIDE))?;
    let (w, h) = pnm::side(&p.fields, MAX_SIDE).unwrap_or((0, 0));
    let mut frame = Frame::new(w, h);
    pnm::pfm_pixels(&p, |i, c| frame.pixels[i] = Rgb::from_array(c));
    Ok(frame)
}

fn read_ppm(mut file: InputFile) -> Result<Rgb8> {
    if file.sample(2)? == b"P3" {
        let p = pnm::read_plain_ppm(file, "PPM image", MAX_SIDE)?;
        let (w, h) = pnm::side(&p.fields, MAX_SIDE).unwrap_or((0, 0));
        return Ok((w, h, p.data));
    }
    let p = pnm::read(file, 4, "PPM image", "", |f| {
        if f[0] != "P6" {
            return Err(format!(
                "not a PPM (P6 or P3) file: it starts with {}",
                shown_value(&f[0])
            ));
        }
        let (w, h) = pnm::side(f, MAX_SIDE)?;
        if f[3] != "255" {
            return Err(format!(
                "its maximum value is {}, check reads 8-bit PPM (255) only; write PFM or EXR for more",
                shown_value(&f[3])
            ));
        }
        Ok((w as u64 * h as u64 * 3, format!("{w}x{h} pixels")))
    })?;
    let (w, h) = pnm::side(&p.fields, MAX_SIDE).unwrap_or((0, 0));
    Ok((w, h, p.data))
}

fn read_png(img: &image::DynamicImage) -> std::result::Result<Rgb8, String> {
    use image::DynamicImage as D;
    match img {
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

fn read_exr(img: &image::DynamicImage) -> std::result::Result<Frame, String> {
    let rgb = img.to_rgb32f();
    let mut frame = Frame::new(rgb.width(), rgb.height());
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
                photonscope_core::render::linear_to_srgb8(super::super::encoding::srgb8_to_linear(
                    c
                )),
                c
            );
        }
    }

    #[test]
    fn pfm_rows_run_bottom_up_in_both_byte_orders() {
        let dir = std::env::temp_dir().join(format!("photonscope-pfm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.pfm");
        let read = |bytes: &[u8]| {
            std::fs::write(&path, bytes).unwrap();
            read_pfm(InputFile::open(&path, "image").unwrap())
        };
        let mut f = Frame::new(2, 2);
        f.pixels[1] = Rgb::new(1.0, 2.0, 3.0); // top right
        let le = photonscope_core::output::encode_image(
            &f,
            photonscope_core::output::ImageFormat::Pfm,
            1.0,
        )
        .unwrap();
        assert_eq!(read(&le).unwrap().pixels, f.pixels);
        let mut be = b"PF\n2 2\n1.0\n".to_vec();
        for y in (0..2).rev() {
            for x in 0..2 {
                for c in f.pixels[y * 2 + x].to_array() {
                    be.extend_from_slice(&c.to_be_bytes());
                }
            }
        }
        assert_eq!(read(&be).unwrap().pixels, f.pixels);
        let e = read(&be[..20]).unwrap_err().to_string();
        assert!(
            e.contains("the header says 2x2 pixels, 59 bytes with the header, but the PFM image is 20 bytes"),
            "{e}"
        );
        let mut tail = be.clone();
        tail.push(0);
        assert!(read(&tail).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

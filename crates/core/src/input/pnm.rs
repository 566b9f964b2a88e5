//! Images of the PNM family (binary PFM, linear floats; binary PPM, 8 bits; ASCII PPM,
//! P3): the header is read first, and the file's size checked against what the header
//! announces before a pixel is read. A valid 16×12 PFM followed by a 2 GiB tail is
//! refused after reading its header, never allocated whole. An ASCII PPM's samples are
//! decimal numbers of any length of white space apart, so its size has a bound
//! ([`MAX_PLAIN_BYTES_PER_SAMPLE`]) rather than an exact length, and every sample is
//! read strictly: a whole number in range, as many as the header says, nothing after.

use super::InputFile;
use crate::error::Result;

/// The most bytes a header may take: four fields, with comments.
pub const MAX_HEADER: u64 = 4096;

/// A file's header fields and the pixel bytes after it.
#[derive(Debug)]
pub struct Pnm {
    /// The header's fields (`PF`, width, height, scale).
    pub fields: Vec<String>,
    /// The bytes after the header: exactly as many as the header announced.
    pub data: Vec<u8>,
}

/// The header fields of a PNM-style file: `n` whitespace-separated tokens (comments from
/// `#` to the end of a line skipped) and the offset after the single whitespace byte
/// that ends the last one.
pub fn header(bytes: &[u8], n: usize) -> std::result::Result<(Vec<String>, usize), String> {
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

/// Reads a file whose header has `n` fields. `announced` reads the fields and says how
/// many bytes of pixels follow and what they are (`(2304, "16x12 pixels")`), or why the
/// file is refused (the sentence after `FILE: `). The file must hold exactly the header
/// and those bytes; `kind` names the format in messages ("PFM image"), `hint` ends them.
pub fn read(
    mut file: InputFile,
    n: usize,
    kind: &str,
    hint: &str,
    announced: impl Fn(&[String]) -> std::result::Result<(u64, String), String>,
) -> Result<Pnm> {
    let mut head = Vec::new();
    file.fill(&mut head, MAX_HEADER)?;
    let bad = |why: &str| format!("not a {kind}: {why}{hint}");
    let (fields, at) = header(&head, n).map_err(|e| file.refuse(bad(&e)))?;
    let (bytes, what) = announced(&fields).map_err(|e| file.refuse(e))?;
    let expected = (at as u64).saturating_add(bytes);
    if file.len() != expected {
        return Err(file.refuse(format!(
            "the header says {what}, {expected} bytes with the header, but the {kind} is {} bytes{hint}",
            file.len()
        )));
    }
    head.truncate(expected.min(head.len() as u64) as usize);
    file.fill(&mut head, expected.saturating_add(1))?;
    if head.len() as u64 != expected {
        return Err(file.refuse(format!("the {kind} changed size while it was read")));
    }
    let data = head.split_off(at);
    Ok(Pnm { fields, data })
}

/// Each pixel of a PFM file, `f(index, [r, g, b])` with the index counted from the top
/// row (a grey `Pf` file's value in all three): `p` as [`read`] returns it with
/// [`pfm_bytes`]. The caller writes into its own image, so decoding holds the file's
/// bytes and the image, no third copy.
pub fn pfm_pixels(p: &Pnm, mut f: impl FnMut(usize, [f32; 3])) {
    let grey = p.fields[0] == "Pf";
    let (w, h) = (dims(&p.fields).0 as usize, dims(&p.fields).1 as usize);
    let little = p.fields[3].parse::<f32>().is_ok_and(|s| s < 0.0);
    let channels = if grey { 1 } else { 3 };
    let value = |c: &[u8]| {
        let b = [c[0], c[1], c[2], c[3]];
        if little {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        }
    };
    for (px, c) in p.data.chunks_exact(4 * channels).enumerate().take(w * h) {
        let rgb = if grey {
            [value(c); 3]
        } else {
            [value(&c[0..4]), value(&c[4..8]), value(&c[8..12])]
        };
        // PFM rows run from the bottom of the picture up.
        let (x, y) = (px % w, h - 1 - px / w);
        f(y * w + x, rgb);
    }
}

fn dims(f: &[String]) -> (u32, u32) {
    (f[1].parse().unwrap_or(0), f[2].parse().unwrap_or(0))
}

/// The pixel bytes a PFM header announces, for [`read`]: `PF` (colour) or `Pf` (grey),
/// a width and height of 1 to `max_side` pixels, and a scale (negative: little-endian).
pub fn pfm_bytes(f: &[String], max_side: u32) -> std::result::Result<(u64, String), String> {
    let channels = match f[0].as_str() {
        "PF" => 3,
        "Pf" => 1,
        _ => return Err("not a PFM image: it does not start with PF or Pf".into()),
    };
    let (w, h) = side(f, max_side)?;
    if f[3].parse::<f32>().is_err() {
        return Err(format!(
            "not a PFM image: the scale {} in the header is not a number",
            super::shown_value(&f[3])
        ));
    }
    Ok((
        w as u64 * h as u64 * channels * 4,
        format!("{w}x{h} pixels"),
    ))
}

/// The width and height of a header, each 1 to `max_side`.
pub fn side(f: &[String], max_side: u32) -> std::result::Result<(u32, u32), String> {
    match (f[1].parse::<u32>(), f[2].parse::<u32>()) {
        (Ok(a), Ok(b)) if a > 0 && b > 0 && a <= max_side && b <= max_side => Ok((a, b)),
        _ => Err(format!(
            "the size {}x{} in the header is not 1 to {max_side} pixels a side",
            super::shown_value(&f[1]),
            super::shown_value(&f[2])
        )),
    }
}

/// The most bytes an ASCII PPM may take per sample, with its white space: `255` and a
/// separator take 4, and a writer that pads or breaks lines takes a few more; 16 is
/// far beyond any writer's and keeps a file of spaces from being read without end.
pub const MAX_PLAIN_BYTES_PER_SAMPLE: u64 = 16;

/// Reads an ASCII PPM (P3) whose samples are at most 255: `P3`, width, height and
/// maximum value (which must be 255, as a binary PPM's) in the header, then 3 × width ×
/// height decimal samples separated by white space, row by row from the top. The
/// samples are returned as bytes, as a P6 file holds them. `max_side` bounds the width
/// and height; `kind` names the format in messages ("PPM image"). Every error names the
/// file, and a bad sample its line and column and what it is.
pub fn read_plain_ppm(mut file: InputFile, kind: &str, max_side: u32) -> Result<Pnm> {
    let mut head = Vec::new();
    file.fill(&mut head, MAX_HEADER)?;
    let (fields, at) = header(&head, 4).map_err(|e| file.refuse(format!("not a {kind}: {e}")))?;
    if fields[0] != "P3" {
        return Err(file.refuse(format!(
            "not an ASCII PPM (P3) file: it starts with {}",
            super::shown_value(&fields[0])
        )));
    }
    let (w, h) = side(&fields, max_side).map_err(|e| file.refuse(e))?;
    if fields[3] != "255" {
        return Err(file.refuse(format!(
            "its maximum value is {}, check reads 8-bit PPM (255) only; write PFM or EXR for more",
            super::shown_value(&fields[3])
        )));
    }
    let samples = 3 * w as u64 * h as u64;
    let limit = (at as u64).saturating_add(samples.saturating_mul(MAX_PLAIN_BYTES_PER_SAMPLE));
    file.check_limit(
        limit,
        &format!(
            " for its {w}x{h} pixels ({MAX_PLAIN_BYTES_PER_SAMPLE} bytes a sample with its white space)"
        ),
    )?;
    file.fill(&mut head, limit.saturating_add(1))?;
    let text = &head[at..];
    // The line and column of byte `i` of the raster, counted in the whole file.
    let place = |i: usize| {
        let before = &head[..at + i];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let col = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
        (line, col)
    };
    let mut data = Vec::with_capacity(samples as usize);
    let mut i = 0;
    while i < text.len() {
        if text[i].is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        while i < text.len() && !text[i].is_ascii_whitespace() {
            i += 1;
        }
        let token = String::from_utf8_lossy(&text[start..i]);
        let (line, col) = place(start);
        if data.len() as u64 == samples {
            return Err(file.refuse(format!(
                "line {line}, column {col}: {} after the last of the {samples} samples the header's {w}x{h} pixels hold",
                super::shown_value(&token)
            )));
        }
        match token.parse::<u32>() {
            Ok(v) if v <= 255 && token.bytes().all(|b| b.is_ascii_digit()) => data.push(v as u8),
            _ => {
                let (x, y, c) = (
                    data.len() as u64 / 3 % w as u64,
                    data.len() as u64 / 3 / w as u64,
                    ["red", "green", "blue"][data.len() % 3],
                );
                return Err(file.refuse(format!(
                    "line {line}, column {col}: the {c} sample of pixel {x},{y} is {}, not a whole number from 0 to 255",
                    super::shown_value(&token)
                )));
            }
        }
        if data.len() % (1 << 16) == 0 {
            crate::interrupt::check()?;
        }
    }
    if (data.len() as u64) < samples {
        return Err(file.refuse(format!(
            "the header says {w}x{h} pixels, {samples} samples, but the {kind} holds {}",
            data.len()
        )));
    }
    Ok(Pnm { fields, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_fields_skip_comments() {
        let (f, at) = header(b"P6\n# made by hand\n2 3\n255\nxyz", 4).unwrap();
        assert_eq!(f, ["P6", "2", "3", "255"]);
        assert_eq!(at, 26);
        assert!(header(b"PF\n2", 4).is_err());
    }
}

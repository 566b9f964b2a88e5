//! Sanity first: cheap checks that catch a black image, a wrong exposure, units or
//! encoding, and a mirrored camera before photonscope renders its reference, each said
//! in one sentence with the fix.
//!
//! - **The light's own pixels** ([`light_check`]): camera rays that meet an emitter's
//!   front see its radiance L_e and nothing else, in every method and every correct
//!   renderer, with no noise. Found from the scene with camera rays only (the pixel's
//!   centre and four points near its corners, so that a pixel filter or an edge does
//!   not mix in the surroundings), no render.
//! - **Mirror, scale and encoding** ([`compare`]): these need photonscope's picture of
//!   the scene. The cheapest faithful one is one render at the check's own settings
//!   with the reference's first seed: the reference renders that seed anyway and takes
//!   this frame instead of rendering it again, so the sanity check costs nothing that
//!   the test would not spend (the emitter mask alone cannot tell a mirrored Cornell box:
//!   its light is centred). The comparison is on block means, whose noise in one frame
//!   is a few percent, against differences (a mirrored wall, a factor 2) of tens.

use super::blocks::{block_rgb, grid, Block};
use super::encoding::Encoding;
use super::labels::SanityCheck;
use photonscope_core::material::Rgb;
use photonscope_core::render::Frame;
use photonscope_core::scene::Scene;

/// A light's pixel must read L_e within this factor or the check stops: beyond any
/// pixel filter or spectral rounding of a correct renderer (a few percent), and below
/// the factors that mistranslations give (0.5 for half the radiance, 0.46 for codes read
/// with the wrong curve).
pub const LIGHT_STOP: f64 = 0.2;

/// A light's pixel off by more than this (and less than [`LIGHT_STOP`]) is a remark.
pub const LIGHT_REMARK: f64 = 0.03;

/// Misfits (the median over the blocks with light of |ln(image/photonscope)|) below this
/// are the noise of one frame's block means; a mirror or an encoding is named only where
/// it brings the misfit below it, from at least twice as much.
pub const MISFIT_NOISE: f64 = 0.05;

/// A uniform factor outside [1/SCALE_STOP, SCALE_STOP] stops the check: no classic
/// mistake scales an image that much (2π r² halves it, k_d (N·L) is at most π).
pub const SCALE_STOP: f64 = 8.0;

/// A uniform factor further from 1 than this is remarked on.
pub const SCALE_REMARK: f64 = 0.1;

/// What the sanity checks found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sanity {
    /// The sentence that ends the check (exit 3) with its kind ("black", "light",
    /// "encoding", "mirror", "scale"), when one does.
    pub stop: Option<(SanityCheck, String)>,
    /// Sentences for the report's remarks.
    pub remarks: Vec<String>,
    /// What the light's own pixels read over L_e, per channel (`None`: no pixel sees a
    /// light, or a channel clips).
    pub light_ratio: Option<[Option<f64>; 3]>,
}

/// The pixels whose centre and four points 0.3 px from its corners all meet the front
/// of one area light, with that light's L_e: (pixel index, L_e).
pub fn light_pixels(scene: &Scene, w: u32, h: u32) -> Vec<(usize, Rgb)> {
    const PROBES: [(f32, f32); 5] = [(0.5, 0.5), (0.2, 0.2), (0.8, 0.2), (0.2, 0.8), (0.8, 0.8)];
    let mut out = Vec::new();
    for y in 0..h {
        if photonscope_core::interrupt::requested() {
            break;
        }
        for x in 0..w {
            let mut seen: Option<(usize, Rgb)> = None;
            let all = PROBES.iter().all(|&(dx, dy)| {
                let ray = scene.camera.ray(x as f32 + dx, y as f32 + dy, w, h);
                let Some(hit) = scene.geometry.intersect(&ray, f32::INFINITY) else {
                    return false;
                };
                let Some(l) = scene.light_of_object(hit.tag.object) else {
                    return false;
                };
                let le = scene.lights[l].emitted_towards(-ray.d);
                if le.max_element() <= 0.0 {
                    return false;
                }
                *seen.get_or_insert((l, le)) == (l, le)
            });
            if let (true, Some((_, le))) = (all, seen) {
                out.push(((y * w + x) as usize, le));
            }
        }
    }
    out
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => None,
        n if n % 2 == 1 => Some(v[n / 2]),
        n => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

/// "(17, 12, 4)".
fn triple(c: Rgb) -> String {
    let [r, g, b] = c.to_array().map(|v| super::report::r6(v as f64));
    format!("({r}, {g}, {b})")
}

/// "0.46" to three significant digits.
fn sig(x: f64) -> String {
    let e = if x > 0.0 { x.log10().floor() as i32 } else { 0 };
    format!("{:.*}", (2 - e).max(0) as usize, x)
}

/// The 8-bit encodings tried when the one given does not fit.
const CANDIDATES: [Encoding; 5] = [
    Encoding::Srgb8,
    Encoding::Gamma8 { gamma: 2.2 },
    Encoding::Gamma8 { gamma: 1.8 },
    Encoding::Gamma8 { gamma: 2.4 },
    Encoding::Linear8,
];

/// The light's own pixels of `image` (stored as `encoding` with `exposure`) against
/// the L_e the scene gives them. Needs no render.
pub fn light_check(scene: &Scene, image: &Frame, encoding: Encoding, exposure: f32) -> Sanity {
    let mut out = Sanity::default();
    let lights = light_pixels(scene, image.width, image.height);
    let black = image.pixels.iter().all(|p| p.max_element() <= 0.0);
    if black {
        let sentence = match lights.first() {
            Some((_, le)) => format!(
                "the image is black: every pixel reads 0, the light's own pixels too, where L_e = {}; the renderer wrote no light (check that it saved its image, and its exposure)",
                triple(*le)
            ),
            None => "the image is black: every pixel reads 0; the renderer wrote no light (check that it saved its image, and its exposure)".to_string(),
        };
        out.stop = Some((SanityCheck::Black, sentence));
        return out;
    }
    if lights.len() < 4 {
        return out;
    }
    // What a correct image holds there: L_e, through the file's encoding.
    let expect = |le: Rgb, e: Encoding| e.round_trip_value(le, exposure);
    let clipped = |le: Rgb, c: usize| encoding.is_8bit() && (le[c] * exposure) >= 1.0;
    let ratios = |e: Encoding, codes: Option<&[u8]>| -> [Option<f64>; 3] {
        [0, 1, 2].map(|c| {
            let v: Vec<f64> = lights
                .iter()
                .filter(|(_, le)| !clipped(*le, c) && le[c] > 0.0)
                .map(|&(i, le)| {
                    let x = match codes {
                        Some(k) => e.decode(k[3 * i + c]) as f64 / exposure as f64,
                        None => image.pixels[i][c] as f64,
                    };
                    x / expect(le, e)[c] as f64
                })
                .collect();
            median(v)
        })
    };
    let read = ratios(encoding, None);
    out.light_ratio = Some(read);
    let le = lights[0].1;
    // Dark everywhere the light is, clipped channels included.
    let dark = lights.iter().all(|&(i, le)| {
        (0..3).all(|c| image.pixels[i][c] as f64 <= 0.01 * expect(le, encoding)[c] as f64)
    });
    if dark {
        out.stop = Some((
            SanityCheck::Light,
            format!(
                "the light's own pixels read 0.0 where L_e = {}: the renderer adds no emitted radiance where a camera ray meets the light (add L_e at the first hit of an emitter)",
                triple(le)
            ),
        ));
        return out;
    }
    let known: Vec<f64> = read.iter().flatten().copied().collect();
    let Some(r) = median(known.clone()) else {
        return out;
    };
    let off = (r.ln()).abs();
    if off <= (1.0 + LIGHT_REMARK).ln() {
        return out;
    }
    let words = format!(
        "the light's own pixels read {}×L_e (R {}, G {}, B {}) where L_e = {}",
        sig(r),
        read[0].map_or("clipped".into(), sig),
        read[1].map_or("clipped".into(), sig),
        read[2].map_or("clipped".into(), sig),
        triple(le)
    );
    // Another curve that makes the light read L_e names the encoding.
    if encoding.is_8bit() {
        let codes = encoding.codes(image, exposure);
        let best = CANDIDATES
            .iter()
            .filter(|&&e| e != encoding)
            .filter_map(|&e| {
                median(ratios(e, Some(&codes)).iter().flatten().copied().collect()).map(|r| (e, r))
            })
            .min_by(|a, b| a.1.ln().abs().total_cmp(&b.1.ln().abs()));
        if let Some((e, rb)) = best.filter(|(_, rb)| rb.ln().abs() <= (1.0 + LIGHT_REMARK).ln()) {
            out.stop = Some((
                SanityCheck::Encoding,
                format!(
                    "{words}: read as {} they read {}×L_e, so the image is {}, not {}: try --encoding {}",
                    e.describe(),
                    sig(rb),
                    e.describe(),
                    encoding.describe(),
                    e.flag()
                ),
            ));
            return out;
        }
    }
    if off > (1.0 + LIGHT_STOP).ln() {
        out.stop = Some((
            SanityCheck::Light,
            format!(
                "{words}: the image is {} by a factor {}: an exposure, units or encoding error (check the light's radiance and the scene's units, the exposure{})",
                if r < 1.0 { "darker" } else { "brighter" },
                sig(if r < 1.0 { 1.0 / r } else { r }),
                if encoding.is_8bit() { ", and --encoding" } else { "" }
            ),
        ));
    } else {
        out.remarks.push(format!(
            "{words}: off by more than {}%, which a pixel filter or spectral rendering can give; the test below decides",
            100.0 * LIGHT_REMARK
        ));
    }
    out
}

/// Each block's mean of `frame` per channel (three values a block: the Cornell box's red
/// and green walls have nearly the same mean over the channels, so a mirrored box is
/// seen only in the channels), mirrored left-right (`fx`) and up-down (`fy`) first.
fn means(frame: &Frame, blocks: &[Block], fx: bool, fy: bool) -> Vec<f64> {
    let (w, h) = (frame.width, frame.height);
    let f = if fx || fy {
        let mut m = Frame::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let (sx, sy) = (
                    if fx { w - 1 - x } else { x },
                    if fy { h - 1 - y } else { y },
                );
                m.pixels[(y * w + x) as usize] = frame.get(sx, sy);
            }
        }
        std::borrow::Cow::Owned(m)
    } else {
        std::borrow::Cow::Borrowed(frame)
    };
    blocks.iter().flat_map(|b| block_rgb(&f, b)).collect()
}

/// The median |ln(x/y) − ln s| over the blocks where `lit`, and s = exp(median ln(x/y)).
fn fit(x: &[f64], y: &[f64], lit: &[bool]) -> (f64, f64) {
    let l: Vec<f64> = x
        .iter()
        .zip(y)
        .zip(lit)
        .filter(|(_, &l)| l)
        .map(|((&x, &y), _)| (x.max(1e-12 * y) / y).ln())
        .collect();
    let s = median(l.clone()).unwrap_or(0.0);
    let m = median(l.iter().map(|v| (v - s).abs()).collect()).unwrap_or(0.0);
    (m, s.exp())
}

/// The image (stored as `encoding` with `exposure`) against photonscope's frame
/// `frame` of the first reference seed, on blocks of `block` pixels: mirrored, scaled or
/// in another encoding. `light` is what [`light_check`] found (a scale the light's
/// pixels share is an exposure or units factor; one they do not is left to the test,
/// which may name a mistake such as 2π r²).
pub fn compare(
    image: &Frame,
    frame: &Frame,
    encoding: Encoding,
    exposure: f32,
    block: u32,
    light: &Sanity,
) -> Sanity {
    let mut out = Sanity::default();
    let blocks = grid(image.width, image.height, block);
    let y = means(&encoding.round_trip(frame, exposure), &blocks, false, false);
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    let lit: Vec<bool> = y.iter().map(|&v| v > 0.01 * mean && v > 0.0).collect();
    if !lit.iter().any(|&l| l) {
        return out;
    }
    let x = means(image, &blocks, false, false);
    let (misfit, s) = fit(&x, &y, &lit);
    // Another encoding of the same codes that fits where this one does not.
    if encoding.is_8bit() && misfit > MISFIT_NOISE {
        let codes = encoding.codes(image, exposure);
        let (w, h) = (image.width, image.height);
        let best = CANDIDATES
            .iter()
            .filter(|&&e| e != encoding)
            .map(|&e| {
                let xe = means(
                    &e.decode_frame(w, h, &codes, exposure),
                    &blocks,
                    false,
                    false,
                );
                let ye = means(&e.round_trip(frame, exposure), &blocks, false, false);
                let (m, se) = fit(&xe, &ye, &lit);
                (e, m, se)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((e, m, se)) = best {
            if m < MISFIT_NOISE && m < 0.5 * misfit && se.ln().abs() < SCALE_REMARK {
                out.stop = Some((
                    SanityCheck::Encoding,
                    format!(
                        "read as {} your image's blocks differ from photonscope's by {:.1}% (median), read as {} by {:.1}%: the image is {}: try --encoding {}",
                        encoding.describe(),
                        100.0 * (misfit.exp() - 1.0),
                        e.describe(),
                        100.0 * (m.exp() - 1.0),
                        e.describe(),
                        e.flag()
                    ),
                ));
                return out;
            }
        }
    }
    // Mirrored: the misfit after the best scale, with the image flipped.
    let flips = [
        (
            true,
            false,
            "left-right",
            "flip your camera's x (its right vector, or the image's columns)",
        ),
        (
            false,
            true,
            "up-down",
            "flip your camera's y (its up vector, or the image's rows: PFM rows run bottom up)",
        ),
        (
            true,
            true,
            "left-right and up-down",
            "turn your camera's image by 180° (both its x and y are flipped)",
        ),
    ];
    let best = flips
        .iter()
        .map(|&(fx, fy, what, fix)| (fit(&means(image, &blocks, fx, fy), &y, &lit).0, what, fix))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((m, what, fix)) = best {
        if misfit > MISFIT_NOISE && m < MISFIT_NOISE && m < 0.5 * misfit {
            out.stop = Some((
                SanityCheck::Mirror,
                format!(
                    "your image matches photonscope's when mirrored {what} (blocks within {:.1}% against {:.1}% as it is): {fix}",
                    100.0 * (m.exp() - 1.0),
                    100.0 * (misfit.exp() - 1.0)
                ),
            ));
            return out;
        }
    }
    // A uniform factor: every block off by the same s.
    if misfit < MISFIT_NOISE && s.ln().abs() > (1.0 + SCALE_REMARK).ln() {
        let light_shares = light
            .light_ratio
            .and_then(|r| median(r.iter().flatten().copied().collect()))
            .is_some_and(|r| (r / s).ln().abs() < (1.0 + LIGHT_REMARK).ln() + MISFIT_NOISE);
        let words = format!(
            "the image is {}× photonscope's everywhere (every block within {:.1}% of that factor)",
            sig(s),
            100.0 * (misfit.exp() - 1.0)
        );
        if s.ln().abs() > SCALE_STOP.ln() || light_shares {
            out.stop = Some((
                SanityCheck::Scale,
                format!(
                    "{words}{}: an exposure or units factor; scale the image by {} or fix the units, the light's radiance or the exposure",
                    if light_shares { ", the light's own pixels too" } else { "" },
                    sig(1.0 / s)
                ),
            ));
        } else {
            out.remarks.push(format!(
                "{words}: an exposure or units factor, or a mistake that scales every estimate (2π r² halves it); the light's own pixels {}, and the test below decides",
                match light.light_ratio {
                    Some(_) => "read L_e",
                    None => "are not in view",
                }
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame with a bright left column band and a dark rest: mirrored left-right it
    /// is found mirrored; halved, scaled by 0.5.
    #[test]
    fn a_mirrored_or_scaled_frame_is_named() {
        let (w, h) = (64, 48);
        let mut f = Frame::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let v = 0.2 + 0.8 * (x < 20) as u32 as f32 + 0.3 * (y < 10) as u32 as f32;
                f.pixels[(y * w + x) as usize] = Rgb::splat(v);
            }
        }
        let none = Sanity::default();
        let same = compare(&f, &f, Encoding::Linear, 1.0, 16, &none);
        assert_eq!(same, Sanity::default());
        let mut m = f.clone();
        for y in 0..h {
            for x in 0..w {
                m.pixels[(y * w + x) as usize] = f.get(w - 1 - x, y);
            }
        }
        let s = compare(&m, &f, Encoding::Linear, 1.0, 16, &none);
        let (kind, sentence) = s.stop.unwrap();
        assert_eq!(kind, SanityCheck::Mirror);
        assert!(sentence.contains("mirrored left-right"), "{sentence}");
        let mut half = f.clone();
        for p in &mut half.pixels {
            *p *= 0.5;
        }
        let s = compare(&half, &f, Encoding::Linear, 1.0, 16, &none);
        assert!(s.stop.is_none(), "{s:?}");
        assert!(
            s.remarks[0].starts_with("the image is 0.500× photonscope's everywhere"),
            "{s:?}"
        );
        let mut tiny = f.clone();
        for p in &mut tiny.pixels {
            *p *= 0.01;
        }
        let s = compare(&tiny, &f, Encoding::Linear, 1.0, 16, &none);
        assert_eq!(s.stop.unwrap().0, SanityCheck::Scale);
    }
}

//! How an image stores radiance: linear floats, or 8-bit codes after an exposure scale
//! through a transfer curve (sRGB, a pure gamma, or none).
//!
//! An 8-bit image has lost its radiance to rounding and clipping; check compares it with
//! photonscope's frames put through the same curve with the same exposure and decoded
//! back ([`Encoding::round_trip`]), so rounding and clipping are on both sides of the
//! test. Which curve a file holds is not in the file (a PPM has no colour space, and
//! PNG's gAMA chunk is often missing or wrong), so `--encoding` says it; sRGB, what
//! photonscope writes, is the default.

use photonscope_core::material::Rgb;
use photonscope_core::render::Frame;

/// How an image stores radiance.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Encoding {
    /// Linear floats (PFM, OpenEXR): radiance as it is.
    Linear,
    /// 8-bit sRGB (IEC 61966-2-1) after an exposure scale, rounded and clipped at 1.
    Srgb8,
    /// 8-bit codes c = round(255 v^(1/γ)) of the exposed value v clipped to [0, 1].
    Gamma8 {
        /// γ (2.2 for the common "gamma 2.2" output).
        gamma: f32,
    },
    /// 8-bit codes c = round(255 v) of the exposed value v clipped to [0, 1], no curve.
    Linear8,
}

/// What `--encoding` asks for 8-bit images.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EncodingChoice {
    /// Codes proportional to radiance.
    Linear,
    /// The sRGB curve (the default for 8-bit images).
    Srgb,
    /// A pure power curve with this γ.
    Gamma(f32),
}

/// The smallest and largest γ `--encoding` takes.
pub const GAMMA_RANGE: (f32, f32) = (0.2, 5.0);

impl EncodingChoice {
    /// Reads `--encoding`'s value: `linear`, `srgb`, `gammaG` or a number G (the γ).
    pub fn parse(s: &str) -> std::result::Result<Self, String> {
        match s {
            "linear" => return Ok(EncodingChoice::Linear),
            "srgb" => return Ok(EncodingChoice::Srgb),
            _ => {}
        }
        let g = s.strip_prefix("gamma").unwrap_or(s);
        match g.parse::<f32>() {
            Ok(g) if (GAMMA_RANGE.0..=GAMMA_RANGE.1).contains(&g) => Ok(if g == 1.0 {
                EncodingChoice::Linear
            } else {
                EncodingChoice::Gamma(g)
            }),
            Ok(_) => Err(format!(
                "a gamma of {g} is not in {}..={}",
                GAMMA_RANGE.0, GAMMA_RANGE.1
            )),
            Err(_) => Err(format!(
                "`{s}` is not an encoding; expected linear, srgb, gamma2.2 or a number (the gamma)"
            )),
        }
    }

    /// The encoding of an 8-bit file read with this choice.
    pub fn eight_bit(self) -> Encoding {
        match self {
            EncodingChoice::Linear => Encoding::Linear8,
            EncodingChoice::Srgb => Encoding::Srgb8,
            EncodingChoice::Gamma(gamma) => Encoding::Gamma8 { gamma },
        }
    }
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

impl Encoding {
    /// Whether the file holds 8-bit codes.
    pub fn is_8bit(self) -> bool {
        self != Encoding::Linear
    }

    /// The linear value (before the exposure) of code `c`.
    pub fn decode(self, c: u8) -> f32 {
        let v = c as f32 / 255.0;
        match self {
            Encoding::Srgb8 => srgb8_to_linear(c),
            Encoding::Gamma8 { gamma } => v.powf(gamma),
            Encoding::Linear8 | Encoding::Linear => v,
        }
    }

    /// The code of the exposed value `v` (clipped to [0, 1]).
    pub fn encode(self, v: f32) -> u8 {
        let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        let s = match self {
            Encoding::Srgb8 => return photonscope_core::render::linear_to_srgb8(v),
            Encoding::Gamma8 { gamma } => v.powf(1.0 / gamma),
            Encoding::Linear8 | Encoding::Linear => v,
        };
        (s * 255.0 + 0.5) as u8
    }

    /// The radiance of `codes` (RGB, row-major) as this encoding stores it with
    /// `exposure`.
    pub fn decode_frame(self, w: u32, h: u32, codes: &[u8], exposure: f32) -> Frame {
        let table: Vec<f32> = (0..=255u8).map(|c| self.decode(c) / exposure).collect();
        let mut f = Frame::new(w, h);
        for (p, c) in f.pixels.iter_mut().zip(codes.chunks_exact(3)) {
            *p = Rgb::new(
                table[c[0] as usize],
                table[c[1] as usize],
                table[c[2] as usize],
            );
        }
        f
    }

    /// `frame` as a file of this encoding with `exposure` holds it, decoded back to
    /// radiance (linear floats: the frame itself).
    pub fn round_trip(self, frame: &Frame, exposure: f32) -> Frame {
        if !self.is_8bit() {
            return frame.clone();
        }
        let mut out = frame.clone();
        for p in &mut out.pixels {
            *p = self.round_trip_value(*p, exposure);
        }
        out
    }

    /// One radiance `v` as a file of this encoding with `exposure` holds it, decoded.
    pub fn round_trip_value(self, v: Rgb, exposure: f32) -> Rgb {
        if !self.is_8bit() {
            return v;
        }
        Rgb::from_array(
            (v * exposure)
                .to_array()
                .map(|c| self.decode(self.encode(c)) / exposure),
        )
    }

    /// The 8-bit codes behind a frame this encoding decoded with `exposure` (each
    /// decoded value encodes back to its own code).
    pub fn codes(self, frame: &Frame, exposure: f32) -> Vec<u8> {
        frame
            .pixels
            .iter()
            .flat_map(|p| (*p * exposure).to_array().map(|v| self.encode(v)))
            .collect()
    }

    /// The value `--encoding` takes for it ("srgb", "gamma2.2", "linear").
    pub fn flag(self) -> String {
        match self {
            Encoding::Srgb8 => "srgb".into(),
            Encoding::Gamma8 { gamma } => format!("gamma{gamma}"),
            Encoding::Linear8 | Encoding::Linear => "linear".into(),
        }
    }

    /// The encoding in words ("8-bit sRGB").
    pub fn describe(self) -> String {
        match self {
            Encoding::Linear => "linear floats".into(),
            Encoding::Srgb8 => "8-bit sRGB".into(),
            Encoding::Gamma8 { gamma } => format!("8-bit gamma {gamma}"),
            Encoding::Linear8 => "8-bit linear".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every code decodes to a value that encodes back to it, in every encoding (so the
    /// codes behind a decoded image are known exactly); the gamma curve is the power
    /// law: code 186 is 0.7294 of full scale, 0.7294^2.2 = 0.4993.
    #[test]
    fn every_code_survives_the_round_trip() {
        for e in [
            Encoding::Srgb8,
            Encoding::Gamma8 { gamma: 2.2 },
            Encoding::Gamma8 { gamma: 1.8 },
            Encoding::Linear8,
        ] {
            for c in 0..=255u8 {
                assert_eq!(e.encode(e.decode(c)), c, "{e:?} {c}");
            }
        }
        let g = Encoding::Gamma8 { gamma: 2.2 };
        assert!((g.decode(186) - (186.0f32 / 255.0).powf(2.2)).abs() < 1e-6);
        assert!((g.decode(186) - 0.4993).abs() < 1e-3);
        assert_eq!(g.encode(0.5), 186);
        assert_eq!(Encoding::Linear8.encode(0.5), 128);
    }

    #[test]
    fn the_flag_reads_names_gammas_and_numbers() {
        assert_eq!(EncodingChoice::parse("srgb"), Ok(EncodingChoice::Srgb));
        assert_eq!(EncodingChoice::parse("linear"), Ok(EncodingChoice::Linear));
        assert_eq!(
            EncodingChoice::parse("gamma2.2"),
            Ok(EncodingChoice::Gamma(2.2))
        );
        assert_eq!(EncodingChoice::parse("1.8"), Ok(EncodingChoice::Gamma(1.8)));
        assert_eq!(EncodingChoice::parse("gamma1"), Ok(EncodingChoice::Linear));
        assert!(EncodingChoice::parse("gamma9")
            .unwrap_err()
            .contains("not in 0.2..=5"));
        assert!(EncodingChoice::parse("rec709")
            .unwrap_err()
            .contains("expected linear, srgb, gamma2.2"));
    }
}

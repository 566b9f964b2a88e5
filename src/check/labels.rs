//! The small closed sets of names that check's reports carry: which sanity check ended
//! a check, which way a block or surface is off, the multiple-test correction, and
//! where the images' variance comes from. Each serializes as the word the report has
//! always written.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which sanity check ended a check before the test (docs/check.md, "Sanity first").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum SanityCheck {
    /// Every pixel reads 0.
    #[default]
    Black,
    /// The light's own pixels do not read L_e.
    Light,
    /// The images store radiance in another encoding than the one given.
    Encoding,
    /// The picture is photonscope's mirrored.
    Mirror,
    /// The picture is photonscope's times a uniform factor no mistake explains.
    Scale,
}

impl SanityCheck {
    /// Its name, as the report writes it.
    pub fn name(self) -> &'static str {
        match self {
            SanityCheck::Black => "black",
            SanityCheck::Light => "light",
            SanityCheck::Encoding => "encoding",
            SanityCheck::Mirror => "mirror",
            SanityCheck::Scale => "scale",
        }
    }
}

impl std::fmt::Display for SanityCheck {
    /// Its name, as the text and the JSON write it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which way the images are off where they differ from photonscope's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum Sign {
    /// Brighter than photonscope's.
    #[serde(rename = "too bright")]
    TooBright,
    /// Darker than photonscope's.
    #[serde(rename = "too dark")]
    TooDark,
}

impl Sign {
    /// The sign of a difference `d` (zero counts as too bright).
    pub fn of(d: f64) -> Self {
        if d >= 0.0 {
            Sign::TooBright
        } else {
            Sign::TooDark
        }
    }

    /// The words, as the report writes them.
    pub fn name(self) -> &'static str {
        match self {
            Sign::TooBright => "too bright",
            Sign::TooDark => "too dark",
        }
    }
}

impl std::fmt::Display for Sign {
    /// The words, as the text and the JSON write them.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The multiple-test correction over the blocks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Correction {
    /// Holm's step-down correction of the family-wise error rate.
    Holm,
}

/// Where the images' variance comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum VarianceFrom {
    /// 8 or more images: their own variance (Welch's test).
    Images,
    /// 2 to 7 images: pooled with photonscope's.
    Pooled,
    /// One image, taken as noisy as photonscope's.
    Photonscope,
    /// One image clearly noisier: photonscope's variance scaled by the image's measured
    /// noise (`noise`).
    ImageNoise,
}

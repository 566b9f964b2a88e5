//! A glossy lobe's sample as the models hold it and the sentence that says it: one
//! place for explain's eye path and trace's photon path, which both meet glossy
//! surfaces (so that neither question's folder imports the other's for it).

use crate::values::Num;
use photonscope_core::material::GlossySample;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A glossy lobe's sample.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GlossyView {
    /// The Phong exponent e.
    pub exponent: Num,
    /// cos α between the sample and the mirror direction.
    pub cos_alpha: Num,
    /// The sample's density per steradian.
    pub pdf: Num,
    /// f_r cos θ / pdf without the albedo.
    pub weight: Num,
}

/// A glossy sample as the model holds it.
pub fn glossy(g: &GlossySample) -> GlossyView {
    GlossyView {
        exponent: Num::new(g.exponent),
        cos_alpha: Num::new(g.cos_alpha),
        pdf: Num::new(g.pdf),
        weight: Num::new(g.weight),
    }
}

/// A glossy sample's sentence: the lobe, the sample and its pdf.
pub fn glossy_text(g: &GlossyView) -> String {
    format!(
        "glossy lobe: Phong exponent e = {}, sample at cos α = {} from the mirror direction, pdf (e+1)/(2π) cos^e α = {} /sr, weight (e+2)/(e+1) cos θ = {}",
        g.exponent, g.cos_alpha, g.pdf, g.weight
    )
}

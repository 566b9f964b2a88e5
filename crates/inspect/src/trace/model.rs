//! The model of one photon's life and of a range of photons' energy accounting
//! (`photonscope trace`): the text, `trace --json`, `/api/trace` and the page render it.

use crate::glossy::GlossyView;
use crate::or_none::OrNone;
use crate::values::{Num, Num3};
use photonscope_core::material::SpecularKind;
use photonscope_core::photon::MapKind;
use photonscope_core::record::Decision;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The data of one step of a photon's life; `event` names its kind.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum LifeEvent {
    /// Leaving its light.
    Emitted {
        /// Emission index.
        id: u32,
        /// The light.
        light: usize,
        /// The light's share of the emission indices.
        light_probability: Num,
        /// Origin.
        origin: Num3,
        /// Direction.
        direction: Num3,
        /// Power.
        power: Num3,
    },
    /// A surface hit.
    Hit {
        /// Bounce number.
        bounce: u32,
        /// Object index.
        object: u32,
        /// Object's name.
        object_name: String,
        /// Material's name.
        material: String,
        /// Point.
        point: Num3,
        /// Geometric normal.
        normal: Num3,
        /// Shading normal, where the surface has one.
        #[serde(skip_serializing_if = "Option::is_none")]
        shading_normal: Option<Num3>,
    },
    /// Stored in a map.
    Stored {
        /// The map.
        map: MapKind,
        /// Its index among the map's stored photons.
        stored_index: usize,
        /// Whether it is a direct photon.
        direct: bool,
        /// Whether it is a caustic photon.
        caustic: bool,
        /// Its power.
        power: Num3,
    },
    /// Russian roulette at a hit (Jensen, section 5.2).
    Roulette {
        /// The number drawn.
        xi: Num,
        /// P_diffuse.
        p_diffuse: Num,
        /// P_specular.
        p_specular: Num,
        /// `diffuse`, `specular` or `absorb`.
        decision: Decision,
        /// Fresnel F at glass (0 elsewhere).
        fresnel: Num,
        /// The second number drawn against F (0 elsewhere).
        fresnel_xi: Num,
        /// The specular lobe (`none` elsewhere).
        lobe: OrNone<SpecularKind>,
        /// Power before.
        power_before: Num3,
        /// Power after.
        power_after: Num3,
        /// The glossy lobe's sample.
        #[serde(skip_serializing_if = "Option::is_none")]
        glossy: Option<GlossyView>,
    },
    /// It left the scene.
    Escaped {
        /// Bounces before.
        bounce: u32,
    },
    /// The path ended.
    Ended {
        /// Bounce.
        bounce: u32,
        /// Why.
        reason: String,
    },
}

/// One step of the life, with its sentences.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct LifeStep {
    /// The step's data.
    #[serde(flatten)]
    pub data: LifeEvent,
    /// The step in sentences.
    pub text: Vec<String>,
}

/// One photon's life (`photonscope trace --photon`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TraceAnswer {
    /// The JSON's schema version.
    pub schema_version: u32,
    /// The scene file, as given on the command line.
    pub scene: String,
    /// The map's pass.
    pub map: MapKind,
    /// Emission index.
    pub emission: u32,
    /// Photons emitted in the pass.
    pub emitted: u64,
    /// Photons the run's caustic map holds: when it holds some, the text says that
    /// `--map caustic` traces that map's pass instead.
    pub caustic_map_photons: usize,
    /// The sentences before the steps.
    pub header: Vec<String>,
    /// The steps.
    pub events: Vec<LifeStep>,
    /// The photons it stored, as photons.json lists them.
    pub stored: Vec<crate::dump::PhotonRecord>,
}

/// One light's energy accounting over a range of photons.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LightAccount {
    /// The light.
    pub light: usize,
    /// Photons it emitted in the range.
    pub photons: u64,
    /// Power emitted.
    pub emitted: Num3,
    /// Absorbed per bounce.
    pub absorbed_per_bounce: Vec<Num3>,
    /// Roulette deaths per bounce.
    pub roulette_deaths_per_bounce: Vec<u64>,
    /// Power that escaped.
    pub escaped: Num3,
    /// Photons that escaped.
    pub escaped_photons: u64,
    /// Power cut at the bounce limit.
    pub cut: Num3,
    /// emitted − absorbed − escaped − cut.
    pub imbalance: Num3,
    /// The relative size Russian roulette's noise predicts for the imbalance.
    pub expected_noise: Num,
    /// The accounting in sentences.
    pub text: Vec<String>,
}

/// A range of photons' fates and energy (`photonscope trace --range`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RangeAnswer {
    /// The JSON's schema version.
    pub schema_version: u32,
    /// The scene file, as given on the command line.
    pub scene: String,
    /// The map whose pass was traced: `global` or `caustic`.
    pub map: String,
    /// First and one-past-last emission index.
    pub range: [u32; 2],
    /// Photons stored.
    pub stored: usize,
    /// Per light.
    pub lights: Vec<LightAccount>,
}

/// Many photons' lives from one run (`photonscope trace --stored 3,17,40..60`): each
/// one as `trace --stored I --json` gives it, in the order asked.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TraceBatch {
    /// The JSON's schema version.
    pub schema_version: u32,
    /// The scene file, as given on the command line.
    pub scene: String,
    /// Photons the run's caustic map holds: when it holds some, the text says that
    /// `--map caustic` traces that map's pass instead.
    pub caustic_map_photons: usize,
    /// The map's pass.
    pub map: MapKind,
    /// The stored indices asked for, in order.
    pub stored: Vec<u32>,
    /// Each photon's life, in the same order.
    pub lives: Vec<TraceAnswer>,
}

impl<'de> Deserialize<'de> for LifeStep {
    /// Its own fields and its flattened data, each refusing a field it does not know
    /// (`crate::flat`).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        /// The fields beside the flattened data.
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Own {
            text: Vec<String>,
        }
        let (Own { text }, data): (Own, LifeEvent) = crate::flat::read_flat(d, &["text"])?;
        Ok(LifeStep { data, text })
    }
}

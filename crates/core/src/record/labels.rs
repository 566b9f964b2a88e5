//! The small labels that events carry and the pipeline shares: which map, which limit
//! ended a search, which class a photon belongs to. They live here, below the photon
//! module, so that the recorded events need nothing from the stages that record them.

/// Which of Jensen's two photon maps.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    Default,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum MapKind {
    /// Every diffuse hit of photons emitted in all directions.
    #[default]
    Global,
    /// Diffuse hits of paths L S+ D, from photons aimed at specular objects.
    Caustic,
}

impl MapKind {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            MapKind::Global => "global",
            MapKind::Caustic => "caustic",
        }
    }
}

impl std::fmt::Display for MapKind {
    /// The name, as the JSON and the text write it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which limit ended a search.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
pub enum Bound {
    /// n photons were found; r is the distance to the farthest of them.
    #[serde(rename = "n")]
    Count,
    /// Fewer than n photons lie within the maximum radius; r is the maximum radius.
    #[serde(rename = "radius")]
    Radius,
}

impl Bound {
    /// Short name for dumps: "n" or "radius".
    pub fn name(self) -> &'static str {
        match self {
            Bound::Count => "n",
            Bound::Radius => "radius",
        }
    }
}

impl std::fmt::Display for Bound {
    /// The name, as the JSON and the text write it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The two classes a global-map photon can belong to, besides plain indirect light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PhotonFlags {
    /// First hit after leaving the light.
    pub direct: bool,
    /// Reached this surface through specular surfaces only (a path L S+ D).
    pub caustic: bool,
}

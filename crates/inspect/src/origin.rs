//! Another program's photon map as every view shows it: the model of its provenance
//! ([`OtherMap`]), made once from the core's [`MapOrigin`] and rendered by the text
//! headers, the figure subtitles, the manifests and the page's title bar.

use photonscope_core::method::get;
use photonscope_core::photon::file::{MapOrigin, OriginCounts, PhotonFormat};
use photonscope_core::photon::MapKind;
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A photon map from elsewhere: which file, what it holds and carries, and what it
/// replaces in the run that reads it.
#[derive(Serialize, Deserialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OtherMap {
    /// The file as given (escaped).
    pub file: String,
    /// Its name, for titles.
    pub name: String,
    /// `csv`, `jsonl` or `photons.json`.
    pub format: PhotonFormat,
    /// Photons in the file, both maps.
    pub photons: u64,
    /// The global map's photons.
    pub global: OtherMapCounts,
    /// The caustic map's photons.
    pub caustic: OtherMapCounts,
    /// Whether every photon has a depth (the depth figures need it).
    pub has_depth: bool,
    /// What the photons carry besides position, power and direction, as words
    /// ("normals", "depths for 12").
    pub carries: Vec<String>,
    /// The one line that names the file and what it replaces under the run's method:
    /// `photon map both.csv (csv, with map names): 60 photons in place of photonscope's
    /// global map; 40 in place of its caustic map`.
    pub replaces: String,
    /// What the figures' subtitles add: `photons of both.csv (csv)`.
    pub subtitle: String,
    /// The page's title bar: `both.csv (csv, 100 photons) in photonscope's kd-trees`.
    pub title: String,
}

/// One map's photons in the file.
#[derive(Serialize, Deserialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OtherMapCounts {
    /// Photons of the map in the file.
    pub photons: u64,
    /// Photons emitted for it, when the file says (`# emitted:`).
    pub emitted: Option<u64>,
    /// Its photons by depth: 0 (direct), 1, 2, 3 and more (photons without a depth
    /// count as 1).
    pub depths: [u64; 4],
}

impl OtherMapCounts {
    fn of(c: &OriginCounts) -> Self {
        OtherMapCounts {
            photons: c.photons,
            emitted: c.emitted,
            depths: c.depths,
        }
    }
}

impl OtherMap {
    /// The model of `origin` as read by the run of `settings` in `scene`.
    pub fn of(origin: &MapOrigin, scene: &Scene, settings: &Settings) -> Self {
        let n = origin.photons();
        let k = origin.carries;
        let carries: Vec<String> = [
            (k.normals, "normals"),
            (k.depth, "depths"),
            (k.maps, "map names"),
        ]
        .into_iter()
        .filter(|&(m, _)| m > 0)
        .map(|(m, what)| {
            if m == n {
                what.to_string()
            } else {
                format!("{what} for {m}")
            }
        })
        .collect();
        let name = origin.file_name();
        let format = origin.format;
        OtherMap {
            file: origin.shown(),
            replaces: replaces(origin, &carries, scene, settings),
            subtitle: format!("photons of {name} ({format})"),
            title: format!(
                "{name} ({format}, {}) in photonscope's kd-trees",
                crate::text::plural(n, "photon")
            ),
            name,
            format,
            photons: n,
            global: OtherMapCounts::of(&origin.global),
            caustic: OtherMapCounts::of(&origin.caustic),
            has_depth: n > 0 && k.depth == n,
            carries,
        }
    }

    /// The counts of `kind`.
    pub fn map(&self, kind: MapKind) -> &OtherMapCounts {
        match kind {
            MapKind::Global => &self.global,
            MapKind::Caustic => &self.caustic,
        }
    }
}

/// The line that names the file and what replaced what under `settings`' method.
fn replaces(origin: &MapOrigin, carries: &[String], scene: &Scene, settings: &Settings) -> String {
    let method = settings.render.method;
    let i = get(method);
    let (g, c) = (origin.global.photons, origin.caustic.photons);
    let emitted = |e: Option<u64>| e.map_or(String::new(), |n| format!(", {n} emitted"));
    let mut parts = Vec::new();
    if i.reads_global_map() {
        parts.push(format!(
            "{g} photons in place of photonscope's global map{}",
            emitted(origin.global.emitted)
        ));
    }
    if i.reads_caustic_map() {
        parts.push(format!(
            "{c} in place of its caustic map{}",
            emitted(origin.caustic.emitted)
        ));
    } else if c > 0 {
        parts.push(format!(
            "its {c} caustic photons unused (--method {} reads no caustic map)",
            method.name()
        ));
    }
    if i.reads_global_map() && i.shading(scene).final_gathers && settings.photons.final_gather > 0 {
        parts.push(format!(
            "final gathering replaced by a direct read of {}'s map (the file's map has no precomputed irradiance)",
            origin.file_name()
        ));
    }
    let with = if carries.is_empty() {
        String::new()
    } else {
        format!(", with {}", carries.join(", "))
    };
    format!(
        "photon map {} ({}{with}): {}",
        origin.shown(),
        origin.format.name(),
        parts.join("; ")
    )
}

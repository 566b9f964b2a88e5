//! Number and vector formatting shared by the debugger's text output, and the names
//! of scene objects and photons as the debugger prints them.

use glam::Vec3;
use photonscope_core::photon::{MapKind, PhotonMaps};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;

/// A number with 4 significant digits, without exponent for everyday magnitudes.
pub fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return if x.is_nan() {
            "NaN".into()
        } else if x == 0.0 {
            "0".into()
        } else {
            format!("{x}")
        };
    }
    let mag = x.abs().log10().floor() as i32;
    if (-3..6).contains(&mag) {
        let decimals = (3 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// A vector as `(x, y, z)` with 4 significant digits each.
pub fn v3(v: Vec3) -> String {
    format!(
        "({}, {}, {})",
        sig(v.x as f64),
        sig(v.y as f64),
        sig(v.z as f64)
    )
}

/// Names of things in a scene and its photon maps.
pub struct Names<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The maps (built with their traced photons kept).
    pub maps: &'a PhotonMaps,
    /// The start of the command that traces one of the maps' photons again: the
    /// program, `trace`, the scene and the flags that made the maps.
    pub trace: String,
}

impl<'a> Names<'a> {
    /// Names for `scene` and `maps`, whose photons `photonscope trace SCENE` followed by
    /// `flags` (the flags that made the maps, as typed; may be empty) traces again.
    pub fn new(scene: &'a Scene, maps: &'a PhotonMaps, flags: &str) -> Self {
        let mut trace = format!("photonscope trace {}", scene.path.display());
        if !flags.is_empty() {
            trace.push(' ');
            trace.push_str(flags);
        }
        Names { scene, maps, trace }
    }

    /// Names for the run of `settings`: the trace command carries the settings that make
    /// the photon passes (photon counts, seed, method), so it traces the same photons
    /// whatever the scene file's defaults.
    pub fn for_run(scene: &'a Scene, maps: &'a PhotonMaps, settings: &Settings) -> Self {
        let p = &settings.photons;
        let flags = format!(
            "--photons {} --caustic-photons {} --seed {} --method {}",
            p.global,
            p.caustic,
            p.seed,
            settings.render.method.name()
        );
        Self::new(scene, maps, &flags)
    }

    /// Whether the maps' photons are photonscope's own, which `photonscope trace` follows
    /// again; another program's photons (`--photon-map`) are not.
    pub fn traceable(&self) -> bool {
        self.maps.origin.is_none()
    }

    /// The flags that pick the photon of emission index `emission` in `map`'s pass;
    /// empty for another program's photons.
    pub fn trace_flags(&self, map: MapKind, emission: u32) -> String {
        if !self.traceable() {
            return String::new();
        }
        format!("--map {} --photon {emission}", map.name())
    }

    /// The whole command that traces that photon again; empty for another program's
    /// photons, which photonscope cannot trace.
    pub fn trace_command(&self, map: MapKind, emission: u32) -> String {
        if !self.traceable() {
            return String::new();
        }
        format!("{} {}", self.trace, self.trace_flags(map, emission))
    }

    /// The heading of a photon table's last column: "trace flags", or nothing for
    /// another program's photons.
    pub fn trace_column(&self) -> &'static str {
        if self.traceable() {
            "trace flags"
        } else {
            ""
        }
    }

    /// The line above a table of photons: how to trace them, or why they cannot be.
    pub fn trace_note(&self) -> String {
        match &self.maps.origin {
            None => format!(
                "(each photon's trace command: `{}` followed by its trace flags)",
                self.trace
            ),
            Some(o) => format!(
                "(the photons are {}'s: `photon` and `emission` are a photon's place among the file's photons; photonscope cannot trace them)",
                o.file_name()
            ),
        }
    }

    /// "object 3 (quad, material white)" or "light 0 (area light)".
    pub fn object(&self, object: u32) -> String {
        if let Some(l) = self.scene.light_of_object(object) {
            return format!("light {l} (area light surface)");
        }
        let o = &self.scene.objects[object as usize];
        format!(
            "object {object} ({}, material {})",
            o.kind,
            self.material(o.material)
        )
    }

    /// A material's name.
    pub fn material(&self, m: u32) -> String {
        self.scene
            .material_names
            .get(m as usize)
            .cloned()
            .unwrap_or_else(|| format!("#{m}"))
    }

    /// (stored index, emission index) of the photon at heap index `heap` of `map`.
    pub fn photon(&self, map: MapKind, heap: u32) -> (u32, u32) {
        let stage = self.maps.stage(map);
        let stored = stage.order.get(heap as usize).copied().unwrap_or(u32::MAX);
        let emission = stage
            .pass
            .photons
            .get(stored as usize)
            .map_or(u32::MAX, |p| p.id);
        (stored, emission)
    }
}

/// `n` and a noun in the number that agrees with it: "1 sample", "16 shadow rays".
/// `word` is the singular; the plural adds an "s" ([`count_of`] takes both forms).
pub fn plural(n: impl Into<u64>, word: &str) -> String {
    let n = n.into();
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// `n` and whichever of `one` and `many` agrees with it.
pub fn count_of(n: impl Into<u64>, one: &str, many: &str) -> String {
    let n = n.into();
    format!("{n} {}", if n == 1 { one } else { many })
}

/// `n` as an English ordinal: 1st, 2nd, 3rd, 4th, 11th, 21st, 100th.
pub fn ordinal(n: u64) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_agree_with_their_nouns() {
        assert_eq!(plural(1u32, "sample"), "1 sample");
        assert_eq!(plural(0u32, "shadow ray"), "0 shadow rays");
        assert_eq!(plural(16u32, "shadow ray"), "16 shadow rays");
        assert_eq!(count_of(1u32, "reaches", "reach"), "1 reaches");
        assert_eq!(count_of(2u32, "reaches", "reach"), "2 reach");
        let o: Vec<String> = [1, 2, 3, 4, 11, 12, 13, 21, 22, 100, 101, 111]
            .iter()
            .map(|&n| ordinal(n))
            .collect();
        assert_eq!(
            o,
            [
                "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "100th",
                "101st", "111th"
            ]
        );
    }
}

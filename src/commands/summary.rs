//! The closing summary of a render: what each photon map holds, where the light's
//! power went, and how long each stage took.

use glam::DVec3;
use photonscope_core::photon::{MapStage, PhotonMaps};
use photonscope_core::record::{GatherCounts, MapKind};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_inspect::text::sig;
use std::fmt::Write;

/// Formats an RGB power as `[r, g, b]` with 4 significant digits.
pub fn rgb(v: DVec3) -> String {
    format!("[{}, {}, {}]", sig(v.x), sig(v.y), sig(v.z))
}

fn map_line(name: &str, m: &MapStage) -> String {
    let mut s = format!("{name:<8} map: ");
    match (&m.note, m.stored) {
        (Some(note), 0) => {
            let _ = write!(s, "empty: {note}");
        }
        _ => {
            let _ = write!(
                s,
                "{} emitted, {} stored ({:.1} MB), stored power {}",
                photonscope_inspect::text::plural(m.pass.emitted, "photon"),
                m.stored,
                m.map.memory_bytes() as f64 / 1e6,
                rgb(m.stored_power)
            );
        }
    }
    s
}

/// One line per map: photons emitted and stored, or why the map is empty.
pub fn maps_report(maps: &PhotonMaps) -> String {
    format!(
        "{}\n{}\n",
        map_line("global", &maps.global),
        map_line("caustic", &maps.caustic)
    )
}

/// Energy accounting of the global photon pass, per light: emitted against absorbed
/// plus escaped, with the difference and the size Russian roulette's noise explains.
pub fn energy_report(scene: &Scene, maps: &PhotonMaps) -> String {
    let mut s = String::new();
    for (k, l) in maps.global.pass.ledger.iter().enumerate() {
        if l.photons == 0 {
            continue;
        }
        let absorbed = l.absorbed_total();
        let diff = l.imbalance();
        let emitted_sum = l.emitted.element_sum();
        let _ = writeln!(
            s,
            "light {k} ({}): {}, emitted {} W",
            if matches!(
                scene.lights[k],
                photonscope_core::light::Light::Point { .. }
            ) {
                "point"
            } else {
                "area"
            },
            photonscope_inspect::text::plural(l.photons, "photon"),
            rgb(l.emitted)
        );
        let _ = writeln!(
            s,
            "  absorbed {} + escaped {} + cut {}",
            rgb(absorbed),
            rgb(l.escaped),
            rgb(l.truncated)
        );
        let per: Vec<String> = l
            .absorbed
            .iter()
            .take(6)
            .map(|a| sig(a.element_sum() / emitted_sum * 100.0))
            .collect();
        let _ = writeln!(
            s,
            "  absorbed per bounce (% of emitted): {}{}",
            per.join(", "),
            if l.absorbed.len() > 6 { ", ..." } else { "" }
        );
        let _ = writeln!(
            s,
            "  emitted − (absorbed + escaped + cut) = {} ({}% of emitted; Russian roulette's noise ±{}%)",
            rgb(diff),
            sig(diff.element_sum() / emitted_sum * 100.0),
            sig(l.expected_noise() / emitted_sum * 100.0)
        );
    }
    s
}

/// The share of gathers above which `render` warns that the maximum radius, not n,
/// ends most searches.
pub const RADIUS_WARNING_SHARE: f64 = 0.25;

/// One warning per map when more than `RADIUS_WARNING_SHARE` of its gathers stopped
/// at the maximum radius before finding n photons: their estimates average fewer
/// photons than asked for, so they are noisier, and the radius is what to change.
///
/// A gather that found fewer than n photons stopped at the maximum radius; when that
/// radius spans the whole map (or the map stores fewer than n photons in all), no
/// radius would have helped: the map holds fewer than n admissible photons there, and
/// the warning says so and suggests more photons or a smaller n instead.
pub fn radius_warnings(
    counts: &GatherCounts,
    settings: &Settings,
    maps: &PhotonMaps,
) -> Vec<String> {
    let p = &settings.photons;
    let mut out = Vec::new();
    for (map, n, r, stage, radius_flag, photons_flag, n_flag) in [
        (
            MapKind::Global,
            p.gather,
            p.max_radius,
            &maps.global,
            "--radius",
            "--photons",
            "--gather",
        ),
        (
            MapKind::Caustic,
            p.caustic_gather,
            p.caustic_max_radius,
            &maps.caustic,
            "--caustic-radius",
            "--caustic-photons",
            "--caustic-gather",
        ),
    ] {
        let (all, by_radius) = counts.of(map);
        if all == 0 || (by_radius as f64) <= RADIUS_WARNING_SHARE * all as f64 {
            continue;
        }
        let share = 100.0 * by_radius as f64 / all as f64;
        let caustic_note = if map == MapKind::Caustic {
            " (expected away from the caustics, where few caustic photons land)"
        } else {
            ""
        };
        let bounds = stage.map.bounds();
        let spans_map = stage.stored < n || (!bounds.is_empty() && r >= bounds.diagonal());
        if spans_map {
            out.push(format!(
                "warning: {share:.0}% of the {} map's {all} gathers found fewer than n = {n} photons: the map holds fewer than {n} admissible photons there ({} stored in all, and a gather admits only those arriving on its side of a surface facing its way), so the maximum radius {} did not stop them; emit more photons ({photons_flag}) or lower n ({n_flag}){caustic_note}",
                map.name(),
                stage.stored,
                photonscope_figure::ticks::label(r as f64),
            ));
        } else {
            out.push(format!(
                "warning: {share:.0}% of the {} map's {all} gathers stopped at the maximum radius {} before finding n = {n} photons; raise {radius_flag} or {photons_flag}{caustic_note}",
                map.name(),
                photonscope_figure::ticks::label(r as f64),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warns_past_a_quarter_and_names_the_map_and_flag() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/caustic.json");
        let (_, s) = photonscope_core::load::load_scene(std::path::Path::new(path)).unwrap();
        let c = GatherCounts {
            global: (100, 25),
            caustic: (100, 26),
        };
        let mut maps = PhotonMaps::default();
        maps.global.stored = 100_000;
        maps.caustic.stored = 100_000;
        let w = radius_warnings(&c, &s, &maps);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("26% of the caustic map's 100 gathers"),
            "{}",
            w[0]
        );
        assert!(w[0].contains("--caustic-radius"), "{}", w[0]);
        assert!(w[0].contains("stopped at the maximum radius"), "{}", w[0]);
        assert!(radius_warnings(&GatherCounts::default(), &s, &maps).is_empty());
        // Fewer photons in the whole map than n: no radius helps, and the warning says so.
        maps.caustic.stored = 10;
        let w = radius_warnings(&c, &s, &maps);
        let n = s.photons.caustic_gather;
        assert!(
            w[0].contains(&format!("holds fewer than {n} admissible photons"))
                && !w[0].contains("stopped at"),
            "{}",
            w[0]
        );
        assert!(w[0].contains("--caustic-photons") && w[0].contains("--caustic-gather"));
    }
}

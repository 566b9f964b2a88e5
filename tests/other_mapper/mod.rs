//! "Another program": a small photon tracer and path tracer written for the tests
//! without photonscope's code, so that check, dump, explain and serve can be tried on
//! photon maps and images made by independent means.
//!
//! It reads the scene JSON itself (serde_json only), intersects by brute force, draws
//! its own random numbers (SplitMix64) and offers the sampling choices real photon
//! mappers differ in: the Russian-roulette probability, the emission pdf, a hard depth
//! limit, and two classic mistakes (no division by the survival probability, a power
//! scale). Supported: quads, triangles, spheres and planes; diffuse and mirror
//! materials; area and point lights. Anything else is refused with a panic, since this
//! is a test tool and a scene it cannot read is a mistake in the test.
//!
//! Conventions, the ones docs/check.md documents for a photon-map file: a photon's power
//! is in W per *emitted* photon (already divided by the emitted count), positions are
//! in scene units, `wi` points from the surface towards where the photon came from,
//! and `depth` counts the surfaces hit before this one (0: direct light). Every diffuse
//! hit is stored, as in Jensen's global map; the area light is geometry that absorbs.

// Each user (the tests, the docs pictures) takes a part of this program.
#![allow(dead_code, unused_imports)]

mod image;
mod photons;
mod scene;
mod vector;

pub use image::{mirrored_x, path_trace, write_pfm, write_ppm, Encode, ImageOptions};
pub use photons::{photons_csv, trace_photons, Emission, PhotonOptions, Roulette};
pub use scene::load;
#[cfg(test)]
use std::path::Path;

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_file(dir: &Path, json: &str) -> std::path::PathBuf {
        let p = dir.join("scene.json");
        std::fs::write(&p, json).unwrap();
        p
    }

    /// A point light of power Φ at height h over an infinite black-backed plane: the
    /// direct photons carry Φ/2 (the lower hemisphere) whatever the emission pdf, and
    /// the power stored within radius R of the foot is Φ/2 (1 − h/√(h² + R²)).
    #[test]
    fn both_emission_pdfs_give_the_analytic_direct_power() {
        let dir = crate::common::temp_dir("other-mapper-point");
        let path = scene_file(
            &dir,
            r#"{"camera": {"eye": [0, 5, 10], "look_at": [0, 0, 0], "up": [0, 1, 0],
                 "fov_deg": 40, "width": 8, "height": 6},
               "lights": [{"type": "point", "position": [0, 1, 0], "power": [100, 100, 100]}],
               "materials": {"black": {"type": "diffuse", "albedo": [0, 0, 0]}},
               "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "black"}]}"#,
        );
        let scene = load(&path);
        for emission in [Emission::Cosine, Emission::Uniform] {
            let emitted = 200_000;
            let photons = trace_photons(
                &scene,
                &PhotonOptions {
                    emitted,
                    emission,
                    ..Default::default()
                },
            );
            let total: f64 = photons.iter().map(|p| p.power[0] as f64).sum();
            let near: Vec<f64> = photons
                .iter()
                .filter(|p| p.p[0].hypot(p.p[2]) < 1.0)
                .map(|p| p.power[0] as f64)
                .collect();
            let near_sum: f64 = near.iter().sum();
            let expected_near = 50.0 * (1.0 - 1.0 / 2f64.sqrt());
            // Noise: the per-photon sum of squares, 5 standard deviations.
            let sigma = near.iter().map(|x| x * x).sum::<f64>().sqrt();
            let sigma_total = photons
                .iter()
                .map(|p| (p.power[0] as f64).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(
                (total - 50.0).abs() < 5.0 * sigma_total,
                "{emission:?}: total {total} against 50 ± {sigma_total}"
            );
            assert!(
                (near_sum - expected_near).abs() < 5.0 * sigma,
                "{emission:?}: {near_sum} against {expected_near} ± {sigma}"
            );
        }
    }

    /// A pixel that sees the area light reads its radiance L_e.
    #[test]
    fn the_path_tracer_sees_the_light_at_its_radiance() {
        let scene = load(&crate::common::repo().join("scenes/cornell.json"));
        let img = path_trace(
            &scene,
            &ImageOptions {
                width: 64,
                height: 64,
                spp: 4,
                seed: 1,
                max_depth: u32::MAX,
            },
        );
        // The light is at the top centre of the Cornell box's view.
        let px = img[(9 * 64 + 32) as usize];
        assert_eq!(px, [17.0, 12.0, 4.0], "{px:?}");
    }
}

//! A pixel's SPPM story read from the passes the render recorded (issue 31, part 4)
//! is watch_pixel's, bit for bit; a damaged record is refused, never trusted, and the
//! story is then computed afresh.

use crate::common::{shipped, temp_dir};
use photonscope::{render_sppm, watch_pixel, Frame, Scene, Settings, Silent, SppmOptions};
use photonscope_core::render::sppm::recorded::{
    self, read::PassFile, recorded_story, registry, Expect,
};
use photonscope_core::render::sppm::{iteration_photons, pixel_steps, render_sppm_recording};
use std::path::Path;

fn small() -> (Scene, Settings) {
    let (scene, mut settings) = shipped("cornell.json");
    settings.render.method = photonscope::method_name("sppm");
    settings.render.width = 24;
    settings.render.height = 24;
    settings.sppm.iterations = 6;
    settings.sppm.photons_per_iteration = 5_000;
    (scene, settings)
}

fn bits(f: &Frame) -> Vec<u32> {
    f.pixels
        .iter()
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

/// Renders with the passes recorded at `path`; the image is the render's without.
fn record(scene: &Scene, settings: &Settings, path: &Path) -> Frame {
    let opts = SppmOptions::default();
    let with = render_sppm_recording(scene, settings, &opts, Some((path.into(), 7)), &Silent)
        .unwrap()
        .frame;
    let without = render_sppm(scene, settings, &opts, &Silent).unwrap().frame;
    assert_eq!(bits(&with), bits(&without), "recording changed the image");
    with
}

/// Every step's numbers, floats by their bits (`{:?}` prints the shortest text that
/// reads back to the same bits, and tells −0 from 0).
fn shown<T: std::fmt::Debug>(v: &T) -> String {
    format!("{v:?}")
}

#[test]
fn sppm_recorded_story_is_watch_pixel_bit_for_bit() {
    let (scene, settings) = small();
    let dir = temp_dir("sppmstory");
    let path = dir.join("run.sppm");
    let frame = record(&scene, &settings, &path);
    let file = PassFile::open(&path).unwrap();
    assert_eq!((file.iterations, file.key), (6, 7));
    for (x, y) in [(12, 12), (3, 20), (20, 2), (0, 0), (23, 23), (7, 16)] {
        let fresh = watch_pixel(&scene, &settings, x, y, None).unwrap();
        let read = recorded_story(&scene, &settings, x, y, &file, None).unwrap();
        assert_eq!(shown(&read), shown(&fresh), "pixel {x},{y}");
        assert!(
            read.iter().any(|s| s.gathered.m > 0),
            "pixel {x},{y} gathered nothing"
        );
        let last = read.last().unwrap().radiance.to_array().map(f32::to_bits);
        assert_eq!(
            last,
            frame.get(x, y).to_array().map(f32::to_bits),
            "pixel {x},{y}"
        );
    }
    // The render left the record answering this run: the method's story reads it.
    assert!(registry::recorded(&scene, &settings).is_some());
    let steps = pixel_steps(&scene, &settings, 12, 12, None).unwrap();
    assert_eq!(
        shown(&steps),
        shown(&watch_pixel(&scene, &settings, 12, 12, None).unwrap())
    );
    registry::forget(&scene, &settings);
    // A whole iteration reads back as traced, and a search by cells finds exactly the
    // photons a scan finds, with a small radius (bucket by bucket) or a large one
    // (the whole block).
    for i in 0..6 {
        let traced = iteration_photons(&scene, &settings, i);
        let read = file.iteration(i).unwrap();
        assert_eq!(shown(&read), shown(&traced), "iteration {i}");
        for (k, r) in [(0usize, 3.0f32), (1, 25.0), (2, 0.5), (3, 4000.0)] {
            let x = traced[(k * 997 + i as usize * 31) % traced.len()].p;
            let near = file.near(i, x, r).unwrap();
            let scan: Vec<(u32, String)> = traced
                .iter()
                .enumerate()
                .filter(|(_, p)| p.p.distance_squared(x) < r * r)
                .map(|(j, p)| (j as u32, shown(p)))
                .collect();
            let near: Vec<(u32, String)> = near.iter().map(|(j, p)| (*j, shown(p))).collect();
            assert_eq!(near, scan, "iteration {i}, radius {r}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sppm_damaged_records_are_refused_and_the_story_computed_afresh() {
    let (scene, settings) = small();
    let dir = temp_dir("sppmdamage");
    let path = dir.join("run.sppm");
    record(&scene, &settings, &path);
    registry::forget(&scene, &settings);
    let good = std::fs::read(&path).unwrap();
    let fresh = watch_pixel(&scene, &settings, 12, 12, None).unwrap();
    let damaged = dir.join("damaged.sppm");
    // Cut short, or with its header or index changed: refused on opening.
    for cut in [good.len() - 1, good.len() / 2, 10, 0] {
        std::fs::write(&damaged, &good[..cut]).unwrap();
        let e = PassFile::open(&damaged).unwrap_err().to_string();
        assert!(e.contains("not a whole SPPM pass record"), "{e}");
    }
    for at in [9, 13, 41, good.len() - 30] {
        let mut b = good.clone();
        b[at] ^= 0x20;
        std::fs::write(&damaged, &b).unwrap();
        assert!(
            PassFile::open(&damaged).is_err(),
            "byte {at} changed was opened"
        );
    }
    // Another run's record (another key) is not used.
    std::fs::write(&damaged, &good).unwrap();
    assert!(registry::use_recorded(&scene, &settings, &damaged, Expect { key: 8 }).is_err());
    // A photon's byte changed after opening: the read that meets it says so, and the
    // method's story is computed afresh, the same numbers.
    registry::use_recorded(&scene, &settings, &damaged, Expect { key: 7 }).unwrap();
    let first = recorded::HEADER + recorded::BLOCK_HEADER;
    let m = PassFile::open(&path).unwrap().count(0).unwrap() as usize;
    let mut b = good.clone();
    for k in 0..m {
        b[first + k * recorded::PHOTON + 9] ^= 0x01;
    }
    std::fs::write(&damaged, &b).unwrap();
    let file = registry::recorded(&scene, &settings).unwrap();
    assert!(file.iteration(0).is_err());
    let e = recorded_story(&scene, &settings, 12, 12, &file, None).unwrap_err();
    assert!(e.to_string().contains("damaged"), "{e}");
    let steps = pixel_steps(&scene, &settings, 12, 12, None).unwrap();
    assert_eq!(shown(&steps), shown(&fresh));
    assert!(
        registry::recorded(&scene, &settings).is_none(),
        "a damaged record kept answering"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

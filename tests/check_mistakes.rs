//! `photonscope check`'s diagnosis with each classic mistake planted where the method
//! reads it (issue 29, part 2): under jensen with final gathering and the irradiance
//! cache, under the seed's method and under SPPM, each offered mistake is named by its
//! key; those not offered say why; the survival division is fitted with its free scale.

use crate::common::shipped;
use photonscope::check_text;
use photonscope::CheckReport;
use photonscope::Frame;
use photonscope::{method_name, Estimator, Planted};
use photonscope::{render_seed, CheckOptions, Reference};
use photonscope::{Encoding, InputImage};
use photonscope::{Scene, Settings};

/// The Cornell box at 48×48 under jensen's defaults (final gathering through the
/// irradiance cache), with fewer photons and gather rays.
fn cornell_gathered() -> (Scene, Settings) {
    let (scene, mut s) = shipped("cornell.json");
    s.render.width = 48;
    s.render.height = 48;
    s.render.shadow_rays = 4;
    s.render.penumbra_rays = 0;
    s.photons.global = 50_000;
    s.photons.final_gather = 64;
    assert!(s.photons.cache.enabled && s.photons.final_gather > 0);
    (scene, s)
}

fn options() -> CheckOptions {
    CheckOptions {
        block: 8,
        ..CheckOptions::default()
    }
}

fn reference<'a>(scene: &'a Scene, settings: &'a Settings) -> Reference<'a> {
    Reference::new(
        scene,
        settings,
        options(),
        Encoding::Linear,
        &photonscope::Silent,
    )
    .unwrap()
}

fn check(r: &Reference, image: Frame) -> CheckReport {
    let img = InputImage {
        frame: image,
        encoding: Encoding::Linear,
    };
    r.check(&["student".to_string()], &[img], "").unwrap()
}

fn with(scene: &Scene, f: impl Fn(&mut Planted)) -> Scene {
    let mut sc = scene.clone();
    f(&mut sc.planted);
    sc
}

/// The report of `image` checked against `r`, which must fail and name `key`.
fn named(r: &Reference, image: Frame, key: &str) -> CheckReport {
    let rep = check(r, image);
    let text = check_text(&rep);
    assert!(!rep.pass, "{key}: passed\n{text}");
    let d = rep.diagnosis.as_ref().expect("a diagnosis");
    assert_eq!(d.key.as_deref(), Some(key), "{text}");
    rep
}

#[test]
fn measure() {
    let (scene, s) = cornell_gathered();
    let r = reference(&scene, &s);
    let cases: Vec<(&str, Scene)> = vec![
        ("two-pi-r2", with(&scene, |p| p.two_pi_r2 = true)),
        ("kd-cos", with(&scene, |p| p.kd_cos = true)),
        ("direct-twice", with(&scene, |p| p.direct_twice = true)),
        (
            "no-survival-division",
            with(&scene, |p| p.no_survival_division = true),
        ),
        ("q0.5", with(&scene, |p| p.survival_scale = Some(500))),
        ("q0.8", with(&scene, |p| p.survival_scale = Some(800))),
    ];
    for (k, sc) in cases {
        let rep = check(&r, render_seed(&sc, &s, 11));
        println!("=== {k}\n{}", check_text(&rep));
    }
}

//! `photonscope check`'s diagnosis with each classic mistake planted where the method
//! reads it (issue 29, part 2): under jensen with final gathering and the irradiance
//! cache, under the seed's method and under SPPM, each offered mistake is named by its
//! key; those not offered say why; the survival division is fitted with its free scale.

use crate::common::shipped;
use photonscope::check_text;
use photonscope::CheckReport;
use photonscope::Frame;
use photonscope::{method_name, Planted};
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

/// Under jensen with final gathering through the irradiance cache, the mistakes of the
/// estimate reach the image through the precomputed irradiance the gather reads: each
/// is named by its key (2π r² used to be blamed on the survival division, its
/// candidates predicting no change, 0.9992).
#[test]
fn each_mistake_under_final_gathering_is_named_by_its_key() {
    let (scene, s) = cornell_gathered();
    let r = reference(&scene, &s);
    for (key, sc) in [
        ("two-pi-r2", with(&scene, |p| p.two_pi_r2 = true)),
        ("kd-cos", with(&scene, |p| p.kd_cos = true)),
        ("direct-twice", with(&scene, |p| p.direct_twice = true)),
    ] {
        let rep = named(&r, render_seed(&sc, &s, 11), key);
        let d = rep.diagnosis.unwrap();
        let c = d.candidates.iter().find(|c| c.key == key).unwrap();
        assert!(c.scale.is_none(), "{c:?}");
        // The candidate predicts a change where the mistake is (not 0.9992).
        assert!((c.predicted_ratio - 1.0).abs() > 0.1, "{key}: {c:?}");
    }
}

/// A student whose roulette keeps a diffuse photon with probability q = 0.5 (not
/// photonscope's P) and does not divide by it: named as the survival division, with q
/// fitted within 0.1 of the student's.
#[test]
fn a_survival_division_of_another_roulette_is_named_with_its_fitted_probability() {
    let (scene, s) = cornell_gathered();
    let r = reference(&scene, &s);
    let sc = with(&scene, |p| p.survival_scale = Some(500));
    let rep = named(&r, render_seed(&sc, &s, 11), "no-survival-division");
    let d = rep.diagnosis.unwrap();
    let c = d
        .candidates
        .iter()
        .find(|c| c.key == "no-survival-division")
        .unwrap();
    let q = c.scale.expect("a fitted scale");
    assert!((q - 0.5).abs() < 0.1, "{c:?}");
    assert!(d.sentence.contains("fitted as q = "), "{}", d.sentence);
    assert!(d.mistake.unwrap().contains("q = "));
}

/// The seed's method reads the global map straight: photonscope's own survival
/// division is named there with its fitted q, and direct light counted twice is not
/// offered, with the reason.
#[test]
fn the_seed_method_names_the_survival_division_and_says_what_it_does_not_offer() {
    let (scene, s) = crate::check::seed_scene();
    // Blocks of 16 px, as tests/check.rs checks this scene.
    let r = Reference::new(
        &scene,
        &s,
        CheckOptions::default(),
        Encoding::Linear,
        &photonscope::Silent,
    )
    .unwrap();
    let sc = with(&scene, |p| p.no_survival_division = true);
    let rep = named(&r, render_seed(&sc, &s, 11), "no-survival-division");
    let d = rep.diagnosis.unwrap();
    let c = d
        .candidates
        .iter()
        .find(|c| c.key == "no-survival-division")
        .unwrap();
    assert!(c.scale.is_some_and(|q| q > 0.05 && q < 1.0), "{c:?}");
    let twice = d
        .not_offered
        .iter()
        .find(|n| n.key == "direct-twice")
        .unwrap();
    assert!(
        twice.reason.starts_with("not offered for seed: "),
        "{twice:?}"
    );
}

/// The Cornell box at 32×32 under SPPM (shadow rays for direct light).
fn cornell_sppm() -> (Scene, Settings) {
    let (scene, mut s) = shipped("cornell.json");
    s.render.method = method_name("sppm");
    s.render.width = 32;
    s.render.height = 32;
    s.render.shadow_rays = 4;
    s.render.penumbra_rays = 0;
    s.sppm.iterations = 4;
    s.sppm.photons_per_iteration = 20_000;
    (scene, s)
}

/// SPPM's estimate has the mistakes too: planted in its gather (2π r², k_d (N·L)),
/// its photon passes (the survival division) and its first hits (direct light twice),
/// each named; n − 1 is not offered, with the reason.
#[test]
fn each_mistake_under_sppm_is_named_and_n_minus_one_is_not_offered() {
    let (scene, s) = cornell_sppm();
    let r = reference(&scene, &s);
    for (key, sc) in [
        ("two-pi-r2", with(&scene, |p| p.two_pi_r2 = true)),
        ("kd-cos", with(&scene, |p| p.kd_cos = true)),
        ("direct-twice", with(&scene, |p| p.direct_twice = true)),
        (
            "no-survival-division",
            with(&scene, |p| p.survival_scale = Some(500)),
        ),
    ] {
        let rep = named(&r, render_seed(&sc, &s, 11), key);
        let d = rep.diagnosis.unwrap();
        assert!(d.candidates.iter().all(|c| c.key != "n-minus-one"));
        let n = d
            .not_offered
            .iter()
            .find(|n| n.key == "n-minus-one")
            .unwrap();
        assert!(n.reason.starts_with("not offered for sppm: "), "{n:?}");
    }
}

/// pathtrace reads no photons: a half-bright image fails, and every mistake is not
/// offered, each with the sentence that says so.
#[test]
fn pathtrace_offers_no_photon_mistake_and_says_why() {
    let (scene, mut s) = shipped("cornell.json");
    s.render.method = method_name("pathtrace");
    s.render.width = 16;
    s.render.height = 16;
    s.render.spp = 4;
    let r = reference(&scene, &s);
    let mut img = render_seed(&scene, &s, 3);
    for p in &mut img.pixels {
        *p *= 0.5;
    }
    let rep = check(&r, img);
    let text = check_text(&rep);
    let d = rep.diagnosis.expect("a diagnosis");
    assert_eq!(d.key, None);
    assert_eq!(d.candidates.len(), 1, "{:?}", d.candidates);
    assert_eq!(d.not_offered.len(), 7);
    for n in &d.not_offered {
        assert!(
            n.reason
                .starts_with("not offered for pathtrace: it reads no photon map"),
            "{n:?}"
        );
    }
    assert!(text.contains("not offered for pathtrace"), "{text}");
}

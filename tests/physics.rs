//! Physics against analytic answers (issue 2, parts 11a and 11b).
//!
//! Tolerances follow from the estimators' known noise: a k-nearest estimate of a
//! density from independent photons of equal power has a relative standard deviation
//! of about 1/√k, and the (k − 1)/k form removes its k/(k − 1) bias.

use crate::common::scene_from;
use glam::Vec3;
use photonscope::Material;
use photonscope::{
    build_maps, radiance_estimate, BuildOptions, GatherParams, Lookup, MapKind, NearestHeap, Use,
};
use photonscope::{direct_light, ShadingPoint, ShadowRays, PILOT_SHADOW_RAYS};
use photonscope::{method_name, Estimator, Filter, Silent};
use photonscope::{Event, EventLog, NoRecord};
use photonscope::{Sampler, Stream};
use std::f32::consts::PI;

const PLANE: &str = r#"{
  "camera": {"eye": [0, 5, -5], "look_at": [0, 0, 0]},
  "lights": [{"type": "point", "position": [0, 1, 0], "power": [1000, 1000, 1000]}],
  "materials": {"grey": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [{"type": "quad", "vertices": [[-10, 0, -10], [10, 0, -10], [10, 0, 10], [-10, 0, 10]], "material": "grey"}],
  "photons": {"global": 4000000, "caustic": 0, "seed": 7},
  "render": {"method": "seed"}
}"#;

/// ρ/π · P/(4π) · cos θ / d² for the light at height 1 over the origin.
fn plane_radiance(x: Vec3) -> f32 {
    let (rho, p, h) = (0.5, 1000.0, 1.0);
    let d2 = x.x * x.x + x.z * x.z + h * h;
    let cos = h / d2.sqrt();
    rho / PI * p / (4.0 * PI) * cos / d2
}

fn grid(extent: f32, n: i32) -> Vec<Vec3> {
    let mut v = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            v.push(Vec3::new(
                i as f32 * extent / n as f32,
                0.0,
                j as f32 * extent / n as f32,
            ));
        }
    }
    v
}

#[test]
fn point_light_over_plane_direct_term_is_exact() {
    let (scene, settings) = scene_from("plane.json", PLANE);
    let m = &scene.materials[0];
    let mut s = Sampler::new(1, Stream::Pixel, 0, 0);
    for x in grid(5.0, 5) {
        let got = direct_light(
            &scene,
            &ShadingPoint::new(x, Vec3::Y, Vec3::Y, m),
            ShadowRays::of(&settings.render),
            &mut s,
            &mut NoRecord,
        );
        let want = plane_radiance(x);
        for c in got.to_array() {
            assert!((c - want).abs() <= 0.005 * want, "at {x}: {c} vs {want}");
        }
    }
}

#[test]
fn point_light_over_plane_photon_estimate() {
    let (scene, mut settings) = scene_from("plane.json", PLANE);
    settings.render.method = method_name("seed");
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    // Each photon that heads for the 20 × 20 quad is stored once and none comes back:
    // the quad subtends 4 asin(a b / √((a² + h²)(b² + h²))) steradians from the light.
    let omega = 4.0 * (100.0f64 / 101.0).asin();
    let want = 4e6 * omega / (4.0 * std::f64::consts::PI);
    // Binomial noise is √(N p (1 − p)) ≈ 1000 photons; 0.5% is ten times that.
    let stored = maps.global.stored as f64;
    assert!(
        (stored - want).abs() < 0.005 * want,
        "{stored} stored, {want} expected"
    );
    let k = 4000;
    let m = &scene.materials[0];
    let mut heap = NearestHeap::new();
    let estimate = |x: Vec3, params: &GatherParams, heap: &mut NearestHeap| {
        radiance_estimate(
            &Lookup {
                map: &maps.global.map,
                kind: MapKind::Global,
                x,
                n: Vec3::Y,
                params,
            },
            Vec3::Y,
            m,
            heap,
            &mut NoRecord,
        )
        .x
    };
    // Relative noise 1/√4000 = 1.6%: 5% is three standard deviations. The points lie
    // at most 1.5 from the centre, more than 8 from the quad's edge, and the
    // density's curvature over r adds well under 1%. The cone and Gaussian filters
    // weigh the same photons differently; normalised, they estimate the same density
    // (their (k−1)/k correction overshoots by under 0.8/k, nothing at this k).
    for filter in [Filter::Box, Filter::Cone, Filter::Gaussian] {
        let params = GatherParams {
            n: k,
            max_radius: 1.0,
            estimator: Estimator::Unbiased,
            filter,
            use_photons: Use::All,
        };
        for x in grid(1.5, 3) {
            let got = estimate(x, &params, &mut heap);
            let want = plane_radiance(x);
            let err = (got - want).abs() / want;
            assert!(
                err < 0.05,
                "{filter:?} at {x}: {got} vs {want} ({:.2}%)",
                err * 100.0
            );
        }
    }
    // The k/(k − 1) bias (García et al. 2012), measured: with k = 10 the plain estimate
    // is high by 10/9 on average and the unbiased one is not. Each estimate has a
    // relative noise of about 1/√(k − 2) = 35%; the 441 points lie 0.03 apart, ten gather
    // radii, so they are independent and their mean is good to 1.7%: 5% is three of
    // those, and the two expected means are 6.5 of them apart.
    let pts = grid(0.3, 10);
    for (estimator, want) in [(Estimator::Jensen, 10.0 / 9.0), (Estimator::Unbiased, 1.0)] {
        let params = GatherParams {
            n: 10,
            max_radius: 1.0,
            estimator,
            filter: Filter::Box,
            use_photons: Use::All,
        };
        let mean_ratio: f64 = pts
            .iter()
            .map(|&x| (estimate(x, &params, &mut heap) / plane_radiance(x)) as f64)
            .sum::<f64>()
            / pts.len() as f64;
        eprintln!("{estimator:?}: mean ratio {mean_ratio:.4} (expected {want:.4})");
        assert!(
            (mean_ratio - want).abs() < 0.05,
            "{estimator:?}: mean ratio {mean_ratio}, expected {want}"
        );
    }
}

const SPHERE: &str = r#"{
  "camera": {"eye": [0, 0, -0.5], "look_at": [0, 0, 1]},
  "lights": [{"type": "point", "position": [0, 0, 0], "power": [100, 100, 100]}],
  "materials": {"grey": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "grey"}],
  "photons": {"global": 1000000, "caustic": 0, "seed": 3},
  "render": {"method": "jensen"}
}"#;

#[test]
fn closed_sphere_stores_p_over_one_minus_rho() {
    let (scene, settings) = scene_from("sphere.json", SPHERE);
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let (p, rho) = (100.0f64, 0.5f64);
    let want = p / (1.0 - rho);
    // Each photon is stored 1/(1−ρ) times on average with variance ρ/(1−ρ)², so the
    // relative error of the total is √ρ / √N = 0.07% here; 1% is far outside it.
    for c in maps.global.stored_power.to_array() {
        assert!((c - want).abs() < 0.01 * want, "stored {c} vs {want}");
    }
    // Russian roulette conserves energy: nothing escapes a closed sphere, so what is
    // absorbed equals what was emitted, up to roulette's own noise.
    let l = &maps.global.pass.ledger[0];
    assert_eq!(l.escaped_count, 0);
    let imbalance = l.imbalance().element_sum();
    assert!(
        imbalance.abs() < 5.0 * l.expected_noise(),
        "imbalance {imbalance} vs noise {}",
        l.expected_noise()
    );
    assert!(l.expected_noise() < 0.01 * l.emitted.element_sum());
}

#[test]
fn closed_sphere_indirect_radiance_is_uniform() {
    let (scene, settings) = scene_from("sphere.json", SPHERE);
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let (p, rho, r) = (100.0f32, 0.5f32, 1.0f32);
    let want = rho * rho * p / (4.0 * PI * PI * r * r * (1.0 - rho));
    let k = 16_000;
    let params = GatherParams {
        n: k,
        max_radius: 0.8,
        estimator: Estimator::Unbiased,
        filter: Filter::Box,
        use_photons: Use::IndirectOnly,
    };
    let m: &Material = &scene.materials[0];
    let mut heap = NearestHeap::new();
    // A cap of a sphere whose rim lies at chord distance r has area exactly π r²
    // (Archimedes), so curvature adds no bias; noise is 1/√16000 = 0.8%, and 3% is
    // beyond 3.7 standard deviations.
    let points = 24;
    for i in 0..points {
        // Fibonacci points cover the sphere evenly.
        let z = 1.0 - 2.0 * (i as f32 + 0.5) / points as f32;
        let phi = i as f32 * PI * (3.0 - 5.0f32.sqrt());
        let s = (1.0 - z * z).sqrt();
        let d = Vec3::new(s * phi.cos(), s * phi.sin(), z);
        let x = d * r;
        let n = -d;
        let got = radiance_estimate(
            &Lookup {
                map: &maps.global.map,
                kind: MapKind::Global,
                x,
                n,
                params: &params,
            },
            n,
            m,
            &mut heap,
            &mut NoRecord,
        );
        let err = (got.x - want).abs() / want;
        assert!(
            err < 0.03,
            "at {x}: {} vs {want} ({:.2}%)",
            got.x,
            err * 100.0
        );
    }
}

const AREA: &str = r#"{
  "camera": {"eye": [0, 5, -5], "look_at": [0, 0, 0]},
  "lights": [{"type": "area", "corner": [-0.5, 1, -0.25], "edge_u": [1, 0, 0], "edge_v": [0, 0, 0.5], "radiance": [3, 3, 3]}],
  "materials": {"grey": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "grey"}],
  "photons": {"global": 0, "caustic": 0},
  "render": {"shadow_rays": 4096}
}"#;

/// Form factor from a point to an a × b rectangle parallel to it at height c, the point
/// below one corner (the standard closed form for parallel rectangles).
fn corner_form_factor(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * std::f64::consts::PI)
}

#[test]
fn area_light_direct_term_matches_the_form_factor() {
    let (scene, settings) = scene_from("area.json", AREA);
    let m = &scene.materials[0];
    let mut s = Sampler::new(2, Stream::Pixel, 0, 0);
    // Directly below the centre of the 1 × 0.5 light at height 1: four corner
    // rectangles of 0.5 × 0.25. E = π L F and the reflected radiance is ρ/π E.
    let f = 4.0 * corner_form_factor(0.5, 0.25, 1.0);
    let want = 0.5 / std::f64::consts::PI * std::f64::consts::PI * 3.0 * f;
    let got = direct_light(
        &scene,
        &ShadingPoint::new(Vec3::ZERO, Vec3::Y, Vec3::Y, m),
        ShadowRays::of(&settings.render),
        &mut s,
        &mut NoRecord,
    );
    // 4096 stratified samples of a smooth integrand: well under 0.5%.
    let err = (got.x as f64 - want).abs() / want;
    assert!(err < 0.005, "{} vs {want} ({:.3}%)", got.x, err * 100.0);
    // Behind the light (above it) nothing arrives: the light is one-sided.
    let above = direct_light(
        &scene,
        &ShadingPoint::new(Vec3::new(0.0, 2.0, 0.0), Vec3::NEG_Y, Vec3::NEG_Y, m),
        ShadowRays::fixed(64),
        &mut s,
        &mut NoRecord,
    );
    assert_eq!(above, Vec3::ZERO);
}

/// The light of [`AREA`], and a large quad at half its height over x < 0: from the
/// origin the quad's edge hides exactly the light's half with x < 0.
const HALF_HIDDEN: &str = r#"{
  "camera": {"eye": [0, 5, -5], "look_at": [0, 0, 0]},
  "lights": [{"type": "area", "corner": [-0.5, 1, -0.25], "edge_u": [1, 0, 0], "edge_v": [0, 0, 0.5], "radiance": [3, 3, 3]}],
  "materials": {"grey": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "grey"},
    {"type": "quad", "vertices": [[-5, 0.5, -5], [0, 0.5, -5], [0, 0.5, 5], [-5, 0.5, 5]], "material": "grey"}
  ],
  "photons": {"global": 0, "caustic": 0},
  "render": {"shadow_rays": 4, "penumbra_rays": 64}
}"#;

/// The rays the light got at `x`, and what the pilot saw: (rays, pilot).
fn shadow_rays_at(
    scene: &photonscope::Scene,
    rays: ShadowRays,
    x: Vec3,
) -> (u32, Option<(u32, u32)>) {
    let mut log = EventLog::default();
    let mut s = Sampler::new(3, Stream::Pixel, 0, 0);
    direct_light(
        scene,
        &ShadingPoint::new(x, Vec3::Y, Vec3::Y, &scene.materials[0]),
        rays,
        &mut s,
        &mut log,
    );
    log.events
        .iter()
        .find_map(|e| match e {
            Event::DirectLight { rays, pilot, .. } => Some((*rays, *pilot)),
            _ => None,
        })
        .expect("one light, one direct-light event")
}

/// Adaptive shadow rays: the pilot sends the penumbra's count where part of the light is
/// hidden and the plain count where all or none of it is, and the value it leads to is
/// unbiased. Half of the light hidden gives exactly the two unhidden corner rectangles'
/// form factor; 4000 evaluations with independent samplers must average to it within
/// 4 standard errors (their spread measured, not assumed).
#[test]
fn adaptive_shadow_rays_find_the_penumbra_and_stay_unbiased() {
    let (scene, settings) = scene_from("half-hidden.json", HALF_HIDDEN);
    let rays = ShadowRays::of(&settings.render);
    assert!(rays.adaptive());
    let pilot = PILOT_SHADOW_RAYS;
    assert_eq!(
        shadow_rays_at(&scene, rays, Vec3::ZERO),
        (64, Some((pilot, 2)))
    );
    assert_eq!(
        shadow_rays_at(&scene, rays, Vec3::new(2.0, 0.0, 0.0)),
        (4, Some((pilot, pilot)))
    );
    assert_eq!(
        shadow_rays_at(&scene, rays, Vec3::new(-2.0, 0.0, 0.0)),
        (4, Some((pilot, 0)))
    );
    // A fixed count has no pilot.
    assert_eq!(
        shadow_rays_at(&scene, ShadowRays::fixed(4), Vec3::ZERO),
        (4, None)
    );

    let want = 0.5 * 3.0 * 2.0 * corner_form_factor(0.5, 0.25, 1.0);
    let n = 4000;
    let values: Vec<f64> = (0..n)
        .map(|i| {
            let mut s = Sampler::new(4, Stream::Pixel, i, 0);
            let l = direct_light(
                &scene,
                &ShadingPoint::new(Vec3::ZERO, Vec3::Y, Vec3::Y, &scene.materials[0]),
                rays,
                &mut s,
                &mut NoRecord,
            );
            l.x as f64
        })
        .collect();
    let mean = values.iter().sum::<f64>() / n as f64;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let se = (var / n as f64).sqrt();
    assert!(se > 0.0, "the estimate varies from sampler to sampler");
    assert!(
        (mean - want).abs() < 4.0 * se,
        "mean {mean} vs {want} (se {se}, {:.2}%)",
        100.0 * (mean - want) / want
    );
}

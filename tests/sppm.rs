//! Stochastic progressive photon mapping in the limit (issue 12, part 3): against the
//! analytic answers of the point light over a plane and the closed diffuse sphere,
//! and against the path tracer on the Cornell box, with the error shrinking as the
//! iterations grow.
//!
//! Each test runs one SPPM render with the answer as its reference, so the relative
//! RMS error of every iteration's image comes out of the run itself
//! (`IterationStats::error`). The slope of log error against log iterations is printed
//! (`cargo test --release sppm -- --nocapture`): Hachisuka and Jensen's analysis, with
//! α = 2/3, has both the noise and the bias fall as i^(−1/3), a slope of −1/3.

use crate::common::{scene_from, shipped};
use glam::Vec3;
use photonscope::render_sample;
use photonscope::NoRecord;
use photonscope::SppmDirect;
use photonscope::{render_sppm, IterationStats, SppmOptions, SppmRun};
use photonscope::{Context, Scratch};
use photonscope::{Frame, Scene, Settings, Silent};
use rayon::prelude::*;
use std::f32::consts::PI;

/// Least-squares slope of log error against log iteration over the given iterations.
fn slope(stats: &[IterationStats], at: &[u32], error: impl Fn(&IterationStats) -> f64) -> f64 {
    let pts: Vec<(f64, f64)> = at
        .iter()
        .map(|&k| {
            let s = &stats[k as usize - 1];
            ((k as f64).ln(), error(s).ln())
        })
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// The relative noise SPPM expects of a pixel after its updates: a density estimate
/// from N photons has a relative standard deviation of about 1/√N, so the RMS over the
/// image is √(mean 1/N) (pixels with no photon yet excluded).
fn predicted_noise(run: &SppmRun) -> f64 {
    let snap = run.snapshots.last().expect("a snapshot");
    let inv: Vec<f64> = snap
        .n
        .iter()
        .filter(|&&n| n > 0.0)
        .map(|&n| 1.0 / n as f64)
        .collect();
    (inv.iter().sum::<f64>() / inv.len() as f64).sqrt()
}

fn run_with(scene: &Scene, settings: &Settings, reference: &Frame) -> SppmRun {
    render_sppm(
        scene,
        settings,
        &SppmOptions {
            snapshot_every: Some(settings.sppm.iterations),
            watch: None,
            reference: Some(reference),
            budget: None,
            on_iteration: None,
            stop_early: None,
        },
        &Silent,
    )
    .unwrap()
}

fn report(name: &str, run: &SppmRun, at: &[u32]) -> f64 {
    for &k in at {
        let s = &run.stats[k as usize - 1];
        eprintln!(
            "{name}: iteration {k:>3}: relative RMS error {:.4}, mean radius {:.4}, mean N {:.0}",
            s.error.unwrap(),
            s.mean_radius,
            s.mean_n
        );
    }
    let m = slope(&run.stats, at, |s| s.error.unwrap());
    eprintln!("{name}: slope of log error against log iterations {m:.3} (theory −1/3)");
    m
}

const PLANE: &str = r#"{
  "camera": {"eye": [0, 4, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov_deg": 30, "width": 16, "height": 16},
  "lights": [{"type": "point", "position": [0, 1, 0], "power": [1000, 1000, 1000]}],
  "materials": {"grey": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [{"type": "quad", "vertices": [[-10, 0, -10], [10, 0, -10], [10, 0, 10], [-10, 0, 10]], "material": "grey"}],
  "photons": {"max_radius": 0.1, "seed": 11}
}"#;

/// ρ/π · P/(4π) · cos θ / d² for the light at height 1 over the origin.
fn plane_radiance(x: Vec3) -> f32 {
    let (rho, p, h) = (0.5, 1000.0, 1.0);
    let d2 = x.x * x.x + x.z * x.z + h * h;
    let cos = h / d2.sqrt();
    rho / PI * p / (4.0 * PI) * cos / d2
}

/// The analytic image: each pixel the mean of the plane's radiance over 8 × 8 points
/// of its footprint (SPPM jitters its eye paths over the pixel).
fn plane_image(scene: &Scene, settings: &Settings) -> Frame {
    let (w, h) = (settings.render.width, settings.render.height);
    let mut f = Frame::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let mut sum = 0.0;
            for j in 0..8 {
                for i in 0..8 {
                    let ray = scene.camera.ray(
                        x as f32 + (i as f32 + 0.5) / 8.0,
                        y as f32 + (j as f32 + 0.5) / 8.0,
                        w,
                        h,
                    );
                    let t = -ray.o.y / ray.d.y;
                    sum += plane_radiance(ray.o + ray.d * t);
                }
            }
            f.pixels[(y * w + x) as usize] = Vec3::splat(sum / 64.0);
        }
    }
    f
}

#[test]
fn sppm_point_light_over_plane_converges_to_the_analytic_radiance() {
    let (scene, mut settings) = scene_from("plane.json", PLANE);
    // All of the plane's light is direct: take it from the photons, so that the test
    // measures the progressive density estimate itself.
    settings.sppm.direct = SppmDirect::Photons;
    settings.sppm.iterations = 64;
    settings.sppm.photons_per_iteration = 100_000;
    settings.sppm.initial_radius = Some(settings.photons.max_radius);
    let reference = plane_image(&scene, &settings);
    let run = run_with(&scene, &settings, &reference);
    let at = [4, 16, 64];
    let m = report("plane", &run, &at);
    check_trend(&run, &at, m, 16 * 16, 0.0, 1.0);
}

const SPHERE: &str = r#"{
  "camera": {"eye": [0, 0, -0.5], "look_at": [0, 0, 1], "width": 16, "height": 16},
  "lights": [{"type": "point", "position": [0, 0, 0], "power": [100, 100, 100]}],
  "materials": {"grey": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "grey"}],
  "photons": {"max_radius": 0.2, "seed": 3}
}"#;

#[test]
fn sppm_closed_sphere_converges_to_the_white_furnace_answer() {
    let (scene, mut settings) = scene_from("sphere.json", SPHERE);
    settings.sppm.iterations = 64;
    settings.sppm.photons_per_iteration = 50_000;
    settings.sppm.initial_radius = Some(settings.photons.max_radius);
    // Inside a closed diffuse sphere with a point light at its centre the radiance is
    // the same everywhere: direct ρ/π · P/(4π r²) plus indirect ρ² P/(4π² r² (1 − ρ)),
    // in all ρ P / (4π² r² (1 − ρ)). A search ball of radius R about a point of the
    // sphere holds a cap of area exactly π R² (Archimedes), so curvature adds no bias.
    let (p, rho, r) = (100.0f32, 0.5f32, 1.0f32);
    let direct = rho / PI * p / (4.0 * PI * r * r);
    let want = rho * p / (4.0 * PI * PI * r * r * (1.0 - rho));
    let mut reference = Frame::new(16, 16);
    reference.pixels.fill(Vec3::splat(want));
    let run = run_with(&scene, &settings, &reference);
    let at = [4, 16, 64];
    let m = report("sphere", &run, &at);
    // Direct light is exact (shadow rays): only the indirect share is noisy.
    check_trend(&run, &at, m, 16 * 16, 0.0, ((want - direct) / want) as f64);
    let mean = run.frame.mean() as f32;
    eprintln!("sphere: mean {mean:.4}, analytic {want:.4}");
}

const W: u32 = 48;
const H: u32 = 48;
const REFERENCE_SPP: u32 = 256;

/// The path tracer's image with REFERENCE_SPP samples jittered over each pixel (SPPM
/// jitters too, so edges must be averaged the same way), and its relative noise in
/// `relative_rms`'s units, from the samples' own variance.
fn path_traced(scene: &Scene, settings: &Settings) -> (Frame, f64) {
    let mut settings = settings.clone();
    settings.render.method = photonscope::method_name("pathtrace");
    settings.render.spp = REFERENCE_SPP;
    let maps = photonscope::PhotonMaps::default();
    let ctx = Context::new(scene, &settings, &maps);
    let (w, h) = (settings.render.width, settings.render.height);
    let px: Vec<(Vec3, f64)> = (0..w * h)
        .into_par_iter()
        .map_init(Scratch::default, |scratch, i| {
            let (mut s1, mut s2) = (glam::DVec3::ZERO, glam::DVec3::ZERO);
            for k in 0..REFERENCE_SPP {
                let l = render_sample(&ctx, i % w, i / w, k, scratch, &mut NoRecord).as_dvec3();
                s1 += l;
                s2 += l * l;
            }
            let n = REFERENCE_SPP as f64;
            let mean = s1 / n;
            let var = (s2 / n - mean * mean) * (n / (n - 1.0));
            (mean.as_vec3(), var.element_sum() / n)
        })
        .collect();
    let mut f = Frame::new(w, h);
    f.pixels = px.iter().map(|p| p.0).collect();
    let var: f64 = px.iter().map(|p| p.1).sum();
    let norm: f64 = f.pixels.iter().map(|c| c.as_dvec3().length_squared()).sum();
    (f, (var / norm).sqrt())
}

#[test]
fn sppm_cornell_box_converges_to_the_path_tracer() {
    let (scene, mut settings) = shipped("cornell.json");
    settings.render.width = W;
    settings.render.height = H;
    let (reference, floor) = path_traced(&scene, &settings);
    settings.render.method = photonscope::method_name("sppm");
    settings.sppm.iterations = 64;
    settings.sppm.photons_per_iteration = 20_000;
    let run = run_with(&scene, &settings, &reference);
    let at = [4, 16, 64];
    let m = report("cornell", &run, &at);
    eprintln!("cornell: reference noise {floor:.4}");
    check_trend(&run, &at, m, (W * H) as usize, floor, 1.0);
}

/// The shared assertions. `floor` is the reference's own relative noise (0 for an
/// analytic answer), removed in quadrature from each error.
///
/// - The final error is at most 3 times the noise SPPM predicts for itself,
///   √(mean 1/N) times the `share` of the radiance that comes from photons: a wrong density (π r² instead of 2π r²,
///   a missing β or BRDF) would be off by a fixed fraction that no N removes.
/// - The error falls: the last checkpoint's excess error must be below the first's by
///   more than the uncertainty of both. An RMS over P pixels of independent errors is
///   uncertain by about 1/√(2P) of itself; neighbouring pixels share photons, so P is
///   taken as a quarter of the pixels.
fn check_trend(run: &SppmRun, at: &[u32], slope: f64, pixels: usize, floor: f64, share: f64) {
    let excess = |k: u32| {
        let e = run.stats[k as usize - 1].error.unwrap();
        (e * e - floor * floor).max(0.0).sqrt()
    };
    let (first, last) = (excess(at[0]), excess(at[at.len() - 1]));
    let unc = 1.0 / (2.0 * pixels as f64 / 4.0).sqrt();
    let noise = predicted_noise(run) * share;
    eprintln!(
        "excess error {first:.4} → {last:.4}, uncertainty ±{:.0}%, predicted noise at the end {noise:.4}",
        unc * 100.0
    );
    assert!(
        last < 3.0 * noise,
        "final excess error {last} above 3 × the predicted noise {noise}"
    );
    assert!(
        last * (1.0 + 2.0 * unc) < first * (1.0 - 2.0 * unc),
        "error did not fall: {first} → {last}"
    );
    assert!(slope < 0.0, "slope {slope}");
}

#[test]
fn sppm_is_identical_with_any_thread_count_and_explain_agrees() {
    let (scene, mut settings) = shipped("cornell.json");
    settings.render.method = photonscope::method_name("sppm");
    settings.render.width = 24;
    settings.render.height = 24;
    settings.sppm.iterations = 6;
    settings.sppm.photons_per_iteration = 5_000;
    let run = |threads| {
        crate::common::with_threads(threads, || {
            render_sppm(&scene, &settings, &SppmOptions::default(), &Silent)
                .unwrap()
                .frame
        })
    };
    let (a, b) = (run(1), run(2));
    let bits = |f: &Frame| -> Vec<u32> {
        f.pixels
            .iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    // explain's pixel, computed alone, is the render's pixel to the bit.
    for (x, y) in [(12, 12), (3, 20), (20, 2)] {
        let steps = photonscope::watch_pixel(&scene, &settings, x, y, None).unwrap();
        let last = steps.last().unwrap().radiance;
        assert_eq!(
            last.to_array().map(f32::to_bits),
            a.get(x, y).to_array().map(f32::to_bits),
            "pixel {x},{y}"
        );
    }
}

fn photonscope(args: &[&str]) -> (i32, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    (o.status.code().unwrap_or(-1), stderr)
}

#[test]
fn sppm_and_glossy_bad_input_is_one_clear_message() {
    let dir = crate::common::temp_dir("sppmbad");
    let scene = dir.join("scene.json");
    let glossy = SPHERE.replace(
        r#"{"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}"#,
        r#"{"type": "glossy", "albedo": [0.5, 0.5, 0.5], "roughness": 0}"#,
    );
    std::fs::write(&scene, &glossy).unwrap();
    let s = scene.to_str().unwrap();
    let out = dir.join("out.png");
    let o = out.to_str().unwrap();
    let (code, err) = photonscope(&["render", s, "-o", o]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("materials.grey.roughness") && err.contains("[0.01, 1]"),
        "{err}"
    );
    std::fs::write(&scene, SPHERE).unwrap();
    let (code, err) = photonscope(&["render", s, "-o", o, "--method", "sppm", "--alpha", "1.5"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--alpha"), "{err}");
    // A reference of the wrong size is refused before anything is written.
    let reference = dir.join("ref.pfm");
    let r = reference.to_str().unwrap();
    let (code, err) = photonscope(&["render", s, "-o", r, "--width", "8", "--height", "8", "-q"]);
    assert_eq!(code, 0, "{err}");
    let dump = dir.join("dump");
    let d = dump.to_str().unwrap();
    let (code, err) = photonscope(&[
        "dump",
        s,
        "--out",
        d,
        "--method",
        "sppm",
        "--iterations",
        "2",
        "--reference",
        r,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("8x8") && err.contains("16x16"), "{err}");
    assert!(!dump.join("sppm.json").exists());
    assert!(!out.exists());
    photonscope::load_scene(&crate::common::repo().join("scenes/glossy.json")).unwrap();
}

/// A floor (y = 0, x > 0) meeting a black wall (x = 0), lit by a point light over the
/// floor: the wall reflects nothing and casts no shadow on the floor (light and floor
/// both lie at x > 0), so the floor's radiance is the plane's analytic answer, but
/// every disc within R of the wall reaches over the edge where no floor photon can be.
const WALL: &str = r#"{
  "camera": {"eye": [1, 4, 0], "look_at": [1, 0, 0], "up": [0, 0, 1], "fov_deg": 30, "width": 32, "height": 32},
  "lights": [{"type": "point", "position": [1, 1, 0], "power": [1000, 1000, 1000]}],
  "materials": {"grey": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]},
                "black": {"type": "diffuse", "albedo": [0, 0, 0]}},
  "objects": [{"type": "quad", "vertices": [[0, 0, -10], [10, 0, -10], [10, 0, 10], [0, 0, 10]], "material": "grey"},
              {"type": "quad", "vertices": [[0, 0, -10], [0, 0, 10], [0, 10, 10], [0, 10, -10]], "material": "black"}],
  "photons": {"max_radius": 0.4, "seed": 5}
}"#;

/// ρ/π · P/(4π) · cos θ / d² for the wall scene's light at (1, 1, 0).
fn wall_radiance(x: Vec3) -> f32 {
    plane_radiance(x - Vec3::new(1.0, 0.0, 0.0))
}

/// The wall scene's analytic image (8 × 8 points per pixel, black where the ray misses
/// the floor) and, per pixel, the distance from its centre's floor point to the wall.
fn wall_image(scene: &Scene, settings: &Settings) -> (Frame, Vec<f32>) {
    let (w, h) = (settings.render.width, settings.render.height);
    let mut f = Frame::new(w, h);
    let mut dist = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let floor = |u: f32, v: f32| {
                let ray = scene.camera.ray(x as f32 + u, y as f32 + v, w, h);
                let p = ray.o + ray.d * (-ray.o.y / ray.d.y);
                (p.x > 0.0).then_some(p)
            };
            let mut sum = 0.0;
            for j in 0..8 {
                for i in 0..8 {
                    if let Some(p) = floor((i as f32 + 0.5) / 8.0, (j as f32 + 0.5) / 8.0) {
                        sum += wall_radiance(p);
                    }
                }
            }
            f.pixels[(y * w + x) as usize] = Vec3::splat(sum / 64.0);
            dist.push(floor(0.5, 0.5).map_or(-1.0, |p| p.x));
        }
    }
    (f, dist)
}

#[test]
fn sppm_edge_bias_vanishes_as_the_radius_shrinks() {
    // Along an inside edge SPPM's disc reaches over onto the wall, whose photons the
    // normal test refuses. Dividing by the whole π R² reads low by the missing part of
    // the disc, half at the edge itself, whatever R: the strip along the wall would stay
    // dark by a fixed fraction as R shrinks. With the coverage correction the estimate
    // is the mean radiance over the part of the disc on the floor, whose centre lies up
    // to 4R/(3π) from the visible point, on the side away from the wall: a first-order
    // blur that shrinks with R. So the strip must not come out dark beyond its noise
    // (and half a percent for the quantised coverage, 32 probes, which averages out
    // over the jittered visible points), nor brighter than that plus the first-order
    // blur; and its error must shrink with R0 (at least halve from R0 = 0.4 to 0.1:
    // first order predicts a quarter).
    let (scene, mut settings) = scene_from("wall.json", WALL);
    settings.sppm.direct = SppmDirect::Photons;
    settings.sppm.iterations = 64;
    settings.sppm.photons_per_iteration = 100_000;
    let (reference, dist) = wall_image(&scene, &settings);
    // Pixels whose centre sees the floor within 0.2 of the wall (three pixels). Those
    // that straddle the edge see the black wall beyond it, in the reference as in the
    // render.
    let strip: Vec<usize> = (0..dist.len())
        .filter(|&i| dist[i] > 0.0 && dist[i] < 0.2)
        .collect();
    assert!(strip.len() >= 64, "strip of {} pixels", strip.len());
    let mut at_end = Vec::new();
    for r0 in [0.4f32, 0.1] {
        settings.sppm.initial_radius = Some(r0);
        let run = render_sppm(
            &scene,
            &settings,
            &SppmOptions {
                snapshot_every: Some(16),
                watch: None,
                reference: Some(&reference),
                on_iteration: None,
                stop_early: None,
                budget: None,
            },
            &Silent,
        )
        .unwrap();
        for snap in &run.snapshots {
            let (mut a, mut b, mut var) = (0.0f64, 0.0f64, 0.0f64);
            for &i in &strip {
                let (img, want) = (snap.frame.pixels[i].x as f64, reference.pixels[i].x as f64);
                a += img;
                b += want;
                // Relative noise of a density estimate from N photons: 1/√N.
                var += want * want / (snap.n[i] as f64).max(1.0);
            }
            // Neighbouring pixels share photons: the sum's noise counted twice over.
            let sigma = 2.0 * var.sqrt() / b;
            let bias = a / b - 1.0;
            eprintln!(
                "wall, R0 {r0}: iteration {:>2}: strip of {} pixels {:+.2}% (noise ±{:.2}%), mean R {:.3}",
                snap.iteration,
                strip.len(),
                100.0 * bias,
                100.0 * sigma,
                run.stats[snap.iteration as usize - 1].mean_radius
            );
            if snap.iteration == settings.sppm.iterations {
                let mean_r = run.stats[snap.iteration as usize - 1].mean_radius;
                at_end.push((r0, bias, sigma, mean_r));
            }
        }
    }
    // The first-order blur's bound: the centroid's offset 4R/(3π) (a half disc, at
    // the edge itself) times the largest relative gradient of the radiance along the
    // strip.
    let gradient = strip
        .iter()
        .map(|&i| {
            let x = Vec3::new(dist[i], 0.0, 0.0);
            let (h, l) = (1e-3, wall_radiance(x));
            let d = (wall_radiance(x + Vec3::X * h) - wall_radiance(x - Vec3::X * h)) / (2.0 * h);
            (d / l).abs() as f64
        })
        .fold(0.0, f64::max);
    for &(r0, bias, sigma, mean_r) in &at_end {
        let blur = 4.0 / (3.0 * std::f64::consts::PI) * mean_r * gradient;
        eprintln!("wall, R0 {r0}: first-order blur bound {:.2}%", 100.0 * blur);
        // Without the correction the strip would be dark by the missing share of its
        // discs (a fifth or more): below the lower bound.
        assert!(
            bias > -(3.0 * sigma + 0.005) && bias < 3.0 * sigma + 0.005 + blur,
            "R0 {r0}: the strip along the wall is {:+.2}% off (noise {:.2}%, blur bound {:.2}%)",
            100.0 * bias,
            100.0 * sigma,
            100.0 * blur
        );
    }
    let ((_, large, sigma_large, _), (_, small, sigma_small, _)) = (at_end[0], at_end[1]);
    assert!(
        small.abs() < 0.5 * large.abs() + 3.0 * (sigma_small + sigma_large),
        "the strip's error did not shrink with R: {:+.2}% at R0 0.4, {:+.2}% at R0 0.1",
        100.0 * large,
        100.0 * small
    );
}

//! Final gathering with and without the irradiance cache against the path tracer on the
//! Cornell box (issue 11, part 6), and the cache's determinism and finite values.
//!
//! The reference: the path tracer through the pixel centres (as the photon mapper
//! shoots its one sample per pixel), `REFERENCE_FRAMES` independent one-sample frames,
//! with each pixel's variance measured from them. Pixels that see the light are masked.

use crate::common::{shipped, with_threads};
use photonscope::render_frame;
use photonscope::Context;
use photonscope::{build_maps, BuildOptions};
use photonscope::{method_name, MethodName, Scene, Settings, Silent};
use photonscope::{Material, Rgb};

const W: u32 = 32;
const REFERENCE_FRAMES: u64 = 1024;

struct Reference {
    mean: Vec<[f64; 3]>,
    /// Variance of one frame's pixel, averaged over channels.
    var1: Vec<f64>,
}

fn small(method: MethodName) -> (Scene, Settings) {
    let (scene, mut s) = shipped("cornell.json");
    s.render.method = method;
    s.render.width = W;
    s.render.height = W;
    // Every sample through the pixel centre, as the reference's: no edge supersampling.
    s.render.edge_samples = 0;
    (scene, s)
}

fn frame(scene: &Scene, s: &Settings) -> Vec<Rgb> {
    let maps = build_maps(scene, s, BuildOptions::default(), &Silent);
    render_frame(&Context::new(scene, s, &maps), &Silent).pixels
}

fn reference() -> Reference {
    let (scene, mut s) = small(method_name("pathtrace"));
    let n = (W * W) as usize;
    let (mut s1, mut s2) = (vec![[0.0f64; 3]; n], vec![0.0f64; n]);
    for k in 0..REFERENCE_FRAMES {
        s.photons.seed = 5000 + k;
        for (i, p) in frame(&scene, &s).iter().enumerate() {
            for c in 0..3 {
                s1[i][c] += p[c] as f64;
                s2[i] += (p[c] as f64).powi(2) / 3.0;
            }
        }
    }
    let m = REFERENCE_FRAMES as f64;
    let mean: Vec<[f64; 3]> = s1.iter().map(|v| v.map(|x| x / m)).collect();
    let var1 = (0..n)
        .map(|i| (s2[i] / m - mean[i].iter().map(|x| x * x).sum::<f64>() / 3.0).max(0.0))
        .collect();
    Reference { mean, var1 }
}

fn light_mask(scene: &Scene) -> Vec<bool> {
    (0..W * W)
        .map(|i| {
            let ray = scene
                .camera
                .ray((i % W) as f32 + 0.5, (i / W) as f32 + 0.5, W, W);
            scene
                .geometry
                .intersect(&ray, f32::INFINITY)
                .is_some_and(|h| matches!(scene.material(h.tag), Material::Emitter { .. }))
        })
        .collect()
}

/// Relative error of the mean and relative RMSE (with the reference's own noise, its
/// variance of the mean var1 / frames, subtracted).
fn compare(img: &[Rgb], r: &Reference, mask: &[bool]) -> (f64, f64) {
    let keep: Vec<usize> = (0..img.len()).filter(|&i| !mask[i]).collect();
    let (mut a, mut b, mut se, mut noise) = (0.0, 0.0, 0.0, 0.0);
    for &i in &keep {
        for (x, m) in img[i].to_array().iter().zip(r.mean[i]) {
            a += *x as f64;
            b += m;
            se += (*x as f64 - m).powi(2) / 3.0;
        }
        noise += r.var1[i] / REFERENCE_FRAMES as f64;
    }
    let k = keep.len() as f64;
    let ref_mean = b / (3.0 * k);
    ((a - b) / b, ((se - noise) / k).max(0.0).sqrt() / ref_mean)
}

/// With and without the cache, final gathering must (1) give the box's mean radiance
/// within 1% (the demand at the defaults) plus 4 standard errors of the
/// reference's mean, and (2) have a lower relative RMSE than a 16-sample path tracer,
/// whose RMSE follows from the reference's measured per-pixel variance: √(var1 / 16).
/// The cached image must also stay close to the uncached one: Ward's bound a = 0.2
/// caps each record's first-order interpolation error near 20% at the edge of its
/// reach, and the weights favour near records, so the two means may differ by at most
/// a tenth of that, 2%.
#[test]
fn final_gathering_with_and_without_the_cache_agrees_with_the_path_tracer() {
    let r = reference();
    let (scene, s) = small(method_name("jensen"));
    let mask = light_mask(&scene);
    let keep: Vec<usize> = (0..mask.len()).filter(|&i| !mask[i]).collect();
    let ref_mean = keep
        .iter()
        .map(|&i| r.mean[i].iter().sum::<f64>() / 3.0)
        .sum::<f64>()
        / keep.len() as f64;
    let se_mean = (keep.iter().map(|&i| r.var1[i]).sum::<f64>() / REFERENCE_FRAMES as f64).sqrt()
        / keep.len() as f64
        / ref_mean;
    let pt16 =
        (keep.iter().map(|&i| r.var1[i] / 16.0).sum::<f64>() / keep.len() as f64).sqrt() / ref_mean;
    let cached = frame(&scene, &s);
    let mut s_off = s.clone();
    s_off.photons.cache.enabled = false;
    let uncached = frame(&scene, &s_off);
    let mut means = Vec::new();
    for (name, img) in [("cached", &cached), ("uncached", &uncached)] {
        let (mean_err, rmse) = compare(img, &r, &mask);
        eprintln!(
            "{name}: mean {:+.2}% (allowed {:.2}%), relative RMSE {rmse:.4} (16-sample path tracer {pt16:.4})",
            mean_err * 100.0,
            (0.01 + 4.0 * se_mean) * 100.0
        );
        assert!(
            mean_err.abs() < 0.01 + 4.0 * se_mean,
            "{name}: mean {mean_err}"
        );
        assert!(rmse < pt16, "{name}: RMSE {rmse} not below {pt16}");
        means.push(mean_err);
    }
    assert!((means[0] - means[1]).abs() < 0.02, "{means:?}");
}

/// `gather = 1` with final gathering (once every pixel was infinite and written black):
/// every pixel finite, and the image not black.
#[test]
fn gather_one_with_final_gathering_is_finite() {
    let (scene, mut s) = small(method_name("jensen"));
    s.photons.gather = 1;
    s.photons.global = 20_000;
    let img = frame(&scene, &s);
    assert!(img.iter().all(|p| p.is_finite()));
    let mean = img.iter().map(|p| p.element_sum()).sum::<f32>() / img.len() as f32;
    assert!(mean > 0.05, "{mean}");
}

/// The cache's records, and the image, are the same with one thread and with two.
#[test]
fn the_cache_does_not_depend_on_threads() {
    let run = |t: usize| {
        with_threads(t, || {
            let (scene, s) = small(method_name("jensen"));
            let maps = build_maps(&scene, &s, BuildOptions::default(), &Silent);
            let ctx = Context::new(&scene, &s, &maps);
            let records = ctx.cache.as_ref().unwrap().records.clone();
            (records, render_frame(&ctx, &Silent).pixels)
        })
    };
    let (r1, i1) = run(1);
    let (r2, i2) = run(2);
    assert!(!r1.is_empty());
    assert_eq!(r1, r2);
    let bits = |v: &[Rgb]| {
        v.iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&i1), bits(&i2));
}

/// A gather ray that ends close to the gathering point's tangent plane (from the green
/// wall up into the ceiling beside it) is taken one bounce further; one that crosses
/// the box to the far wall reads the precomputed irradiance. (What the refinement does
/// to the image is measured against the path tracer by examples/equal_time.rs.)
#[test]
fn short_gather_rays_are_taken_one_bounce_further() {
    use glam::Vec3;
    use photonscope::Ray;
    use photonscope::{gather_ray, Scratch};
    use photonscope::{Sampler, Stream};
    let (scene, mut s) = small(method_name("jensen"));
    s.photons.global = 50_000;
    let maps = build_maps(&scene, &s, BuildOptions::default(), &Silent);
    let ctx = Context::new(&scene, &s, &maps);
    let mut scratch = Scratch::default();
    let mut sampler = Sampler::new(1, Stream::Cache, 0, 0);
    // The green wall is the plane x = 0 (normal +x); the ceiling is y = 548.8.
    let (x, n) = (Vec3::new(0.5, 546.0, 280.0), Vec3::X);
    let up = Vec3::new(0.2, 1.0, 0.0).normalize();
    let short = gather_ray(&ctx, &Ray::new(x, up), Some(n), &mut sampler, &mut scratch);
    assert!(
        short.end.is_some() && short.outcome == photonscope::GatherOutcome::Further,
        "{short:?}"
    );
    let across = Vec3::new(1.0, -0.1, 0.0).normalize();
    let long = gather_ray(
        &ctx,
        &Ray::new(x, across),
        Some(n),
        &mut sampler,
        &mut scratch,
    );
    assert!(
        long.end.is_some() && long.outcome == photonscope::GatherOutcome::Diffuse,
        "{long:?}"
    );
}

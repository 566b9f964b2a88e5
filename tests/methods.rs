//! The photon-mapping methods against the path tracer on the Cornell box (issue 2,
//! part 11e).
//!
//! The path tracer is unbiased; its per-pixel noise is measured from its own samples.
//! Photon mapping is consistent but biased at any finite photon count (blur over the
//! gather disc, most visible along edges and in corners), so each method may differ
//! from the reference by at most 3% in mean radiance, and its per-pixel RMSE may
//! exceed the reference's own noise by at most a bias budget of 10% of the mean.

use crate::common::shipped;
use photonscope::NoRecord;
use photonscope::Rgb;
use photonscope::{build_maps, BuildOptions};
use photonscope::{method_name, MethodName, Silent};
use photonscope::{render_frame, render_sample};
use photonscope::{Context, Scratch};
use rayon::prelude::*;

const W: u32 = 48;
const H: u32 = 48;
const REFERENCE_SPP: u32 = 512;

struct Reference {
    mean: Vec<Rgb>,
    /// Variance of each pixel's mean (sample variance / spp), averaged over channels.
    var_of_mean: Vec<f64>,
}

fn reference() -> Reference {
    let (scene, mut settings) = shipped("cornell.json");
    settings.render.method = method_name("pathtrace");
    settings.render.width = W;
    settings.render.height = H;
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let ctx = Context::new(&scene, &settings, &maps);
    let px: Vec<(Rgb, f64)> = (0..W * H)
        .into_par_iter()
        .map_init(Scratch::default, |scratch, i| {
            let (x, y) = (i % W, i / W);
            let (mut s1, mut s2) = (Rgb::ZERO.as_dvec3(), Rgb::ZERO.as_dvec3());
            for k in 0..REFERENCE_SPP {
                let l = render_sample(&ctx, x, y, k, scratch, &mut NoRecord).as_dvec3();
                s1 += l;
                s2 += l * l;
            }
            let n = REFERENCE_SPP as f64;
            let mean = s1 / n;
            let var = (s2 / n - mean * mean) * (n / (n - 1.0));
            (mean.as_vec3(), var.element_sum() / 3.0 / n)
        })
        .collect();
    Reference {
        mean: px.iter().map(|p| p.0).collect(),
        var_of_mean: px.iter().map(|p| p.1).collect(),
    }
}

fn render(method: MethodName) -> Vec<Rgb> {
    let (scene, mut settings) = shipped("cornell.json");
    settings.render.method = method;
    settings.render.width = W;
    settings.render.height = H;
    // The reference's samples all go through the pixel centres: so do these, edges
    // included (no edge supersampling).
    settings.render.edge_samples = 0;
    if method == method_name("seed") {
        // The seed method reads the global map at every pixel: it keeps the 100 photons
        // per estimate that cornell.json used before final gathering (which reads the
        // map only at gather rays' ends) lowered the scene's gather to 50.
        settings.photons.gather = 100;
    }
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    render_frame(&Context::new(&scene, &settings, &maps), &Silent).pixels
}

fn mean(v: &[Rgb]) -> f64 {
    v.iter().map(|p| p.element_sum() as f64).sum::<f64>() / (3.0 * v.len() as f64)
}

#[test]
fn jensen_and_seed_agree_with_the_path_tracer() {
    let r = reference();
    let m_ref = mean(&r.mean);
    let noise2 = r.var_of_mean.iter().sum::<f64>() / r.var_of_mean.len() as f64;
    for method in [method_name("jensen"), method_name("seed")] {
        let img = render(method);
        let m = mean(&img);
        let rel = (m - m_ref).abs() / m_ref;
        let mse = img
            .iter()
            .zip(&r.mean)
            .map(|(a, b)| ((*a - *b).as_dvec3()).length_squared() / 3.0)
            .sum::<f64>()
            / img.len() as f64;
        let budget = (noise2 + (0.10 * m_ref).powi(2)).sqrt();
        eprintln!(
            "{method:?}: mean {m:.5} vs reference {m_ref:.5} ({:.2}%), RMSE {:.5}, reference noise {:.5}, allowed {budget:.5}",
            rel * 100.0,
            mse.sqrt(),
            noise2.sqrt()
        );
        assert!(
            rel <= 0.03,
            "{method:?}: mean differs by {:.2}%",
            rel * 100.0
        );
        assert!(
            mse.sqrt() <= budget,
            "{method:?}: RMSE {} above {budget}",
            mse.sqrt()
        );
    }
}

/// Every row of the method registry renders: a forgotten or broken row fails here. Each
/// registered method renders a small Cornell box to a finite, non-negative image that
/// is not black, through the same entry point `render` uses, and explains a pixel with
/// the radiance the frame has there.
#[test]
fn every_registered_method_renders_and_explains_its_pixel() {
    let (scene, base) = shipped("cornell.json");
    assert!(photonscope::METHODS.len() >= 5);
    for m in photonscope::METHODS {
        let mut settings = base.clone();
        settings.render.method = m.name();
        settings.render.width = 16;
        settings.render.height = 16;
        settings.photons.global = 2_000;
        settings.photons.caustic = 1_000;
        settings.photons.final_gather = 16;
        settings.sppm.iterations = 2;
        settings.sppm.photons_per_iteration = 2_000;
        let maps = build_maps(&scene, &settings, BuildOptions::DEBUG, &Silent);
        let ctx = Context::new(&scene, &settings, &maps);
        let frame = render_frame(&ctx, &Silent);
        assert_eq!(frame.pixels.len(), 16 * 16, "{}", m.name());
        assert!(
            frame
                .pixels
                .iter()
                .all(|p| p.is_finite() && p.min_element() >= 0.0),
            "{}: a pixel is not finite or negative",
            m.name()
        );
        let total: f32 = frame.pixels.iter().map(|p| p.element_sum()).sum();
        assert!(total > 0.0, "{}: the image is black", m.name());
        let answer = photonscope::explain_answer(&ctx, (8, 12), 0).unwrap();
        let explained = serde_json::to_value(&answer).unwrap()["radiance"].clone();
        let pixel = frame.pixels[12 * 16 + 8];
        let shown: [f64; 3] = serde_json::from_value(explained).unwrap();
        assert_eq!(shown.map(|v| v as f32), pixel.to_array(), "{}", m.name());
    }
}

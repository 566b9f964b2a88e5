//! Glass against analytic answers and the path tracer (issue 11, parts 4 and 6): the
//! radiance scaling at refraction, seen by a camera inside a glass sphere, and a
//! caustic under a small area light.

use crate::common::scene_from;
use photonscope::render_frame;
use photonscope::Context;
use photonscope::{build_maps, BuildOptions};
use photonscope::{method_name, MethodName, Silent};

/// A camera at the centre of a glass sphere (ior 1.5) looking at an area light of
/// radiance 1 that fills its view. Every eye ray meets the glass at normal incidence,
/// where F = ((η − 1)/(η + 1))² = 0.04 on both sides.
const INSIDE_GLASS: &str = r#"{
  "camera": {"eye": [0, 0, 0], "look_at": [0, 0, 1], "up": [0, 1, 0], "fov_deg": 20, "width": 8, "height": 8, "spp": 1},
  "lights": [{"type": "area", "corner": [-10, -10, 5], "edge_u": [0, 20, 0], "edge_v": [20, 0, 0], "radiance": [1, 1, 1]}],
  "materials": {"glass": {"type": "glass", "ior": 1.5}},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "glass"}],
  "photons": {"global": 0, "caustic": 0},
  "render": {"method": "jensen", "max_depth": 16}
}"#;

fn mean_radiance(method: MethodName, spp: u32) -> f64 {
    let (scene, mut settings) = scene_from("inside-glass.json", INSIDE_GLASS);
    settings.render.method = method;
    settings.render.spp = spp;
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let frame = render_frame(&Context::new(&scene, &settings, &maps), &Silent);
    frame
        .pixels
        .iter()
        .map(|p| p.element_sum() as f64 / 3.0)
        .sum::<f64>()
        / frame.pixels.len() as f64
}

/// The ray leaving the glass carries (1 − F) η² L_e (radiance / η² is conserved across
/// the interface); the reflected part crosses the sphere, leaves through the back into
/// darkness or reflects once more towards the light: L = (1 − F) η² L_e + F² L, so
/// L = η² L_e / (1 + F) = 2.25 / 1.04 = 2.163. Without the scaling it would be 0.96.
#[test]
fn a_camera_inside_glass_sees_eta_squared_times_the_radiance() {
    let f = 0.04f64;
    let expected = 1.5f64.powi(2) / (1.0 + f);
    // jensen follows both lobes at the first two interfaces and one lobe, chosen by F,
    // deeper: only paths with two reflections or more (weight F² = 0.0016) are random,
    // so the pixel mean is within 0.2% of the answer.
    let jensen = mean_radiance(method_name("jensen"), 1);
    assert!(
        (jensen - expected).abs() < 0.002 * expected,
        "jensen {jensen} vs {expected}"
    );
    // The path tracer picks one lobe per interface: a sample is 2.25 with probability
    // about 0.96 and 0 otherwise, a standard deviation of 2.25 √(0.96 · 0.04) = 0.44.
    // 64 pixels × 64 samples give 0.44 / 64 = 0.0069 (0.32%) on the mean; 5 standard
    // deviations: 1.6%.
    let pt = mean_radiance(method_name("pathtrace"), 64);
    assert!(
        (pt - expected).abs() < 0.016 * expected,
        "pathtrace {pt} vs {expected}"
    );
}

/// A glass sphere over a white floor under a small square light: the caustic is the
/// bright spot under the sphere. The camera looks at it from 60° off the vertical, so
/// that the line of sight to the focus passes 0.3 beside the sphere: the focus and the
/// caustic estimate's blur around it (up to `caustic_max_radius`) are in full view. (From
/// 45°, the focus sat on the sphere's silhouette, and the region's sum below cut through
/// it: the blur moved light across that edge, and the comparison measured where the
/// estimate put the light, not how much there was.)
const CAUSTIC: &str = r#"{
  "camera": {"eye": [0, 3.5, -6], "look_at": [0, 0.3, 0], "up": [0, 1, 0], "fov_deg": 30, "width": 32, "height": 32, "spp": 1},
  "lights": [{"type": "area", "corner": [-0.25, 6, -0.25], "edge_u": [0.5, 0, 0], "edge_v": [0, 0, 0.5], "radiance": [400, 400, 400]}],
  "materials": {"white": {"type": "diffuse", "albedo": [0.8, 0.8, 0.8]}, "glass": {"type": "glass", "ior": 1.5}},
  "objects": [
    {"type": "quad", "vertices": [[-4, 0, -4], [-4, 0, 4], [4, 0, 4], [4, 0, -4]], "material": "white"},
    {"type": "sphere", "center": [0, 1.5, 0], "radius": 1, "material": "glass"}
  ],
  "photons": {"global": 100000, "final_gather": 0, "caustic": 400000, "caustic_gather": 100, "caustic_max_radius": 0.3},
  "render": {"method": "jensen", "max_depth": 8, "shadow_rays": 4}
}"#;

/// Pixels whose camera ray reaches the floor directly (not through the sphere), and the
/// floor point each sees.
fn floor_pixels(scene: &photonscope::Scene, w: u32, h: u32) -> Vec<(usize, glam::Vec3)> {
    (0..w * h)
        .filter_map(|i| {
            let ray = scene
                .camera
                .ray((i % w) as f32 + 0.5, (i / w) as f32 + 0.5, w, h);
            let hit = scene.geometry.intersect(&ray, f32::INFINITY)?;
            (hit.tag.object == 0).then_some((i as usize, hit.p))
        })
        .collect()
}

/// The caustic's light on the floor, jensen against the path tracer. The floor sees
/// direct light, the caustic (L S+ D, the caustic map) and a little of the lit floor
/// through the glass (L D S+ D, about 1% of the disc's light: the global map, read
/// directly since nothing else is diffuse); the path tracer sees the same three.
///
/// Compared: the summed radiance of the floor pixels within 1.2 of the point under the
/// sphere, where the caustic falls (a disc larger than the caustic plus the caustic
/// estimate's disc, so the estimate's blur moves light within it rather than out).
/// The path tracer's noise is measured from its own 96 independent 192-sample frames
/// (it finds the caustic only when a diffuse bounce happens to reach the light through
/// the glass, so it is noisy: about 1.3% on the sum). The tolerance is 4 standard errors
/// of its sum plus the caustic estimate's own error on a sum over a region that holds
/// the whole caustic: the photons' noise on the region's total power is tiny (tens of
/// thousands of photons fall in it), and what remains is the n-nearest estimator's
/// normalisation, k/(π r_k²) with the k-th photon on the disc's edge, which overestimates
/// a uniform density by k/(k − 1), 1% for k = 100: 2% of the caustic part, added.
#[test]
fn a_glass_sphere_caustic_agrees_with_the_path_tracer() {
    let (scene, mut settings) = scene_from("caustic-small-light.json", CAUSTIC);
    // Jittered samples, so that each pixel is the mean over its area and the sum over
    // the disc's pixels measures the light that falls in it, however sharp the focus
    // (the ball lens focuses at 1.5 from its centre: right on the floor).
    settings.render.spp = 16;
    let (w, h) = (settings.render.width, settings.render.height);
    let region: Vec<usize> = floor_pixels(&scene, w, h)
        .into_iter()
        .filter(|(_, p)| glam::Vec2::new(p.x, p.z).length() < 1.2)
        .map(|(i, _)| i)
        .collect();
    assert!(region.len() >= 20, "{} pixels", region.len());
    let sum = |pixels: &[photonscope::Rgb]| {
        region
            .iter()
            .map(|&i| pixels[i].element_sum() as f64 / 3.0)
            .sum::<f64>()
    };
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let jensen = render_frame(&Context::new(&scene, &settings, &maps), &Silent);
    // The same image without the caustic map: direct light and the global map's part.
    let mut direct_only = settings.clone();
    direct_only.photons.caustic = 0;
    let maps0 = build_maps(&scene, &direct_only, BuildOptions::default(), &Silent);
    let direct = render_frame(&Context::new(&scene, &direct_only, &maps0), &Silent);
    let (l_jensen, l_direct) = (sum(&jensen.pixels), sum(&direct.pixels));
    // The jensen image's own noise (jittered samples over a sharp caustic) is not
    // measured; 16 samples per pixel over ~30 pixels make it small next to the
    // path tracer's.
    let mut pt = Vec::new();
    for k in 0..96u64 {
        let mut s = settings.clone();
        s.render.method = method_name("pathtrace");
        s.render.spp = 192;
        s.photons.seed = 100 + k;
        let m = build_maps(&scene, &s, BuildOptions::default(), &Silent);
        pt.push(sum(
            &render_frame(&Context::new(&scene, &s, &m), &Silent).pixels
        ));
    }
    let n = pt.len() as f64;
    let mean = pt.iter().sum::<f64>() / n;
    let se = (pt.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    let caustic = l_jensen - l_direct;
    let allowed = 4.0 * se + 0.02 * caustic;
    eprintln!(
        "caustic disc: jensen {l_jensen:.4} (direct {l_direct:.4} + caustic {caustic:.4}), path tracer {mean:.4} ± {se:.4}, allowed {allowed:.4}"
    );
    // The caustic must be a real part of the light there, or the test could not fail.
    assert!(caustic > 0.2 * l_jensen, "caustic {caustic} of {l_jensen}");
    assert!(
        (l_jensen - mean).abs() < allowed,
        "jensen {l_jensen} vs path tracer {mean} ± {se}"
    );
}

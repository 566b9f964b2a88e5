//! `photonscope check`: is another photon mapper right, and if not, where and how?
//!
//! The other renderer's images of a scene are compared with the expected value of
//! photonscope's *same estimator at the same settings*, which photonscope estimates from
//! K renders with independent seeds. The image is cut into blocks; in each, Welch's
//! t-test (src/check/welch.rs) compares the images' block means with photonscope's,
//! against a relative tolerance T, and Holm's correction keeps the chance of failing a
//! correct renderer anywhere in the image at the significance α. Failing blocks are
//! reported with their place, z-score, sign and the surfaces they see, and the classic
//! mistakes (src/check/mistakes.rs) are tried to name what went wrong. `--photons`
//! compares photon maps instead (src/check/photons.rs).

pub mod blocks;
pub mod figure;
pub mod image;
pub mod mistakes;
pub mod photons;
pub mod report;
pub mod welch;

use photonscope_core::method::build_maps;
use photonscope_core::method::render_frame;
use photonscope_core::photon::BuildOptions;
use photonscope_core::progress::{Progress, Silent};
use photonscope_core::render::{Context, Frame};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;

use blocks::{block_mean, block_surfaces, grid, surfaces_seen, Block};
use image::{quantised, Encoding, InputImage};
use mistakes::{misfit, Mistake, MATCH_SHARE};
use report::{r6, BlockResult, Candidate, CheckReport, Diagnosis, SurfaceResult};
use std::sync::OnceLock;

/// K, photonscope's seeds, by default: with 16 seeds a single image's test has 15
/// degrees of freedom (docs/check.md gives the power this buys).
pub const DEFAULT_SEEDS: u32 = 16;
/// Block side in pixels by default.
pub const DEFAULT_BLOCK: u32 = 16;
/// Family-wise significance by default.
pub const DEFAULT_SIGNIFICANCE: f64 = 0.01;
/// Relative tolerance T by default: 5%.
pub const DEFAULT_TOLERANCE: f64 = 0.05;
/// photonscope's reference seeds are FIRST_SEED, FIRST_SEED + 1, ...: far from the
/// small seeds people render with, so that an image made by photonscope itself is
/// independent of them.
pub const FIRST_SEED: u64 = 1_000_000;
/// The seeds of the diagnosis's renders of each mistake start here.
pub const MISTAKE_SEED: u64 = 2_000_000;
/// Renders averaged for each mistake's prediction.
pub const MISTAKE_RENDERS: u32 = 2;

/// How to run the test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckOptions {
    /// K, photonscope's independent seeds (at least 2).
    pub seeds: u32,
    /// The first of them.
    pub first_seed: u64,
    /// Block side in pixels.
    pub block: u32,
    /// Family-wise significance α.
    pub significance: f64,
    /// Relative tolerance T.
    pub tolerance: f64,
    /// Try the classic mistakes when a block fails.
    pub diagnose: bool,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            seeds: DEFAULT_SEEDS,
            first_seed: FIRST_SEED,
            block: DEFAULT_BLOCK,
            significance: DEFAULT_SIGNIFICANCE,
            tolerance: DEFAULT_TOLERANCE,
            diagnose: true,
        }
    }
}

/// Renders `scene` with `settings` and its seed replaced by `seed`.
pub fn render_seed(scene: &Scene, settings: &Settings, seed: u64) -> Frame {
    let mut s = settings.clone();
    s.photons.seed = seed;
    let maps = build_maps(scene, &s, BuildOptions::default(), &Silent);
    let ctx = Context::new(scene, &s, &maps);
    render_frame(&ctx, &Silent)
}

/// photonscope's side of a check, rendered once and reusable for many images.
pub struct Reference<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its settings.
    pub settings: &'a Settings,
    /// How the test runs.
    pub options: CheckOptions,
    /// How the images store radiance (photonscope's frames are quantised to match).
    pub encoding: Encoding,
    /// The exposure of 8-bit images.
    pub exposure: f32,
    /// The blocks.
    pub blocks: Vec<Block>,
    /// Columns and rows of blocks.
    pub columns: u32,
    /// Rows of blocks.
    pub rows: u32,
    /// Each block's mean in each of photonscope's K frames: `means[block][k]`.
    pub means: Vec<Vec<f64>>,
    /// The mean of photonscope's frames.
    pub mean_frame: Frame,
    /// What each pixel centre sees.
    pub seen: Vec<Option<(u32, u32)>>,
    mistakes: OnceLock<Vec<(Mistake, Vec<f64>)>>,
}

impl<'a> Reference<'a> {
    /// Renders photonscope's K seeds of `scene` at `settings`, for images stored as
    /// `encoding` (8-bit ones with `exposure`).
    pub fn new(
        scene: &'a Scene,
        settings: &'a Settings,
        options: CheckOptions,
        encoding: Encoding,
        progress: &dyn Progress,
    ) -> Reference<'a> {
        let (w, h) = (settings.render.width, settings.render.height);
        let exposure = settings.render.exposure;
        let blocks = grid(w, h, options.block);
        let columns = blocks.iter().filter(|b| b.y == 0).count() as u32;
        let rows = blocks.len() as u32 / columns.max(1);
        progress.begin("photonscope's seeds", options.seeds as u64);
        let mut means = vec![Vec::with_capacity(options.seeds as usize); blocks.len()];
        let mut sum = Frame::new(w, h);
        for k in 0..options.seeds {
            let f = render_seed(scene, settings, options.first_seed + k as u64);
            let f = match encoding {
                Encoding::Linear => f,
                Encoding::Srgb8 => quantised(&f, exposure),
            };
            for (m, b) in means.iter_mut().zip(&blocks) {
                m.push(block_mean(&f, b));
            }
            for (s, p) in sum.pixels.iter_mut().zip(&f.pixels) {
                *s += *p / options.seeds as f32;
            }
            progress.advance(1);
        }
        progress.end();
        Reference {
            scene,
            settings,
            options,
            encoding,
            exposure,
            blocks,
            columns,
            rows,
            means,
            mean_frame: sum,
            seen: surfaces_seen(scene, w, h),
            mistakes: OnceLock::new(),
        }
    }

    /// Each applicable mistake's block means (rendered on first use).
    fn mistake_means(&self) -> &[(Mistake, Vec<f64>)] {
        self.mistakes.get_or_init(|| {
            Mistake::ALL
                .iter()
                .filter(|m| m.applies(self.scene, self.settings))
                .map(|&m| {
                    let (sc, st) = m.plant(self.scene, self.settings);
                    let mut acc = vec![0.0; self.blocks.len()];
                    for j in 0..MISTAKE_RENDERS {
                        let f = render_seed(&sc, &st, MISTAKE_SEED + j as u64);
                        let f = match self.encoding {
                            Encoding::Linear => f,
                            Encoding::Srgb8 => quantised(&f, self.exposure),
                        };
                        for (a, b) in acc.iter_mut().zip(&self.blocks) {
                            *a += block_mean(&f, b) / MISTAKE_RENDERS as f64;
                        }
                    }
                    (m, acc)
                })
                .collect()
        })
    }

    /// Checks `images` (named `names`) against this reference.
    pub fn check(&self, names: &[String], images: &[InputImage], flags: &str) -> CheckReport {
        analyse(self, names, images, flags)
    }
}

fn sign(z: f64) -> String {
    if z >= 0.0 { "too bright" } else { "too dark" }.to_string()
}

/// The name of object `o` ("sphere 3"; "light N" for a light's surface).
pub fn object_name(scene: &Scene, o: u32) -> String {
    match scene.light_of_object(o) {
        Some(l) => format!("light {l}"),
        None => format!(
            "{} {o}",
            scene.objects.get(o as usize).map_or("object", |i| i.kind)
        ),
    }
}

/// Each block: the images' block means x and the test against photonscope's.
fn block_tests(r: &Reference, images: &[InputImage]) -> Vec<(Vec<f64>, welch::Welch)> {
    r.blocks
        .iter()
        .zip(&r.means)
        .map(|(b, y)| {
            let x: Vec<f64> = images.iter().map(|i| block_mean(&i.frame, b)).collect();
            let t = welch::welch(&x, y, r.options.tolerance);
            (x, t)
        })
        .collect()
}

/// "object (material)" for a surface of the scene.
fn surface_label(scene: &Scene, o: u32, m: u32) -> String {
    format!(
        "{} ({})",
        object_name(scene, o),
        scene.material_names.get(m as usize).map_or("?", |s| s)
    )
}

/// Block `i`'s line in the report, with the adjusted p-value `p`.
fn block_result(
    r: &Reference,
    tests: &[(Vec<f64>, welch::Welch)],
    i: usize,
    p: f64,
) -> BlockResult {
    let b = &r.blocks[i];
    let (x, t) = &tests[i];
    let xm = x.iter().sum::<f64>() / x.len() as f64;
    let ym = r.means[i].iter().sum::<f64>() / r.means[i].len() as f64;
    BlockResult {
        index: i as u32,
        x: b.x,
        y: b.y,
        width: b.w,
        height: b.h,
        z: r6(t.z),
        sign: sign(t.z),
        ratio: r6(if ym > 0.0 { xm / ym } else { 0.0 }),
        image_mean: r6(xm),
        photonscope_mean: r6(ym),
        p: r6(p),
        surfaces: block_surfaces(&r.seen, r.settings.render.width, b)
            .iter()
            .take(4)
            .map(|&(o, m, _)| surface_label(r.scene, o, m))
            .collect(),
    }
}

/// The mean of the images.
fn mean_frame(images: &[InputImage], w: u32, h: u32) -> Frame {
    let mut xbar = Frame::new(w, h);
    for img in images {
        for (s, p) in xbar.pixels.iter_mut().zip(&img.frame.pixels) {
            *s += *p / images.len() as f32;
        }
    }
    xbar
}

/// The report's sentences on how to read it.
fn remarks(r: &Reference, images: usize) -> Vec<String> {
    let mut out = Vec::new();
    if images == 1 {
        out.push(format!(
            "one image: its variance is taken from photonscope's {} seeds (the same estimator at the same settings has the same variance); give {} or more images rendered with different seeds to measure theirs",
            r.options.seeds,
            welch::MIN_WELCH_IMAGES
        ));
    } else if images < welch::MIN_WELCH_IMAGES {
        out.push(format!(
            "{images} images: their variance is pooled with photonscope's {} seeds' (Welch's test with fewer than {} images rejects correct renderers too often); give {} or more to measure theirs alone",
            r.options.seeds,
            welch::MIN_WELCH_IMAGES,
            welch::MIN_WELCH_IMAGES
        ));
    }
    if r.encoding == Encoding::Srgb8 {
        out.push(format!(
            "8-bit sRGB images (exposure {}): photonscope's frames were rounded and clipped the same way before the test, so quantisation is on both sides; clipped (white) pixels carry no information",
            r.exposure
        ));
    }
    out
}

fn estimator_settings(s: &Settings, flags: &str) -> report::EstimatorSettings {
    let p = &s.photons;
    report::EstimatorSettings {
        method: s.render.method.name().to_string(),
        photons: p.global,
        caustic_photons: p.caustic,
        gather: p.gather as u64,
        radius: r6(p.max_radius as f64),
        final_gather: p.final_gather,
        estimator: p.estimator.name().to_string(),
        width: s.render.width,
        height: s.render.height,
        spp: s.render.spp,
        flags: flags.to_string(),
    }
}

fn analyse(r: &Reference, names: &[String], images: &[InputImage], flags: &str) -> CheckReport {
    let opts = r.options;
    let tests = block_tests(r, images);
    let p_margin: Vec<f64> = tests.iter().map(|t| t.1.p_margin).collect();
    let p_zero: Vec<f64> = tests.iter().map(|t| t.1.p_zero).collect();
    let (fail, adj) = welch::holm(&p_margin, opts.significance);
    let (diff, adj0) = welch::holm(&p_zero, opts.significance);
    let mut failing: Vec<BlockResult> = (0..fail.len())
        .filter(|&i| fail[i])
        .map(|i| block_result(r, &tests, i, adj[i]))
        .collect();
    let mut within: Vec<BlockResult> = (0..diff.len())
        .filter(|&i| diff[i] && !fail[i])
        .map(|i| block_result(r, &tests, i, adj0[i]))
        .collect();
    let by_z = |a: &BlockResult, b: &BlockResult| b.z.abs().total_cmp(&a.z.abs());
    failing.sort_by(by_z);
    within.sort_by(by_z);
    // The images' mean frame, for ratios per channel and per surface.
    let xbar = mean_frame(images, r.settings.render.width, r.settings.render.height);
    let total = |f: &Frame, c: usize| f.pixels.iter().map(|p| p[c] as f64).sum::<f64>();
    let mean_ratio = [0, 1, 2].map(|c| {
        let y = total(&r.mean_frame, c);
        r6(if y > 0.0 { total(&xbar, c) / y } else { 0.0 })
    });
    let surfaces = failing_surfaces(r, &fail, &xbar);
    let diagnosis = (opts.diagnose && !failing.is_empty()).then(|| diagnose(r, &tests, &fail));
    CheckReport {
        schema: report::SCHEMA.to_string(),
        scene: r.scene.path.display().to_string(),
        images: names.to_vec(),
        encoding: r.encoding,
        estimator: estimator_settings(r.settings, flags),
        test: report::TestSettings {
            seeds: opts.seeds,
            first_seed: opts.first_seed,
            block: opts.block,
            columns: r.columns,
            rows: r.rows,
            significance: opts.significance,
            tolerance: opts.tolerance,
            correction: "holm".to_string(),
            variance_from: match images.len() {
                n if n >= welch::MIN_WELCH_IMAGES => "images",
                1 => "photonscope",
                _ => "pooled",
            }
            .to_string(),
        },
        pass: failing.is_empty(),
        mean_ratio,
        failing,
        within_tolerance: within,
        surfaces,
        diagnosis,
        z: tests.iter().map(|t| r6(t.1.z)).collect(),
        remarks: remarks(r, images.len()),
    }
}

/// The surfaces the failing blocks see, with their ratio over all their pixels.
fn failing_surfaces(r: &Reference, fail: &[bool], xbar: &Frame) -> Vec<SurfaceResult> {
    let w = r.settings.render.width;
    let mut out: Vec<(u32, u32, u32)> = Vec::new();
    for (_, b) in r.blocks.iter().enumerate().filter(|(i, _)| fail[*i]) {
        for (o, m, _) in block_surfaces(&r.seen, w, b) {
            match out.iter_mut().find(|s| s.0 == o && s.1 == m) {
                Some(s) => s.2 += 1,
                None => out.push((o, m, 1)),
            }
        }
    }
    out.sort_by(|a, b| b.2.cmp(&a.2).then(a.0.cmp(&b.0)));
    out.iter()
        .map(|&(o, m, n)| {
            let (mut xs, mut ys) = (0.0f64, 0.0f64);
            for (i, s) in r.seen.iter().enumerate() {
                if *s == Some((o, m)) {
                    xs += xbar.pixels[i].element_sum() as f64;
                    ys += r.mean_frame.pixels[i].element_sum() as f64;
                }
            }
            let ratio = if ys > 0.0 { xs / ys } else { 0.0 };
            SurfaceResult {
                object: o,
                name: object_name(r.scene, o),
                material: r
                    .scene
                    .material_names
                    .get(m as usize)
                    .cloned()
                    .unwrap_or_default(),
                failing_blocks: n,
                ratio: r6(ratio),
                sign: sign(ratio - 1.0),
            }
        })
        .collect()
}

/// Tries each applicable mistake against the observed block ratios.
fn diagnose(r: &Reference, tests: &[(Vec<f64>, welch::Welch)], fail: &[bool]) -> Diagnosis {
    let y: Vec<f64> = r
        .means
        .iter()
        .map(|m| m.iter().sum::<f64>() / m.len() as f64)
        .collect();
    let observed: Vec<f64> = tests
        .iter()
        .zip(&y)
        .map(|((x, _), &ym)| {
            let xm = x.iter().sum::<f64>() / x.len() as f64;
            if ym > 0.0 {
                xm / ym
            } else {
                1.0
            }
        })
        .collect();
    let failing_mean = |v: &[f64]| {
        let (s, n) = v
            .iter()
            .zip(fail)
            .filter(|(_, &f)| f)
            .fold((0.0, 0), |(s, n), (v, _)| (s + v, n + 1));
        s / n.max(1) as f64
    };
    let estimator = r.settings.photons.estimator;
    let mut candidates = vec![Candidate {
        key: "none".into(),
        name: "no mistake (photonscope's own estimator)".into(),
        misfit: r6(misfit(&observed, &vec![1.0; y.len()], &y)),
        predicted_ratio: 1.0,
    }];
    for (m, means) in r.mistake_means() {
        let pred: Vec<f64> = means
            .iter()
            .zip(&y)
            .map(|(&c, &ym)| if ym > 0.0 { c / ym } else { 1.0 })
            .collect();
        candidates.push(Candidate {
            key: m.key().into(),
            name: m.name(estimator).into(),
            misfit: r6(misfit(&observed, &pred, &y)),
            predicted_ratio: r6(failing_mean(&pred)),
        });
    }
    let none = candidates[0].misfit;
    candidates.sort_by(|a, b| a.misfit.total_cmp(&b.misfit));
    let best = candidates
        .iter()
        .find(|c| c.key != "none")
        .filter(|c| c.misfit < MATCH_SHARE * none)
        .cloned();
    let sentence = match &best {
        Some(c) => format!(
            "the failing blocks look like {}: photonscope with that mistake planted predicts block ratios within {:.1}% (median) of the images', against {:.1}% for no mistake; observed ratio over the failing blocks {}, predicted {}",
            c.name,
            100.0 * (c.misfit.exp() - 1.0),
            100.0 * (none.exp() - 1.0),
            r6(failing_mean(&observed)),
            c.predicted_ratio
        ),
        None => format!(
            "no classic mistake explains the failing blocks better than half the misfit of no mistake ({:.1}%): look at the failing surfaces with `photonscope explain`",
            100.0 * (none.exp() - 1.0)
        ),
    };
    Diagnosis {
        mistake: best.as_ref().map(|c| c.name.clone()),
        key: best.map(|c| c.key),
        sentence,
        candidates,
    }
}

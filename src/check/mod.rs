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
pub mod cache;
pub mod encoding;
pub mod figure;
pub mod image;
pub mod labels;
pub mod mistakes;
pub mod noise;
pub mod photons;
pub mod reference;
pub mod report;
pub mod sanity;
pub mod welch;

pub use reference::{render_seed, Reference};

use photonscope_core::budget::Budget;
use photonscope_core::error::{Error, Result};
use photonscope_core::render::Frame;
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;

use blocks::{block_mean, block_surfaces, grid, Block};
use labels::{Correction, Sign, VarianceFrom};
use report::{r6, BlockResult, CheckReport, Detectable, SurfaceResult};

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
    /// The memory budget each of photonscope's renders (reference and diagnosis) must
    /// fit in: its photon maps stop at the budget's photon limit (exit code 2, as in
    /// `render`). Unlimited by default.
    pub budget: Budget,
    /// Bytes the caller keeps beside each render (the images' statistics, photonscope's
    /// sums: `memory`'s `held`), set aside from the budget before the photons' share.
    pub held: u64,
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
            budget: Budget::UNLIMITED,
            held: 0,
        }
    }
}

/// Bytes of one frame of `settings`' size (a radiance per pixel).
fn frame_of(settings: &Settings) -> u64 {
    pixels_of(settings) * std::mem::size_of::<photonscope_core::material::Rgb>() as u64
}

fn pixels_of(settings: &Settings) -> u64 {
    settings.render.width as u64 * settings.render.height as u64
}

/// Bytes of the report and the analysis per block besides the block means: the
/// block, its test, its p-values and Holm's orders, its z (and its line in the JSON),
/// and at most one [`BlockResult`] with its strings (failing or a note, each line of
/// the JSON about 600 bytes), the diagnosis's ratios.
const BLOCK_BYTES: u64 = (std::mem::size_of::<Block>()
    + std::mem::size_of::<welch::Welch>()
    + std::mem::size_of::<BlockResult>()
    + 2 * std::mem::size_of::<Vec<f64>>()) as u64
    + 1024;

/// Bytes decoded per pixel while one image is read, at most: the decoder's RGBA floats
/// (16, OpenEXR), their RGB copy (12) and the frame (12).
pub const DECODE_BYTES_PER_PIXEL: u64 = 40;

/// Bytes per pixel of the plot while the figures are drawn: the plot's canvas (4), its
/// scaled copy of the image (3), and for each of the two figures its framed canvas (4)
/// and its PNG (at most 4, uncompressed), with a share for the margins.
pub const FIGURE_BYTES_PER_PIXEL: u64 = 4 + 3 + 2 * (4 + 4) + 8;

/// What `photonscope check` holds, estimated before it reads or renders anything.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CheckMemory {
    /// Bytes kept from the first image read to the report: the images' mean frame and
    /// block means (and the first image, for the figures), photonscope's mean frame,
    /// what each pixel sees, K block means and the analysis per block. Each of
    /// photonscope's renders comes on top (`Budget::check_check`).
    pub held: u64,
    /// The most held at once besides that outside the renders: reading the largest
    /// image (its file and its decoded pixels), or drawing the figures.
    pub peak: u64,
    /// What `peak` is, for the message.
    pub peak_is: String,
}

/// The memory a check of `images` (their files' sizes in bytes, in order, with their
/// names) holds at `settings` and `options`, `figures` when it draws check.png and
/// zscore.png. Images are read one at a time, so the count of images adds only its
/// block means; photonscope's K frames are summed as they are rendered, so K adds
/// only its block means.
pub fn memory(
    settings: &Settings,
    options: &CheckOptions,
    images: &[(String, u64)],
    figures: bool,
) -> CheckMemory {
    let px = pixels_of(settings);
    let (columns, rows) =
        blocks::grid_size(settings.render.width, settings.render.height, options.block);
    let blocks = columns as u64 * rows as u64;
    let seen = px * std::mem::size_of::<Option<(u32, u32)>>() as u64;
    // The images' mean, photonscope's mean, the first image (the sanity checks and the
    // figures read it) and the sanity checks' frame of the first seed, which the
    // reference then takes as its first.
    let frames = 4 * frame_of(settings);
    let per_block = BLOCK_BYTES + 8 * (options.seeds as u64 + images.len() as u64);
    let held = frames
        .saturating_add(seen)
        .saturating_add(blocks.saturating_mul(per_block));
    let decoded = px.saturating_mul(DECODE_BYTES_PER_PIXEL);
    let (mut peak, mut peak_is) = (0, String::new());
    if let Some((name, bytes)) = images.iter().max_by_key(|i| i.1) {
        peak = bytes.saturating_add(decoded);
        peak_is = format!(
            "reading the largest image, {name} ({})",
            photonscope_core::budget::human(*bytes)
        );
    }
    if figures {
        let s = figure::scale_for(settings.render.width) as u64;
        // check.png draws the image and photonscope's mean side by side.
        let drawn = (2 * px * s * s).saturating_mul(FIGURE_BYTES_PER_PIXEL) + 6 * px;
        if drawn > peak {
            (peak, peak_is) = (drawn, "drawing the figures".to_string());
        }
    }
    CheckMemory {
        held,
        peak,
        peak_is,
    }
}

/// The other renderer's images as the test reads them, added one at a time so that
/// one image is held at once whatever their number: each block's mean in each image,
/// the images' mean frame and, when asked, the first image (for check.png).
pub struct Observed {
    /// The images' names, in the order added.
    pub names: Vec<String>,
    /// Each block's mean in each image: `means[block][image]`.
    pub means: Vec<Vec<f64>>,
    /// The mean of the images.
    pub mean_frame: Frame,
    /// The first image, when kept.
    pub first: Option<Frame>,
    /// Each block's roughness in the first image (src/check/noise.rs): a single
    /// image's own noise is measured from it.
    pub roughness: Vec<f64>,
    blocks: Vec<Block>,
    count: usize,
    keep_first: bool,
}

impl Observed {
    /// Ready for `count` images of `width` × `height` pixels, cut into blocks of `block`
    /// pixels; `keep_first` keeps the first image.
    pub fn new(width: u32, height: u32, block: u32, count: usize, keep_first: bool) -> Self {
        let blocks = grid(width, height, block);
        Observed {
            names: Vec::with_capacity(count),
            means: vec![Vec::with_capacity(count); blocks.len()],
            mean_frame: Frame::new(width, height),
            first: None,
            roughness: Vec::new(),
            blocks,
            count,
            keep_first,
        }
    }

    /// Adds one image (of the size given to [`Observed::new`]).
    pub fn add(&mut self, name: String, frame: &Frame) {
        for (m, b) in self.means.iter_mut().zip(&self.blocks) {
            m.push(block_mean(frame, b));
        }
        for (s, p) in self.mean_frame.pixels.iter_mut().zip(&frame.pixels) {
            *s += *p / self.count as f32;
        }
        if self.names.is_empty() {
            self.roughness = self
                .blocks
                .iter()
                .map(|b| noise::roughness(frame, b))
                .collect();
        }
        if self.keep_first && self.first.is_none() {
            self.first = Some(frame.clone());
        }
        self.names.push(name);
    }
}

fn sign(z: f64) -> Sign {
    Sign::of(z)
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

/// Each block's test of the images' block means against photonscope's, a single
/// image's variance `scales[i]` times photonscope's.
fn block_tests(r: &Reference, observed: &Observed, scales: &[f64]) -> Vec<welch::Welch> {
    observed
        .means
        .iter()
        .zip(&r.means)
        .zip(scales)
        .map(|((x, y), &c)| welch::welch_scaled(x, y, r.options.tolerance, c))
        .collect()
}

/// The blocks with light: photonscope's mean above 1% of the mean block's (the blocks
/// the diagnosis, the detectable difference and the noise ratio count).
fn lit_blocks(r: &Reference) -> Vec<bool> {
    let y: Vec<f64> = r.means.iter().map(|m| welch::mean_var(m).0).collect();
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    y.iter().map(|&v| v > 0.01 * mean).collect()
}

/// A single image's noise against photonscope's (src/check/noise.rs); `None` for
/// several images, which measure their own.
fn single_image_noise(r: &Reference, observed: &Observed) -> Option<noise::NoiseRatio> {
    if observed.names.len() != 1 || observed.roughness.len() != r.blocks.len() {
        return None;
    }
    let mean: Vec<f64> = r
        .blocks
        .iter()
        .map(|b| noise::roughness(&r.mean_frame, b))
        .collect();
    Some(noise::ratio(
        &observed.roughness,
        &r.roughness,
        &mean,
        r.options.seeds,
        &lit_blocks(r),
    ))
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
    observed: &Observed,
    tests: &[welch::Welch],
    i: usize,
    p: f64,
) -> BlockResult {
    let b = &r.blocks[i];
    let (x, t) = (&observed.means[i], &tests[i]);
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

/// The report's sentences on how to read it.
fn remarks(r: &Reference, images: usize, noise: Option<&noise::NoiseRatio>) -> Vec<String> {
    let mut out = Vec::new();
    if images == 1 {
        let measured = match noise.and_then(|n| n.median.map(|m| (m, n.measured))) {
            Some((m, b)) => format!(
                "its pixel-to-pixel noise is {}× photonscope's (median of {b} block{}, neighbouring pixels with the signal's gradient removed)",
                r6(m),
                if b == 1 { "" } else { "s" }
            ),
            None => "its pixel-to-pixel noise could not be measured (no block with light and noise)".to_string(),
        };
        let used = match noise {
            Some(n) if n.noisier() => format!(
                "so each block's variance is photonscope's times the image's noise ratio there (at least {}×)",
                r6(n.median.unwrap_or(1.0))
            ),
            _ => format!(
                "so its variance is taken from photonscope's {} seeds",
                r.options.seeds
            ),
        };
        out.push(format!(
            "one image: {measured}, {used}; give {} or more images rendered with different seeds to measure theirs",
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
    if r.encoding.is_8bit() {
        out.push(format!(
            "{} images (exposure {}): photonscope's frames were rounded and clipped the same way before the test, so quantisation is on both sides; clipped (white) pixels carry no information",
            r.encoding.describe(),
            r.exposure
        ));
    }
    out
}

/// The settings of the reference's estimator that its method reads (the settings
/// table's [`photonscope_core::settings_table::reads`]).
pub fn estimator_settings(scene: &Scene, s: &Settings, flags: &str) -> report::EstimatorSettings {
    use photonscope_core::settings_table::{reads, setting, SETTINGS};
    let method = photonscope_core::method::get(s.render.method);
    let read = |flag: &str| setting(flag).is_some_and(|spec| reads(spec, method, scene, s));
    let p = &s.photons;
    // Named in the header already, or not the estimate's: the check's own seeds replace
    // the seed.
    let shown = ["method", "width", "height", "spp", "seed", "exposure"];
    report::EstimatorSettings {
        method: s.render.method.name().to_string(),
        photons: read("photons").then_some(p.global),
        caustic_photons: read("caustic-photons").then_some(p.caustic),
        gather: read("gather").then_some(p.gather as u64),
        radius: read("radius").then_some(r6(p.max_radius as f64)),
        final_gather: read("final-gather").then_some(p.final_gather),
        estimator: read("estimator").then_some(p.estimator),
        width: s.render.width,
        height: s.render.height,
        spp: s.render.spp,
        reads: SETTINGS
            .iter()
            .filter(|spec| !shown.contains(&spec.flag) && reads(spec, method, scene, s))
            .filter_map(|spec| {
                Some(report::SettingRead {
                    flag: spec.flag.to_string(),
                    value: (spec.get)(s)?.to_string(),
                })
            })
            .collect(),
        flags: flags.to_string(),
    }
}

pub(crate) fn analyse(r: &Reference, observed: &Observed, flags: &str) -> Result<CheckReport> {
    let opts = r.options;
    let images = observed.names.len();
    let noise = single_image_noise(r, observed);
    if let Some(n) = noise
        .as_ref()
        .filter(|n| n.noisier() && n.measured < noise::MIN_NOISE_BLOCKS)
    {
        return Err(Error::input(format!(
            "the image is noisier than photonscope's at these settings ({}× its pixel-to-pixel noise) but that was measured in only {} block{}, too few to test one image by: give {} or more images rendered with different seeds",
            r6(n.median.unwrap_or(0.0)),
            n.measured,
            if n.measured == 1 { "" } else { "s" },
            welch::MIN_WELCH_IMAGES
        )));
    }
    let scales: Vec<f64> = (0..r.blocks.len())
        .map(|i| noise.as_ref().map_or(1.0, |n| n.scale(i)))
        .collect();
    let tests = block_tests(r, observed, &scales);
    let p_margin: Vec<f64> = tests.iter().map(|t| t.p_margin).collect();
    let p_zero: Vec<f64> = tests.iter().map(|t| t.p_zero).collect();
    let (fail, adj) = welch::holm(&p_margin, opts.significance);
    let (diff, adj0) = welch::holm(&p_zero, opts.significance);
    let mut failing: Vec<BlockResult> = (0..fail.len())
        .filter(|&i| fail[i])
        .map(|i| block_result(r, observed, &tests, i, adj[i]))
        .collect();
    let mut within: Vec<BlockResult> = (0..diff.len())
        .filter(|&i| diff[i] && !fail[i])
        .map(|i| block_result(r, observed, &tests, i, adj0[i]))
        .collect();
    let by_z = |a: &BlockResult, b: &BlockResult| b.z.abs().total_cmp(&a.z.abs());
    failing.sort_by(by_z);
    within.sort_by(by_z);
    // The images' mean frame, for ratios per channel and per surface.
    let xbar = &observed.mean_frame;
    let total = |f: &Frame, c: usize| f.pixels.iter().map(|p| p[c] as f64).sum::<f64>();
    let mean_ratio = [0, 1, 2].map(|c| {
        let y = total(&r.mean_frame, c);
        r6(if y > 0.0 { total(xbar, c) / y } else { 0.0 })
    });
    let surfaces = failing_surfaces(r, &fail, xbar);
    let diagnosis = match opts.diagnose && !failing.is_empty() {
        true => Some(mistakes::diagnose(r, observed, &fail)?),
        false => None,
    };
    let detectable = detectable(r, observed, &scales);
    Ok(CheckReport {
        schema: report::SCHEMA.to_string(),
        scene: r.scene.path.display().to_string(),
        images: observed.names.clone(),
        encoding: r.encoding,
        estimator: estimator_settings(r.scene, r.settings, flags),
        test: report::TestSettings {
            seeds: opts.seeds,
            first_seed: opts.first_seed,
            block: opts.block,
            columns: r.columns,
            rows: r.rows,
            significance: opts.significance,
            tolerance: opts.tolerance,
            correction: Correction::Holm,
            variance_from: match images {
                n if n >= welch::MIN_WELCH_IMAGES => VarianceFrom::Images,
                1 if noise.as_ref().is_some_and(|n| n.noisier()) => VarianceFrom::ImageNoise,
                1 => VarianceFrom::Photonscope,
                _ => VarianceFrom::Pooled,
            },
        },
        pass: failing.is_empty(),
        detectable,
        mean_ratio,
        failing,
        within_tolerance: within,
        surfaces,
        diagnosis,
        z: tests.iter().map(|t| r6(t.z)).collect(),
        noise: noise.as_ref().map(|n| report::NoiseReport {
            ratio: n.median.map(r6),
            blocks: n.measured,
            noisier_above: noise::NOISIER,
            used: n.noisier(),
        }),
        remarks: remarks(r, images, noise.as_ref()),
    })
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

/// The smallest relative difference the test detects with [`welch::DETECTION_POWER`]:
/// in each block with light (photonscope's mean above 1% of the mean block's, as the
/// diagnosis counts them), [`welch::detectable`] at the level of Holm's first step,
/// α / 2B for each side of B blocks (the level a block that alone differs must reach);
/// the median block's and the most sensitive block's. The shift λ is computed once per
/// class of degrees of freedom, rounded down ([`df_class`]: fewer degrees, a larger λ).
fn detectable(r: &Reference, observed: &Observed, scales: &[f64]) -> Detectable {
    let opts = r.options;
    let level = opts.significance / (2.0 * r.blocks.len().max(1) as f64);
    let lit = lit_blocks(r);
    let mut shifts: Vec<(f64, f64)> = Vec::new();
    let mut shift = |df: f64| {
        let df = df_class(df);
        match shifts.iter().find(|s| s.0 == df) {
            Some(s) => s.1,
            None => {
                let l = welch::power_shift(df, level, welch::DETECTION_POWER);
                shifts.push((df, l));
                l
            }
        }
    };
    let mut d: Vec<f64> = observed
        .means
        .iter()
        .zip(&r.means)
        .zip(&lit)
        .zip(scales)
        .filter(|((_, &l), _)| l)
        .filter_map(|(((x, ys), _), &c)| {
            welch::detectable_scaled(x, ys, opts.tolerance, c, &mut shift)
        })
        .collect();
    d.sort_by(f64::total_cmp);
    let median = match d.len() {
        0 => None,
        k if k % 2 == 1 => Some(d[k / 2]),
        k => Some(0.5 * (d[k / 2 - 1] + d[k / 2])),
    };
    Detectable {
        power: welch::DETECTION_POWER,
        difference: median.map(r6),
        smallest: d.first().copied().map(r6),
        blocks: d.len() as u32,
    }
}

/// Rounds degrees of freedom down to two significant digits (whole numbers below 100),
/// so that the blocks of a Welch test share a few computations of λ.
fn df_class(df: f64) -> f64 {
    if df < 100.0 {
        return df.floor().max(1.0);
    }
    let unit = 10f64.powi(df.log10().floor() as i32 - 1);
    (df / unit).floor() * unit
}

/// The most seeds `--seeds` takes.
pub const MAX_SEEDS: u32 = 4096;

/// A test with fewer degrees of freedom than makes λ this many times its value with
/// unlimited seeds is refused ([`too_few_seeds`]).
pub const MAX_SEED_COST: f64 = 2.0;

/// The degrees of freedom of a block's test of `images` against `seeds` seeds when both
/// renderers are equally noisy (what the same estimator gives): K − 1 for one image,
/// M + K − 2 pooled below [`welch::MIN_WELCH_IMAGES`] images, Welch–Satterthwaite's
/// for the contrast x̄ − (1 + T) ȳ above.
pub fn expected_df(images: usize, seeds: u32, tolerance: f64) -> f64 {
    let (m, k) = (images as f64, seeds as f64);
    if images >= welch::MIN_WELCH_IMAGES {
        let c = 1.0 + tolerance;
        let (a, b) = (1.0 / m, c * c / k);
        (a + b) * (a + b) / (a * a / (m - 1.0) + b * b / (k - 1.0))
    } else {
        m + k - 2.0
    }
}

/// The shift λ at which a block fails 80% of the time at the level of Holm's first
/// step, with the degrees of freedom `images` against `seeds` give, and with unlimited
/// seeds.
fn seed_cost(images: usize, seeds: u32, blocks: usize, options: &CheckOptions) -> (f64, f64, f64) {
    let level = options.significance / (2.0 * blocks.max(1) as f64);
    let df = expected_df(images, seeds, options.tolerance);
    let at = welch::power_shift(df, level, welch::DETECTION_POWER);
    let unlimited = welch::power_shift(f64::INFINITY, level, welch::DETECTION_POWER);
    (df, at, unlimited)
}

/// Refuses (exit code 2, before anything is rendered) a `--seeds` so small for
/// `images` images that the test could not fail much: where its few degrees of freedom
/// ask a block to differ by more than [`MAX_SEED_COST`] times the standard errors that
/// unlimited seeds would (Student's t's tails at the level of Holm's first step over
/// the `blocks`). `check --seeds 2` with one image has 1 degree of freedom, and a block
/// must then differ by hundreds of standard errors: an image at half the brightness
/// passed. The message names the fewest seeds that make the test worth running.
pub fn too_few_seeds(images: usize, blocks: usize, options: &CheckOptions) -> Result<()> {
    let (df, at, unlimited) = seed_cost(images, options.seeds, blocks, options);
    if at <= MAX_SEED_COST * unlimited {
        return Ok(());
    }
    // The cost falls as the seeds grow: the fewest that do, by bisection.
    let enough = |k: u32| seed_cost(images, k, blocks, options).1 <= MAX_SEED_COST * unlimited;
    let (mut lo, mut hi) = (options.seeds, MAX_SEEDS);
    let advice = if enough(hi) {
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if enough(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        format!("give --seeds {hi} or more")
    } else {
        format!("even --seeds {MAX_SEEDS} would not do: raise --block or --significance")
    };
    Err(Error::input(format!(
        "--seeds {} is too few for {images} image{} over {blocks} blocks at significance {}: the test would have {} degree{} of freedom, and a block would have to differ by {} standard errors beyond the tolerance to fail 80% of the time ({} with many seeds), so a pass would say little; {advice}{}",
        options.seeds,
        if images == 1 { "" } else { "s" },
        options.significance,
        r6(df),
        if df == 1.0 { "" } else { "s" },
        sig3(at),
        sig3(unlimited),
        if images < welch::MIN_WELCH_IMAGES {
            ", or give more images"
        } else {
            ""
        }
    )))
}

/// Three significant digits, for a message.
fn sig3(x: f64) -> String {
    let e = if x > 0.0 { x.log10().floor() as i32 } else { 0 };
    format!("{:.*}", (2 - e).max(0) as usize, x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(w: u32, h: u32) -> Settings {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/seed.json");
        let (_, mut s) = photonscope_core::load::load_scene(&path).unwrap();
        s.render.width = w;
        s.render.height = h;
        s
    }

    /// Images are read one at a time: each more image adds only its block means.
    #[test]
    fn memory_grows_with_the_images_only_by_their_block_means() {
        let s = settings(256, 192);
        let o = CheckOptions::default();
        let one = memory(&s, &o, &[("a".into(), 1000)], false);
        let many: Vec<(String, u64)> = (0..100).map(|i| (format!("{i}"), 1000)).collect();
        let hundred = memory(&s, &o, &many, false);
        let blocks = 16 * 12;
        assert_eq!(hundred.held - one.held, blocks * 8 * 99);
        assert_eq!(hundred.peak, one.peak);
        // The largest file is the peak, by name.
        let big = memory(&s, &o, &[("a".into(), 10), ("b".into(), 1 << 30)], false);
        assert!(
            big.peak > 1 << 30 && big.peak_is.contains("b (1.0 GiB)"),
            "{big:?}"
        );
        // Photonscope's seeds add their block means too, never a frame each.
        let k = CheckOptions { seeds: 1016, ..o };
        assert_eq!(
            memory(&s, &k, &[("a".into(), 1000)], false).held - one.held,
            blocks * 8 * 1000
        );
    }

    /// Equal variances: K − 1 for one image, M + K − 2 pooled, and Welch–Satterthwaite's
    /// between min(M, K) − 1 and M + K − 2 from 8 images.
    #[test]
    fn expected_degrees_of_freedom() {
        assert_eq!(expected_df(1, 16, 0.05), 15.0);
        assert_eq!(expected_df(3, 16, 0.05), 17.0);
        let w = expected_df(8, 16, 0.0);
        assert!(w > 7.0 && w < 22.0, "{w}");
    }

    /// --seeds 2 with one image is refused with the fewest seeds that do; the default
    /// 16 is not, nor 2 seeds against enough images to carry the test.
    #[test]
    fn too_few_seeds_are_refused_with_the_number_that_would_do() {
        let o = |seeds| CheckOptions {
            seeds,
            ..CheckOptions::default()
        };
        let e = too_few_seeds(1, 12, &o(2)).unwrap_err().to_string();
        assert!(
            e.starts_with("--seeds 2 is too few for 1 image over 12 blocks"),
            "{e}"
        );
        assert!(
            e.contains("1 degree of freedom") && e.contains("give --seeds 7 or more"),
            "{e}"
        );
        assert!(too_few_seeds(1, 12, &o(7)).is_ok());
        assert!(too_few_seeds(1, 12, &o(6)).is_err());
        assert!(too_few_seeds(1, 192, &o(16)).is_ok());
        assert!(too_few_seeds(7, 12, &o(2)).is_ok());
    }

    #[test]
    fn degrees_of_freedom_are_classed_downwards() {
        assert_eq!(df_class(0.4), 1.0);
        assert_eq!(df_class(15.9), 15.0);
        assert_eq!(df_class(1234.5), 1200.0);
        assert_eq!(sig3(979.039), "979");
        assert_eq!(sig3(4.1831), "4.18");
    }
}

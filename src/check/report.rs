//! The report of `photonscope check`: one serde value that the text, the JSON (schema in
//! docs/schema/check.schema.json, generated from these types) and the figures render.

use super::image::Encoding;
use super::labels::{Correction, SanityCheck, Sign, VarianceFrom};
use photonscope_core::settings::Estimator;
use schemars::JsonSchema;
use serde::Serialize;
use std::fmt::Write;

/// The version tag of the report's JSON.
pub const SCHEMA: &str = "photonscope-check/1";

/// Everything `photonscope check` found.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct CheckReport {
    /// Always "photonscope-check/1".
    pub schema: String,
    /// The scene file.
    pub scene: String,
    /// The images checked.
    pub images: Vec<String>,
    /// How the images store radiance.
    pub encoding: Encoding,
    /// photonscope's estimator the images are compared with.
    pub estimator: EstimatorSettings,
    /// How the test was run.
    pub test: TestSettings,
    /// Whether no block is significantly further from photonscope than the tolerance.
    pub pass: bool,
    /// The smallest difference the test detects, at its settings and the images' and
    /// photonscope's noise.
    pub detectable: Detectable,
    /// The images' mean over photonscope's mean, per channel (R, G, B).
    pub mean_ratio: [f64; 3],
    /// The blocks that fail, most significant first.
    pub failing: Vec<BlockResult>,
    /// Blocks significantly different from photonscope but within the tolerance.
    pub within_tolerance: Vec<BlockResult>,
    /// The surfaces the failing blocks cover, most failing blocks first.
    pub surfaces: Vec<SurfaceResult>,
    /// Which classic mistake, if any, explains the failing blocks.
    pub diagnosis: Option<Diagnosis>,
    /// Every block's z-score (x̄ − ȳ)/se, row by row from the top left.
    pub z: Vec<f64>,
    /// A single image's own noise against photonscope's (null for several images,
    /// which measure their variance): src/check/noise.rs.
    pub noise: Option<NoiseReport>,
    /// Sentences about how to read the result (variance source, quantisation, the
    /// sanity checks' remarks).
    pub remarks: Vec<String>,
}

/// The version tag of a check that its sanity checks ended before any test.
pub const SANITY_SCHEMA: &str = "photonscope-check-sanity/1";

/// A check ended by a sanity check (docs/check.md, "Sanity first"): one sentence with
/// the fix, before (or instead of) photonscope's reference renders. Exit code 3.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct SanityReport {
    /// Always "photonscope-check-sanity/1".
    pub schema: String,
    /// The scene file.
    pub scene: String,
    /// The images checked.
    pub images: Vec<String>,
    /// How the images store radiance.
    pub encoding: Encoding,
    /// photonscope's estimator the images were to be compared with.
    pub estimator: EstimatorSettings,
    /// Always false.
    pub pass: bool,
    /// Which check ended it: "black", "light", "encoding", "mirror" or "scale".
    pub check: SanityCheck,
    /// What it found and the fix, in one sentence.
    pub sentence: String,
    /// The reference renders made before it ended: 0 (the light's pixels need none) or
    /// 1 (the reference's first seed, for mirror, scale and encoding).
    pub renders: u32,
}

/// A sanity report as text: the header and the sentence.
pub fn sanity_text(r: &SanityReport) -> String {
    format!(
        "{}\nFAIL before the test: {}\n",
        header(&r.images, &r.estimator),
        r.sentence
    )
}

/// A single image's pixel-to-pixel noise against photonscope's in the same blocks
/// (docs/check.md, "One image").
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct NoiseReport {
    /// The median over the blocks measured of the image's noise over photonscope's
    /// (neighbouring pixels' squared differences, the signal's gradient removed); null
    /// when no block could be measured.
    pub ratio: Option<f64>,
    /// The blocks measured (with light, and noise on photonscope's side).
    pub blocks: u32,
    /// The image counts as noisier above this ratio.
    pub noisier_above: f64,
    /// Whether the test used the image's noise: each block's variance photonscope's
    /// times max(the block's ratio, the median).
    pub used: bool,
}

/// The render settings photonscope's reference used (every render flag applies): the
/// ones the method reads, as the settings table and the method registry say
/// (`photonscope_core::settings_table::reads`); a setting the method does not read is
/// null.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct EstimatorSettings {
    /// Render method.
    pub method: String,
    /// Global-map photons (null: the method reads no global map).
    pub photons: Option<u64>,
    /// Caustic-map photons (null: the method reads no caustic map).
    pub caustic_photons: Option<u64>,
    /// n of the global estimate.
    pub gather: Option<u64>,
    /// Maximum global gather radius.
    pub radius: Option<f64>,
    /// Final-gather rays (0 = off; null: the method never final-gathers).
    pub final_gather: Option<u32>,
    /// Density estimator ("jensen" or "unbiased").
    pub estimator: Option<Estimator>,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Every other setting the method reads, as its flag and value, in the settings
    /// table's order (the header prints them).
    pub reads: Vec<SettingRead>,
    /// The flags given, as typed.
    pub flags: String,
}

/// One setting the method reads.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct SettingRead {
    /// Its flag, without `--`.
    pub flag: String,
    /// Its value as the flag takes it.
    pub value: String,
}

/// How the test was run.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct TestSettings {
    /// K, photonscope's independent seeds.
    pub seeds: u32,
    /// The first of photonscope's seeds (they are consecutive).
    pub first_seed: u64,
    /// Block side in pixels.
    pub block: u32,
    /// Columns of blocks.
    pub columns: u32,
    /// Rows of blocks.
    pub rows: u32,
    /// Family-wise significance α.
    pub significance: f64,
    /// Relative tolerance T: a block fails only where |x̄ − ȳ| > T ȳ significantly.
    pub tolerance: f64,
    /// The multiple-test correction ("holm").
    pub correction: Correction,
    /// Where the images' variance comes from: "images" (8 or more: Welch's test),
    /// "pooled" (2 to 7, pooled with photonscope's), "photonscope" (one image, as noisy
    /// as photonscope's) or "image-noise" (one image clearly noisier: photonscope's
    /// variance scaled by the image's measured noise, `noise`).
    pub variance_from: VarianceFrom,
}

/// The smallest relative difference between the images and photonscope that the test
/// detects (docs/check.md, "What it can detect").
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Detectable {
    /// The chance that a block that far off fails (0.8).
    pub power: f64,
    /// The relative difference |x̄/ȳ − 1| at which the median block fails with that
    /// power: its own standard error and degrees of freedom, at the level of Holm's
    /// first step (α over twice the blocks: what a block that alone differs must reach).
    /// A difference spread over many blocks is caught sooner (Holm's later steps are
    /// milder, and any block failing fails the image). Null when no block has light.
    pub difference: Option<f64>,
    /// The same for the most sensitive block: an image off by this much everywhere
    /// fails at least that often (that block alone fails it).
    pub smallest: Option<f64>,
    /// The blocks measured: those whose photonscope mean is above 1% of the mean block's.
    pub blocks: u32,
}

/// One block's result.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct BlockResult {
    /// Block index, row by row.
    pub index: u32,
    /// Left pixel.
    pub x: u32,
    /// Top pixel.
    pub y: u32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// (x̄ − ȳ)/se.
    pub z: f64,
    /// "too bright" or "too dark".
    pub sign: Sign,
    /// x̄ / ȳ.
    pub ratio: f64,
    /// The images' block mean x̄ (mean of the channels).
    pub image_mean: f64,
    /// photonscope's block mean ȳ.
    pub photonscope_mean: f64,
    /// Holm-adjusted p-value of the test against the tolerance.
    pub p: f64,
    /// The surfaces the block sees, "object (material)", most pixels first.
    pub surfaces: Vec<String>,
}

/// A surface that failing blocks cover.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct SurfaceResult {
    /// Object index in the scene file (lights' surfaces follow the file's objects).
    pub object: u32,
    /// "sphere 3", "plane 0", ...
    pub name: String,
    /// Its material's name.
    pub material: String,
    /// Failing blocks in which it has pixels.
    pub failing_blocks: u32,
    /// The images' mean over photonscope's mean on its pixels.
    pub ratio: f64,
    /// "too bright" or "too dark".
    pub sign: Sign,
}

/// The classic mistakes tried against the failing blocks.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Diagnosis {
    /// The best-matching mistake's name, when one matches.
    pub mistake: Option<String>,
    /// Its key ("two-pi-r2", "kd-cos", ...).
    pub key: Option<String>,
    /// One sentence for the reader.
    pub sentence: String,
    /// Every mistake tried, best fit first.
    pub candidates: Vec<Candidate>,
    /// The classic mistakes not tried with this method and scene, each with the reason.
    pub not_offered: Vec<NotOffered>,
}

/// A classic mistake check does not try, and why.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct NotOffered {
    /// Key.
    pub key: String,
    /// Name.
    pub name: String,
    /// Why it is not tried ("not offered for sppm: ...").
    pub reason: String,
}

/// One mistake tried: photonscope rendered it and compared its block ratios with the
/// images'.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Candidate {
    /// Key ("none" for no mistake at all).
    pub key: String,
    /// Name.
    pub name: String,
    /// Median over the blocks of |ln(observed ratio) − ln(the mistake's ratio)|.
    pub misfit: f64,
    /// The mistake's mean ratio over the failing blocks.
    pub predicted_ratio: f64,
    /// The fitted scale of a mistake whose size depends on the student's choices (the
    /// survival division: the survival probability q per bounce that fits best);
    /// absent for a mistake of a fixed size.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
}

/// Rounds to 6 significant digits (every float of the report); NaN reads as 0 and an
/// infinite z (a difference where neither side has noise) as ±10⁹.
pub fn r6(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return if x.is_infinite() {
            x.signum() * 1e9
        } else {
            0.0
        };
    }
    let e = x.abs().log10().floor() as i32;
    let f = 10f64.powi(5 - e);
    (x * f).round() / f
}

/// "1 block", "2 blocks".
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The report's first line: the images, the method and the settings it reads.
pub fn header(images: &[String], e: &EstimatorSettings) -> String {
    let reads: Vec<String> = e
        .reads
        .iter()
        .map(|r| format!("--{} {}", r.flag, r.value))
        .collect();
    format!(
        "check {} against photonscope's {} at {}x{}, {} spp{}{}",
        images.join(", "),
        e.method,
        e.width,
        e.height,
        e.spp,
        if reads.is_empty() {
            String::new()
        } else {
            format!(" ({})", reads.join(" "))
        },
        if e.flags.is_empty() {
            String::new()
        } else {
            format!("; given: {}", e.flags)
        }
    )
}

/// The misfit of a mistake's prediction as the diagnosis states it: the median block
/// ratio's distance e^m − 1, in percent. The sentence and the table both print this.
pub fn misfit_percent(misfit: f64) -> f64 {
    100.0 * (misfit.exp() - 1.0)
}

/// The report as text.
pub fn to_text(r: &CheckReport) -> String {
    let mut s = String::new();
    let t = &r.test;
    let e = &r.estimator;
    let _ = writeln!(s, "{}", header(&r.images, e));
    let _ = writeln!(
        s,
        "test: Welch's t-test in each of {} blocks of {} px ({}x{}) against {} photonscope seeds from {}, tolerance T = {}%, significance {} after Holm's correction",
        t.columns * t.rows,
        t.block,
        t.columns,
        t.rows,
        t.seeds,
        t.first_seed,
        r6(100.0 * t.tolerance),
        t.significance
    );
    if let Some(d) = r.detectable.difference {
        let _ = writeln!(
            s,
            "detects: a block {}% brighter or darker than photonscope fails {}% of the time (the median of {} blocks with light; the most sensitive block: {}%); the tolerance is {}%",
            r6(100.0 * d),
            r6(100.0 * r.detectable.power),
            r.detectable.blocks,
            r6(100.0 * r.detectable.smallest.unwrap_or(d)),
            r6(100.0 * t.tolerance)
        );
    }
    for m in &r.remarks {
        let _ = writeln!(s, "note: {m}");
    }
    let _ = writeln!(
        s,
        "mean ratio image / photonscope: R {}, G {}, B {}",
        r.mean_ratio[0], r.mean_ratio[1], r.mean_ratio[2]
    );
    let _ = writeln!(
        s,
        "{}: {} of {} {}; {} more {} significantly, but not significantly beyond the tolerance",
        if r.pass { "PASS" } else { "FAIL" },
        r.failing.len(),
        count((t.columns * t.rows) as usize, "block", "blocks"),
        if r.failing.len() == 1 {
            "fails"
        } else {
            "fail"
        },
        r.within_tolerance.len(),
        if r.within_tolerance.len() == 1 {
            "differs"
        } else {
            "differ"
        }
    );
    write_blocks(&mut s, r);
    if !r.surfaces.is_empty() {
        let _ = writeln!(s, "surfaces of the failing blocks:");
        for f in &r.surfaces {
            let _ = writeln!(
                s,
                "  {} ({}): {}, {} (ratio {})",
                f.name,
                f.material,
                count(f.failing_blocks as usize, "failing block", "failing blocks"),
                f.sign,
                f.ratio
            );
        }
    }
    if let Some(d) = &r.diagnosis {
        let _ = writeln!(s, "diagnosis: {}", d.sentence);
        for c in &d.candidates {
            let _ = writeln!(
                s,
                "  {:<58} within {:>5.1}% (median), ratio {}{}",
                c.name,
                misfit_percent(c.misfit),
                c.predicted_ratio,
                c.scale
                    .map_or(String::new(), |q| format!(", fitted q = {q}"))
            );
        }
        for n in &d.not_offered {
            let _ = writeln!(s, "  {}: {}", n.name, n.reason);
        }
    }
    s
}

/// The failing blocks and the notes, at most 20 of each.
fn write_blocks(s: &mut String, r: &CheckReport) {
    for (title, list) in [
        ("failing blocks", &r.failing),
        (
            "significantly different, but not significantly beyond the tolerance (notes)",
            &r.within_tolerance,
        ),
    ] {
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(s, "{title}:");
        for b in list.iter().take(20) {
            let _ = writeln!(
                s,
                "  block {:>3} at x {}..{}, y {}..{}: z {:+.2}, {} (ratio {}), p {:.2e}; {}",
                b.index,
                b.x,
                b.x + b.width,
                b.y,
                b.y + b.height,
                b.z,
                b.sign,
                b.ratio,
                b.p,
                b.surfaces.join(", ")
            );
        }
        if list.len() > 20 {
            let _ = writeln!(s, "  ... and {} more (--json lists all)", list.len() - 20);
        }
    }
}

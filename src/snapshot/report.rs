//! The report of `photonscope snapshot --check`: its model (every number the text, the
//! JSON and report.txt show) and its text.

use schemars::JsonSchema;
use serde::Serialize;
use serde_json::Value;

/// How a field or picture compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// It differs, within its tolerance.
    Within,
    /// It differs beyond its tolerance: the check fails.
    Beyond,
    /// It differs and is not judged (the reason is in `rule`).
    Unjudged,
}

impl Verdict {
    /// Its word in the text report.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Within => "within",
            Verdict::Beyond => "BEYOND",
            Verdict::Unjudged => "not judged",
        }
    }
}

/// One field (or column of fields) that differs.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FieldReport {
    /// The file (photons.json, gather.json, ..., or manifest.json for the settings).
    pub file: String,
    /// The field's path in the file; for a column, its element furthest beyond its
    /// tolerance (or the first that differs).
    pub path: String,
    /// For a column, its path with `[i]` for the indices (`global.estimate[i][i]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    /// The recorded value.
    pub recorded: Value,
    /// The new run's value.
    pub new: Value,
    /// The tolerance on |recorded − new|, for a field judged by the noise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub tolerance: Option<f64>,
    /// The rule: how the tolerance follows from the estimator, or why it is exact or not judged.
    pub rule: String,
    /// Values compared in the column (1 for a single field).
    pub compared: usize,
    /// Of those, how many differ.
    pub differing: usize,
    /// Of those, how many lie beyond their tolerance.
    pub beyond: usize,
    /// The column's verdict: beyond if any element is.
    pub verdict: Verdict,
}

/// One picture that changed.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PictureReport {
    /// The picture's file name.
    pub file: String,
    /// Its size in the recording and in the new run, `W×H`.
    pub recorded_size: String,
    /// The new run's size.
    pub new_size: String,
    /// Pixels compared (those of the smaller picture).
    pub pixels: usize,
    /// Pixels whose colour differs.
    pub changed: usize,
    /// The largest difference of a channel, in 8-bit levels (0–255).
    pub largest_levels: u32,
    /// For render.png, pixels whose radiance differs beyond the tolerance (the others
    /// are drawn from the stage files, which are judged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beyond: Option<usize>,
    /// How the picture is judged.
    pub rule: String,
    /// Its verdict.
    pub verdict: Verdict,
    /// The diff picture written, relative to the report's folder.
    pub diff: String,
}

/// The report of one `--check`.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SnapshotReport {
    /// photonscope's JSON schema version.
    pub schema_version: u32,
    /// The snapshot folder.
    pub snapshot: String,
    /// The photonscope that recorded it.
    pub recorded_by: String,
    /// The scene file as recorded and as read now.
    pub scene: SceneCheck,
    /// Bonferroni's k: every noise tolerance is k σ.
    pub k: f64,
    /// Numbers compared (M in k = Φ⁻¹(1 − α/2M)).
    pub numbers: usize,
    /// The family-wise false-alarm rate α.
    pub alpha: f64,
    /// Every field or column that differs, settings first, then by file.
    pub fields: Vec<FieldReport>,
    /// Values compared that are identical.
    pub identical: usize,
    /// Every picture that changed.
    pub pictures: Vec<PictureReport>,
    /// Pictures compared that are identical.
    pub pictures_identical: usize,
    /// Pass when nothing is beyond its tolerance; the exit code is 0 then, 3 otherwise.
    pub verdict: Outcome,
}

/// The scene file, recorded and now.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneCheck {
    /// Its file name when recorded.
    pub recorded_file: String,
    /// Its file name now.
    pub file: String,
    /// FNV-1a of its bytes when recorded.
    pub recorded_fnv1a64: String,
    /// FNV-1a of its bytes now.
    pub fnv1a64: String,
    /// Whether its bytes changed: a changed scene fails the check (record it again to
    /// accept the change).
    pub changed: bool,
}

/// A check's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// Everything within tolerance.
    Pass,
    /// Something beyond it (or the scene file changed).
    Fail,
}

fn value(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A tolerance as the text shows it: 4 significant digits.
fn tol(t: f64) -> String {
    if !(t > 0.0) || !t.is_finite() {
        return format!("{t}");
    }
    let p = 10f64.powi(3 - t.log10().floor() as i32);
    format!("{}", (t * p).round() / p)
}

/// One field's line of the text report.
fn field_line(f: &FieldReport) -> String {
    let what = match &f.column {
        Some(c) => format!(
            "{} {}: {} of {} differ, {} beyond; the furthest, {}:",
            f.file, c, f.differing, f.compared, f.beyond, f.path
        ),
        None => format!("{} {}:", f.file, f.path),
    };
    let t = f
        .tolerance
        .map_or(String::new(), |t| format!(", tolerance ±{}", tol(t)));
    format!(
        "{:<11} {what} recorded {}, new {}{t} ({})\n",
        f.verdict.word(),
        value(&f.recorded),
        value(&f.new),
        f.rule
    )
}

impl SnapshotReport {
    /// Fields and pictures beyond their tolerance.
    pub fn failures(&self) -> usize {
        self.fields
            .iter()
            .filter(|f| f.verdict == Verdict::Beyond)
            .count()
            + self
                .pictures
                .iter()
                .filter(|p| p.verdict == Verdict::Beyond)
                .count()
            + self.scene.changed as usize
    }

    /// The report as text, one line per field or picture that differs.
    pub fn text(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!(
            "snapshot {} (recorded by photonscope {})\n",
            self.snapshot, self.recorded_by
        ));
        let sc = &self.scene;
        if sc.changed {
            s.push_str(&format!(
                "BEYOND      scene {}: its bytes changed (fnv1a64 {} → {}); record the snapshot again to accept the change\n",
                sc.file, sc.recorded_fnv1a64, sc.fnv1a64
            ));
        } else {
            s.push_str(&format!(
                "same        scene {} (fnv1a64 {})\n",
                sc.file, sc.fnv1a64
            ));
        }
        s.push_str(&format!(
            "tolerances: k σ with k = {:.2} (Bonferroni over {} numbers, α = {}), plus one unit of the 6th digit\n",
            self.k, self.numbers, self.alpha
        ));
        let mut i = 0;
        while i < self.fields.len() {
            let f = &self.fields[i];
            // The fields of one file not judged for one reason share a line.
            let run = self.fields[i..]
                .iter()
                .take_while(|g| {
                    g.verdict == Verdict::Unjudged
                        && f.verdict == Verdict::Unjudged
                        && g.file == f.file
                        && g.rule == f.rule
                })
                .count();
            if run > 2 {
                let names: Vec<&str> = self.fields[i..i + run]
                    .iter()
                    .map(|g| g.column.as_deref().unwrap_or(&g.path))
                    .collect();
                s.push_str(&format!(
                    "{:<11} {}: {run} fields differ ({}) ({})\n",
                    f.verdict.word(),
                    f.file,
                    names.join(", "),
                    f.rule
                ));
                i += run;
                continue;
            }
            s.push_str(&field_line(f));
            i += 1;
        }
        for p in &self.pictures {
            let size = if p.recorded_size == p.new_size {
                String::new()
            } else {
                format!(" (size {} → {})", p.recorded_size, p.new_size)
            };
            let beyond = p
                .beyond
                .map_or(String::new(), |b| format!(", {b} beyond the tolerance"));
            s.push_str(&format!(
                "{:<11} picture {}{size}: {} of {} pixels changed, by up to {} levels{beyond} ({}); diff: {}\n",
                p.verdict.word(),
                p.file,
                p.changed,
                p.pixels,
                p.largest_levels,
                p.rule,
                p.diff
            ));
        }
        s.push_str(&format!(
            "{} values and {} pictures identical; {} fields or pictures differ, {} beyond their tolerance: {}\n",
            self.identical,
            self.pictures_identical,
            self.fields.len() + self.pictures.len(),
            self.failures(),
            match self.verdict {
                Outcome::Pass => "PASS",
                Outcome::Fail => "FAIL",
            }
        ));
        s
    }
}

//! Snapshots of a user's own scene (`photonscope snapshot SCENE --dir DIR [--check]`):
//! a recording keeps a run's stage files (the dump's JSON and pictures) with a manifest
//! of how they were made; a check runs again and compares field by field, within
//! tolerances that follow from the estimator's noise, and draws a diff picture of every
//! picture that changed.
//!
//! One concept per file: [`manifest`] (DIR/manifest.json), [`rounding`] (the numbers'
//! text), [`tolerances`] (the rule of each field), [`compare`] (the JSON walk),
//! [`pictures`] (pixels), [`diff_picture`] (the visual diff), [`report`] (the model and
//! its text).

pub mod compare;
pub mod diff_picture;
pub mod manifest;
pub mod pictures;
pub mod report;
pub mod rounding;
pub mod tolerances;

use manifest::{fnv1a64, FileKind, SceneRecord, SnapshotFile, SnapshotManifest, SNAPSHOT_LAYOUT};
use photonscope_core::error::{Error, Result};
use photonscope_core::input::{shown_path, InputFile};
use report::{FieldReport, Outcome, PictureReport, SceneCheck, SnapshotReport, Verdict};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use tolerances::{bonferroni_k, Context, ALPHA};

/// A file of a run or of a snapshot: its name and bytes.
pub type NamedFile = (String, Vec<u8>);

/// Largest snapshot file read back, in bytes.
const FILE_LIMIT: u64 = 1 << 30;

/// What a snapshot records of a run besides its files.
pub struct RunFacts<'a> {
    /// The scene file's name.
    pub scene_file: String,
    /// The scene file's bytes.
    pub scene_bytes: &'a [u8],
    /// The settings' flags given, without `--`, with their values as typed.
    pub flags: BTreeMap<String, String>,
    /// Every setting (the settings table's echo).
    pub settings: Value,
}

/// The dump's files as a snapshot keeps them: the dump's manifest.json renamed
/// dump-manifest.json (the snapshot's own manifest takes the name).
pub fn snapshot_files(dump: Vec<NamedFile>) -> Vec<NamedFile> {
    dump.into_iter()
        .map(|(n, b)| {
            if n == "manifest.json" {
                ("dump-manifest.json".to_string(), b)
            } else {
                (n, b)
            }
        })
        .collect()
}

/// The manifest of a recording of `files` (from [`snapshot_files`]).
pub fn manifest_of(facts: &RunFacts, files: &[NamedFile]) -> SnapshotManifest {
    SnapshotManifest {
        schema_version: photonscope_inspect::SCHEMA_VERSION,
        snapshot_layout: SNAPSHOT_LAYOUT,
        photonscope_version: env!("CARGO_PKG_VERSION").to_string(),
        scene: SceneRecord {
            file: facts.scene_file.clone(),
            bytes: facts.scene_bytes.len() as u64,
            fnv1a64: fnv1a64(facts.scene_bytes),
        },
        flags: facts.flags.clone(),
        settings: rounding::rounded(&facts.settings),
        float_digits: rounding::SIGNIFICANT_DIGITS as u32,
        files: files
            .iter()
            .map(|(n, b)| SnapshotFile {
                name: n.clone(),
                kind: FileKind::of(n),
                bytes: b.len() as u64,
            })
            .collect(),
    }
}

/// Reads the snapshot file `name` of `dir`.
fn read_recorded(dir: &Path, name: &str) -> Result<Vec<u8>> {
    let path = dir.join(name);
    if !path.exists() {
        return Err(Error::input(format!(
            "{}: missing: the snapshot's manifest.json lists it, but the folder has no such file (record the snapshot again)",
            shown_path(&path)
        )));
    }
    InputFile::open(&path, "snapshot file")?.read_all(FILE_LIMIT, "")
}

fn parse(path: &Path, bytes: &[u8]) -> Result<Value> {
    serde_json::from_slice(bytes).map_err(|e| {
        Error::input(format!(
            "{}:{}:{}: not a snapshot's JSON: {}",
            shown_path(path),
            e.line(),
            e.column(),
            e.to_string().split(" at line ").next().unwrap_or_default()
        ))
    })
}

fn decode(path: &Path, bytes: &[u8]) -> Result<image::RgbImage> {
    image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .map(|i| i.to_rgb8())
        .map_err(|e| {
            Error::input(format!(
                "{}: not a snapshot's picture: cannot decode it as PNG: {e}",
                shown_path(path)
            ))
        })
}

/// What a check compares the snapshot with.
pub struct NewRun<'a> {
    /// The run's facts (scene, flags, settings).
    pub facts: RunFacts<'a>,
    /// Its files, from [`snapshot_files`].
    pub files: &'a [NamedFile],
    /// Where the diff pictures are written, as the report names it.
    pub out_shown: String,
}

/// The report of a check of `run` against the snapshot in `dir` (whose manifest is
/// `m`), and the diff pictures to write beside it (name, PNG bytes).
pub fn check(
    dir: &Path,
    m: &SnapshotManifest,
    run: &NewRun,
) -> Result<(SnapshotReport, Vec<NamedFile>)> {
    let new_of = |name: &str| run.files.iter().find(|(n, _)| n == name).map(|(_, b)| b);
    // Every recorded stage file, parsed, beside the new run's.
    let mut stages: Vec<(String, Value, Option<Value>)> = Vec::new();
    let mut pictures: Vec<(String, Vec<u8>)> = Vec::new();
    for f in &m.files {
        let bytes = read_recorded(dir, &f.name)?;
        match f.kind {
            FileKind::Stage => {
                let old = parse(&dir.join(&f.name), &bytes)?;
                let new = match new_of(&f.name) {
                    Some(b) => Some(parse(Path::new(&f.name), b)?),
                    None => None,
                };
                stages.push((f.name.clone(), old, new));
            }
            FileKind::Picture => pictures.push((f.name.clone(), bytes)),
            FileKind::PicturesManifest => {}
        }
    }
    let photons = |i: usize| {
        stages
            .iter()
            .find(|(n, _, _)| n == "photons.json")
            .map(|(_, o, n)| if i == 0 { Some(o) } else { n.as_ref() })
    };
    let photons_identical = match (photons(0).flatten(), photons(1).flatten()) {
        (Some(a), Some(b)) => a == b,
        _ => false,
    };
    let render_pixels = new_of("render.png")
        .and_then(|b| image::load_from_memory(b).ok())
        .map_or(0, |i| (i.width() * i.height() * 3) as usize);
    let numbers = stages
        .iter()
        .filter_map(|(_, _, n)| n.as_ref())
        .map(compare::numbers_in)
        .sum::<usize>()
        + render_pixels;
    let k = bonferroni_k(numbers, ALPHA);
    let seed = |s: &Value| s.get("photons").and_then(|p| p.get("seed")).cloned();
    let same_seed = seed(&m.settings) == seed(&run.facts.settings);

    let mut fields: Vec<FieldReport> = Vec::new();
    let mut identical = 0;
    // The settings: exact, but for the seed, whose change is a new sample of the same
    // estimator (the way to see the tolerances hold).
    let old_settings = serde_json::json!({ "settings": m.settings });
    let new_settings = serde_json::json!({ "settings": rounding::rounded(&run.facts.settings) });
    let c = compare::compare(
        &Context {
            file: "manifest.json",
            old: &old_settings,
            new: &new_settings,
            photons_identical,
            same_seed,
        },
        k,
    );
    fields.extend(c.fields);
    identical += c.identical;
    for (name, old, new) in &stages {
        match new {
            Some(new) => {
                let c = compare::compare(
                    &Context {
                        file: name,
                        old,
                        new,
                        photons_identical,
                        same_seed,
                    },
                    k,
                );
                fields.extend(c.fields);
                identical += c.identical;
            }
            None => fields.push(missing(name, "recorded", "not made by the new run")),
        }
    }
    for (name, _) in run.files {
        if FileKind::of(name) != FileKind::PicturesManifest
            && !m.files.iter().any(|f| &f.name == name)
        {
            fields.push(missing(name, "not in the snapshot", "made by the new run"));
        }
    }

    // N_e: the photons emitted by the new run (render.png's mean is judged as a total
    // over them).
    let emitted = photons(1).flatten().map_or(0.0, |p| {
        ["global", "caustic"]
            .iter()
            .filter_map(|m| {
                p.get(m)
                    .and_then(|m| m.get("emitted"))
                    .and_then(Value::as_f64)
            })
            .sum()
    });
    let gather = stages.iter().find(|(n, _, _)| n == "gather.json");
    let render_rule = pictures::RenderRule {
        k,
        n: gather.map_or_else(Vec::new, |(_, old, new)| {
            photons_per_pixel(old, new.as_ref().unwrap_or(old))
        }),
    };
    let mut reports = Vec::new();
    let mut diffs = Vec::new();
    let mut pictures_identical = 0;
    for (name, old_bytes) in &pictures {
        let Some(new_bytes) = new_of(name) else {
            fields.push(missing(name, "recorded", "not made by the new run"));
            continue;
        };
        if old_bytes == new_bytes {
            pictures_identical += 1;
            continue;
        }
        let old = decode(&dir.join(name), old_bytes)?;
        let new = decode(Path::new(name), new_bytes)?;
        let judged = (name == "render.png").then_some(&render_rule);
        let d = pictures::diff(&old, &new, judged);
        if d.changed == 0 {
            pictures_identical += 1;
            continue;
        }
        let same_size = old.dimensions() == new.dimensions();
        if name == "render.png" {
            fields.extend(image_mean(&old, &new, emitted, k));
        }
        let verdict = d.verdict(same_size);
        let rule = match judged {
            Some(r) => r.text(),
            None => "drawn from the stage files, which are judged: shown, not judged".to_string(),
        };
        let note = d.beyond_count().map(|b| {
            format!(
                "{b} of {} pixels lie beyond the check's tolerance: k = {k:.2} standard deviations in linear light, σ = max/√n with n the fewest photons a map's estimate found at the pixel, plus half an 8-bit step.",
                d.pixels
            )
        });
        let fig = diff_picture::diff_figure(&diff_picture::DiffPictures {
            file: name,
            picture: name,
            recorded: &old,
            new: &new,
            diff: &d,
            // The folder's own name, not its path: the picture is the same wherever the
            // snapshot lies.
            subtitle: format!(
                "snapshot {} of {} · left as recorded, middle the new run of {}",
                dir.file_name()
                    .map_or_else(|| ".".into(), |n| n.to_string_lossy()),
                m.scene.file,
                run.facts.scene_file
            ),
            note,
        })?;
        let png = fig.png().map_err(|e| Error::input(e.0))?;
        diffs.push((name.clone(), png));
        let size = |i: &image::RgbImage| format!("{}×{}", i.width(), i.height());
        reports.push(PictureReport {
            file: name.clone(),
            recorded_size: size(&old),
            new_size: size(&new),
            pixels: d.pixels,
            changed: d.changed.min(d.pixels),
            largest_levels: d.largest,
            beyond: d.beyond_count(),
            rule,
            verdict,
            diff: format!("{}/{name}", run.out_shown),
        });
    }
    let hash = fnv1a64(run.facts.scene_bytes);
    let scene = SceneCheck {
        recorded_file: m.scene.file.clone(),
        file: run.facts.scene_file.clone(),
        recorded_fnv1a64: m.scene.fnv1a64.clone(),
        changed: hash != m.scene.fnv1a64,
        fnv1a64: hash,
    };
    let mut report = SnapshotReport {
        schema_version: photonscope_inspect::SCHEMA_VERSION,
        snapshot: shown_path(dir),
        recorded_by: m.photonscope_version.clone(),
        scene,
        k,
        numbers,
        alpha: ALPHA,
        fields,
        identical,
        pictures: reports,
        pictures_identical,
        verdict: Outcome::Pass,
    };
    if report.failures() > 0 {
        report.verdict = Outcome::Fail;
    }
    Ok((report, diffs))
}

/// Per pixel, the fewest photons an estimate found there in either run, over the maps
/// that found any there in one of the runs, at least 1: render.png's n.
fn photons_per_pixel(old: &Value, new: &Value) -> Vec<f64> {
    let found = |v: &Value, map: &str| -> Vec<f64> {
        v.get(map)
            .and_then(|m| m.get("found"))
            .and_then(Value::as_array)
            .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(0.0)).collect())
            .unwrap_or_default()
    };
    let maps = [
        (found(old, "global"), found(new, "global")),
        (found(old, "caustic"), found(new, "caustic")),
    ];
    let n = maps
        .iter()
        .map(|(a, b)| a.len().max(b.len()))
        .max()
        .unwrap_or(0);
    (0..n)
        .map(|i| {
            let mut n = f64::INFINITY;
            for (a, b) in &maps {
                let (a, b) = (
                    a.get(i).copied().unwrap_or(0.0),
                    b.get(i).copied().unwrap_or(0.0),
                );
                if a > 0.0 || b > 0.0 {
                    n = n.min(a.min(b));
                }
            }
            if n.is_finite() {
                n.max(1.0)
            } else {
                1.0
            }
        })
        .collect()
}

/// render.png's mean per channel in linear light, judged as a total over the N_e
/// emitted photons: σ = max(a, b)/√N_e, as photons.json's stored power. The pixels'
/// own tests bound each pixel by its noisiest estimate; the mean over the image sees a
/// change that is small in every pixel but shared by many (a wall's colour). Without
/// photons (another method) it is not judged.
fn image_mean(
    old: &image::RgbImage,
    new: &image::RgbImage,
    emitted: f64,
    k: f64,
) -> Vec<FieldReport> {
    let mean = |img: &image::RgbImage, c: usize| {
        let n = (img.width() * img.height()).max(1) as f64;
        img.pixels()
            .map(|p| pictures::linear(p.0[c] as f64))
            .sum::<f64>()
            / n
    };
    (0..3)
        .filter_map(|c| {
            let (a, b) = (mean(old, c), mean(new, c));
            let (a, b) = (rounding::rounded(&Value::from(a)), rounding::rounded(&Value::from(b)));
            if a == b {
                return None;
            }
            let (x, y) = (a.as_f64().unwrap_or(0.0), b.as_f64().unwrap_or(0.0));
            let (tolerance, verdict, rule) = if emitted > 0.0 {
                let t = k * x.abs().max(y.abs()) / emitted.sqrt() + rounding::last_digit(x, y);
                let v = if (x - y).abs() <= t { Verdict::Within } else { Verdict::Beyond };
                (Some(t), v, format!("k·σ, σ = max/√N_e, N_e = {emitted} emitted photons: the image's light is a total over them"))
            } else {
                (None, Verdict::Unjudged, "not judged: the run emitted no photon".to_string())
            };
            Some(FieldReport {
                file: "render.png".to_string(),
                path: format!("mean_linear[{c}]"),
                column: None,
                recorded: a,
                new: b,
                tolerance,
                rule,
                compared: 1,
                differing: 1,
                beyond: (verdict == Verdict::Beyond) as usize,
                verdict,
            })
        })
        .collect()
}

/// A file one run has and the other not.
fn missing(name: &str, recorded: &str, new: &str) -> FieldReport {
    FieldReport {
        file: name.to_string(),
        path: "(the whole file)".to_string(),
        column: None,
        recorded: Value::from(recorded),
        new: Value::from(new),
        tolerance: None,
        rule: "exact: the same stages make the same files".to_string(),
        compared: 1,
        differing: 1,
        beyond: 1,
        verdict: Verdict::Beyond,
    }
}

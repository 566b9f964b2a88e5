//! Snapshot tests of every dump stage for small versions of the shipped scenes (issue
//! 3, part 4). Snapshots live in the top-level snapshots/ folder; pictures are
//! compared by a hash of their decoded pixels, not by their PNG bytes.
//!
//! Every picture a run hashes is kept under target/snapshot-pictures/ by its hash; when
//! a hash differs from the snapshot's, the picture of the recorded hash (kept by an
//! earlier run in this checkout) and the new one are drawn side by side with their
//! difference into target/snapshot-diffs/, as `photonscope snapshot --check` draws them,
//! and the failure names the files.
//!
//! See every pending snapshot at once with `cargo insta test --release --review` (or
//! accept all with `INSTA_UPDATE=always cargo test --release`), then commit the .snap
//! files. A test with several snapshots checks all of them before it fails ([`Snaps`]).

use crate::common::{repo, seed_method, shipped};
use photonscope::Silent;
use photonscope::{dump_files, DumpOptions, Run};
use serde_json::Value;

const SCENES: [&str; 5] = ["cornell", "cornell-point", "caustic", "seed", "mesh"];
const PARTS: [&str; 5] = ["photons", "kdtree", "gather", "manifest", "pictures"];

/// Every snapshot name the tests use; anything else in snapshots/ is unreferenced.
fn snapshot_names() -> Vec<String> {
    let mut v: Vec<String> = SCENES
        .iter()
        .flat_map(|s| PARTS.iter().map(move |p| format!("dump-{s}-{p}")))
        .collect();
    v.extend(crate::debugger::snapshot_names());
    v.extend(crate::figures::snapshot_names());
    v
}

/// Asserts `text` against snapshot `name` (which must be listed in `snapshot_names`).
/// Paths under the checkout are written relative to it, so a snapshot does not depend on
/// where the repository was cloned.
pub fn snap(name: &str, text: &str) {
    let root = format!("{}/", repo().display());
    let text = &text.replace(&root, "");
    assert!(
        snapshot_names().iter().any(|n| n == name),
        "snapshot {name} is not registered"
    );
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(repo().join("snapshots"));
    settings.set_prepend_module_to_snapshot(false);
    settings.set_omit_expression(true);
    settings.bind(|| insta::assert_snapshot!(name, text));
}

/// The snapshots of one test, each checked even when one before it differs: insta's
/// assertion panics at the first difference, which would leave the later snapshots of
/// the test unchecked and their `.snap.new` files unwritten.
#[derive(Default)]
pub struct Snaps {
    failed: Vec<String>,
    notes: Vec<String>,
}

impl Snaps {
    /// Asserts `text` against snapshot `name`, as [`snap`], recording a difference.
    pub fn snap(&mut self, name: &str, text: &str) {
        let checked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| snap(name, text)));
        if checked.is_err() {
            self.failed.push(name.to_string());
        }
    }

    /// A line for the failure message (where a diff picture is).
    pub fn note(&mut self, line: String) {
        self.notes.push(line);
    }

    /// Fails when a snapshot differed, naming each (their diffs are printed above).
    pub fn finish(self) {
        assert!(
            self.failed.is_empty(),
            "these snapshots differ (each diff is printed above; `cargo insta test --release --review` shows and reviews every pending one): {:?}\n{}",
            self.failed,
            self.notes.join("\n")
        );
    }
}

/// Where the pictures hashed by the snapshots are kept, by name and hash.
fn kept_pictures() -> std::path::PathBuf {
    repo().join("target").join("snapshot-pictures")
}

/// The recorded hash of each picture in snapshot `name`'s committed .snap file.
fn recorded_hashes(name: &str) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(repo().join("snapshots").join(format!("{name}.snap")))
        .unwrap_or_default();
    text.lines()
        .filter_map(|l| {
            let (file, rest) = l.split_once(": ")?;
            let hash = rest.rsplit(' ').next()?;
            Some((file.to_string(), hash.to_string()))
        })
        .collect()
}

/// Keeps `img` (picture `file` of snapshot `name`) under its hash, and when the
/// snapshot recorded another hash, draws the visual diff against the picture kept for
/// it, returning a line saying where it is.
fn keep_and_diff(name: &str, file: &str, img: &image::RgbImage, hash: &str) -> Option<String> {
    let kept = kept_pictures().join(name);
    std::fs::create_dir_all(&kept).ok()?;
    let stem = file.trim_end_matches(".png");
    let path = kept.join(format!("{stem}-{hash}.png"));
    if !path.exists() {
        img.save(&path).ok()?;
    }
    let recorded = recorded_hashes(name);
    let old_hash = recorded.iter().find(|(f, _)| f == file).map(|(_, h)| h)?;
    if old_hash == hash {
        return None;
    }
    let old_path = kept.join(format!("{stem}-{old_hash}.png"));
    let Ok(old) = image::open(&old_path).map(|i| i.to_rgb8()) else {
        return Some(format!(
            "{name}: {file} changed (hash {old_hash} → {hash}); no picture of the recorded hash is kept in {} (kept only by runs in this checkout): the new one is {}",
            kept.display(),
            path.display()
        ));
    };
    let diff = photonscope::picture_diff(&old, img);
    let out = repo().join("target").join("snapshot-diffs").join(name);
    std::fs::create_dir_all(&out).ok()?;
    let fig = photonscope::diff_figure(&photonscope::DiffPictures {
        file,
        picture: file,
        recorded: &old,
        new: img,
        diff: &diff,
        subtitle: format!("snapshot {name}: hash {old_hash} recorded, {hash} new"),
        note: None,
    })
    .ok()?;
    let diff_path = out.join(file);
    std::fs::write(&diff_path, fig.png().ok()?).ok()?;
    Some(format!(
        "{name}: {file} changed (hash {old_hash} → {hash}): {} pixels differ; the visual diff is {}",
        diff.changed,
        diff_path.display()
    ))
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Keeps the first `n` elements of the list at `key` of every map.
fn first(mut v: Value, key: &str, n: usize) -> Value {
    for map in ["global", "caustic"] {
        if let Some(Value::Array(a)) = v.get_mut(map).and_then(|m| m.get_mut(key)) {
            a.truncate(n);
        }
    }
    v
}

fn pretty(v: &Value) -> String {
    serde_json::to_string_pretty(v).unwrap()
}

fn dump_scene(scene: &str) {
    let (sc, mut settings) = shipped(&format!("{scene}.json"));
    seed_method(scene, &mut settings);
    settings.render.width = 64;
    settings.render.height = 48;
    settings.photons.global = 400;
    settings.photons.caustic = 400;
    let run = Run::new(&sc, &settings, &Silent);
    let files = dump_files(&run, &DumpOptions::default()).unwrap();
    let get = |name: &str| -> &[u8] { &files.iter().find(|(n, _)| n == name).unwrap().1 };
    let json = |name: &str| -> Value { serde_json::from_slice(get(name)).unwrap() };
    let mut snaps = Snaps::default();

    snaps.snap(
        &format!("dump-{scene}-photons"),
        &pretty(&first(json("photons.json"), "photons", 6)),
    );
    snaps.snap(
        &format!("dump-{scene}-kdtree"),
        &pretty(&first(json("kdtree.json"), "heap", 7)),
    );
    let mut g = json("gather.json");
    // Per-pixel columns: keep the middle row, every 8th pixel.
    let row: Vec<usize> = (0..8).map(|k| 24 * 64 + k * 8).collect();
    let pick = |v: &Value| Value::Array(row.iter().map(|&i| v[i].clone()).collect());
    let mut small = serde_json::Map::new();
    for (k, v) in g.as_object_mut().unwrap().iter() {
        let v = match k.as_str() {
            "hit" | "position" => pick(v),
            "global" | "caustic" => {
                let mut m = serde_json::Map::new();
                for (ck, cv) in v.as_object().unwrap() {
                    m.insert(
                        ck.clone(),
                        if ck == "summary" {
                            cv.clone()
                        } else {
                            pick(cv)
                        },
                    );
                }
                Value::Object(m)
            }
            _ => v.clone(),
        };
        small.insert(k.clone(), v);
    }
    snaps.snap(
        &format!("dump-{scene}-gather"),
        &pretty(&Value::Object(small)),
    );
    let mut m = json("manifest.json");
    // The scene path is machine-specific; keep its file name.
    m["scene"] = Value::from(format!("scenes/{scene}.json"));
    snaps.snap(&format!("dump-{scene}-manifest"), &pretty(&m));
    let mut pics = String::new();
    for (name, bytes) in files.iter().filter(|(n, _)| n.ends_with(".png")) {
        let img = image::load_from_memory(bytes).unwrap().to_rgb8();
        let hash = format!("{:016x}", fnv1a(img.as_raw()));
        pics.push_str(&format!(
            "{name}: {}x{} rgb8 fnv1a64 {hash}\n",
            img.width(),
            img.height(),
        ));
        if let Some(line) = keep_and_diff(&format!("dump-{scene}-pictures"), name, &img, &hash) {
            snaps.note(line);
        }
    }
    snaps.snap(&format!("dump-{scene}-pictures"), &pics);
    snaps.finish();
}

#[test]
fn dump_cornell() {
    dump_scene("cornell");
}

#[test]
fn dump_cornell_point() {
    dump_scene("cornell-point");
}

#[test]
fn dump_caustic() {
    dump_scene("caustic");
}

#[test]
fn dump_seed() {
    dump_scene("seed");
}

#[test]
fn dump_mesh() {
    dump_scene("mesh");
}

#[test]
fn no_unreferenced_snapshots() {
    let names = snapshot_names();
    let mut extra = Vec::new();
    for e in std::fs::read_dir(repo().join("snapshots"))
        .unwrap()
        .flatten()
    {
        let f = e.file_name().to_string_lossy().into_owned();
        if let Some(stem) = f.strip_suffix(".snap") {
            if !names.iter().any(|n| n == stem) {
                extra.push(f);
            }
        }
    }
    assert!(
        extra.is_empty(),
        "unreferenced snapshots (delete them): {extra:?}"
    );
}

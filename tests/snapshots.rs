//! Snapshot tests of every dump stage for small versions of the shipped scenes (issue
//! 3, part 4). Snapshots live in the top-level snapshots/ folder; pictures are
//! compared by a hash of their decoded pixels, not by their PNG bytes.
//!
//! Review a change with `cargo insta review` (or accept all with
//! `INSTA_UPDATE=always cargo test --release`), then commit the .snap files.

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

    snap(
        &format!("dump-{scene}-photons"),
        &pretty(&first(json("photons.json"), "photons", 6)),
    );
    snap(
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
    snap(
        &format!("dump-{scene}-gather"),
        &pretty(&Value::Object(small)),
    );
    let mut m = json("manifest.json");
    // The scene path is machine-specific; keep its file name.
    m["scene"] = Value::from(format!("scenes/{scene}.json"));
    snap(&format!("dump-{scene}-manifest"), &pretty(&m));
    let mut pics = String::new();
    for (name, bytes) in files.iter().filter(|(n, _)| n.ends_with(".png")) {
        let img = image::load_from_memory(bytes).unwrap().to_rgb8();
        pics.push_str(&format!(
            "{name}: {}x{} rgb8 fnv1a64 {:016x}\n",
            img.width(),
            img.height(),
            fnv1a(img.as_raw())
        ));
    }
    snap(&format!("dump-{scene}-pictures"), &pics);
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

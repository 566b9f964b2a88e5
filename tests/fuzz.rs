//! Fuzzing on stable Rust (issue 10, part 8): generated scenes and byte-level mutations
//! of the shipped scenes and of an OBJ file go through parsing, validation and a tiny
//! render. Every outcome must be a clean error (exit-code-2 kind, one line, a position)
//! or a finished image: never a panic, a hang or an unbounded allocation.
//!
//! The number of cases is bounded so the suite stays fast; a longer run is one command
//! (docs/reliability.md):
//!
//! ```text
//! PHOTONSCOPE_FUZZ_CASES=20000 cargo test --release fuzz -- --nocapture
//! ```
//!
//! Every run tries the same cases (a fixed seed), so that a failure is reproducible and
//! CI does not fail at random; `PHOTONSCOPE_FUZZ_SEED=N` (any integer) explores others.

use photonscope::{build_maps, parse_scene, render_frame, BuildOptions, Context, Silent};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::cell::Cell;
use std::path::Path;

/// Cases per fuzz test: PHOTONSCOPE_FUZZ_CASES, or `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PHOTONSCOPE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The cases' random numbers: from PHOTONSCOPE_FUZZ_SEED, or a fixed seed.
fn rng() -> TestRng {
    let seed: u64 = std::env::var("PHOTONSCOPE_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x7068_6f74_6f6e);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)
}

fn runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        // Shrinking re-runs cases; keep it short so a failure is still reported quickly.
        max_shrink_iters: 200,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, rng())
}

/// Parses `text` as the scene file `path`; when valid, renders it tiny. Returns
/// whether it rendered. Panics (failing the case) on a bad outcome.
fn check_scene(path: &Path, text: &str) -> bool {
    match parse_scene(path, text) {
        Err(e) => {
            let m = e.to_string();
            if std::env::var("PHOTONSCOPE_FUZZ_VERBOSE").is_ok() {
                eprintln!("rejected: {m}");
            }
            assert_eq!(e.exit_code(), 2, "{m}");
            assert!(!m.contains('\n'), "message of more than one line: {m:?}");
            assert!(
                !m.chars().any(|c| c.is_control()),
                "control character in {m:?}"
            );
            false
        }
        Ok((scene, mut settings)) => {
            // A tiny render: the point is to run every stage on the input, not to look.
            let r = &mut settings.render;
            r.width = r.width.min(6);
            r.height = r.height.min(5);
            r.spp = 1;
            r.max_depth = r.max_depth.min(6);
            r.shadow_rays = r.shadow_rays.min(2);
            let p = &mut settings.photons;
            p.global = p.global.min(300);
            p.caustic = p.caustic.min(100);
            p.gather = p.gather.min(20);
            p.caustic_gather = p.caustic_gather.min(10);
            p.final_gather = p.final_gather.min(2);
            settings.sppm.iterations = settings.sppm.iterations.min(2);
            settings.sppm.photons_per_iteration = settings.sppm.photons_per_iteration.min(200);
            let (w, h) = (settings.render.width, settings.render.height);
            let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
            let frame = render_frame(&Context::new(&scene, &settings, &maps), &Silent);
            assert_eq!(frame.pixels.len(), (w * h) as usize);
            assert!(
                frame.pixels.iter().all(|p| p.is_finite()),
                "a pixel is not finite"
            );
            true
        }
    }
}

/// A byte-level edit of a file.
#[derive(Clone, Debug)]
enum Edit {
    /// Replace the byte at (position mod length).
    Set(usize, u8),
    /// Insert a byte.
    Insert(usize, u8),
    /// Delete a run of bytes.
    Delete(usize, usize),
    /// Copy a run of bytes elsewhere (duplicates keys, objects, digits).
    Splice(usize, usize, usize),
    /// Replace the n-th number of the text (mod their count) with another: most of
    /// these edits keep the JSON valid and so reach validation and the render.
    Number(usize, String),
}

/// Bytes that matter to JSON and OBJ: structure, digits, signs, exponents, escapes.
fn interesting_byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        prop::sample::select(b"{}[]\",:.-+eE0123456789 \n\\u/fvn#".to_vec()),
        any::<u8>(),
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        1 => (any::<usize>(), interesting_byte()).prop_map(|(i, b)| Edit::Set(i, b)),
        1 => (any::<usize>(), interesting_byte()).prop_map(|(i, b)| Edit::Insert(i, b)),
        1 => (any::<usize>(), 1usize..8).prop_map(|(i, n)| Edit::Delete(i, n)),
        1 => (any::<usize>(), 1usize..40, any::<usize>()).prop_map(|(a, n, b)| Edit::Splice(a, n, b)),
        4 => (any::<usize>(), number()).prop_map(|(i, x)| Edit::Number(i, x)),
    ]
}

fn apply(bytes: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut v = bytes.to_vec();
    for e in edits {
        let len = v.len().max(1);
        match *e {
            Edit::Set(i, b) if !v.is_empty() => v[i % len] = b,
            Edit::Set(..) => v.push(0),
            Edit::Insert(i, b) => v.insert(i % (v.len() + 1), b),
            Edit::Delete(i, n) => {
                let a = i % len;
                let b = (a + n).min(v.len());
                v.drain(a.min(v.len())..b);
            }
            Edit::Number(k, ref x) => {
                // Spans of number characters that start with a digit or a minus sign.
                let mut spans = Vec::new();
                let mut i = 0;
                while i < v.len() {
                    if v[i].is_ascii_digit()
                        || (v[i] == b'-' && v.get(i + 1).is_some_and(|c| c.is_ascii_digit()))
                    {
                        let start = i;
                        while i < v.len() && (v[i].is_ascii_digit() || b"-+.eE".contains(&v[i])) {
                            i += 1;
                        }
                        spans.push((start, i));
                    } else {
                        i += 1;
                    }
                }
                if !spans.is_empty() {
                    let (a, b) = spans[k % spans.len()];
                    v.splice(a..b, x.bytes());
                }
            }
            Edit::Splice(a, n, b) => {
                let a = a % len;
                let piece: Vec<u8> = v.iter().skip(a).take(n).copied().collect();
                let at = b % (v.len() + 1);
                v.splice(at..at, piece);
            }
        }
    }
    v
}

#[test]
fn fuzz_mutated_shipped_scenes() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut texts = Vec::new();
    for name in [
        "cornell.json",
        "caustic.json",
        "cornell-point.json",
        "seed.json",
        "mesh.json",
    ] {
        let path = repo.join("scenes").join(name);
        texts.push((path.clone(), std::fs::read(&path).unwrap()));
    }
    let (parsed, rendered) = (Cell::new(0), Cell::new(0));
    let t = std::time::Instant::now();
    runner(cases(160))
        .run(
            &(0..texts.len(), prop::collection::vec(edit(), 1..3)),
            |(k, edits)| {
                let (path, bytes) = &texts[k];
                let mutated = apply(bytes, &edits);
                // Scene files are text; invalid UTF-8 is load_scene's first check.
                if let Ok(text) = String::from_utf8(mutated) {
                    parsed.set(parsed.get() + 1);
                    rendered.set(rendered.get() + check_scene(path, &text) as u32);
                }
                Ok(())
            },
        )
        .unwrap();
    println!(
        "fuzz: {} mutated scenes parsed, {} rendered, in {:.1} s",
        parsed.get(),
        rendered.get(),
        t.elapsed().as_secs_f64()
    );
}

/// A small OBJ: a tetrahedron with a quad face, a comment, a material library and an
/// object name, so that mutations reach every kind of line.
const OBJ: &str = "# fuzz\nmtllib none.mtl\no tet\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nusemtl m\nf 1 2 3\nf 1 2 4\nf 2 3 4 1\nf -1 -2 -3\n";

const MESH_SCENE: &str = r#"{
  "camera": {"eye": [0.3, 0.3, 3], "look_at": [0.3, 0.3, 0], "width": 6, "height": 5},
  "lights": [{"type": "point", "position": [0, 2, 2], "power": [20, 20, 20]}],
  "materials": {"m": {"type": "diffuse"}, "g": {"type": "glass"}},
  "objects": [
    {"type": "mesh", "obj": "fuzz.obj", "material": "g"},
    {"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "m"}
  ],
  "photons": {"global": 300, "caustic": 100}
}"#;

#[test]
fn fuzz_mutated_obj_files() {
    let dir = crate::common::temp_dir("fuzz-obj");
    let scene = dir.join("scene.json");
    let t = std::time::Instant::now();
    let rendered = Cell::new(0);
    let total = cases(120);
    runner(total)
        .run(&prop::collection::vec(edit(), 1..8), |edits| {
            std::fs::write(dir.join("fuzz.obj"), apply(OBJ.as_bytes(), &edits)).unwrap();
            rendered.set(rendered.get() + check_scene(&scene, MESH_SCENE) as u32);
            Ok(())
        })
        .unwrap();
    println!(
        "fuzz: {total} mutated OBJ files, {} rendered, in {:.1} s",
        rendered.get(),
        t.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Numbers that validation must get right: zero, signs, denormals, the f32 edges and
/// beyond them.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        1 => prop::sample::select(vec![
            "0", "-0", "1", "-1", "0.5", "1e-50", "1e-39", "1.2e-38", "3.4e38", "3e38", "1e39",
            "1e300", "-1e39", "2", "16", "17", "0.01", "100000000", "4294967296",
        ])
        .prop_map(str::to_string),
        3 => (-10.0f64..10.0).prop_map(|x| format!("{x}")),
    ]
}

/// Usually a plain value from `lo..hi`, sometimes one of the edge cases of [`number`],
/// so that most scenes pass validation and reach the render.
fn mostly(lo: f64, hi: f64) -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (lo..hi).prop_map(|x| format!("{x}")),
        1 => number(),
    ]
}

fn vec3() -> impl Strategy<Value = String> {
    (mostly(-3.0, 3.0), mostly(-3.0, 3.0), mostly(-3.0, 3.0))
        .prop_map(|(a, b, c)| format!("[{a}, {b}, {c}]"))
}

fn colour() -> impl Strategy<Value = String> {
    (mostly(0.0, 1.0), mostly(0.0, 1.0), mostly(0.0, 1.0))
        .prop_map(|(a, b, c)| format!("[{a}, {b}, {c}]"))
}

fn material() -> impl Strategy<Value = String> {
    prop_oneof![
        colour().prop_map(|c| format!(r#"{{"type": "diffuse", "albedo": {c}}}"#)),
        colour().prop_map(|c| format!(r#"{{"type": "mirror", "reflectance": {c}}}"#)),
        mostly(1.0, 2.5).prop_map(|n| format!(r#"{{"type": "glass", "ior": {n}}}"#)),
    ]
}

fn light() -> impl Strategy<Value = String> {
    prop_oneof![
        (vec3(), colour())
            .prop_map(|(p, w)| format!(r#"{{"type": "point", "position": {p}, "power": {w}}}"#)),
        (vec3(), vec3(), vec3(), colour()).prop_map(|(c, u, v, l)| format!(
            r#"{{"type": "area", "corner": {c}, "edge_u": {u}, "edge_v": {v}, "radiance": {l}}}"#
        )),
    ]
}

fn object() -> impl Strategy<Value = String> {
    let mat = prop::sample::select(vec!["a", "b", "c"]);
    prop_oneof![
        (vec3(), mostly(0.05, 2.0), mat.clone()).prop_map(|(c, r, m)| format!(
            r#"{{"type": "sphere", "center": {c}, "radius": {r}, "material": "{m}"}}"#
        )),
        (vec3(), vec3(), mat.clone()).prop_map(|(p, n, m)| format!(
            r#"{{"type": "plane", "point": {p}, "normal": {n}, "material": "{m}"}}"#
        )),
        (vec3(), vec3(), vec3(), mat).prop_map(|(a, b, c, m)| format!(
            r#"{{"type": "triangle", "vertices": [{a}, {b}, {c}], "material": "{m}"}}"#
        )),
    ]
}

#[test]
fn fuzz_generated_scenes() {
    let strategy = (
        (vec3(), vec3(), mostly(10.0, 120.0)),
        prop::collection::vec(material(), 3),
        prop::collection::vec(light(), 1..3),
        prop::collection::vec(object(), 1..5),
        (mostly(0.05, 1.0), mostly(0.01, 0.5), mostly(0.1, 4.0)),
    );
    let t = std::time::Instant::now();
    let (total, rendered) = (Cell::new(0), Cell::new(0));
    runner(cases(200))
        .run(&strategy, |((eye, look, fov), mats, lights, objects, (r, cr, ex))| {
            let text = format!(
                r#"{{"camera": {{"eye": {eye}, "look_at": {look}, "fov_deg": {fov}, "width": 6, "height": 5}},
"materials": {{"a": {}, "b": {}, "c": {}}},
"lights": [{}],
"objects": [{}],
"photons": {{"global": 200, "caustic": 50, "max_radius": {r}, "caustic_max_radius": {cr}}},
"render": {{"exposure": {ex}}}}}"#,
                mats[0],
                mats[1],
                mats[2],
                lights.join(", "),
                objects.join(", ")
            );
            total.set(total.get() + 1);
            rendered.set(rendered.get() + check_scene(Path::new("generated.json"), &text) as u32);
            Ok(())
        })
        .unwrap();
    println!(
        "fuzz: {} generated scenes, {} rendered, in {:.1} s",
        total.get(),
        rendered.get(),
        t.elapsed().as_secs_f64()
    );
}

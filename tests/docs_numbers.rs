//! Numbers the docs state, re-measured (issue 19 part 7). A measured number in README.md,
//! docs/stages.md, docs/figures.md, docs/tutorial.md or docs/web.md carries a marker
//! right after it, `16.12 mm<!--= cornell global.summary.r.mean -->`: SOURCE names one
//! of the commands in [`SOURCES`], KEY a path into the JSON that command gives. The test
//! runs each source once and fails when a marked number is not what its command gives
//! today, at the digits the doc shows, so a change of defaults or of the renderer cannot
//! leave a stale number behind. A marker alone on the line before a ```json block says
//! that the block is the JSON value at KEY, whole. Whole command outputs are checked line by line by
//! `docs_transcripts`.
//!
//! What is not measured by a command, and so carries no marker:
//! - timings, speed-ups and the workloads of the timing tables: they come from the
//!   benchmark examples under examples/ (perf, serve_latency, recording_cost) and say
//!   which machine they were measured on;
//! - the results of the accuracy examples (equal_time, sppm_time), which take minutes
//!   and name the example that prints them;
//! - inputs: a scene file's values (the light's radiance, a sphere's centre, n = 50,
//!   the mesh's triangle count) and the flags' and the server's defaults and limits,
//!   which the scene files, `crates/core/src/settings/` and the code state;
//! - arithmetic the prose does on measured numbers (π r², a ratio, a mean cosine,
//!   2π(1 − cos θ)) and counts over a JSON list (the thin cells per depth, photons per
//!   class), which the prose derives from the marked numbers;
//! - counts read off a picture (a legend's count), which the docs_pictures check
//!   compares byte for byte;
//! - history, hardware and citations (Jensen's book and its sections, the seed's
//!   pseudo-code, papers' years, the 20-byte photon record, the 2-core machine).

use crate::common::{repo, temp_dir};
use serde_json::Value;
use std::collections::HashMap;

/// The marker after a measured number in the docs: `40<!--= cornell global.summary.r.max -->`.
const MARKER: &str = "<!--=";

/// Where a source's JSON comes from.
#[derive(Clone, Copy)]
enum Json {
    /// The command's standard output (`explain --json`, `query --json`, ...).
    Stdout,
    /// A file the command writes into its `--out` folder (`dump`'s gather.json, ...).
    File(&'static str),
}

/// The named sources a marker may give: name, photonscope's arguments (run from the
/// repository root; a [`Json::File`] source gets `--out DIR` added) and its JSON.
const SOURCES: &[(&str, &[&str], Json)] = &[
    // The dumps, every stage: the Cornell box and the caustic scene with the global map
    // read directly (the dump's gather stage reads it so at the defaults too).
    (
        "cornell",
        &["dump", "scenes/cornell.json", "--final-gather", "0"],
        Json::File("gather.json"),
    ),
    (
        "cornell-kdtree",
        &["dump", "scenes/cornell.json", "--final-gather", "0"],
        Json::File("kdtree.json"),
    ),
    (
        "cornell-photons",
        &["dump", "scenes/cornell.json", "--final-gather", "0"],
        Json::File("photons.json"),
    ),
    (
        "cornell-manifest",
        &["dump", "scenes/cornell.json", "--final-gather", "0"],
        Json::File("manifest.json"),
    ),
    (
        "cornell-seed",
        &[
            "dump",
            "scenes/cornell.json",
            "--final-gather",
            "0",
            "--method",
            "seed",
            "--stage",
            "gather",
        ],
        Json::File("gather.json"),
    ),
    (
        "caustic",
        &["dump", "scenes/caustic.json", "--final-gather", "0"],
        Json::File("gather.json"),
    ),
    (
        "caustic-kdtree",
        &["dump", "scenes/caustic.json", "--final-gather", "0"],
        Json::File("kdtree.json"),
    ),
    (
        "caustic-manifest",
        &["dump", "scenes/caustic.json", "--final-gather", "0"],
        Json::File("manifest.json"),
    ),
    (
        "caustic-photons",
        &["dump", "scenes/caustic.json", "--final-gather", "0"],
        Json::File("photons.json"),
    ),
    // The irradiance cache at the defaults (README's count of its records).
    (
        "cornell-cache",
        &["dump", "scenes/cornell.json", "--stage", "gather"],
        Json::File("cache.json"),
    ),
    // The tutorial's pixel, photons and searches.
    (
        "pixel",
        &[
            "explain",
            "scenes/cornell.json",
            "--pixel",
            "100,470",
            "--final-gather",
            "0",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "pixel-fg",
        &[
            "explain",
            "scenes/cornell.json",
            "--pixel",
            "100,470",
            "--json",
        ],
        Json::Stdout,
    ),
    // docs/stages.md's floor pixel beside the red wall, at the defaults (the Jensen
    // gather beside final gathering, the origins) and with the global map read directly.
    (
        "corner-fg",
        &[
            "explain",
            "scenes/cornell.json",
            "--pixel",
            "64,450",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "corner-fg0",
        &[
            "explain",
            "scenes/cornell.json",
            "--pixel",
            "64,450",
            "--final-gather",
            "0",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "photon-119603",
        &[
            "trace",
            "scenes/cornell.json",
            "--photon",
            "119603",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "range",
        &[
            "trace",
            "scenes/cornell.json",
            "--range",
            "0..20000",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "query-book",
        &[
            "query",
            "scenes/cornell.json",
            "--pixel",
            "100,470",
            "--gather",
            "10",
            "--order",
            "book",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "query",
        &[
            "query",
            "scenes/cornell.json",
            "--pixel",
            "100,470",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "query-small",
        &[
            "query",
            "scenes/cornell.json",
            "--photons",
            "300",
            "--caustic-photons",
            "100",
            "--gather",
            "4",
            "--at",
            "278,0,280",
            "--normal",
            "0,1,0",
            "--order",
            "book",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "caustic-photon-0",
        &[
            "trace",
            "scenes/caustic.json",
            "--map",
            "caustic",
            "--photon",
            "0",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "caustic-photon-27",
        &[
            "trace",
            "scenes/caustic.json",
            "--map",
            "caustic",
            "--photon",
            "27",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "caustic-query",
        &[
            "query",
            "scenes/caustic.json",
            "--map",
            "caustic",
            "--at",
            "408.269,0,223.675",
            "--normal",
            "0,1,0",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "caustic-pixel",
        &[
            "explain",
            "scenes/caustic.json",
            "--pixel",
            "165,406",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "caustic-focus-pixel",
        &[
            "explain",
            "scenes/caustic.json",
            "--pixel",
            "158,402",
            "--json",
        ],
        Json::Stdout,
    ),
    (
        "caustic-glass-pixel",
        &[
            "explain",
            "scenes/caustic.json",
            "--pixel",
            "190,260",
            "--json",
        ],
        Json::Stdout,
    ),
];

/// The floor of marked numbers per doc: removing markers from a doc fails the test.
const FLOORS: [(&str, usize); 5] = [
    ("README.md", 4),
    ("docs/stages.md", 161),
    ("docs/figures.md", 10),
    ("docs/tutorial.md", 88),
    ("docs/web.md", 1),
];

/// Runs photonscope with `args` from the repository root and returns its standard
/// output, failing the test when the command fails.
pub fn photonscope_stdout(args: &[&str]) -> String {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .current_dir(repo())
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "photonscope {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// The JSON of the source `name`. Each command runs once: `runs` keeps its standard
/// output, or for a [`Json::File`] source the folder it wrote, which the sources with the
/// same arguments share.
fn source_json(name: &str, runs: &mut HashMap<String, String>) -> Option<Value> {
    let &(_, args, json) = SOURCES.iter().find(|s| s.0 == name)?;
    let run = runs.entry(args.join(" ")).or_insert_with(|| match json {
        Json::Stdout => photonscope_stdout(args),
        Json::File(_) => {
            let dir = temp_dir(&format!("docs-numbers-{name}"));
            let out = dir.to_str().unwrap().to_string();
            let mut a = args.to_vec();
            a.extend(["--quiet", "--out", &out]);
            photonscope_stdout(&a);
            out
        }
    });
    let text = match json {
        Json::Stdout => run.clone(),
        Json::File(file) => std::fs::read_to_string(std::path::Path::new(run).join(file)).unwrap(),
    };
    Some(serde_json::from_str(&text).unwrap_or_else(|e| panic!("source {name}: {e}")))
}

/// The value a marker's key names in `g`: a path of fields and array indices
/// (`global.summary.r.mean`, `samples.0.hits.0.distance`); a per-pixel array of
/// gather.json at a pixel (`global.r@256,200`, `caustic.estimate@158,402.0` for a channel); the length of an array, `#` after its
/// path (`events.20.records#`), or of its elements whose field (a path with `/`) has a
/// value (`global.photons[position/1=0]#`); a text gives the first number written in it (a
/// figure's note in manifest.json); any of these with `%` after it: its share of
/// gather.json's pixels with a diffuse hit, in per cent. An array of numbers is returned
/// whole, for a tuple written in the doc.
fn measured(g: &Value, key: &str) -> Option<Vec<f64>> {
    let (key, percent) = match key.strip_suffix('%') {
        Some(k) => (k, true),
        None => (key, false),
    };
    let (path, at, channel) = match key.split_once('@') {
        Some((p, xy)) => {
            let (xy, channel) = match xy.split_once('.') {
                Some((xy, c)) => (xy, Some(c.parse::<usize>().ok()?)),
                None => (xy, None),
            };
            let (x, y) = xy.split_once(',')?;
            let w = g["width"].as_u64()?;
            let i = y.parse::<u64>().ok()? * w + x.parse::<u64>().ok()?;
            (p, Some(i), channel)
        }
        None => (key, None, None),
    };
    let (path, count) = match path.strip_suffix('#') {
        Some(p) => (p, true),
        None => (path, false),
    };
    let (path, filter) = match path.strip_suffix(']').and_then(|p| p.rsplit_once('[')) {
        Some((p, f)) if count => (p, Some(f.split_once('=')?)),
        _ => (path, None),
    };
    let mut v = g;
    for field in path.split('.') {
        v = child(v, field)?;
    }
    if let Some(i) = at {
        v = v.get(i as usize)?;
    }
    if let Some(c) = channel {
        v = v.get(c)?;
    }
    if count {
        let list = v.as_array()?;
        let n = match filter {
            None => list.len(),
            Some((field, want)) => {
                let want: f64 = want.parse().ok()?;
                let at = |x: &Value| field.split('/').try_fold(x, |x, f| child(x, f))?.as_f64();
                list.iter().filter(|x| at(x) == Some(want)).count()
            }
        };
        return Some(vec![n as f64]);
    }
    let xs = match v {
        Value::Array(a) => a.iter().map(Value::as_f64).collect::<Option<Vec<_>>>()?,
        Value::String(s) => vec![first_number(s)?],
        _ => vec![v.as_f64()?],
    };
    if percent {
        let hits = g["summary"]["diffuse_hits"].as_f64()?;
        return Some(xs.iter().map(|x| 100.0 * x / hits).collect());
    }
    Some(xs)
}

/// The field `name` of an object, or the element `name` (a number) of an array.
fn child<'a>(v: &'a Value, name: &str) -> Option<&'a Value> {
    match name.parse::<usize>() {
        Ok(i) if v.is_array() => v.get(i),
        _ => v.get(name),
    }
}

/// The first number written in a text (a figure's note: `255,213 photons are ...`).
fn first_number(s: &str) -> Option<f64> {
    let start = s.find(|c: char| c.is_ascii_digit())?;
    let digits: String = s[start..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == ',' || *c == '.')
        .filter(|c| *c != ',')
        .collect();
    digits.trim_end_matches('.').parse().ok()
}

/// Units a marked number may carry between it and its marker.
const UNITS: [&str; 7] = ["mm²", "mm", "%", "W", "sr", "°", "pixels"];

/// One number as the docs write it: `6,096`, `−0.2807`, `8.540e-4`; its value and the
/// decimals it shows (`16.12` shows 2; `8.540e-4` shows 7).
fn parse_number(s: &str) -> Option<(f64, i32)> {
    let s = s.trim().replace(',', "").replace('−', "-");
    let (mantissa, exp) = match s.split_once('e') {
        Some((m, e)) => (m.to_string(), e.parse::<i32>().ok()?),
        None => (s.clone(), 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len() as i32);
    Some((s.parse().ok()?, decimals - exp))
}

/// The number, or the parenthesised tuple `(0.1184, 0.08186, 0.02613)`, written just
/// before a marker (after stripping a unit): each value with the decimals it shows.
fn written_before(text: &str) -> Option<Vec<(f64, i32)>> {
    let mut t = text.trim_end();
    for unit in UNITS {
        if let Some(rest) = t.strip_suffix(unit) {
            t = rest.trim_end();
            break;
        }
    }
    if let Some(inner) = t.strip_suffix(')') {
        let open = inner.rfind('(')?;
        return inner[open + 1..].split(", ").map(parse_number).collect();
    }
    let start = t
        .char_indices()
        .rev()
        .find(|&(_, c)| !(c.is_ascii_digit() || ",.−-e".contains(c)))
        .map_or(0, |(i, c)| i + c.len_utf8());
    let s = t[start..]
        .trim_start_matches(',')
        .trim_end_matches(['.', ',']);
    Some(vec![parse_number(s)?])
}

/// Whether `measured` rounds to `shown` at the decimals the doc shows.
fn agrees(measured: f64, (shown, decimals): (f64, i32)) -> bool {
    let p = 10f64.powi(decimals);
    (measured * p).round() == (shown * p).round()
}

/// The text of the ```json block that a marker standing alone on its line (from `at` to
/// `end`, its closing `-->`) introduces: the doc shows that JSON value whole.
fn json_block_after(text: &str, at: usize, end: usize) -> Option<&str> {
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[end..].find('\n')? + end;
    if !text[line_start..at].trim().is_empty() || text[end + 3..line_end].trim() != "" {
        return None;
    }
    let rest = text[line_end + 1..].strip_prefix("```json\n")?;
    Some(&rest[..rest.find("```")?])
}

/// Whether the JSON `block` (one value, perhaps with the comma that followed it in its
/// file) is the value at the path `key` of `g`.
fn json_block_agrees(g: &Value, key: &str, block: &str) -> Result<(), String> {
    let shown: Value = serde_json::from_str(block.trim().trim_end_matches(','))
        .map_err(|e| format!("not JSON: {e}"))?;
    let v = key
        .split('.')
        .try_fold(g, child)
        .ok_or_else(|| format!("`{key}` names nothing"))?;
    if &shown == v {
        Ok(())
    } else {
        Err(format!("the doc shows {shown}, the command gives {v}"))
    }
}

/// Every number the five docs mark is what its command measures today, rounded to the
/// digits the doc shows; each doc keeps at least its floor of marked numbers.
#[test]
fn marked_numbers_in_the_docs_are_what_the_commands_measure() {
    let mut cache: HashMap<String, Value> = HashMap::new();
    let mut runs: HashMap<String, String> = HashMap::new();
    let mut wrong = Vec::new();
    let mut counts = Vec::new();
    for (doc, floor) in FLOORS {
        let text = std::fs::read_to_string(repo().join(doc)).unwrap();
        let mut n = 0;
        for (at, _) in text.match_indices(MARKER) {
            let end = text[at..].find("-->").expect("a closed marker") + at;
            let spec = text[at + MARKER.len()..end].trim();
            let (source, key) = spec.split_once(' ').expect("`SOURCE KEY`");
            if !cache.contains_key(source) {
                let g = source_json(source, &mut runs)
                    .unwrap_or_else(|| panic!("{doc}: no source `{source}` in SOURCES"));
                cache.insert(source.to_string(), g);
            }
            if let Some(block) = json_block_after(&text, at, end) {
                if let Err(e) = json_block_agrees(&cache[source], key, block) {
                    wrong.push(format!("{doc}: the JSON block after `{spec}`: {e}"));
                }
                n += 1;
                continue;
            }
            let Some(m) = measured(&cache[source], key) else {
                wrong.push(format!("{doc}: `{spec}` names no number"));
                continue;
            };
            let Some(shown) = written_before(&text[..at]) else {
                wrong.push(format!("{doc}: no number before `{spec}`"));
                continue;
            };
            let same = m.len() == shown.len() && m.iter().zip(&shown).all(|(&m, &s)| agrees(m, s));
            if !same {
                let shown: Vec<f64> = shown.iter().map(|s| s.0).collect();
                wrong.push(format!(
                    "{doc}: `{spec}` says {shown:?}, the command gives {m:?}"
                ));
            }
            n += 1;
        }
        counts.push((doc, n, floor));
    }
    for (args, dir) in &runs {
        if args.starts_with("dump") {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
    eprintln!("marked numbers checked per doc (doc, marked, floor): {counts:?}");
    assert!(wrong.is_empty(), "stale numbers: {wrong:#?}");
    let thin: Vec<_> = counts.iter().filter(|c| c.1 < c.2).collect();
    assert!(
        thin.is_empty(),
        "docs below their floor of marked numbers (doc, marked, floor): {thin:?}"
    );
}

/// The number parser reads the forms the docs write.
#[test]
fn marked_numbers_are_read_as_the_docs_write_them() {
    assert_eq!(written_before("had 6,096 "), Some(vec![(6096.0, 0)]));
    assert_eq!(written_before("r = 16.12 mm"), Some(vec![(16.12, 2)]));
    assert_eq!(written_before("(1.7 %"), Some(vec![(1.7, 1)]));
    assert_eq!(
        written_before("direct (0.1184, −0.08186, 8.540e-4)"),
        Some(vec![(0.1184, 4), (-0.08186, 5), (8.540e-4, 7)])
    );
    assert_eq!(
        written_before("Φ = (729,006, 514,593, 171,531) W"),
        Some(vec![(729006.0, 0), (514593.0, 0), (171531.0, 0)])
    );
    assert!(agrees(16.1249, (16.12, 2)) && !agrees(16.126, (16.12, 2)));
    let doc = "x\n<!--= s a.0 -->\n```json\n  {\"b\": [1.5, 2]},\n```\n";
    let at = doc.find(MARKER).unwrap();
    let block = json_block_after(doc, at, doc.find("-->").unwrap()).unwrap();
    let g: Value = serde_json::json!({"a": [{"b": [1.5, 2]}]});
    assert!(json_block_agrees(&g, "a.0", block).is_ok());
    assert!(json_block_agrees(&g, "a.1", block).is_err());
    let h: Value = serde_json::json!({"a": [{"b": [1.5, 3]}]});
    assert!(json_block_agrees(&h, "a.0", block).is_err());
    assert!(json_block_after("r = 4<!--= s k -->\n```json\n1\n```\n", 5, 15).is_none());
    assert!(agrees(0.00085404, (8.540e-4, 7)) && !agrees(0.0008544, (8.540e-4, 7)));
    let g: Value = serde_json::json!({"width": 2, "a": [{"b": [1.5, 2.5]}], "r": [0, 1, 2, 3],
        "summary": {"diffuse_hits": 4}});
    assert_eq!(measured(&g, "a.0.b"), Some(vec![1.5, 2.5]));
    assert_eq!(measured(&g, "a.0.b.1"), Some(vec![2.5]));
    assert_eq!(measured(&g, "r@1,1"), Some(vec![3.0]));
    assert_eq!(measured(&g, "r@1,1%"), Some(vec![75.0]));
    assert_eq!(measured(&g, "a.1"), None);
    assert_eq!(measured(&g, "r#"), Some(vec![4.0]));
    let l: Value = serde_json::json!({"l": [{"d": 1, "p": [0, 0]}, {"d": 2, "p": [1, 0]}, {"d": 1, "p": [0, 1]}]});
    assert_eq!(measured(&l, "l[d=1]#"), Some(vec![2.0]));
    assert_eq!(measured(&l, "l[p/1=0]#"), Some(vec![2.0]));
    assert_eq!(measured(&l, "l[d=3]#"), Some(vec![0.0]));
    let h: Value = serde_json::json!({"width": 1, "e": [[1, 2], [3, 4]]});
    assert_eq!(measured(&h, "e@0,1.1"), Some(vec![4.0]));
    let n: Value = serde_json::json!({"notes": ["255,213 photons are too many. 3 more"]});
    assert_eq!(measured(&n, "notes.0"), Some(vec![255213.0]));
}

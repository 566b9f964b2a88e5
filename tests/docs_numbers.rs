//! Numbers the docs state, re-measured: each check runs the command the docs name and
//! fails when a number in the prose is not what the command gives today, so a change of
//! defaults or of the renderer cannot leave a stale number behind. (Timings are not
//! checked here: they come from the benchmark examples and name their machine.)

use crate::common::{repo, temp_dir};
use serde_json::Value;
use std::process::Command;

/// `x` as the docs write it: four significant digits, no trailing zeros after a
/// whole number (40, not 40.00).
fn sig4(x: f64) -> String {
    if x == x.round() && x.abs() < 1e4 {
        return format!("{}", x as i64);
    }
    let digits = 4 - 1 - x.abs().log10().floor() as i32;
    format!("{:.*}", digits.max(0) as usize, x)
}

/// A whole number with thousands separators, as the docs write counts.
fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// docs/stages.md's table of the Cornell box's gather (stage 3) against
/// `photonscope dump scenes/cornell.json --final-gather 0 --stage gather`.
#[test]
fn stages_md_gather_table_is_what_the_dump_measures() {
    let dir = temp_dir("docs-numbers");
    let o = Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .current_dir(repo())
        .args([
            "dump",
            "scenes/cornell.json",
            "--final-gather",
            "0",
            "--stage",
            "gather",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let g: Value =
        serde_json::from_slice(&std::fs::read(dir.join("gather.json")).unwrap()).unwrap();
    let s = &g["global"]["summary"];
    let f = |v: &Value| v.as_f64().unwrap();
    let u = |v: &Value| v.as_u64().unwrap();
    let (hits, pixels) = (u(&g["summary"]["diffuse_hits"]), u(&g["summary"]["pixels"]));
    let pct = |n: u64| format!("{:.1} %", 100.0 * n as f64 / hits as f64);
    let rows = [
        format!(
            "| `summary.diffuse_hits` | {} of {} pixels.",
            thousands(hits),
            thousands(pixels)
        ),
        format!(
            "| `r` | from {} to {} mm, mean {} mm |",
            sig4(f(&s["r"]["min"])),
            sig4(f(&s["r"]["max"])),
            sig4(f(&s["r"]["mean"]))
        ),
        format!(
            "| `found` | from {} to {}, mean {} |",
            u(&s["found"]["min"]),
            u(&s["found"]["max"]),
            sig4(f(&s["found"]["mean"]))
        ),
        format!(
            "| `bound_n` | {} pixels ({}):",
            thousands(u(&s["bound_n"])),
            pct(u(&s["bound_n"]))
        ),
        format!(
            "| `bound_radius` | {} pixels ({}):",
            thousands(u(&s["bound_radius"])),
            pct(u(&s["bound_radius"]))
        ),
    ];
    let doc = std::fs::read_to_string(repo().join("docs/stages.md")).unwrap();
    let stale: Vec<&String> = rows.iter().filter(|r| !doc.contains(r.as_str())).collect();
    assert!(
        stale.is_empty(),
        "docs/stages.md lacks what the dump measures now: {stale:#?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The marker after a measured number in the docs: `40<!--= cornell global.summary.r.max -->`.
const MARKER: &str = "<!--=";

/// The docs whose marked numbers are re-measured.
const MARKED_DOCS: [&str; 5] = [
    "README.md",
    "docs/stages.md",
    "docs/figures.md",
    "docs/tutorial.md",
    "docs/web.md",
];

/// The command behind each source name a marker may give, run once: each writes a
/// gather.json whose numbers the markers name.
fn source_args(source: &str) -> Option<&'static [&'static str]> {
    Some(match source {
        "cornell" => &["scenes/cornell.json", "--final-gather", "0"],
        "cornell-seed" => &[
            "scenes/cornell.json",
            "--final-gather",
            "0",
            "--method",
            "seed",
        ],
        "caustic" => &["scenes/caustic.json"],
        _ => return None,
    })
}

/// `photonscope dump ARGS --stage gather`'s gather.json.
fn gather_json(args: &[&str]) -> Value {
    let dir = temp_dir("docs-marked");
    let o = Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .current_dir(repo())
        .arg("dump")
        .args(args)
        .args(["--stage", "gather", "--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let g = serde_json::from_slice(&std::fs::read(dir.join("gather.json")).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    g
}

/// The value a marker's key names in gather.json `g`: a path of fields
/// (`global.summary.r.mean`), a per-pixel array at a pixel (`global.r@256,200`), or
/// either with `%` after it: its share of the pixels with a diffuse hit, in per cent.
fn measured(g: &Value, key: &str) -> Option<f64> {
    let (key, percent) = match key.strip_suffix('%') {
        Some(k) => (k, true),
        None => (key, false),
    };
    let (path, at) = match key.split_once('@') {
        Some((p, xy)) => {
            let (x, y) = xy.split_once(',')?;
            let w = g["width"].as_u64()?;
            (p, Some(y.parse::<u64>().ok()? * w + x.parse::<u64>().ok()?))
        }
        None => (key, None),
    };
    let mut v = g;
    for field in path.split('.') {
        v = v.get(field)?;
    }
    if let Some(i) = at {
        v = v.get(i as usize)?;
    }
    let x = v.as_f64()?;
    Some(if percent {
        100.0 * x / g["summary"]["diffuse_hits"].as_f64()?
    } else {
        x
    })
}

/// The number written just before a marker (after stripping a unit): its value and the
/// decimals it shows. `6,096` is 6096 with 0 decimals, `16.12 mm` 16.12 with 2.
fn written_before(text: &str) -> Option<(f64, usize)> {
    let t = text.trim_end();
    let t = t
        .strip_suffix("mm")
        .or_else(|| t.strip_suffix('%'))
        .unwrap_or(t)
        .trim_end();
    let start = t
        .rfind(|c: char| !(c.is_ascii_digit() || c == ',' || c == '.'))
        .map_or(0, |i| i + t[i..].chars().next().map_or(1, char::len_utf8));
    let s = t[start..].trim_end_matches('.').replace(',', "");
    let decimals = s.split_once('.').map_or(0, |(_, d)| d.len());
    Some((s.parse().ok()?, decimals))
}

/// Every number the five docs mark is what its command measures today, rounded to the
/// digits the doc shows (issue 19 part 7). Returns how many were checked per doc.
#[test]
fn marked_numbers_in_the_docs_are_what_the_commands_measure() {
    let mut cache: std::collections::HashMap<String, Value> = Default::default();
    let mut wrong = Vec::new();
    let mut counts = Vec::new();
    for doc in MARKED_DOCS {
        let text = std::fs::read_to_string(repo().join(doc)).unwrap();
        let mut n = 0;
        for (at, _) in text.match_indices(MARKER) {
            let end = text[at..].find("-->").expect("a closed marker") + at;
            let spec = text[at + MARKER.len()..end].trim();
            let (source, key) = spec.split_once(' ').expect("`SOURCE KEY`");
            let args = source_args(source).unwrap_or_else(|| panic!("{doc}: no source `{source}`"));
            let g = cache
                .entry(source.to_string())
                .or_insert_with(|| gather_json(args));
            let m = measured(g, key).unwrap_or_else(|| panic!("{doc}: `{spec}` names no number"));
            let (shown, decimals) = written_before(&text[..at])
                .unwrap_or_else(|| panic!("{doc}: no number before `{spec}`"));
            let p = 10f64.powi(decimals as i32);
            if ((m * p).round() - (shown * p).round()).abs() > 0.0 {
                wrong.push(format!(
                    "{doc}: `{spec}` says {shown}, the command gives {m}"
                ));
            }
            n += 1;
        }
        counts.push((doc, n));
    }
    assert!(wrong.is_empty(), "stale numbers: {wrong:#?}");
    let total: usize = counts.iter().map(|c| c.1).sum();
    assert!(total >= 20, "the docs mark {total} numbers: {counts:?}");
    eprintln!("marked numbers checked: {counts:?}");
}

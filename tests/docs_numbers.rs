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

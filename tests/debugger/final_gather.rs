//! Final gathering explained: an edge pixel's sub-samples, and Jensen's gather beside the final gather with origins that add up.

use super::*;

/// An edge pixel's explanation says how many sub-samples its value is the mean of, and
/// that they read the irradiance cache only where the run has one: without final
/// gathering each sub-sample is shaded in full (it once said "read the irradiance
/// cache" there too, and "1 sample per pixel" alone).
#[test]
fn an_edge_pixel_says_what_its_sub_samples_do() {
    let run = |extra: &[&str]| {
        let out = crate::common::cli()
            .current_dir(crate::common::repo())
            .args(["explain", "scenes/cornell.json", "--pixel", "264,300"])
            .args(["--photons", "3000", "--rows", "1"])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let text = run(&["--final-gather", "0"]);
    assert!(
        text.lines()
            .next()
            .unwrap()
            .ends_with("1 sample per pixel (this edge pixel: 16 sub-samples)"),
        "{text}"
    );
    assert!(text.contains("16 stratified sub-samples, each shaded in full as below"));
    assert!(!text.contains("read the irradiance cache"), "{text}");
}

/// The shares of every origins table in `v` (a `rows` list with `share` triples),
/// checked to add up to 1 per channel where the table brings light in that channel,
/// and the rows' counts (`count`) to add up to `total`. Returns the tables checked.
fn origins_add_up(rows: &serde_json::Value, count: &str, total: u64, what: &str) -> usize {
    let rows = rows.as_array().unwrap();
    assert!(!rows.is_empty(), "{what}: no rows");
    let n: u64 = rows.iter().map(|r| r[count].as_u64().unwrap()).sum();
    assert_eq!(
        n, total,
        "{what}: the rows' {count} add up to {n}, not {total}"
    );
    for c in 0..3 {
        let s: f64 = rows.iter().map(|r| r["share"][c].as_f64().unwrap()).sum();
        let sum: f64 = rows.iter().map(|r| r["sum"][c].as_f64().unwrap()).sum();
        // Each share is rounded to 4 significant digits.
        if sum > 0.0 {
            assert!(
                (s - 1.0).abs() < 2e-3,
                "{what}: channel {c}'s shares add up to {s}"
            );
        } else {
            assert_eq!(s, 0.0, "{what}: channel {c} brings nothing but has shares");
        }
    }
    1
}

/// Issue 31 parts 1 and 2: at the defaults (final gathering through the irradiance
/// cache), explain shows beside final gathering the global map's own gather at the same
/// point, which is exactly the search `--final-gather 0` makes and explains there (its
/// photons, formula and origins); the ratio and the coverage are in the model; every
/// origins table (the gathered photons by sender, the final-gather rays by surface)
/// adds up to its photons or rays and to 1 per channel.
#[test]
fn jensen_gather_beside_final_gathering_is_what_final_gather_0_reads() {
    use photonscope::explain_answer;
    let (sc, mut settings) = shipped("cornell.json");
    small(&mut settings);
    settings.photons.global = 20_000;
    let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    let ctx = Context::new(&sc, &settings, &maps);
    let mut direct = settings.clone();
    direct.photons.final_gather = 0;
    let dctx = Context::new(&sc, &direct, &maps);
    let (mut gathers, mut tables) = (0, 0);
    // A floor pixel near the red wall (its disc 73% on the floor), one in the floor's
    // open middle, a red-wall pixel and an edge pixel of the tall block (16 sub-samples).
    for (x, y) in [(12, 44), (14, 45), (10, 40), (32, 30)] {
        let a = serde_json::to_value(explain_answer(&ctx, (x, y), 0).unwrap()).unwrap();
        let d = serde_json::to_value(explain_answer(&dctx, (x, y), 0).unwrap()).unwrap();
        assert_eq!(a["samples"], d["samples"], "pixel {x},{y}");
        let globals: Vec<serde_json::Value> = d["events"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["event"] == "gather" && s["map"] == "global")
            .map(|s| {
                let mut g = s.clone();
                let o = g.as_object_mut().unwrap();
                for k in ["event", "indent", "text"] {
                    o.remove(k);
                }
                g
            })
            .collect();
        let jensen = a["jensen_gathers"].as_array().unwrap();
        assert!(
            !jensen.is_empty(),
            "pixel {x},{y}: no Jensen gather at the defaults"
        );
        assert_eq!(jensen.len(), globals.len(), "pixel {x},{y}");
        let indirect: Vec<&serde_json::Value> = a["events"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["event"] == "diffuse")
            .map(|s| &s["indirect"])
            .collect();
        for (k, (j, g)) in jensen.iter().zip(&globals).enumerate() {
            assert_eq!(&j["gather"], g, "pixel {x},{y}: Jensen gather {k}");
            assert_eq!(j["global_map"], g["estimate"]);
            assert_eq!(
                &j["final_gather"], indirect[k],
                "the pixel's own indirect light"
            );
            for c in 0..3 {
                let (gl, fg) = (
                    j["global_map"][c].as_f64().unwrap(),
                    j["final_gather"][c].as_f64().unwrap(),
                );
                let ratio = j["ratio"][c].as_f64().unwrap();
                assert!(
                    (ratio - gl / fg).abs() <= 1e-3 * ratio.abs(),
                    "{ratio} {gl} {fg}"
                );
            }
            let cov = j["coverage"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&cov), "coverage {cov}");
            let r = j["gather"]["r"].to_string();
            assert!(j["reason"].as_str().unwrap().contains(&format!("r = {r}")));
            let found = j["gather"]["found"].as_u64().unwrap();
            let rows = &j["gather"]["origins"]["rows"];
            tables += origins_add_up(rows, "photons", found, "Jensen gather's photons");
            gathers += 1;
        }
        for r in a["cache_records_made"]
            .as_array()
            .unwrap()
            .iter()
            .chain(a["cache_records_used"].as_array().unwrap())
        {
            let rays = r["rays"].as_array().unwrap().len() as u64;
            tables += origins_add_up(&r["origins"]["rows"], "rays", rays, "a record's rays");
            for ray in r["rays"].as_array().unwrap() {
                let reached = ray["reached"].as_str().unwrap();
                if ray["surface"].as_i64().unwrap() >= 0 {
                    assert!(reached.contains("object") || reached.contains("light"));
                }
            }
        }
    }
    assert!(
        gathers >= 3 && tables >= 4,
        "{gathers} gathers, {tables} tables"
    );
}

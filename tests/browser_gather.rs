//! Issue 31 in the browser: at the defaults (final gathering through the irradiance
//! cache) a clicked pixel shows the gather it uses first, then the global map read
//! directly at the same point (what `--final-gather 0` would read), each with its table
//! of where the light came from, rendered from explain --json's fields.

use crate::browser::{open, panel_radiance, point_of};
use crate::http::cli;
use serde_json::Value;

/// The default page, a floor pixel beside the red wall: the record's gather card, then
/// the Jensen gather card with explain's numbers, and both origin tables with
/// explain's rows.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_global_gather_is_shown_second_with_the_origins() {
    let size = ["--width", "128", "--height", "128"];
    let p = open(&size);
    let d = &p.d;
    let (x, y) = (16, 112);
    let (cx, cy) = point_of(d, x as f64, y as f64);
    d.click_at(cx, cy);
    let _ = panel_radiance(d, 1);
    let pixel = format!("{x},{y}");
    let mut args = vec![
        "explain",
        "scenes/cornell.json",
        "--pixel",
        &pixel,
        "--json",
    ];
    args.extend(size);
    let e: Value = serde_json::from_slice(&cli(&args)).unwrap();
    let jensen = &e["jensen_gathers"][0];
    assert!(jensen.is_object(), "no Jensen gather at pixel {x},{y}: {e}");
    d.wait(
        "the Jensen gather card",
        "return document.getElementById('jensen-gather-0') !== null",
    );
    // The card titles in order: the gather the pixel uses just before the global map's.
    let titles = d.script(
        "return [...document.querySelectorAll('#explain-body .card h3')].map((h) => h.textContent)",
    );
    let titles: Vec<&str> = titles
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect();
    let at = titles
        .iter()
        .position(|t| t.contains("what --final-gather 0 would read"))
        .unwrap_or_else(|| panic!("no global-map card: {titles:?}"));
    assert!(
        at > 0 && titles[at - 1].contains("what this pixel uses"),
        "{titles:?}"
    );
    let first = titles.iter().position(|t| t.contains("gather")).unwrap();
    assert!(first < at, "{titles:?}");
    // The card shows explain's sentences (its numbers) and its origins, row by row.
    let text = d.script("return document.getElementById('jensen-gather-0').textContent");
    let text = text.as_str().unwrap();
    for line in jensen["text"].as_array().unwrap() {
        let line = line.as_str().unwrap().trim();
        assert!(text.contains(line), "the card lacks `{line}`: {text}");
    }
    let rows = d.script(
        "return [...document.querySelectorAll('#jensen-origins-0 tr')].slice(1).map((r) => r.children[0].textContent + ' | ' + r.children[1].textContent)",
    );
    let want: Vec<String> = jensen["gather"]["origins"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            format!(
                "{} | {}",
                r["sent_by"].as_str().unwrap(),
                r["path"].as_str().unwrap()
            )
        })
        .collect();
    let shown: Vec<String> = rows
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap().to_string())
        .collect();
    assert_eq!(shown, want);
    let record = e["cache_records_used"]
        .as_array()
        .unwrap()
        .iter()
        .chain(e["cache_records_made"].as_array().unwrap())
        .next()
        .expect("a record's gather");
    let id = format!("fg-origins-{}", record["record"]);
    let n = d.script(&format!(
        "const t = document.getElementById('{id}'); return t ? t.querySelectorAll('tr').length - 1 : -1"
    ));
    assert_eq!(
        n.as_u64(),
        Some(record["origins"]["rows"].as_array().unwrap().len() as u64),
        "the rays' origins table"
    );
    // The gather marks over the picture name Jensen's gather as not in the pixel, with
    // explain's photon count, and list no empty kind of mark.
    let photons = jensen["gather"]["found"].as_u64().unwrap();
    let legend = d.wait(
        "the marks' legend",
        "const t = document.getElementById('marks-legend').textContent; return t.includes('photons of') ? t : null",
    );
    let legend = legend.as_str().unwrap();
    assert!(
        legend.contains(&format!("{photons} photons of Jensen's gather"))
            && legend.contains("not in the pixel"),
        "{legend}"
    );
    // Final gathering answers this pixel: no map gather of its own, so no line for one.
    assert!(
        !legend.contains("photons used"),
        "an empty kind of mark is listed: {legend}"
    );
}

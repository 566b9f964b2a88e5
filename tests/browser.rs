//! The page in a real browser: Debian's headless Chromium driven through chromedriver
//! with the W3C WebDriver protocol (plain JSON over HTTP, spoken with the tests' own
//! small client, so no WebDriver crate and its async stack is needed). It clicks pixel
//! (100, 470) of the Cornell box and compares the panel's radiance with
//! `explain --json`, toggles the kd-tree layer, steps the search, follows a photon,
//! changes n and renders again, and saves screenshots into docs/ (web-*.png).
//!
//! Ignored by `cargo test` (it needs the packages chromium and chromium-driver);
//! `.ci/run` installs them and runs it.

use crate::http::{cli, raw, Server};
use serde_json::{json, Value};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The key under which WebDriver returns an element reference.
const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

struct Driver {
    child: Child,
    addr: String,
    session: String,
}

impl Drop for Driver {
    fn drop(&mut self) {
        // Ending the session closes Chromium; a failure here must not panic in a drop.
        let (addr, path) = (self.addr.clone(), format!("/session/{}", self.session));
        let _ =
            std::panic::catch_unwind(move || raw(&addr, "DELETE", &path, Some(&addr), &[], b""));
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

impl Driver {
    fn start() -> Driver {
        let port = free_port();
        let child = Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver is not installed (apt-get install chromium chromium-driver)");
        let addr = format!("127.0.0.1:{port}");
        let t = Instant::now();
        while std::net::TcpStream::connect(&addr).is_err() {
            assert!(
                t.elapsed() < Duration::from_secs(20),
                "chromedriver did not start"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let mut d = Driver {
            child,
            addr,
            session: String::new(),
        };
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into()),
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                         "--window-size=1500,1000", "--hide-scrollbars", "--force-device-scale-factor=1"]
            }
        }}});
        let v = d.call("POST", "/session", Some(caps));
        d.session = v["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {v}"))
            .to_string();
        d
    }

    /// One WebDriver command; returns its `value`.
    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let body = body.map(|b| b.to_string()).unwrap_or_default();
        let path = if path == "/session" {
            path.to_string()
        } else {
            format!("/session/{}{path}", self.session)
        };
        let a = raw(
            &self.addr,
            method,
            &path,
            Some(&self.addr),
            &[("Content-Type", "application/json")],
            body.as_bytes(),
        );
        let v = a.json();
        assert_eq!(a.status, 200, "{method} {path}: {v}");
        v["value"].clone()
    }

    fn script(&self, js: &str) -> Value {
        self.call(
            "POST",
            "/execute/sync",
            Some(json!({"script": js, "args": []})),
        )
    }

    /// Waits until `js` returns something truthy, and returns it.
    fn wait(&self, what: &str, js: &str) -> Value {
        let t = Instant::now();
        loop {
            let v = self.script(js);
            if !(v.is_null() || v == json!(false) || v == json!("")) {
                return v;
            }
            assert!(
                t.elapsed() < Duration::from_secs(120),
                "timed out waiting for {what}"
            );
            std::thread::sleep(Duration::from_millis(150));
        }
    }

    fn element(&self, css: &str) -> String {
        let v = self.call(
            "POST",
            "/element",
            Some(json!({"using": "css selector", "value": css})),
        );
        v[ELEMENT]
            .as_str()
            .unwrap_or_else(|| panic!("{css}: {v}"))
            .to_string()
    }

    fn click(&self, css: &str) {
        let e = self.element(css);
        self.call("POST", &format!("/element/{e}/click"), Some(json!({})));
    }

    fn type_into(&self, css: &str, text: &str) {
        let e = self.element(css);
        self.call("POST", &format!("/element/{e}/clear"), Some(json!({})));
        self.call(
            "POST",
            &format!("/element/{e}/value"),
            Some(json!({"text": text})),
        );
    }

    /// A real mouse click at viewport point (x, y).
    fn click_at(&self, x: i64, y: i64) {
        self.call(
            "POST",
            "/actions",
            Some(json!({"actions": [{
            "type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
            "actions": [
                {"type": "pointerMove", "duration": 0, "origin": "viewport", "x": x, "y": y},
                {"type": "pointerDown", "button": 0},
                {"type": "pointerUp", "button": 0}
            ]}]})),
        );
    }

    fn screenshot(&self, name: &str) {
        let b64 = self.call("GET", "/screenshot", None);
        let png = base64_decode(b64.as_str().unwrap());
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("docs")
            .join(name);
        std::fs::write(&path, png).unwrap();
    }
}

fn base64_decode(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    };
    let bytes: Vec<u8> = s
        .bytes()
        .filter(|c| !c.is_ascii_whitespace() && *c != b'=')
        .collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (i, c) in chunk.iter().enumerate() {
            n |= (val(*c) as u32) << (18 - 6 * i);
        }
        let b = n.to_be_bytes();
        out.extend_from_slice(&b[1..chunk.len()]);
    }
    out
}

fn radiance_of(json: &[u8]) -> Vec<f64> {
    let v: Value = serde_json::from_slice(json).unwrap();
    v["radiance"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_f64().unwrap())
        .collect()
}

/// The panel's radiance, once it shows run `run`.
fn panel_radiance(d: &Driver, run: u64) -> Vec<f64> {
    let text = d.wait(
        "the pixel panel",
        &format!(
            "const h = document.querySelector('#pixel-panel h2'); const r = document.getElementById('pixel-radiance');
             return h && h.textContent.includes('run {run}') && r ? r.dataset.radiance : null;"
        ),
    );
    serde_json::from_str::<Vec<f64>>(text.as_str().unwrap()).unwrap()
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_page_in_headless_chromium() {
    // Without final gathering (the shipped scenes' default) the eye pass searches the
    // global map at pixel (100, 470), so the panel has a photon table and a gather disc.
    let server = Server::start(&["scenes/cornell.json", "--final-gather", "0"]);
    server.wait_for_run(1);
    let d = Driver::start();
    d.call(
        "POST",
        "/url",
        Some(json!({"url": format!("http://{}/", server.addr)})),
    );
    d.wait("the first run on the page", "return document.getElementById('runinfo').textContent.includes('run 1') && document.getElementById('picture').width === 512");
    d.screenshot("web-page.png");

    // Click pixel (100, 470): the panel shows explain --json's radiance.
    let rect = d.script("const r = document.getElementById('picture').getBoundingClientRect(); return [r.left, r.top, r.width / 512];");
    let (left, top, zoom) = (
        rect[0].as_f64().unwrap(),
        rect[1].as_f64().unwrap(),
        rect[2].as_f64().unwrap(),
    );
    let at = |x: f64, y: f64| {
        (
            (left + (x + 0.5) * zoom).floor() as i64,
            (top + (y + 0.5) * zoom).floor() as i64,
        )
    };
    let (cx, cy) = at(100.0, 470.0);
    d.click_at(cx, cy);
    let shown = panel_radiance(&d, 1);
    let cmd = cli(&[
        "explain",
        "scenes/cornell.json",
        "--pixel",
        "100,470",
        "--final-gather",
        "0",
        "--json",
    ]);
    assert_eq!(
        shown,
        radiance_of(&cmd),
        "the panel's radiance is not explain's"
    );
    let header = d.script("return document.querySelector('#pixel-panel h2').textContent");
    assert_eq!(header, json!("Pixel 100,470 · run 1"));
    d.wait("the gather marks", "const g = document.getElementById('mark-gather-img'); return !g.hidden && g.complete && g.naturalWidth > 0");
    d.screenshot("web-pixel.png");

    // The wheel zooms in at the cursor, to single pixels: the readout names the pixel.
    d.call("POST", "/actions", Some(json!({"actions": [{
        "type": "wheel", "id": "wheel", "actions": [
            {"type": "scroll", "x": cx, "y": cy, "deltaX": 0, "deltaY": -100, "duration": 0, "origin": "viewport"},
            {"type": "pause", "duration": 100},
            {"type": "scroll", "x": cx, "y": cy, "deltaX": 0, "deltaY": -100, "duration": 0, "origin": "viewport"},
            {"type": "pause", "duration": 100},
            {"type": "scroll", "x": cx, "y": cy, "deltaX": 0, "deltaY": -100, "duration": 0, "origin": "viewport"}
        ]}]})));
    d.call("POST", "/actions", Some(json!({"actions": [{
        "type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
        "actions": [{"type": "pointerMove", "duration": 0, "origin": "viewport", "x": cx + 1, "y": cy + 1}]}]})));
    let readout = d.wait("the cursor readout", "const t = document.getElementById('cursor').textContent; return t.startsWith('pixel') ? t : null");
    assert!(
        readout.as_str().unwrap().starts_with("pixel 100,470 "),
        "{readout}"
    );
    d.screenshot("web-zoom.png");
    d.click("#zoom-fit");

    // The kd-tree layer.
    d.click("#layer-kdtree");
    d.wait("the kd-tree overlay", "const o = document.getElementById('overlay'); return !o.hidden && o.src.includes('kdtree.png') && o.complete && o.naturalWidth > 0");
    d.screenshot("web-kdtree.png");

    // Three steps of the search: the panel describes query's third step.
    d.wait(
        "the search",
        "return document.getElementById('step-out').textContent.startsWith('0 /')",
    );
    for _ in 0..3 {
        d.click("#step-next");
    }
    d.wait("step 3", "const i = document.getElementById('step-img'); return document.getElementById('step-out').textContent.startsWith('3 /') && i.complete && i.naturalWidth > 0 && i.src.includes('step=3')");
    let q: Value = serde_json::from_slice(&cli(&[
        "query",
        "scenes/cornell.json",
        "--pixel",
        "100,470",
        "--final-gather",
        "0",
        "--json",
    ]))
    .unwrap();
    // The panel's sentence of each step is the query model's, number for number.
    let step_text = || {
        d.script("return document.getElementById('step-text').textContent")
            .as_str()
            .unwrap()
            .to_string()
    };
    let third = &q["steps"][2];
    assert_eq!(
        step_text(),
        third["text"].as_str().unwrap().trim(),
        "step 3"
    );
    // A prune step shows the distance bound the search compared (the page once read
    // a key no answer has and printed "undefined").
    let prune = q["steps"]
        .as_array()
        .unwrap()
        .iter()
        .position(|s| s["step"] == "prune")
        .expect("the search prunes a subtree");
    d.script(&format!(
        "const s = document.getElementById('step'); s.value = '{}'; s.dispatchEvent(new Event('input'));",
        prune + 1
    ));
    let text = step_text();
    assert_eq!(text, q["steps"][prune]["text"].as_str().unwrap().trim());
    assert!(
        !text.contains("undefined") && text.contains("distance²"),
        "{text}"
    );
    let bound = q["steps"][prune]["bound_d2"].as_f64().unwrap();
    assert!(
        text.contains(&format!("{}", bound.round() as i64))
            || text.contains(&format!("{bound:.1}"))
            || text.contains(&format!("{bound:.3}")),
        "{text} does not show bound_d2 {bound}"
    );
    // The gather card's eviction count is explain's.
    let e: Value = serde_json::from_slice(&cli(&[
        "explain",
        "scenes/cornell.json",
        "--pixel",
        "100,470",
        "--final-gather",
        "0",
        "--json",
    ]))
    .unwrap();
    let gather = e["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["event"] == "gather" && v["map"] == "global")
        .expect("a global gather at the pixel");
    let refused = d.script("return document.getElementById('gather-refused-global').textContent");
    assert!(
        refused
            .as_str()
            .unwrap()
            .contains(&format!("{} pushed out", gather["evicted"])),
        "{refused} vs evicted {}",
        gather["evicted"]
    );
    d.script("document.getElementById('search-panel').scrollIntoView()");
    d.screenshot("web-search.png");

    // Follow the nearest gathered photon from the panel's table.
    d.click("#layer-photons");
    d.click("#explain-panel tr.click");
    d.wait("the photon panel", "return !document.getElementById('photon-panel').hidden && document.querySelector('#photon-body table')");
    d.wait("the path marks", "const p = document.getElementById('mark-path-img'); return !p.hidden && p.complete && p.naturalWidth > 0");
    d.script("document.getElementById('photon-panel').scrollIntoView()");
    d.screenshot("web-photon.png");

    // An invalid n is refused with the command line's message next to its field.
    d.click("#layer-render");
    d.type_into("#f-gather", "0");
    d.click("#render-button");
    let err = d.wait(
        "the field's message",
        "return document.getElementById('err-gather').textContent",
    );
    assert!(err.as_str().unwrap().contains("--gather"), "{err}");
    d.screenshot("web-invalid.png");

    // Change n and render again: the panel follows, with explain's radiance at n = 30.
    d.type_into("#f-gather", "30");
    d.click("#render-button");
    let shown = panel_radiance(&d, 2);
    let cmd = cli(&[
        "explain",
        "scenes/cornell.json",
        "--pixel",
        "100,470",
        "--gather",
        "30",
        "--final-gather",
        "0",
        "--json",
    ]);
    assert_eq!(
        shown,
        radiance_of(&cmd),
        "after the re-render the panel's radiance is not explain's"
    );
    d.wait(
        "the timings",
        "return document.getElementById('timings').textContent.includes('run 2')",
    );
    d.script("document.getElementById('timings').scrollIntoView(); document.getElementById('pixel-panel').scrollIntoView()");
    d.screenshot("web-rerender.png");
    d.click("#layer-diff");
    d.wait(
        "the difference view",
        "return document.getElementById('legend').textContent.includes('run 1')",
    );
    d.screenshot("web-diff.png");
    // With a cone filter the estimate is multiplied by the filter's normalisation: the
    // card shows explain's formula, line for line.
    d.click("#layer-render");
    d.script("document.getElementById('f-filter').value = 'cone'");
    d.click("#render-button");
    let _ = panel_radiance(&d, 3);
    let e: Value = serde_json::from_slice(&cli(&[
        "explain",
        "scenes/cornell.json",
        "--pixel",
        "100,470",
        "--gather",
        "30",
        "--filter",
        "cone",
        "--final-gather",
        "0",
        "--json",
    ]))
    .unwrap();
    let gather = e["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["event"] == "gather" && v["map"] == "global")
        .expect("a global gather at the pixel");
    let lines: Vec<&str> = gather["formula"]["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    assert!(
        lines.iter().any(|l| l.contains("filter normalisation")),
        "{lines:?}"
    );
    let shown = d.wait("the cone formula", "const f = document.getElementById('gather-formula-global'); return f && f.textContent.includes('filter') ? f.textContent : null");
    assert_eq!(shown.as_str().unwrap(), lines.join("\n"));
}

/// At the defaults (final gathering through the irradiance cache), a click on a floor
/// pixel shows the gather of the lookup's heaviest record with its rays by outcome, the
/// counts explain --json gives, and explain --out's final-gather.png and
/// cache-lookup.png, drawn by the server.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn final_gathering_shown_at_the_defaults() {
    let size = ["--width", "128", "--height", "128"];
    let mut args = vec!["scenes/cornell.json"];
    args.extend(size);
    let server = Server::start(&args);
    server.wait_for_run(1);
    let d = Driver::start();
    d.call(
        "POST",
        "/url",
        Some(json!({"url": format!("http://{}/", server.addr)})),
    );
    d.wait("the first run on the page", "return document.getElementById('runinfo').textContent.includes('run 1') && document.getElementById('picture').width === 128");
    let rect = d.script("const r = document.getElementById('picture').getBoundingClientRect(); return [r.left, r.top, r.width / 128];");
    let (left, top, zoom) = (
        rect[0].as_f64().unwrap(),
        rect[1].as_f64().unwrap(),
        rect[2].as_f64().unwrap(),
    );
    d.click_at(
        (left + 25.5 * zoom).floor() as i64,
        (top + 117.5 * zoom).floor() as i64,
    );
    let _ = panel_radiance(&d, 1);
    let mut explain = vec![
        "explain",
        "scenes/cornell.json",
        "--pixel",
        "25,117",
        "--json",
    ];
    explain.extend(size);
    let e: Value = serde_json::from_slice(&cli(&explain)).unwrap();
    let records: Vec<&Value> = ["cache_records_used", "cache_records_made"]
        .iter()
        .flat_map(|k| e[*k].as_array().unwrap())
        .collect();
    let first = records
        .first()
        .expect("a cache record's gather at the pixel");
    let counts: Vec<u64> = first["outcomes"]["outcomes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["rays"].as_u64().unwrap())
        .collect();
    // The counts add up to the rays, and the page shows explain's counts.
    assert_eq!(
        counts.iter().sum::<u64>(),
        first["outcomes"]["rays"].as_u64().unwrap()
    );
    let shown = d.wait(
        "the record's gather",
        "const g = document.querySelector('.gather-outcomes'); return g ? g.dataset.counts : null",
    );
    let shown: Vec<u64> = serde_json::from_str(shown.as_str().unwrap()).unwrap();
    assert_eq!(shown, counts);
    let text = d.script("return document.querySelector('.gather-outcomes').textContent");
    let sentence = first["outcomes"]["text"].as_str().unwrap();
    assert!(text.as_str().unwrap().contains(sentence), "{text}");
    for id in ["final-gather-img", "cache-lookup-img"] {
        d.wait(
            id,
            &format!("const i = document.getElementById('{id}'); return i && i.complete && i.naturalWidth > 0"),
        );
    }
}

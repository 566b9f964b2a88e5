//! `photonscope serve`: every API endpoint over real HTTP against a server on port 0.
//! The debugging answers must be the commands' own bytes (`explain`, `trace`, `query`
//! --json; `dump`'s pictures), the settings panel must validate as the command line
//! does, and hostile requests must get a 4xx without hurting the server.

use crate::common::temp_dir;
use crate::http::{cli, cli_error, Server};
use crate::serve_schema::{get, post_json, raw};
use serde_json::json;

/// A small Cornell box: quick to build, big enough for every picture.
pub(crate) const SMALL: [&str; 7] = [
    "scenes/cornell.json",
    "--width",
    "96",
    "--height",
    "80",
    "--photons",
    "20000",
];

pub(crate) fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

pub(crate) fn with<'a>(base: &[&'a str], more: &[&'a str]) -> Vec<&'a str> {
    base.iter().chain(more).copied().collect()
}

#[test]
fn the_page_and_its_files_are_served() {
    let s = Server::start(&SMALL);
    assert!(
        s.first_line
            .starts_with("photonscope: serving scenes/cornell.json at http://127.0.0.1:"),
        "{}",
        s.first_line
    );
    let page = get(&s.addr, "/");
    assert_eq!(page.status, 200);
    assert!(page.text().contains("<html") && page.text().contains("/app.js"));
    assert!(page
        .header("content-security-policy")
        .unwrap()
        .contains("default-src 'self'"));
    let js = get(&s.addr, "/app.js");
    assert_eq!(js.status, 200);
    assert!(js
        .header("content-type")
        .unwrap()
        .starts_with("text/javascript"));
    assert!(js.text().contains("/api/explain"));
    assert_eq!(get(&s.addr, "/style.css").status, 200);
}

#[test]
fn the_form_offers_every_method_and_both_search_orders() {
    let s = Server::start(&SMALL);
    let info = get(&s.addr, "/api/info").json();
    let names = |k: &str| -> Vec<String> {
        info["choices"][k]
            .as_array()
            .unwrap_or_else(|| panic!("no choices for {k}: {info}"))
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect()
    };
    let methods: Vec<String> = photonscope::METHODS
        .iter()
        .map(|m| m.name().to_string())
        .collect();
    assert_eq!(methods.len(), 5);
    assert_eq!(names("method"), methods);
    assert_eq!(names("order"), ["renderer", "book"]);
    assert_eq!(names("estimator"), ["jensen", "unbiased"]);
    assert_eq!(names("filter"), ["none", "cone", "gaussian"]);
    let fields: Vec<&str> = info["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for f in ["method", "estimator", "filter", "gather", "radius", "width"] {
        assert!(fields.contains(&f), "the form lacks {f}: {fields:?}");
    }
    for f in &fields {
        assert!(info["labels"][f].is_string(), "{f} has no label");
    }
    // The page builds its selects from these choices (the method field and the search
    // order), not from lists of its own.
    let js = get(&s.addr, "/app.js").text();
    assert!(js.contains("CHOICES[name]") && js.contains("CHOICES.order"));
    let html = get(&s.addr, "/").text();
    assert!(
        html.contains(r#"<select id="search-order""#) && !html.contains(r#"<option value="book">"#)
    );
}

#[test]
fn api_answers_are_the_commands_own_bytes() {
    let s = Server::start(&SMALL);
    s.wait_for_run(1);
    // explain, query and trace: byte for byte what the commands print.
    for (x, y) in [(20, 70), (48, 40), (90, 5)] {
        let api = get(&s.addr, &format!("/api/explain?x={x}&y={y}"));
        assert_eq!(api.status, 200, "{}", api.text());
        let pixel = format!("{x},{y}");
        let cmd = cli(&with(
            &["explain"],
            &with(&SMALL, &["--pixel", &pixel, "--json"]),
        ));
        assert!(
            api.body == cmd,
            "explain {pixel} differs from the command's JSON"
        );
        crate::schema::assert_valid_text("explain.schema.json", &api.text());
    }
    let api = get(&s.addr, "/api/query?x=20&y=70&map=global");
    let cmd = cli(&with(
        &["query"],
        &with(&SMALL, &["--pixel", "20,70", "--json"]),
    ));
    assert!(api.body == cmd, "query differs: {}", api.text());
    crate::schema::assert_valid_text("query.schema.json", &api.text());
    let api = get(&s.addr, "/api/query?x=20&y=70&map=global&order=book");
    let cmd = cli(&with(
        &["query"],
        &with(&SMALL, &["--pixel", "20,70", "--json", "--order", "book"]),
    ));
    assert!(
        api.body == cmd,
        "query --order book differs: {}",
        api.text()
    );
    let api = get(&s.addr, "/api/trace?photon=17&map=global");
    let cmd = cli(&with(
        &["trace"],
        &with(&SMALL, &["--photon", "17", "--json"]),
    ));
    assert!(api.body == cmd, "trace differs: {}", api.text());
    crate::schema::assert_valid_text("trace.schema.json", &api.text());
    crate::schema::assert_valid_text("api-info.schema.json", &get(&s.addr, "/api/info").text());
    crate::schema::assert_valid_text(
        "api-status.schema.json",
        &get(&s.addr, "/api/status").text(),
    );

    // The render and the overlays: the very files `dump` writes.
    let dir = temp_dir("serve-dump");
    let d = dir.to_string_lossy().to_string();
    cli(&with(&["dump"], &with(&SMALL, &["--out", &d, "--quiet"])));
    let file = |n: &str| std::fs::read(dir.join(n)).unwrap();
    assert!(get(&s.addr, "/api/render.png").body == file("render.png"));
    for name in [
        "photons.png",
        "kdtree.png",
        "radius.png",
        "count.png",
        "estimate.png",
        "bound.png",
    ] {
        let a = get(&s.addr, &format!("/api/overlay.png?name={name}&depth=6"));
        assert_eq!(a.status, 200, "{name}: {}", a.text());
        assert!(
            same_as_plot(&a.body, &file(name), &file("manifest.json"), name),
            "{name} differs from the plot of dump's"
        );
        // The legend beside it is the figure's description in dump's manifest.
        let d = get(&s.addr, &format!("/api/overlay.json?name={name}&depth=6")).json();
        let manifest: serde_json::Value = serde_json::from_slice(&file("manifest.json")).unwrap();
        let entry = manifest["files"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["name"] == name)
            .unwrap();
        assert_eq!(d, entry["figure"], "{name}'s description");
    }
    // Another kd-tree depth is dump --depth's picture.
    let d3 = temp_dir("serve-dump-depth");
    let d3s = d3.to_string_lossy().to_string();
    cli(&with(
        &["dump"],
        &with(
            &SMALL,
            &[
                "--out", &d3s, "--quiet", "--stage", "kdtree", "--depth", "3",
            ],
        ),
    ));
    let a = get(&s.addr, "/api/overlay.png?name=kdtree.png&depth=3");
    let read = |n: &str| std::fs::read(d3.join(n)).unwrap();
    assert!(same_as_plot(
        &a.body,
        &read("kdtree.png"),
        &read("manifest.json"),
        "kdtree.png"
    ));

    // The radiance under the cursor is the float image's value, which explain reports.
    let info = get(&s.addr, "/api/info").json();
    assert_eq!(info["current"]["width"], 96);
    let rad = get(&s.addr, "/api/radiance").body;
    assert_eq!(rad.len(), 96 * 80 * 12);
    let e = get(&s.addr, "/api/explain?x=48&y=40").json();
    let i = (40 * 96 + 48) * 12;
    for c in 0..3 {
        let v = f32::from_le_bytes(rad[i + 4 * c..i + 4 * c + 4].try_into().unwrap());
        // Compared as f32, the film's type: serde_json's default float parser (without
        // its float_roundtrip feature) may land one f64 ulp off the written value.
        assert_eq!(v, e["radiance"][c].as_f64().unwrap() as f32);
    }

    // The marks: pictures of the view's size (the overlay's, the plot of dump's picture).
    let view = png_size(&get(&s.addr, "/api/overlay.png?name=photons.png&depth=6").body);
    for path in [
        "/api/gather.png?x=20&y=70".to_string(),
        "/api/path.png?photon=17&map=global".to_string(),
    ] {
        let a = get(&s.addr, &path);
        assert_eq!(a.status, 200, "{path}: {}", a.text());
        assert_eq!(png_size(&a.body), view, "{path}");
    }
    // Each step of the search is `query --steps`'s picture of that step: step 3 is not
    // step 0, and a step past the end is the last one.
    let q = get(&s.addr, "/api/query?x=20&y=70").json();
    let steps = q["steps"].as_array().unwrap().len();
    let step = |k: usize| {
        get(
            &s.addr,
            &format!("/api/step.png?x=20&y=70&step={k}&plane=xz"),
        )
    };
    let (zero, three, last) = (step(0), step(3), step(steps));
    assert_eq!(three.status, 200, "{}", three.text());
    assert!(png_size(&three.body).0 > 400);
    assert!(zero.body != three.body && three.body != last.body);
    assert!(step(steps + 100).body == last.body);

    // A photon picked on the image is a stored photon drawn there.
    let mut picked = None;
    'search: for y in (5..80).step_by(7) {
        for x in (5..96).step_by(7) {
            let a = get(
                &s.addr,
                &format!("/api/photon-at?x={x}.5&y={y}.5&map=global"),
            );
            if a.status == 200 {
                picked = Some(a.json()["photon"].as_u64().unwrap());
                break 'search;
            }
            assert_eq!(a.status, 404, "{}", a.text());
        }
    }
    let id = picked.expect("no photon found anywhere on the image");
    let t = get(&s.addr, &format!("/api/trace?photon={id}&map=global")).json();
    assert!(
        !t["stored"].as_array().unwrap().is_empty(),
        "photon {id} stored nothing"
    );
}

#[test]
fn caustic_map_answers_match_the_commands() {
    let args = [
        "scenes/caustic.json",
        "--width",
        "64",
        "--height",
        "64",
        "--photons",
        "10000",
        "--caustic-photons",
        "10000",
    ];
    let s = Server::start(&args);
    s.wait_for_run(1);
    let api = get(&s.addr, "/api/query?x=32&y=50&map=caustic");
    let cmd = cli(&with(
        &["query"],
        &with(&args, &["--pixel", "32,50", "--map", "caustic", "--json"]),
    ));
    assert!(api.body == cmd, "{}", api.text());
    let api = get(&s.addr, "/api/trace?photon=5&map=caustic");
    let cmd = cli(&with(
        &["trace"],
        &with(&args, &["--photon", "5", "--map", "caustic", "--json"]),
    ));
    assert!(api.body == cmd, "{}", api.text());
}

#[test]
fn rerender_validates_like_the_cli_and_keeps_the_previous_run() {
    let s = Server::start(&SMALL);
    s.wait_for_run(1);
    // Refused fields get the command line's own message, each next to its field.
    let bad = post_json(
        &s.addr,
        "/api/render",
        &json!({"gather": "0", "radius": "-2", "method": "magic", "spp": "2"}),
    );
    assert_eq!(bad.status, 422, "{}", bad.text());
    let errors = bad.json()["errors"].clone();
    let cli_message = |flag: &str, v: &str| {
        let e = cli_error(&with(
            &["render"],
            &with(&SMALL, &["--out", "x.png", &format!("{flag}={v}")]),
        ));
        // The message: the lines up to the first blank one, joined.
        let lines: Vec<&str> = e
            .lines()
            .take_while(|l| !l.trim().is_empty())
            .map(str::trim)
            .collect();
        lines.join(" ").trim_start_matches("error: ").to_string()
    };
    assert_eq!(errors["gather"], cli_message("--gather", "0"));
    assert_eq!(errors["radius"], cli_message("--radius", "-2"));
    assert_eq!(errors["method"], cli_message("--method", "magic"));
    assert!(errors.get("spp").is_none());
    assert_eq!(
        get(&s.addr, "/api/status").json()["job"]["id"],
        1,
        "a refused form started a run"
    );

    // A valid form re-runs the pipeline; the first run stays as the previous one.
    let ok = post_json(
        &s.addr,
        "/api/render",
        &json!({"gather": "30", "width": "", "filter": "cone"}),
    );
    assert_eq!(ok.status, 202, "{}", ok.text());
    s.wait_for_run(2);
    let info = get(&s.addr, "/api/info").json();
    assert_eq!(info["current"]["id"], 2);
    assert_eq!(info["previous"]["id"], 1);
    assert_eq!(info["current"]["settings"]["gather"], 30);
    assert_eq!(info["current"]["settings"]["filter"], "cone");
    assert_eq!(info["current"]["settings"]["width"], 96);
    assert_eq!(info["previous"]["settings"]["gather"], 50);
    let stages: Vec<&str> = info["current"]["timings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["stage"].as_str().unwrap())
        .collect();
    assert!(stages.contains(&"eye pass") && stages.contains(&"total"));
    let flags = with(&SMALL, &["--gather", "30", "--filter", "cone"]);
    let api = get(&s.addr, "/api/explain?x=20&y=70");
    let cmd = cli(&with(
        &["explain"],
        &with(&flags, &["--pixel", "20,70", "--json"]),
    ));
    assert!(api.body == cmd, "explain after the re-render differs");
    let api = get(&s.addr, "/api/explain?x=20&y=70&run=previous");
    let cmd = cli(&with(
        &["explain"],
        &with(&SMALL, &["--pixel", "20,70", "--json"]),
    ));
    assert!(api.body == cmd, "explain of the previous run differs");
    let prev = get(&s.addr, "/api/render.png?run=previous").body;
    assert!(prev != get(&s.addr, "/api/render.png").body);

    // A new request cancels the running one; only the last one finishes.
    let slow = post_json(
        &s.addr,
        "/api/render",
        &json!({"photons": "1000000", "width": "400", "height": "400"}),
    );
    assert_eq!(slow.status, 202);
    let slow_id = slow.json()["job"].as_u64().unwrap();
    let fast = post_json(
        &s.addr,
        "/api/render",
        &json!({"photons": "20000", "width": "96", "height": "80", "gather": "40"}),
    );
    let fast_id = fast.json()["job"].as_u64().unwrap();
    let st = s.wait_for_run(fast_id);
    assert_eq!(st["current"].as_u64(), Some(fast_id), "{st}");
    assert_eq!(
        st["previous"].as_u64(),
        Some(2),
        "the cancelled run {slow_id} was kept: {st}"
    );
}

#[test]
fn hostile_requests_get_a_4xx_and_the_server_survives() {
    let s = Server::start(&SMALL);
    let a = &s.addr;
    let foreign = raw(a, "GET", "/", Some("evil.example"), &[], b"");
    assert_eq!(foreign.status, 403);
    assert!(foreign.text().contains("DNS rebinding"));
    let port = a.split(':').nth(1).unwrap();
    assert_eq!(
        raw(
            a,
            "GET",
            "/",
            Some(&format!("evil.example:{port}")),
            &[],
            b""
        )
        .status,
        403
    );
    assert_eq!(
        raw(a, "GET", "/api/info", None, &[], b"").status,
        403,
        "no Host header"
    );
    assert_eq!(
        raw(a, "GET", "/", Some(&format!("localhost:{port}")), &[], b"").status,
        200
    );
    for path in [
        "/../../../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/scenes/cornell.json",
        "/src/main.rs",
        "/api/nothing?x=%ff%fe",
    ] {
        let r = get(a, path);
        assert_eq!(r.status, 404, "{path}");
        assert!(!r.text().contains("root:"), "{path}");
    }
    s.wait_for_run(1);
    for path in [
        "/api/explain?x=abc&y=1",
        "/api/explain?x=1",
        "/api/explain?x=96&y=0",
        "/api/explain?x=1&y=1&sample=1",
        "/api/explain?x=1&y=1&run=other",
        "/api/trace?photon=20000",
        "/api/trace?photon=1&map=nope",
        "/api/overlay.png?name=../../etc/passwd",
        "/api/overlay.png?name=kdtree.png&depth=0",
        "/api/step.png?x=1&y=1&plane=ab",
        "/api/photon-at?x=NaN&y=1",
        "/api/query?x=1&y=1&map=global&x=%ff",
    ] {
        let r = get(a, path);
        assert!((400..500).contains(&r.status), "{path}: {}", r.status);
        assert!(!r.json()["error"].as_str().unwrap().is_empty(), "{path}");
    }
    // The message is the command line's.
    let r = get(a, "/api/explain?x=96&y=0").json();
    assert_eq!(
        r["error"],
        "--pixel 96,0 is outside the 96x80 image (0,0 is the top-left pixel)"
    );
    assert_eq!(get(a, "/api/render.png?run=previous").status, 404);
    // Bodies: bounded, and must be a JSON object.
    let big = vec![b'x'; 100_000];
    assert_eq!(
        raw(a, "POST", "/api/render", Some(a), &[], &big).status,
        413
    );
    let origin = format!("http://{a}");
    let own: &[(&str, &str)] = &[("Content-Type", "application/json"), ("Origin", &origin)];
    assert_eq!(
        raw(a, "POST", "/api/render", Some(a), own, b"{not json").status,
        400
    );
    assert_eq!(raw(a, "POST", "/", Some(a), own, b"x").status, 405);
    assert_eq!(raw(a, "GET", "/api/render", Some(a), &[], b"").status, 405);
    // A run that cannot fit in memory is refused before it starts, with the reason.
    let huge = post_json(
        a,
        "/api/render",
        &json!({"photons": "100000000", "width": "16384", "height": "16384"}),
    );
    assert_eq!(huge.status, 422, "{}", huge.text());
    assert!(huge.json()["error"].as_str().unwrap().contains("of memory"));
    assert_eq!(get(a, "/api/status").json()["job"]["id"], 1);
    // Still serving.
    assert_eq!(get(a, "/").status, 200);
    let status = s.stop("TERM");
    assert!(status.success(), "SIGTERM: {status}");
}

#[test]
fn ctrl_c_stops_the_server_cleanly() {
    let s = Server::start(&SMALL);
    assert_eq!(get(&s.addr, "/").status, 200);
    let status = s.stop("INT");
    assert!(status.success(), "SIGINT: {status}");
}

/// Whether the overlay `png` is, pixel for pixel, the plot inside dump's framed picture
/// `framed`, at the rectangle manifest.json gives for it.
fn same_as_plot(png: &[u8], framed: &[u8], manifest: &[u8], name: &str) -> bool {
    let m: serde_json::Value = serde_json::from_slice(manifest).unwrap();
    let Some(entry) = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == name)
    else {
        return false;
    };
    let r = &entry["figure"]["plot"];
    let at = |k: &str| r[k].as_u64().unwrap() as u32;
    let (x, y, w, h) = (at("left"), at("top"), at("width"), at("height"));
    let a = image::load_from_memory(png).unwrap().to_rgb8();
    let b = image::load_from_memory(framed).unwrap().to_rgb8();
    (a.width(), a.height()) == (w, h)
        && (0..h).all(|j| (0..w).all(|i| a.get_pixel(i, j) == b.get_pixel(x + i, y + j)))
}

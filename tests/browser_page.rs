//! Issue 31 part 4, a page that keeps up, in a real browser (see tests/browser.rs and
//! its driver, tests/browser_driver.rs): at the defaults the settings panel is filled
//! and the first run's progress drawn on the canvas before that run is done; a click's
//! requests are all answered; no picture is wider than its card and a click on one
//! opens it large; a re-render clears the old run's cards at once and shows loading
//! signs until the new answers are in; SPPM's iterations and photons per iteration are
//! in the panel. Besides, not needing a browser: the page's Content-Security-Policy and
//! no inline style in anything the server puts into the page, and the marks pictures
//! opaque marks on a transparent ground.

use crate::browser_driver::{click_pixel, open, open_early, point_of, Driver};
use crate::http::{get, Server};
use serde_json::{json, Value};

/// Every request the page made to the API since the page was loaded: its path and
/// query, and its HTTP status (0 while unanswered).
fn api_requests(d: &Driver) -> Vec<(String, u64)> {
    let v = d.script(
        "return performance.getEntriesByType('resource').filter((e) => e.name.includes('/api/')) \
           .map((e) => [new URL(e.name).pathname + new URL(e.name).search, e.responseStatus || 0]);",
    );
    v.as_array()
        .unwrap()
        .iter()
        .map(|e| (e[0].as_str().unwrap().to_string(), e[1].as_u64().unwrap()))
        .collect()
}

/// Each picture of the pixel's cards and the step picture: whether it is loaded and
/// not wider than the card or panel that holds it.
const PICTURES_FIT: &str = "return [...document.querySelectorAll('#explain-body img, #step-img')].map((i) => { \
    const box = i.closest('.card') || i.closest('section'); \
    return [i.id, i.complete && i.naturalWidth > 0, i.getBoundingClientRect().width <= box.clientWidth + 0.5, i.naturalWidth, Math.round(i.getBoundingClientRect().width), box.clientWidth]; });";

/// `photonscope serve scenes/cornell.json` with no flag, as the acceptance asks: the
/// panel before the first run is done, the progress on the canvas, then a click.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_defaults_page_keeps_up() {
    let p = open_early(&[], false);
    let d = &p.d;
    // Before the first run is done: the fields with the run's settings, and the
    // run's progress drawn on the canvas (not a blank picture).
    let before = d.wait(
        "the panel and the progress before the first run",
        "const f = document.getElementById('f-photons'); const c = document.getElementById('picture'); \
         if (!f || !f.value || c.width === 0) return null; \
         const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; \
         let lit = 0; for (let i = 0; i < px.length; i += 4) if (px[i] + px[i + 1] + px[i + 2] > 150) lit++; \
         return lit > 0 && !document.getElementById('runinfo').textContent.includes('run 1') ? [f.value, lit] : null;",
    );
    assert_eq!(before[0], json!("200000"), "{before}");
    d.screenshot("web-first-run.png");
    p.wait_for_first_run(&[]);
    click_pixel(d, 1);
    for id in ["final-gather-img", "cache-lookup-img"] {
        d.wait(
            id,
            &format!("const i = document.getElementById('{id}'); return i && i.complete && i.naturalWidth > 0 && !i.closest('.loading')"),
        );
    }
    d.wait("the step picture", "const i = document.getElementById('step-img'); return !i.hidden && i.complete && i.naturalWidth > 0");
    // Every request of the click was answered, with no failure.
    let t = std::time::Instant::now();
    let requests = loop {
        let r = api_requests(d);
        if r.iter().all(|(_, s)| *s != 0) || t.elapsed().as_secs() > 60 {
            break r;
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    };
    for route in [
        "/api/explain",
        "/api/gather.png",
        "/api/query",
        "/api/step.png",
        "/api/final-gather.png",
    ] {
        assert!(
            requests.iter().any(|(u, _)| u.starts_with(route)),
            "the click made no {route} request: {requests:?}"
        );
    }
    let failed: Vec<&(String, u64)> = requests.iter().filter(|(_, s)| *s != 200).collect();
    assert!(
        failed.is_empty(),
        "requests not answered with 200: {failed:?}"
    );
    // No picture is wider than its card: final-gather.png is over 1000 pixels wide.
    let fit = d.script(PICTURES_FIT);
    let fit = fit.as_array().unwrap();
    assert!(fit.len() >= 3, "{fit:?}");
    for f in fit {
        assert_eq!((&f[1], &f[2]), (&json!(true), &json!(true)), "{f}");
    }
    // The step picture is at least 0.4 of its own size (its captions, 24 pixels high
    // in the picture, about 10 pixels on the screen).
    let step = fit.iter().find(|f| f[0] == "step-img").unwrap();
    let shown = step[4].as_f64().unwrap() / step[3].as_f64().unwrap();
    assert!(
        shown >= 0.4,
        "the step picture is shown at {shown} of its size: {step}"
    );
    d.script("document.getElementById('final-gather-img').closest('.card').scrollIntoView()");
    d.screenshot("web-defaults-cards.png");
    // A click on a card's picture opens it at its own size.
    d.click("#final-gather-img");
    let large = d.wait("the large view", "const g = document.getElementById('large'); const i = document.getElementById('large-img'); return g.open && i.complete && i.naturalWidth > 0 ? [i.naturalWidth, Math.round(i.getBoundingClientRect().width)] : null");
    assert_eq!(
        large[0], large[1],
        "the large view is not at the picture's size: {large}"
    );
    d.screenshot("web-large.png");
}

/// A re-render: the old run's cards go at once, loading signs show meanwhile, and no
/// card of run 1 is ever shown under run 2's title; the difference layer is on a log
/// scale and says so.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn a_rerender_clears_the_old_cards() {
    let flags = ["--width", "160", "--height", "160"];
    let p = open(&flags);
    let d = &p.d;
    let (cx, cy) = point_of(d, 30.0, 150.0);
    d.click_at(cx, cy);
    crate::browser_driver::panel_radiance(d, 1);
    d.wait(
        "run 1's search",
        "return document.getElementById('step-out').textContent.includes('/')",
    );
    // Mark run 1's cards and search text; watch every change of the page from now on.
    d.script(
        "for (const c of document.querySelectorAll('#explain-body > *')) c.dataset.old = '1'; \
         window.__oldStep = document.getElementById('step-text').textContent; \
         window.__stale = []; window.__loading = 0; \
         const check = () => { const h = document.querySelector('#pixel-panel h2'); \
           const step = document.getElementById('step-text').textContent; \
           if (h && h.textContent.includes('run 2') && (document.querySelector('#explain-body [data-old]') || step === window.__oldStep)) window.__stale.push(h.textContent); \
           if (document.querySelector('#pixel-panel .loading, #explain-body .loading, #step-text .loading')) window.__loading++; }; \
         new MutationObserver(check).observe(document.body, { subtree: true, childList: true, characterData: true, attributes: true });",
    );
    d.type_into("#f-gather", "30");
    d.click("#render-button");
    crate::browser_driver::panel_radiance(d, 2);
    d.wait("run 2's search", "const t = document.getElementById('step-text'); return t.textContent !== window.__oldStep && document.getElementById('step-out').textContent.includes('/')");
    let stale = d.script("return window.__stale");
    assert_eq!(stale, json!([]), "run 1's cards under run 2's title");
    let loading = d.script("return window.__loading");
    assert!(
        loading.as_u64().unwrap() > 0,
        "no loading sign during the re-render"
    );
    d.click("#layer-diff");
    let legend = d.wait("the difference's legend", "const l = document.getElementById('legend'); return l.textContent.includes('run 1') && l.querySelector('canvas.bar') ? l.textContent : null");
    assert!(legend.as_str().unwrap().contains("log scale"), "{legend}");
}

/// Under SPPM the panel holds its iterations and photons per iteration, with the run's
/// values, and a change to them is a re-render with them.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn sppm_iterations_are_in_the_panel() {
    let flags = [
        "--method",
        "sppm",
        "--iterations",
        "4",
        "--photons-per-iteration",
        "5000",
        "--width",
        "128",
        "--height",
        "128",
    ];
    let p = open(&flags);
    let d = &p.d;
    let values = d.script("return ['iterations', 'photons_per_iteration'].map((f) => { const i = document.getElementById('f-' + f); return i ? [i.value, document.querySelector(`label[for=f-${f}]`).textContent] : null; })");
    assert_eq!(values[0][0], json!("4"), "{values}");
    assert_eq!(values[1][0], json!("5000"), "{values}");
    d.type_into("#f-iterations", "6");
    d.click("#render-button");
    d.wait(
        "run 2",
        "return document.getElementById('runinfo').textContent.includes('run 2')",
    );
    let info: Value = get(&p.server.addr, "/api/info").json();
    assert_eq!(info["current"]["settings"]["iterations"], json!(6));
    let shown = d.script("return document.getElementById('f-iterations').value");
    assert_eq!(shown, json!("6"));
}

/// The page's Content-Security-Policy allows nothing but the server itself (no inline
/// style or script), and nothing the server puts into the page carries an inline
/// style, which that policy would block: not the page, its script, nor a figure's
/// description.
#[test]
fn the_page_has_its_policy_and_no_inline_style() {
    let s = Server::start(&[
        "scenes/cornell.json",
        "--width",
        "48",
        "--height",
        "48",
        "--photons",
        "2000",
    ]);
    s.wait_for_run(1);
    let page = get(&s.addr, "/");
    let csp = page
        .header("content-security-policy")
        .expect("the page's Content-Security-Policy");
    assert!(csp.contains("default-src 'self'"), "{csp}");
    assert!(!csp.contains("unsafe-inline"), "{csp}");
    for path in [
        "/",
        "/app.js",
        "/api/info",
        "/api/overlay.json?name=radius.png",
        "/api/explain?x=20&y=40",
        "/api/step.json?x=20&y=40",
        "/api/gather.json?x=20&y=40",
    ] {
        let body = String::from_utf8_lossy(&get(&s.addr, path).body).to_string();
        for inline in [
            "style=",
            "style: \"",
            "style: '",
            "style: `",
            "setAttribute(\"style\"",
        ] {
            assert!(
                !body.contains(inline),
                "{path} holds an inline style ({inline})"
            );
        }
    }
}

/// The marks the page lays over its layers are opaque marks on a transparent ground:
/// every pixel either fully transparent or fully opaque, so no colour is blended.
#[test]
fn the_marks_are_opaque_on_transparent() {
    let s = Server::start(&[
        "scenes/cornell.json",
        "--width",
        "64",
        "--height",
        "64",
        "--photons",
        "5000",
        "--final-gather",
        "0",
    ]);
    s.wait_for_run(1);
    let png = get(&s.addr, "/api/gather.png?x=20&y=50&legend=0").body;
    let img = image::load_from_memory(&png).unwrap().to_rgba8();
    let (mut clear, mut opaque) = (0, 0);
    for p in img.pixels() {
        match p.0[3] {
            0 => clear += 1,
            255 => opaque += 1,
            a => panic!("a marks pixel with alpha {a}: blended"),
        }
    }
    assert!(
        clear > 0 && opaque > 0,
        "{clear} transparent, {opaque} opaque"
    );
}

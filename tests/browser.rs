//! The page in a real browser: Debian's headless Chromium driven through chromedriver
//! with the W3C WebDriver protocol (plain JSON over HTTP, spoken with the tests' own
//! small client, so no WebDriver crate and its async stack is needed). One test per
//! interaction, each on its own server and browser (one at a time, see [`open`]): the
//! first run on the page, a click on pixel (100, 470) of the Cornell box against
//! `explain --json`, the wheel's zoom, the kd-tree layer, the search stepped in the
//! renderer's and the book's order against `query --json`, a photon followed, a field
//! refused, a re-render with another n and the difference view, a cone filter's
//! formula, and an SPPM run's pixel history; each saves its screenshots into docs/
//! (web-*.png).
//!
//! Ignored by `cargo test` (it needs the packages chromium and chromium-driver);
//! `.ci/run` installs them and runs it.

pub(crate) use crate::browser_driver::{click_pixel, open, panel_radiance, point_of, Driver, FG0};
use crate::http::{cli, raw};
use serde_json::{json, Value};

fn radiance_of(json: &[u8]) -> Vec<f64> {
    let v: Value = serde_json::from_slice(json).unwrap();
    v["radiance"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_f64().unwrap())
        .collect()
}

/// `photonscope ARGS… --json` on the Cornell box at pixel (100, 470), parsed.
fn cli_json(command: &str, flags: &[&str]) -> Value {
    let mut args = vec![command, "scenes/cornell.json", "--pixel", "100,470"];
    args.extend_from_slice(flags);
    args.push("--json");
    serde_json::from_slice(&cli(&args)).unwrap()
}

fn global_gather(e: &Value) -> &Value {
    e["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["event"] == "gather" && v["map"] == "global")
        .expect("a global gather at the pixel")
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_first_run_is_shown() {
    let p = open(&FG0);
    let w =
        p.d.script("return document.getElementById('picture').width");
    assert_eq!(w, json!(512));
    p.d.screenshot("web-page.png");
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn a_click_shows_explains_numbers() {
    let p = open(&FG0);
    let shown = click_pixel(&p.d, 1);
    let e = cli_json("explain", &FG0);
    assert_eq!(
        shown,
        radiance_of(&serde_json::to_vec(&e).unwrap()),
        "the panel's radiance is not explain's"
    );
    let header =
        p.d.script("return document.querySelector('#pixel-panel h2').textContent");
    assert_eq!(header, json!("Pixel 100,470 · run 1"));
    // The gather card's eviction count is explain's.
    let gather = global_gather(&e);
    let refused =
        p.d.script("return document.getElementById('gather-refused-global').textContent");
    assert!(
        refused
            .as_str()
            .unwrap()
            .contains(&format!("{} pushed out", gather["evicted"])),
        "{refused} vs evicted {}",
        gather["evicted"]
    );
    // The table's last column is inside its card, not cut off.
    let fits = p.d.script("const t = document.querySelector('#explain-panel table.data'); const c = t.closest('.card'); return t.scrollWidth <= c.scrollWidth && c.scrollWidth - c.clientWidth >= 0;");
    assert_eq!(fits, json!(true));
    p.d.wait("the gather marks", "const g = document.getElementById('mark-gather-img'); return !g.hidden && g.complete && g.naturalWidth > 0");
    p.d.screenshot("web-pixel.png");
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_wheel_zooms_to_a_pixel() {
    let p = open(&FG0);
    wheel_in_at(&p.d, 100.0, 470.0);
    p.d.screenshot("web-zoom.png");
    // Near the picture's bottom right corner too, after fitting the picture again: the
    // scroll there would pass the content without the room the page adds around it.
    p.d.click("#zoom-fit");
    wheel_in_at(&p.d, 508.0, 505.0);
}

/// Three wheel steps in (to 8× from the fitted zoom) at pixel (x, y), then the cursor
/// moved a point away and back (a move fires the readout): it must still name that
/// pixel.
fn wheel_in_at(d: &Driver, x: f64, y: f64) {
    let (cx, cy) = point_of(d, x, y);
    let scroll = json!({"type": "scroll", "x": cx, "y": cy, "deltaX": 0, "deltaY": -100, "duration": 0, "origin": "viewport"});
    let pause = json!({"type": "pause", "duration": 100});
    d.call(
        "POST",
        "/actions",
        Some(json!({"actions": [{
        "type": "wheel", "id": "wheel", "actions": [scroll, pause, scroll, pause, scroll]}]})),
    );
    d.call(
        "POST",
        "/actions",
        Some(json!({"actions": [{
        "type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
        "actions": [
            {"type": "pointerMove", "duration": 0, "origin": "viewport", "x": cx + 1, "y": cy + 1},
            {"type": "pointerMove", "duration": 0, "origin": "viewport", "x": cx, "y": cy}]}]})),
    );
    let want = format!("pixel {x},{y} ");
    let readout = d.wait(
        "the cursor readout after the zoom",
        "const t = document.getElementById('cursor').textContent; return document.getElementById('zoom-text').textContent.startsWith('8') && t.startsWith('pixel') ? t : null",
    );
    assert!(
        readout.as_str().unwrap().starts_with(&want),
        "{want}: {readout}"
    );
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_kdtree_layer_is_drawn() {
    let p = open(&FG0);
    p.d.click("#layer-kdtree");
    p.d.wait("the kd-tree overlay", "const o = document.getElementById('overlay'); return !o.hidden && o.src.includes('kdtree.png') && o.complete && o.naturalWidth > 0");
    p.d.screenshot("web-kdtree.png");
}

/// The step text shown now.
fn step_text(d: &Driver) -> String {
    d.script("return document.getElementById('step-text').textContent")
        .as_str()
        .unwrap()
        .to_string()
}

/// Moves the step slider to step `k`.
fn go_to_step(d: &Driver, k: usize) {
    d.script(&format!(
        "const s = document.getElementById('step'); s.value = '{k}'; s.dispatchEvent(new Event('input'));"
    ));
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn stepping_the_search_shows_querys_sentences() {
    let p = open(&FG0);
    click_pixel(&p.d, 1);
    let d = &p.d;
    d.wait(
        "the search",
        "return document.getElementById('step-out').textContent.startsWith('0 /')",
    );
    for _ in 0..3 {
        d.click("#step-next");
    }
    d.wait("step 3", "const i = document.getElementById('step-img'); return document.getElementById('step-out').textContent.startsWith('3 /') && i.complete && i.naturalWidth > 0 && i.src.includes('step=3')");
    let q = cli_json("query", &FG0);
    // The panel's sentence of each step is the query model's, number for number.
    assert_eq!(
        step_text(d),
        q["steps"][2]["text"].as_str().unwrap().trim(),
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
    go_to_step(d, prune + 1);
    let text = step_text(d);
    assert_eq!(text, q["steps"][prune]["text"].as_str().unwrap().trim());
    let bound = q["steps"][prune]["bound_d2"].as_f64().unwrap();
    assert!(
        !text.contains("undefined")
            && (text.contains(&format!("{}", bound.round() as i64))
                || text.contains(&format!("{bound:.1}"))
                || text.contains(&format!("{bound:.3}"))),
        "{text} does not show bound_d2 {bound}"
    );
    // The legend beside the step picture is the picture's own description: the same
    // labels in the same colours (the page once called blue cells red).
    let x = p.server.addr.clone();
    let url = format!(
        "/api/step.json?x=100&y=470&map=global&order=renderer&step={}",
        prune + 1
    );
    let desc: Value =
        serde_json::from_slice(&raw(&x, "GET", &url, Some(&x), &[], b"").body).unwrap();
    d.wait(
        "the step legend",
        "return document.querySelectorAll('#step-legend .swatch').length > 0",
    );
    let shown = d.script("return [...document.querySelectorAll('#step-legend div')].map((e) => [e.textContent, getComputedStyle(e.querySelector('.swatch')).backgroundColor])");
    let want: Vec<Value> = desc["legend"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| json!([e["label"], css_rgb(e["colour"].as_str().unwrap())]))
        .collect();
    assert_eq!(shown, Value::Array(want));
    d.script("document.getElementById('search-panel').scrollIntoView()");
    d.screenshot("web-search.png");
}

/// `#rrggbb` or `#rrggbbaa` as the browser computes it: `rgb(r, g, b)` or `rgba(…)`.
fn css_rgb(hex: &str) -> String {
    let h = hex.trim_start_matches('#');
    let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).unwrap();
    if h.len() == 8 && c(6) != 255 {
        // The browser keeps two decimals of the alpha.
        let a = c(6) as f64 / 255.0;
        format!(
            "rgba({}, {}, {}, {})",
            c(0),
            c(2),
            c(4),
            (a * 100.0).round() / 100.0
        )
    } else {
        format!("rgb({}, {}, {})", c(0), c(2), c(4))
    }
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_book_order_is_steppable() {
    let p = open(&FG0);
    let d = &p.d;
    click_pixel(d, 1);
    d.wait(
        "the search",
        "return document.getElementById('step-out').textContent.startsWith('0 /')",
    );
    d.script("const o = document.getElementById('search-order'); o.value = 'book'; o.dispatchEvent(new Event('change'));");
    let q = cli_json("query", &[FG0[0], FG0[1], "--order", "book"]);
    let n = q["steps"].as_array().unwrap().len();
    d.wait(
        "the book's search",
        &format!("return document.getElementById('step-out').textContent === '0 / {n}'"),
    );
    // A far child searched after its near child: the book's own step, with its numbers.
    let resume = q["steps"]
        .as_array()
        .unwrap()
        .iter()
        .position(|s| s["step"] == "resume")
        .expect("the book's search takes up a far child");
    go_to_step(d, resume + 1);
    let text = step_text(d);
    assert_eq!(text, q["steps"][resume]["text"].as_str().unwrap().trim());
    assert!(
        text.contains("back to the far child") && text.contains("< d²"),
        "{text}"
    );
    d.wait("the book's step picture", &format!("const i = document.getElementById('step-img'); return i.complete && i.naturalWidth > 0 && i.src.includes('order=book') && i.src.includes('step={}')", resume + 1));
    d.script("document.getElementById('search-panel').scrollIntoView()");
    d.screenshot("web-search-book.png");
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn a_photon_is_followed_from_the_table() {
    let p = open(&FG0);
    let d = &p.d;
    click_pixel(d, 1);
    d.click("#layer-photons");
    d.click("#explain-panel tr.click");
    d.wait("the photon panel", "return !document.getElementById('photon-panel').hidden && document.querySelector('#photon-body table')");
    d.wait("the path marks", "const p = document.getElementById('mark-path-img'); return !p.hidden && p.complete && p.naturalWidth > 0");
    d.script("document.getElementById('photon-panel').scrollIntoView()");
    d.screenshot("web-photon.png");
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn a_rerender_is_refused_then_followed() {
    let p = open(&FG0);
    let d = &p.d;
    click_pixel(d, 1);
    // An invalid n is refused with the command line's message next to its field.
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
    let shown = panel_radiance(d, 2);
    let e = cli_json("explain", &["--gather", "30", FG0[0], FG0[1]]);
    assert_eq!(
        shown,
        radiance_of(&serde_json::to_vec(&e).unwrap()),
        "after the re-render the panel's radiance is not explain's"
    );
    d.wait(
        "the timings",
        "return document.getElementById('timings').textContent.includes('run 2')",
    );
    // The step picture shown is the new run's, not the browser's cached picture of the
    // run before: its pixels are those of a fresh fetch of run 2's step picture.
    d.wait(
        "the step picture of run 2",
        "const i = document.getElementById('step-img'); return i.complete && i.naturalWidth > 0 && i.src.includes('id=2')",
    );
    d.script(
        "window.stepCompare = null;
         const pixels = (img) => { const c = document.createElement('canvas');
           c.width = img.naturalWidth; c.height = img.naturalHeight;
           const g = c.getContext('2d'); g.drawImage(img, 0, 0);
           return Array.from(g.getImageData(0, 0, c.width, c.height).data).join(','); };
         const shown = document.getElementById('step-img');
         const fresh = new Image();
         fresh.onload = () => { window.stepCompare = pixels(shown) === pixels(fresh) ? 'same' : 'different'; };
         fresh.onerror = () => { window.stepCompare = 'failed'; };
         fresh.src = shown.src + '&fresh=' + Date.now();",
    );
    let same = d.wait("the comparison", "return window.stepCompare");
    assert_eq!(same, "same", "the step picture shown is not run 2's");
    d.script("document.getElementById('timings').scrollIntoView(); document.getElementById('pixel-panel').scrollIntoView()");
    d.screenshot("web-rerender.png");
    d.click("#layer-diff");
    d.wait(
        "the difference view",
        "return document.getElementById('legend').textContent.includes('run 1')",
    );
    d.screenshot("web-diff.png");
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn a_cone_filters_formula_is_explains() {
    // The estimate is multiplied by the filter's normalisation: the card shows
    // explain's formula, line for line.
    let p = open(&["--filter", "cone", FG0[0], FG0[1]]);
    click_pixel(&p.d, 1);
    let e = cli_json("explain", &["--filter", "cone", FG0[0], FG0[1]]);
    let lines: Vec<&str> = global_gather(&e)["formula"]["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    assert!(
        lines.iter().any(|l| l.contains("filter normalisation")),
        "{lines:?}"
    );
    let shown = p.d.wait("the cone formula", "const f = document.getElementById('gather-formula-global'); return f && f.textContent.includes('filter') ? f.textContent : null");
    assert_eq!(shown.as_str().unwrap(), lines.join("\n"));
}

#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn an_sppm_run_shows_the_pixels_history() {
    // SPPM at 8 iterations of 20,000 photons: the card lists each iteration's radius,
    // photon count and N as explain --json gives them.
    let flags = [
        "--method",
        "sppm",
        "--iterations",
        "8",
        "--photons-per-iteration",
        "20000",
    ];
    let p = open(&flags);
    let shown = click_pixel(&p.d, 1);
    let e = cli_json("explain", &flags);
    assert_eq!(shown, radiance_of(&serde_json::to_vec(&e).unwrap()));
    let rows = p.d.wait("the SPPM card", "const t = [...document.querySelectorAll('#explain-body .card')].find((c) => c.querySelector('h3').textContent.startsWith('SPPM')); return t ? [...t.querySelectorAll('tr')].slice(1).map((r) => r.firstChild.textContent) : null");
    let its: Vec<Value> = e["sppm"]["iterations"]
        .as_array()
        .expect("explain's SPPM history")
        .iter()
        .map(|r| json!(r["iteration"].to_string()))
        .collect();
    assert_eq!(rows, Value::Array(its));
    p.d.script("document.getElementById('explain-panel').scrollIntoView()");
    p.d.screenshot("web-sppm.png");
}

/// Under SPPM the page offers the R, N and τ layers of the run's last iteration: each
/// is the server's picture, with its own colour bar in the legend.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_sppm_layers_are_drawn() {
    let p = open(&[
        "--method",
        "sppm",
        "--iterations",
        "8",
        "--photons-per-iteration",
        "20000",
    ]);
    for (id, title) in [
        ("radius", "gather radius R"),
        ("n", "photon count N"),
        ("tau", "flux τ"),
    ] {
        let file = format!("sppm-{id}.png");
        p.d.click(&format!("#layer-sppm-{id}"));
        // The legend is this layer's (its title and the range its colour bar spans).
        p.d.wait(&file, &format!("const o = document.getElementById('overlay'); const l = document.getElementById('legend'); return !o.hidden && o.src.includes('{file}') && o.complete && o.naturalWidth === 512 && l.textContent.includes('{title} of each pixel, after iteration 8') && l.textContent.includes('the range of the last iteration') && l.querySelector('canvas.bar') !== null"));
        p.d.screenshot(&format!("web-sppm-{id}.png"));
    }
}

/// At the defaults (final gathering through the irradiance cache), a click on a floor
/// pixel shows the gather of the lookup's heaviest record with its rays by outcome, the
/// counts explain --json gives, and explain --out's final-gather.png and
/// cache-lookup.png, drawn by the server.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn final_gathering_shown_at_the_defaults() {
    let size = ["--width", "128", "--height", "128"];
    let p = open(&size);
    let d = &p.d;
    let (cx, cy) = point_of(d, 25.0, 117.0);
    d.click_at(cx, cy);
    let _ = panel_radiance(d, 1);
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

/// `photonscope serve scenes/cornell.json` as a user starts it, at the defaults (final
/// gathering through the irradiance cache, 512 × 512): a click on pixel (100, 470)
/// shows explain --json's radiance and the final-gather and cache-lookup pictures. Its
/// screenshot is the docs' picture of the page.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn the_defaults_page_explains_a_pixel() {
    let p = open(&[]);
    let shown = click_pixel(&p.d, 1);
    let e = cli_json("explain", &[]);
    assert_eq!(
        shown,
        radiance_of(&serde_json::to_vec(&e).unwrap()),
        "the panel's radiance is not explain's at the defaults"
    );
    for id in ["final-gather-img", "cache-lookup-img"] {
        p.d.wait(
            id,
            &format!("const i = document.getElementById('{id}'); return i && i.complete && i.naturalWidth > 0"),
        );
    }
    p.d.screenshot("web-defaults.png");
}

/// Issue 30 part 4: `serve --photon-map FILE --image IMAGE` on maps and an image made by
/// the independent photon mapper of tests/other_mapper.rs (luminance roulette, uniform
/// emission, no division by the survival probability): the title bar names the map,
/// the run switch shows its layers, the difference layer compares the render with the
/// image, and a clicked pixel shows both maps' gathers side by side.
#[test]
#[ignore = "needs Chromium and chromedriver (packages chromium, chromium-driver); .ci/run runs it"]
fn another_programs_map_and_image_beside_photonscopes() {
    use crate::other_mapper::{self as om, Emission, ImageOptions, PhotonOptions, Roulette};
    let dir = crate::common::temp_dir("browser-other-map");
    let scene = om::load(&crate::common::repo().join("scenes/cornell.json"));
    let o = PhotonOptions {
        emitted: 20_000,
        seed: 7,
        roulette: Roulette::Luminance,
        emission: Emission::Uniform,
        max_depth: u32::MAX,
        divide_by_survival: false,
        power_scale: 1.0,
    };
    let map = dir.join("theirs.csv");
    std::fs::write(
        &map,
        om::photons_csv(&om::trace_photons(&scene, &o), o.emitted),
    )
    .unwrap();
    let image = dir.join("theirs.pfm");
    let (w, h) = (160, 120);
    let img = om::path_trace(
        &scene,
        &ImageOptions {
            width: w,
            height: h,
            spp: 8,
            seed: 3,
            max_depth: u32::MAX,
        },
    );
    om::write_pfm(&image, w, h, &img);
    let p = open(&[
        "--photons",
        "20000",
        "--width",
        "160",
        "--height",
        "120",
        "--spp",
        "4",
        "--final-gather",
        "0",
        "--photon-map",
        map.to_str().unwrap(),
        "--image",
        image.to_str().unwrap(),
    ]);
    let d = &p.d;
    let title = d.wait(
        "the other map's title",
        "const t = document.getElementById('other-title'); return !t.hidden && t.textContent;",
    );
    assert!(
        title.as_str().unwrap().starts_with("theirs.csv (csv, "),
        "{title}"
    );
    // The switch: the other map's photons, drawn by the server for run=other.
    d.wait(
        "the other map's switch",
        "return !document.getElementById('run-other').disabled",
    );
    d.click("#run-other");
    d.click("#layer-photons");
    let src = d.wait(
        "the other map's photons layer",
        "const o = document.getElementById('overlay'); return !o.hidden && o.complete && o.naturalWidth > 0 && o.src;",
    );
    assert!(src.as_str().unwrap().contains("run=other"), "{src}");
    let legend = d.wait(
        "the other photons' legend",
        "const l = document.getElementById('legend'); return l.textContent.includes('photons of theirs.csv') && l.textContent;",
    );
    assert!(
        legend.as_str().unwrap().contains("by depth")
            || legend.as_str().unwrap().contains("Stored photons")
    );
    // A click: both maps' gathers side by side, in the same columns.
    let (cx, cy) = point_of(d, 80.0, 40.0);
    d.click_at(cx, cy);
    let sides = d.wait(
        "the side-by-side card",
        "const s = document.getElementById('side-by-side'); return s && s.querySelectorAll('.side table').length >= 2 && [...s.querySelectorAll('.side')].map((c) => c.querySelector('tr').textContent);",
    );
    let heads = sides.as_array().unwrap();
    assert_eq!(heads.len(), 2);
    assert_eq!(heads[0], heads[1], "the two columns differ: {sides}");
    let card =
        d.script("return document.getElementById('side-by-side').closest('.card').textContent");
    assert!(
        card.as_str()
            .unwrap()
            .contains("in place of photonscope's global map"),
        "{card}"
    );
    // The other map's radiance there is explain --photon-map's.
    let other: Value = serde_json::from_slice(&cli(&[
        "explain",
        "scenes/cornell.json",
        "--photons",
        "20000",
        "--width",
        "160",
        "--height",
        "120",
        "--spp",
        "4",
        "--final-gather",
        "0",
        "--pixel",
        "80,40",
        "--photon-map",
        map.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    let found = global_gather(&other)["found"].clone();
    let column = d.script("return document.getElementById('side-other').textContent");
    assert!(
        column
            .as_str()
            .unwrap()
            .contains(&format!("global map: n = {}", global_gather(&other)["n"]))
            && column
                .as_str()
                .unwrap()
                .contains(&format!("found {found} (")),
        "{column} against explain --photon-map's {found} photons"
    );
    d.script("document.getElementById('side-by-side').scrollIntoView()");
    d.screenshot("web-other-map.png");
    // The difference layer: photonscope's render minus the other program's image.
    d.click("#run-current-radio");
    d.click("#layer-diff-image");
    let t = d.wait(
        "the image difference",
        "const t = document.getElementById('diff-image-title'); return t && t.textContent;",
    );
    assert!(t.as_str().unwrap().contains("theirs.pfm"), "{t}");
    d.wait(
        "photonscope's search picture again",
        "const i = document.getElementById('step-img'); return i.complete && i.naturalWidth > 0 && i.src.includes('run=current');",
    );
    d.screenshot("web-other-diff.png");
}

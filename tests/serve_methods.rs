//! `photonscope serve` under every method: each serves its render and the commands'
//! answers, SPPM's layers draw the run's own R, N and τ, and the marks' legends are the
//! pictures' own words and colours.

use crate::common::temp_dir;
use crate::http::{cli, Server};
use crate::serve::{with, SMALL};
use crate::serve_schema::get;

/// A small SPPM run: the page's render is `render --method sppm`'s, and its explain and
/// query are the commands' bytes (issue 18 part 3).
const SPPM: [&str; 11] = [
    "scenes/cornell.json",
    "--width",
    "48",
    "--height",
    "48",
    "--method",
    "sppm",
    "--iterations",
    "4",
    "--photons-per-iteration",
    "3000",
];

#[test]
fn sppm_serves_the_render_and_the_commands_answers() {
    let s = Server::start(&SPPM);
    s.wait_for_run(1);
    assert_serves_the_render(&s, &SPPM, 48, "sppm");
    for (x, y) in [(24, 40), (10, 10)] {
        let pixel = format!("{x},{y}");
        let api = get(&s.addr, &format!("/api/explain?x={x}&y={y}"));
        let cmd = cli(&with(
            &["explain"],
            &with(&SPPM, &["--pixel", &pixel, "--json"]),
        ));
        assert!(api.body == cmd, "explain {pixel} differs");
        crate::schema::assert_valid_text("explain.schema.json", &api.text());
    }
    let api = get(&s.addr, "/api/query?x=24&y=40&map=global");
    let cmd = cli(&with(
        &["query"],
        &with(&SPPM, &["--pixel", "24,40", "--json"]),
    ));
    assert!(api.body == cmd, "query differs: {}", api.text());
    crate::schema::assert_valid_text("query.schema.json", &api.text());
}

/// Checks that the server's `/api/radiance` is `render`'s .pfm with the same flags, bit
/// for bit, on a `w` × `w` image.
fn assert_serves_the_render(s: &Server, args: &[&str], w: usize, tag: &str) {
    let dir = temp_dir(&format!("serve-render-{tag}"));
    let pfm = dir.join("render.pfm");
    let p = pfm.to_string_lossy().to_string();
    cli(&with(&["render"], &with(args, &["-o", &p, "--quiet"])));
    let bytes = std::fs::read(&pfm).unwrap();
    // The PFM's pixels, bottom row first, after its three header lines.
    let mut nl = 0;
    let start = bytes.iter().position(|&b| {
        nl += (b == b'\n') as u32;
        nl == 3
    });
    let data = &bytes[start.unwrap() + 1..];
    let rad = get(&s.addr, "/api/radiance").body;
    assert_eq!(rad.len(), w * w * 12, "{tag}");
    for y in 0..w {
        for x in 0..w {
            let a = (y * w + x) * 12;
            let b = ((w - 1 - y) * w + x) * 12;
            assert!(rad[a..a + 12] == data[b..b + 12], "{tag}: pixel {x},{y}");
        }
    }
}

/// Under every method of the registry, the page's render is `render`'s and
/// `/api/explain` is `explain --json`'s bytes (issue 18 part 3).
#[test]
fn every_method_serves_its_render_and_explains_as_the_command_does() {
    for method in photonscope::METHODS {
        let name = method.name().name();
        let args = [
            "scenes/cornell.json",
            "--width",
            "32",
            "--height",
            "32",
            "--photons",
            "4000",
            "--method",
            name,
            "--iterations",
            "2",
            "--photons-per-iteration",
            "2000",
            "--spp",
            "4",
        ];
        let s = Server::start(&args);
        s.wait_for_run(1);
        assert_serves_the_render(&s, &args, 32, name);
        for (x, y) in [(16, 28), (5, 12)] {
            let pixel = format!("{x},{y}");
            let api = get(&s.addr, &format!("/api/explain?x={x}&y={y}"));
            assert_eq!(api.status, 200, "{name}: {}", api.text());
            let cmd = cli(&with(
                &["explain"],
                &with(&args, &["--pixel", &pixel, "--json"]),
            ));
            assert!(api.body == cmd, "{name}: explain {pixel} differs");
            crate::schema::assert_valid_text("explain.schema.json", &api.text());
        }
    }
}

/// The settings the SPPM flags give.
fn sppm_settings() -> (photonscope::Scene, photonscope::Settings) {
    let (scene, mut s) = crate::common::shipped("cornell.json");
    s.render.width = 48;
    s.render.height = 48;
    s.render.method = photonscope::method_name("sppm");
    s.sppm.iterations = 4;
    s.sppm.photons_per_iteration = 3000;
    (scene, s)
}

/// The page's SPPM layers draw the run's own R, N and τ (issue 19 part 3): the run keeps
/// each pixel's state after the last iteration bit for bit as explain's history ends,
/// the served layer is the library's heatmap of it, and a pixel's colour is the colour
/// bar's colour of its value.
#[test]
fn sppm_layers_draw_the_runs_own_r_n_and_tau() {
    use photonscope::{layer_figure, map_values, SnapshotMap};
    use photonscope::{pixel_story, PixelStory, Run, View};
    let s = Server::start(&SPPM);
    s.wait_for_run(1);
    let (scene, settings) = sppm_settings();
    let run = Run::new(&scene, &settings, &photonscope::Silent);
    let kept = run
        .sppm
        .as_ref()
        .expect("an SPPM run keeps its last iteration");
    let ctx = photonscope::Context::new(&scene, &settings, &run.maps);
    let pixels = [(24u32, 40u32), (10, 10), (30, 20)];
    for (x, y) in pixels {
        let PixelStory::Sppm(steps) = pixel_story(&ctx, x, y) else {
            panic!("SPPM tells a pixel's story over its iterations")
        };
        let last = steps.last().expect("4 iterations").after;
        let i = (y * 48 + x) as usize;
        assert_eq!(kept.radius[i].to_bits(), last.r.to_bits(), "R at {x},{y}");
        assert_eq!(
            kept.n[i].to_bits(),
            (last.n as f32).to_bits(),
            "N at {x},{y}"
        );
        assert_eq!(kept.tau[i], last.tau.as_vec3(), "τ at {x},{y}");
    }
    let view = View::new(&run);
    let k = view.scale();
    for map in SnapshotMap::ALL {
        let fig = layer_figure(&run, k, map).unwrap();
        let served = get(&s.addr, &format!("/api/overlay.png?name={}", map.layer()));
        assert!(served.body == fig.plot.to_png().unwrap(), "{}", map.layer());
        let png = image::load_from_memory(&served.body).unwrap().to_rgb8();
        assert_eq!((png.width(), png.height()), (48 * k, 48 * k));
        let bar = fig.description.colour_bar.as_ref().unwrap();
        let values = map_values(kept, map);
        for (x, y) in pixels {
            let c = values[(y * 48 + x) as usize].map_or(photonscope::GREY, |v| bar.colour(v));
            let p = png.get_pixel(x * k + k / 2, y * k + k / 2);
            assert_eq!(
                [p[0], p[1], p[2]],
                [c.0, c.1, c.2],
                "{} at {x},{y}",
                map.layer()
            );
        }
        let about = get(&s.addr, &format!("/api/overlay.json?name={}", map.layer())).text();
        assert!(about.contains("after iteration 4"), "{about}");
    }
    // Under another method there is no SPPM state to draw.
    let other = Server::start(&SMALL);
    other.wait_for_run(1);
    let r = get(&other.addr, "/api/overlay.png?name=sppm-radius.png");
    assert!(
        r.status >= 400 && r.text().contains("--method sppm"),
        "{}",
        r.text()
    );
}

/// Every colour a marks legend names is a colour its picture draws (issue 19 part 8):
/// the page's legend of the gather and path marks is the server's, not the page's own.
fn legend_colours_are_drawn(addr: &str, json: &str, png: &str) -> usize {
    let d: serde_json::Value = serde_json::from_str(&get(addr, json).text()).unwrap();
    let img = image::load_from_memory(&get(addr, png).body)
        .unwrap()
        .to_rgb8();
    let entries = d["legend"].as_array().expect("a legend");
    for e in entries {
        let hex = e["colour"].as_str().unwrap().trim_start_matches('#');
        let c = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).unwrap();
        let drawn = img.pixels().any(|p| p.0 == [c(0), c(2), c(4)]);
        let label = e["label"].as_str().unwrap();
        // A kind of mark the picture has none of gets no line, so every line is drawn.
        assert!(drawn, "{json}: {label} is not drawn");
    }
    entries.len()
}

#[test]
fn the_marks_legends_are_the_pictures_and_a_step_comes_without_its_legend() {
    let s = Server::start(&with(&SMALL, &["--final-gather", "0"]));
    s.wait_for_run(1);
    let n = legend_colours_are_drawn(
        &s.addr,
        "/api/gather.json?x=20&y=70",
        "/api/gather.png?x=20&y=70&legend=0",
    );
    // The global map's gather; the Cornell box has no caustic map, so no caustic line.
    assert_eq!(n, 1);
    let p = get(&s.addr, "/api/photon-at?x=48&y=40&map=global");
    let id = serde_json::from_str::<serde_json::Value>(&p.text())
        .map(|v| v["photon"].as_u64().unwrap_or(0))
        .unwrap_or(0);
    let n = legend_colours_are_drawn(
        &s.addr,
        &format!("/api/path.json?photon={id}&map=global"),
        &format!("/api/path.png?photon={id}&map=global&legend=0"),
    );
    assert!(n >= 2, "the light and at least one bounce");
    let step = "/api/step.png?x=20&y=70&map=global&step=3";
    let with_legend = get(&s.addr, step).body;
    let without = get(&s.addr, &format!("{step}&legend=0")).body;
    assert!(with_legend != without, "legend=0 leaves the legend out");
    let about: serde_json::Value =
        serde_json::from_str(&get(&s.addr, "/api/step.json?x=20&y=70&map=global&step=3").text())
            .unwrap();
    assert!(
        !about["legend"].as_array().unwrap().is_empty(),
        "step.json keeps the legend"
    );
}

//! The debugger commands against the renderer (issue 4): explain's radiance is the
//! rendered pixel, query's result is the renderer's search, trace's photons are the
//! stored ones; and their JSON is snapshot-tested.

use crate::common::{seed_method, shipped};
use crate::snapshots::snap;
use glam::Vec3;
use photonscope::explain_text;
use photonscope::gather_figures;
use photonscope::model_text as to_text;
use photonscope::render_frame;
use photonscope::Context;
use photonscope::Event;
use photonscope::Names;
use photonscope::{build_maps, BuildOptions, MapKind, NearestHeap, NoSearchRecord, Use};
use photonscope::{explain_model as answer, explain_pixel};
use photonscope::{frames, query_figures, StepPictures, MAX_FRAMES};
use photonscope::{life_answer, resolve_photon, trace_one, trace_range, PhotonRef};
use photonscope::{method_name, PhotonMaps, Scene, Settings, Silent};
use photonscope::{query_model as query_answer, run_query, run_query_in_order, SearchOrder, Step};
use photonscope::{search_in_order, QueryAt};

/// Snapshot names used by this module.
pub fn snapshot_names() -> Vec<String> {
    let mut v = Vec::new();
    for (scene, px) in EXPLAINED {
        v.push(format!("explain-{scene}-{}-{}", px.0, px.1));
    }
    for (scene, map, id) in TRACED {
        v.push(format!("trace-{scene}-{map}-{id}"));
    }
    v.push("query-cornell-pixel".into());
    v.push("figure-explain-cornell-32-40".into());
    v.push("figure-query-cornell-32-40".into());
    v.push("query-caustic-point".into());
    for (name, _) in TEXT_CASES {
        v.push(format!("explain-text-{name}"));
        v.push(format!("query-text-{name}"));
    }
    v.push("query-text-cornell-book".into());
    v
}

/// The number of steps a query's text lists: one a line, a folded line its count.
fn steps_in_text(text: &str, q: &photonscope::QueryAnswer) -> usize {
    let lines: Vec<&str> = text.lines().collect();
    lines[q.header.len()..lines.len() - q.result.len()]
        .iter()
        .map(|l| {
            match l
                .trim()
                .split_once(" photons tested not closer than r: nodes")
            {
                Some((n, _)) => n.parse::<usize>().unwrap(),
                None => 1,
            }
        })
        .sum()
}

/// The teaching product's text, snapshot-tested: one Cornell pixel at the defaults
/// (final gathering through the cache), with `--final-gather 0`, and under SPPM.
/// A named change to the settings.
type Case = (&'static str, fn(&mut Settings));

const TEXT_CASES: [Case; 3] = [
    ("cornell-defaults", |_| {}),
    ("cornell-final-gather-0", |s| s.photons.final_gather = 0),
    ("cornell-sppm", |s| {
        s.render.method = method_name("sppm");
        s.sppm.iterations = 4;
        s.sppm.photons_per_iteration = 2000;
    }),
];

#[test]
fn explain_and_query_text_snapshots() {
    use photonscope::query_text;
    use photonscope::{explain_answer, query_answer};
    for (name, set) in TEXT_CASES {
        let (sc, mut settings) = shipped("cornell.json");
        small(&mut settings);
        settings.photons.global = 2000;
        set(&mut settings);
        let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
        let ctx = Context::new(&sc, &settings, &maps);
        let names = fixed_names(&sc, &maps, "cornell");
        let a = explain_answer(&ctx, (20, 40), 0).unwrap();
        // The text is the model's sentences: the header is the test's own.
        snap(
            &format!("explain-text-{name}"),
            &explain_text(&a, &names, "explain cornell --pixel 20,40", 8),
        );
        let (q, _) = query_answer(
            &ctx,
            MapKind::Global,
            QueryAt::Pixel(20, 40),
            SearchOrder::Renderer,
        )
        .unwrap();
        let text = query_text(&q);
        assert_eq!(steps_in_text(&text, &q), q.steps.len(), "{name}");
        snap(&format!("query-text-{name}"), &text);
        if name == "cornell-final-gather-0" {
            // Jensen's order as the book writes it, every step listed.
            let order = SearchOrder::Book;
            let (q, _) =
                query_answer(&ctx, MapKind::Global, QueryAt::Pixel(20, 40), order).unwrap();
            let text = query_text(&q);
            assert_eq!(steps_in_text(&text, &q), q.steps.len(), "book order");
            assert!(q.counts.resumed > 0 && q.counts.pruned > 0);
            snap("query-text-cornell-book", &text);
        }
    }
}

#[test]
fn sppm_explain_is_the_render_and_its_query_is_the_last_gather() {
    use photonscope::{explain_answer, query_answer};
    let (sc, mut settings) = shipped("cornell.json");
    small(&mut settings);
    settings.render.width = 24;
    settings.render.height = 18;
    settings.render.method = method_name("sppm");
    settings.sppm.iterations = 5;
    settings.sppm.photons_per_iteration = 3000;
    let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    let ctx = Context::new(&sc, &settings, &maps);
    let frame = render_frame(&ctx, &Silent);
    let mut queried = 0;
    for y in (0..18).step_by(3) {
        for x in (0..24).step_by(3) {
            let a = explain_answer(&ctx, (x, y), 0).unwrap();
            let l = frame.get(x, y).to_array().map(|c| c as f64);
            assert_eq!(
                a.radiance, l,
                "pixel {x},{y}: explain's radiance is the render's"
            );
            let sppm = a.sppm.expect("an sppm explanation has the pixel's history");
            assert_eq!(sppm.iterations.len(), 5);
            let Some(last) = sppm.iterations.iter().rev().find(|i| i.visible) else {
                continue;
            };
            let (q, none) = query_answer(
                &ctx,
                MapKind::Global,
                QueryAt::Pixel(x, y),
                SearchOrder::Renderer,
            )
            .unwrap();
            assert!(none.is_none(), "sppm's search is not a kd-tree's");
            assert_eq!(q.order, "sppm-grid");
            assert_eq!(
                q.found as u32, last.m,
                "pixel {x},{y}: the query finds the photons the last gather used"
            );
            assert_eq!(q.r, last.r_gather);
            queried += 1;
        }
    }
    assert!(queried >= 20, "{queried} pixels queried");
}

const EXPLAINED: [(&str, (u32, u32)); 4] = [
    ("cornell", (10, 30)),
    ("cornell", (32, 40)),
    ("caustic", (40, 30)),
    ("seed", (20, 30)),
];
const TRACED: [(&str, &str, u32); 3] = [
    ("cornell", "global", 3),
    ("caustic", "caustic", 7),
    ("caustic", "global", 11),
];

/// A shipped scene at 64×48 with 400 photons per map, and its debugger maps.
fn setup(scene: &str) -> (Scene, Settings, PhotonMaps) {
    let (sc, mut settings) = shipped(&format!("{scene}.json"));
    seed_method(scene, &mut settings);
    small(&mut settings);
    let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    (sc, settings, maps)
}

/// Names whose trace commands do not depend on where the repository lies.
fn fixed_names<'a>(sc: &'a Scene, maps: &'a PhotonMaps, scene: &str) -> Names<'a> {
    Names {
        scene: sc,
        maps,
        trace: format!("photonscope trace scenes/{scene}.json --photons 400 --caustic-photons 400"),
    }
}

fn small(settings: &mut Settings) {
    settings.render.width = 64;
    settings.render.height = 48;
    settings.photons.global = 400;
    settings.photons.caustic = 400;
}

#[test]
fn explain_radiance_equals_rendered_pixel_for_every_method() {
    for scene in ["cornell", "caustic"] {
        for method in [
            method_name("jensen"),
            method_name("seed"),
            method_name("pathtrace"),
        ] {
            let (sc, mut settings) = shipped(&format!("{scene}.json"));
            small(&mut settings);
            settings.render.width = 24;
            settings.render.height = 18;
            settings.render.spp = 2;
            settings.render.method = method;
            settings.photons.final_gather = if method == method_name("jensen") {
                4
            } else {
                0
            };
            let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
            let ctx = Context::new(&sc, &settings, &maps);
            let frame = render_frame(&ctx, &Silent);
            for y in 0..18 {
                for x in 0..24 {
                    let e = explain_pixel(&ctx, x, y);
                    assert_eq!(
                        e.radiance.to_array(),
                        frame.get(x, y).to_array(),
                        "{scene} {method:?} pixel {x},{y}"
                    );
                    // An edge pixel of jensen takes its 16 sub-samples instead.
                    let edge = photonscope::edge_surfaces(&ctx, x, y);
                    let want = edge.map_or(2, |_| settings.render.edge_samples as usize);
                    assert_eq!(e.samples.len(), want, "{scene} {method:?} pixel {x},{y}");
                }
            }
        }
    }
}

#[test]
fn render_maps_equal_debugger_maps() {
    // The debugger builds its maps keeping the traced photons; the tree must be the
    // very tree the renderer builds.
    let (sc, mut settings) = shipped("cornell.json");
    small(&mut settings);
    let plain = build_maps(&sc, &settings, BuildOptions::default(), &Silent);
    let kept = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    assert_eq!(plain.global.map.photons(), kept.global.map.photons());
}

#[test]
fn query_equals_the_plain_search() {
    let (sc, mut settings) = shipped("cornell.json");
    small(&mut settings);
    settings.photons.global = 20_000;
    let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    let map = &maps.global.map;
    let mut heap = NearestHeap::new();
    for (i, p) in maps.global.pass.photons.iter().step_by(997).enumerate() {
        let x = p.p + Vec3::splat(i as f32 % 7.0);
        for n in [1, 10, 100] {
            let q = run_query(
                &maps.global,
                MapKind::Global,
                x,
                Some(p.n),
                n,
                40.0,
                Use::IndirectOnly,
            );
            map.locate(
                x,
                n,
                1600.0,
                |ph| photonscope::admit(ph, p.n, Use::IndirectOnly),
                &mut heap,
                &mut NoSearchRecord,
            );
            assert_eq!(q.photons, heap.sorted());
            assert!(!q.steps.is_empty());
        }
    }
}

#[test]
fn traced_photons_are_the_stored_photons() {
    let (sc, settings, maps) = setup("caustic");
    for stage in [&maps.global, &maps.caustic] {
        for id in 0..stage.pass.emitted as u32 {
            let life = trace_one(&sc, &stage.pass, id, settings.photons.seed);
            for (i, p) in &life.stored {
                assert_eq!(&stage.pass.photons[*i], p);
            }
        }
        let all = trace_range(
            &sc,
            &stage.pass,
            0,
            stage.pass.emitted as u32,
            settings.photons.seed,
        );
        assert_eq!(all.stored, stage.stored);
    }
    // The range's energy ledger is the pass's.
    let r = trace_range(&sc, &maps.global.pass, 0, 400, settings.photons.seed);
    assert_eq!(r.ledger[0].emitted, maps.global.pass.ledger[0].emitted);
}

#[test]
fn explain_trace_and_query_snapshots() {
    for (scene, (x, y)) in EXPLAINED {
        let (sc, settings, maps) = setup(scene);
        let ctx = Context::new(&sc, &settings, &maps);
        let e = explain_pixel(&ctx, x, y);
        let names = fixed_names(&sc, &maps, scene);
        snap(
            &format!("explain-{scene}-{x}-{y}"),
            &to_text(&answer(&ctx, &e, 0, &names)),
        );
    }
    for (scene, map, id) in TRACED {
        let (sc, settings, maps) = setup(scene);
        let stage = if map == "global" {
            &maps.global
        } else {
            &maps.caustic
        };
        let life = trace_one(&sc, &stage.pass, id, settings.photons.seed);
        let names = fixed_names(&sc, &maps, scene);
        snap(
            &format!("trace-{scene}-{map}-{id}"),
            &to_text(&life_answer(&life, &sc, &names, None)),
        );
    }
    let (sc, _, maps) = setup("cornell");
    let names = fixed_names(&sc, &maps, "cornell");
    let q = run_query(
        &maps.global,
        MapKind::Global,
        Vec3::new(271.0, 0.0, 300.0),
        Some(Vec3::Y),
        8,
        60.0,
        Use::IndirectOnly,
    );
    snap(
        "query-cornell-pixel",
        &to_text(&query_answer(&q, &maps.global, &names, "jensen")),
    );
    let (sc, _, maps) = setup("caustic");
    let names = fixed_names(&sc, &maps, "caustic");
    let q = run_query(
        &maps.caustic,
        MapKind::Caustic,
        Vec3::new(380.0, 0.0, 250.0),
        None,
        6,
        30.0,
        Use::All,
    );
    snap(
        "query-caustic-point",
        &to_text(&query_answer(&q, &maps.caustic, &names, "jensen")),
    );
}

#[test]
fn explain_counts_the_evictions_of_the_renderers_search() {
    // explain's "pushed out for nearer photons" is what the renderer's search did: the
    // recorded query in the renderer's order evicts exactly as many photons.
    let (sc, mut settings) = shipped("cornell.json");
    small(&mut settings);
    settings.photons.global = 20_000;
    // The global map read at the eye's hits (final gathering reads it only at its
    // rays' ends, without a recorded search).
    settings.photons.final_gather = 0;
    let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    let ctx = Context::new(&sc, &settings, &maps);
    let mut checked = 0;
    for (x, y) in (0..8).map(|k| (3 + 8 * k, 4 + 5 * k)) {
        let e = explain_pixel(&ctx, x, y);
        for ev in &e.samples[0] {
            let Event::Gather(g) = ev else { continue };
            if g.map != MapKind::Global || g.map_photons == 0 {
                continue;
            }
            let q = run_query(
                &maps.global,
                MapKind::Global,
                g.p,
                Some(g.n),
                g.n_wanted,
                g.max_radius,
                ctx.global.use_photons,
            );
            assert_eq!(q.counts().evicted as u32, g.evicted, "pixel {x},{y}");
            assert!(g.evicted <= g.beyond_r, "pixel {x},{y}");
            let book = run_query_in_order(
                &maps.global,
                MapKind::Global,
                g.p,
                Some(g.n),
                g.n_wanted,
                g.max_radius,
                ctx.global.use_photons,
                SearchOrder::Book,
            );
            assert_eq!(book.photons, q.photons);
            checked += 1;
        }
    }
    assert!(checked >= 4, "{checked} gathers checked");
}

/// Under `--method seed-as-written` the sum is divided by 2π r²: explain's recorded
/// estimate, its formula and its model's area show that division, and the estimate is
/// the indirect light the render adds to the ambient term, pixel by pixel.
#[test]
fn seed_as_written_explains_the_area_it_divides_by() {
    use photonscope::Formula;
    let (sc, mut settings) = shipped("seed.json");
    small(&mut settings);
    settings.photons.global = 4_000;
    settings.render.method = method_name("seed-as-written");
    let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    let ctx = Context::new(&sc, &settings, &maps);
    let frame = render_frame(&ctx, &Silent);
    let mut checked = 0;
    for (x, y) in (0..8).map(|k| (4 + 7 * k, 30 + 2 * k)) {
        let e = explain_pixel(&ctx, x, y);
        let gathers: Vec<_> = e.samples[0]
            .iter()
            .filter_map(|ev| match ev {
                Event::Gather(g) => Some(g),
                _ => None,
            })
            .collect();
        let Some(g) = gathers.first().filter(|g| g.found > 0) else {
            continue;
        };
        assert_eq!(gathers.len(), 1, "pixel {x},{y}: one global estimate");
        assert_eq!(g.disc, 2.0, "pixel {x},{y}");
        let Some((indirect, ambient)) = e.samples[0].iter().find_map(|ev| match ev {
            Event::Diffuse {
                indirect, ambient, ..
            } => Some((*indirect, *ambient)),
            _ => None,
        }) else {
            panic!("pixel {x},{y}: no diffuse sum");
        };
        assert_eq!(g.estimate, indirect, "pixel {x},{y}");
        let rendered = frame.get(x, y);
        for c in 0..3 {
            let want = (rendered[c] - ambient[c]) as f64;
            assert!(
                (g.estimate[c] as f64 - want).abs() <= 1e-5 * want.abs().max(1e-6),
                "pixel {x},{y}: gather {} vs rendered minus ambient {want}",
                g.estimate[c]
            );
        }
        // The formula divides the recorded sum by the area it shows: 2π r².
        let f = Formula::of(g);
        let area = 2.0 * std::f64::consts::PI * (g.r as f64).powi(2);
        assert!(
            (f.area.get() - area).abs() <= 1e-3 * area,
            "{} vs {area}",
            f.area
        );
        assert!(f.text.contains("2π r²"), "{}", f.text);
        let s = g.sum.element_sum() as f64 / f.area.get();
        let l = g.estimate.element_sum() as f64;
        assert!((s - l).abs() <= 2e-3 * l, "sum / area {s} vs estimate {l}");
        checked += 1;
    }
    assert!(checked >= 4, "{checked} pixels checked");
}

#[test]
fn explain_indents_each_specular_branch_under_its_hit() {
    // At a glass sphere the eye path splits; each branch line sits two spaces inside
    // the line of its hit, and the hits it leads to two spaces further.
    let (sc, settings, maps) = setup("caustic");
    let ctx = Context::new(&sc, &settings, &maps);
    let names = fixed_names(&sc, &maps, "caustic");
    let mut branches = 0;
    for y in (0..48).step_by(3) {
        for x in (0..64).step_by(3) {
            let text = explain_text(
                &answer(&ctx, &explain_pixel(&ctx, x, y), 0, &names),
                &names,
                "",
                3,
            );
            for line in text.lines() {
                let body = line.trim_start();
                let ind = line.len() - body.len();
                let depth_of = |prefix: &str| {
                    body.strip_prefix(prefix)
                        .and_then(|r| r.split(':').next())
                        .and_then(|d| d.parse::<usize>().ok())
                };
                if let Some(d) = body
                    .split_once(" branch of hit ")
                    .and_then(|(_, r)| r.split(':').next())
                    .and_then(|d| d.parse::<usize>().ok())
                {
                    assert_eq!(ind, 2 + 4 * d + 2, "{line}");
                    branches += 1;
                } else if let Some(d) = depth_of("hit ") {
                    assert_eq!(ind, 2 + 4 * d, "{line}");
                }
            }
        }
    }
    assert!(branches > 0);
}

#[test]
fn trace_by_stored_and_heap_index_names_the_same_photon() {
    let (_, _, maps) = setup("caustic");
    for stage in [&maps.global, &maps.caustic] {
        for node in [0u32, 3, 17] {
            let stored = stage.order[node as usize];
            let emission = stage.pass.photons[stored as usize].id;
            let by_node = resolve_photon(stage, PhotonRef::Node(node)).unwrap().0;
            let by_stored = resolve_photon(stage, PhotonRef::Stored(stored)).unwrap().0;
            assert_eq!((by_node, by_stored), (emission, emission));
        }
        let n = stage.pass.photons.len() as u32;
        assert!(resolve_photon(stage, PhotonRef::Stored(n)).is_err());
        assert!(resolve_photon(stage, PhotonRef::Node(n)).is_err());
    }
}

/// Cornell at 64×48 with 20,000 global photons, so that a gather holds its n photons.
fn setup_dense() -> (Scene, Settings, PhotonMaps) {
    let (sc, mut settings) = shipped("cornell.json");
    small(&mut settings);
    settings.photons.global = 20_000;
    // The global map read at the eye's hits, so that the pixel has a gather to draw.
    settings.photons.final_gather = 0;
    let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    (sc, settings, maps)
}

/// The gather pictures of one explained pixel (cornell 32,40: one diffuse hit).
fn gather_pictures(threads: usize) -> Vec<photonscope::Figure> {
    let (sc, settings, maps) = setup_dense();
    crate::common::with_threads(threads, || {
        let ctx = Context::new(&sc, &settings, &maps);
        let e = explain_pixel(&ctx, 32, 40);
        gather_figures(&ctx, &e, 0, "cornell.json").unwrap()
    })
}

/// The search pictures, step by step, of the query at cornell's pixel 32,40.
fn query_pictures(threads: usize) -> Vec<photonscope::Figure> {
    let (sc, settings, maps) = setup_dense();
    crate::common::with_threads(threads, || {
        let ctx = Context::new(&sc, &settings, &maps);
        let q = search_in_order(
            &ctx,
            MapKind::Global,
            QueryAt::Pixel(32, 40),
            SearchOrder::Renderer,
        )
        .unwrap();
        query_figures(&q, &maps.global, "cornell.json", StepPictures::Grouped).unwrap()
    })
}

fn figure_snapshot(figs: &[photonscope::Figure]) -> String {
    let mut s = String::new();
    for f in figs {
        s.push_str(&serde_json::to_string_pretty(&f.description_json()).unwrap());
        s.push('\n');
        s.push_str(&f.display_text());
        s.push('\n');
    }
    s
}

#[test]
fn gather_and_query_pictures_describe_themselves() {
    let g = gather_pictures(2);
    assert_eq!(
        g.iter().map(|f| f.file()).collect::<Vec<_>>(),
        ["gather-global.png"]
    );
    snap("figure-explain-cornell-32-40", &figure_snapshot(&g));
    let q = query_pictures(2);
    let names: Vec<&str> = q.iter().map(|f| f.file()).collect();
    assert_eq!(
        &names[..3],
        ["query-xy.png", "query-xz.png", "query-yz.png"]
    );
    assert_eq!(names.last(), Some(&"query-steps-sheet.png"));
    let steps = names.len() - 4;
    assert!((1..=MAX_FRAMES).contains(&steps), "{steps} step pictures");
    // Overviews, the first and last step and the sheet: the rest are alike.
    let pick: Vec<_> = [0, 1, 2, 3, q.len() - 2, q.len() - 1]
        .iter()
        .map(|&i| &q[i])
        .collect();
    let mut s = String::new();
    for f in pick {
        s.push_str(&figure_snapshot(std::slice::from_ref(f)));
    }
    snap("figure-query-cornell-32-40", &s);
}

#[test]
fn gather_and_query_pictures_are_the_same_on_any_thread_count() {
    let png = |figs: Vec<photonscope::Figure>| -> Vec<Vec<u8>> {
        figs.iter().map(|f| f.png().unwrap()).collect()
    };
    assert_eq!(png(gather_pictures(1)), png(gather_pictures(2)));
    assert_eq!(png(query_pictures(1)), png(query_pictures(2)));
}

#[test]
fn step_groups_cover_every_step_once_and_stay_few() {
    for len in [0usize, 1, 5, 47, 48, 49, 100, 919, 5000] {
        let steps: Vec<Step> = (0..len)
            .map(|i| {
                if i % 7 == 0 {
                    Step::Prune {
                        node: i as u32,
                        delta2: 1.0,
                        r2: 1.0,
                    }
                } else {
                    Step::Scan { node: i as u32 }
                }
            })
            .collect();
        let g = frames(&steps);
        assert!(g.len() <= MAX_FRAMES, "{len}: {} groups", g.len());
        let mut next = 0;
        for &(a, b) in &g {
            assert_eq!(a, next);
            assert!(b > a);
            next = b;
        }
        assert_eq!(next, len);
    }
}

#[test]
fn blocked_shadow_rays_name_their_blocker() {
    // Under the spheres of the caustic scene some shadow rays are blocked: each names
    // the object it meets first, and visible rays name none.
    let (sc, settings, maps) = setup("caustic");
    let ctx = Context::new(&sc, &settings, &maps);
    let (mut blocked, mut visible) = (0, 0);
    for y in (0..48).step_by(2) {
        for x in (0..64).step_by(2) {
            for ev in &explain_pixel(&ctx, x, y).samples[0] {
                if let Event::ShadowRay {
                    visible: v,
                    blocker,
                    ..
                } = ev
                {
                    if *v {
                        assert_eq!(*blocker, None);
                        visible += 1;
                    } else {
                        let o = blocker.expect("a blocked ray names its blocker");
                        assert!((o as usize) < sc.objects.len() + sc.lights.len());
                        blocked += 1;
                    }
                }
            }
        }
    }
    assert!(
        blocked > 0 && visible > 0,
        "{blocked} blocked, {visible} visible"
    );
}

/// What the book's `locate_photons` does, written out here on its own from the
/// pseudocode (Jensen 2001, section 6.3) over the map's nodes: the far-child tests with
/// their δ² and d², and the photons tested, in order.
#[derive(Debug, PartialEq)]
enum BookEvent {
    Visit(u32),
    FarTest(u32, f32, f32, bool),
    Photon(u32),
}

fn book_reference(
    map: &photonscope::PhotonMap,
    i: u32,
    q: Vec3,
    n: usize,
    d2: &mut f32,
    heap: &mut Vec<f32>,
    out: &mut Vec<BookEvent>,
) {
    let len = map.len() as u32;
    if 2 * i + 1 < len {
        let ph = map.get(i);
        let a = ph.axis() as usize;
        let delta = q[a] - ph.position()[a];
        out.push(BookEvent::Visit(i));
        let (near, far) = if delta < 0.0 {
            (2 * i + 1, 2 * i + 2)
        } else {
            (2 * i + 2, 2 * i + 1)
        };
        if near < len {
            book_reference(map, near, q, n, d2, heap, out);
        }
        if far < len {
            let take = delta * delta < *d2;
            out.push(BookEvent::FarTest(far, delta * delta, *d2, take));
            if take {
                book_reference(map, far, q, n, d2, heap, out);
            }
        }
    }
    out.push(BookEvent::Photon(i));
    let dist2 = (map.get(i).position() - q).length_squared();
    if dist2 < *d2 {
        heap.push(dist2);
        heap.sort_by(f32::total_cmp);
        heap.truncate(n);
        if heap.len() == n {
            *d2 = heap[n - 1];
        }
    }
}

#[test]
fn book_order_is_locate_photons_as_written() {
    // Near child, far child only if δ² < d² with d² as the near child left it, the
    // node's own photon last: the recorded steps against the pseudocode written out.
    let (_, _, maps) = setup("cornell");
    let map = &maps.global.map;
    let mut resumed = 0;
    for (k, q) in [
        Vec3::new(278.0, 0.0, 280.0),
        Vec3::new(100.0, 200.0, 5.0),
        Vec3::new(500.0, 540.0, 300.0),
        Vec3::new(0.0, 300.0, 500.0),
    ]
    .into_iter()
    .enumerate()
    {
        let n = [4, 8, 20, 50][k];
        let max_r = [40.0, 80.0, 150.0, 1000.0][k];
        let (mut d2, mut heap, mut want) = (max_r * max_r, Vec::new(), Vec::new());
        book_reference(map, 0, q, n, &mut d2, &mut heap, &mut want);
        let got_q = run_query_in_order(
            &maps.global,
            MapKind::Global,
            q,
            None,
            n,
            max_r,
            Use::All,
            SearchOrder::Book,
        );
        let got: Vec<BookEvent> = got_q
            .steps
            .iter()
            .filter_map(|s| match *s {
                Step::Visit { node, .. } => Some(BookEvent::Visit(node)),
                Step::Resume { node, delta2, r2 } => {
                    Some(BookEvent::FarTest(node, delta2, r2, true))
                }
                Step::Prune { node, delta2, r2 } => {
                    Some(BookEvent::FarTest(node, delta2, r2, false))
                }
                Step::Consider { node, .. } => Some(BookEvent::Photon(node)),
                Step::Defer { .. } | Step::Scan { .. } => None,
            })
            .collect();
        assert_eq!(got, want, "query {k} at {q}");
        resumed += want
            .iter()
            .filter(|e| matches!(e, BookEvent::FarTest(_, _, _, true)))
            .count();
        // And the same photons as the renderer's own search.
        let renderer = run_query(&maps.global, MapKind::Global, q, None, n, max_r, Use::All);
        assert_eq!(got_q.photons, renderer.photons, "query {k}");
    }
    assert!(
        resumed > 0,
        "no far child was searched after its near child"
    );
}

/// A pixel's query under a method that reads no photon map (or not the map asked for)
/// is refused with the method and the map named, not "reaches no diffuse surface";
/// the same point searched with `--at` is answered.
#[test]
fn query_at_a_pixel_names_the_method_that_reads_no_map() {
    let base = [
        "query",
        "scenes/cornell.json",
        "--width",
        "32",
        "--height",
        "32",
    ];
    let base = [&base[..], &["--photons", "2000"]].concat();
    for (more, method, map) in [
        (&["--method", "pathtrace"][..], "pathtrace", "global"),
        (
            &["--method", "seed", "--map", "caustic"][..],
            "seed",
            "caustic",
        ),
    ] {
        let args = [&base[..], more, &["--pixel", "16,28"]].concat();
        let e = crate::http::cli_error(&args);
        assert!(
            e.contains(&format!("--method {method} reads no {map} photon map")),
            "{e}"
        );
        let at = [&base[..], more, &["--at", "300,0,250", "--json"]].concat();
        let out = crate::http::cli(&at);
        assert!(!out.is_empty());
    }
}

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

//! The text and JSON answers snapshot-tested: explain, query and trace at fixed pixels and photons.

use super::*;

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
pub(super) type Case = (&'static str, fn(&mut Settings));

pub(super) const TEXT_CASES: [Case; 3] = [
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

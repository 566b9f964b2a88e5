//! The gather and search pictures of one explained pixel, on any thread count.

use super::*;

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

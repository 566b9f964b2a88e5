//! What explain and query say about a search: evictions, the seed's divided area, specular branches, blocked shadow rays, the book's locate_photons, a method that reads no map.

use super::*;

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

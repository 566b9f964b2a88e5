//! The debugger agrees with the renderer: explain is the rendered pixel under every method, query is the renderer's search, trace's photons are the stored ones.

use super::*;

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
            assert_eq!(q.order, SearchOrder::SppmGrid);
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

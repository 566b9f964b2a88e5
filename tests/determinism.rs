//! Byte-identical results with any number of threads (issue 2, part 11d).

use crate::common::{shipped, with_threads};
use photonscope::render_frame;
use photonscope::Context;
use photonscope::{build_maps, BuildOptions};
use photonscope::{encode_image, ImageFormat};
use photonscope::{method_name, MethodName, Silent};

fn render_bytes(method: MethodName, threads: usize) -> (Vec<u8>, Vec<[f32; 3]>) {
    let (scene, mut settings) = shipped("caustic.json");
    settings.render.method = method;
    settings.render.width = 48;
    settings.render.height = 36;
    settings.photons.global = 20_000;
    settings.photons.caustic = 20_000;
    with_threads(threads, || {
        let maps = build_maps(&scene, &settings, BuildOptions::DEBUG, &Silent);
        let frame = render_frame(&Context::new(&scene, &settings, &maps), &Silent);
        let photons = maps
            .global
            .pass
            .photons
            .iter()
            .map(|p| p.p.to_array())
            .collect();
        (
            encode_image(&frame, ImageFormat::Pfm, 1.0).unwrap(),
            photons,
        )
    })
}

#[test]
fn one_and_two_threads_give_identical_images_and_photons() {
    for method in [
        method_name("jensen"),
        method_name("seed"),
        method_name("pathtrace"),
    ] {
        let (a, pa) = render_bytes(method, 1);
        let (b, pb) = render_bytes(method, 2);
        assert!(a == b, "{method:?}: images differ");
        assert!(pa == pb, "{method:?}: photons differ");
        assert!(!pa.is_empty());
    }
}

#[test]
fn dumps_are_identical_with_one_and_two_threads() {
    use photonscope::{dump_files, DumpOptions, Run};
    let (scene, mut settings) = shipped("caustic.json");
    settings.render.width = 40;
    settings.render.height = 30;
    settings.photons.global = 3000;
    settings.photons.caustic = 3000;
    let files = |t| {
        with_threads(t, || {
            let run = Run::new(&scene, &settings, &Silent);
            let opts = DumpOptions {
                steps: true,
                ..DumpOptions::default()
            };
            dump_files(&run, &opts).unwrap()
        })
    };
    let (a, b) = (files(1), files(2));
    // Every figure of both maps, the kd-tree steps included (PNG bytes compared).
    let pngs = a.iter().filter(|(n, _)| n.ends_with(".png")).count();
    assert!(pngs >= 25, "{pngs} pictures");
    assert!(a.iter().any(|(n, _)| n == "caustic-kdtree-steps-sheet.png"));
    assert_eq!(a.len(), b.len());
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(ba == bb, "{na} differs between 1 and 2 threads");
    }
}

//! What the debugger costs: the plain eye pass against the same pass with the dump's
//! per-pixel recorder, and a whole `dump` against a whole `render`, on cornell.json at
//! its defaults. Each figure is the best of three runs.
//!
//! Run with `cargo run --release --example recording_cost`.

use photonscope::Context;
use photonscope::PixelGatherRecorder;
use photonscope::{build_maps, BuildOptions};
use photonscope::{dump_files, DumpOptions, Run};
use photonscope::{encode_image, ImageFormat};
use photonscope::{load_scene, Silent};
use photonscope::{render_frame, render_frame_with};
use std::path::Path;
use std::time::Instant;

fn best<T>(mut f: impl FnMut() -> T) -> f64 {
    (0..3)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.json");
    let (scene, settings) = load_scene(&path).expect("cornell.json loads");
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let ctx = Context::new(&scene, &settings, &maps);
    let plain = best(|| render_frame(&ctx, &Silent));
    let recorded = best(|| render_frame_with(&ctx, PixelGatherRecorder::default, &Silent));
    let render_all = best(|| {
        let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
        let frame = render_frame(&Context::new(&scene, &settings, &maps), &Silent);
        encode_image(&frame, ImageFormat::Png, 1.0).expect("png")
    });
    let dump_all = best(|| {
        let run = Run::new(&scene, &settings, &Silent);
        dump_files(&run, &DumpOptions::default()).expect("dump")
    });
    let run = Run::new(&scene, &settings, &Silent);
    let files_only = best(|| dump_files(&run, &DumpOptions::default()).expect("dump"));
    println!(
        "cornell.json at its defaults, {} threads, best of 3:",
        rayon::current_num_threads()
    );
    println!("  eye pass, no recorder (what render runs)      {plain:>8.3} s");
    println!(
        "  eye pass, per-pixel gather recorder (dump)    {recorded:>8.3} s   ({:.2}x)",
        recorded / plain
    );
    println!("  whole render: photons, maps, eye pass, PNG    {render_all:>8.3} s");
    println!(
        "  whole dump: the same plus every stage's files {dump_all:>8.3} s   ({:.2}x of render)",
        dump_all / render_all
    );
    println!("    of which making the files                   {files_only:>8.3} s");
}

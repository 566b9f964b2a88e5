//! Figures legible on a slide (issue 19 part 5), measured on the display lists: every
//! kind of figure photonscope draws is made here (a dump's with --steps, explain's,
//! query's, trace's, SPPM's and check's: over 90 figures), and each
//! text's laid-out box (its left and top, the font's width of the text and its line
//! height at its size) is checked against every other text's box of the same figure,
//! and its size against the floor below, in both figure styles (`screen`, the default,
//! and `slide`).

use crate::common::shipped;
use photonscope::{dump_figure_list, DumpOptions, Run, View};
use photonscope::{explain_answer, search_in_order, trace_answer, QueryAt, TraceReply, TraceWhat};
use photonscope::{font, with_style, Figure, FigureStyle, Prim};
use photonscope::{query_figures, SearchOrder, StepPictures};
use photonscope::{Context, MapKind, Settings, Silent};

/// A text's box: left, top, right, bottom, in picture pixels; its size; its words.
type TextBox = (f32, f32, f32, f32, f32, String);

fn text_boxes(f: &Figure) -> Vec<TextBox> {
    boxes(&f.canvas)
}

/// The text boxes of what was drawn on `c`.
fn boxes(c: &photonscope::Canvas) -> Vec<TextBox> {
    c.display_list()
        .prims
        .iter()
        .filter_map(|p| match p {
            Prim::Text { x, y, px, text, .. } => {
                let (x, y) = (*x as f32, *y as f32);
                let w = font::text_width(text, *px);
                Some((x, y, x + w, y + font::line_height(*px), *px, text.clone()))
            }
            _ => None,
        })
        .collect()
}

/// The pairs of texts of `f` whose boxes overlap (by more than a pixel each way: the
/// font's line height includes its leading).
fn overlaps(f: &Figure) -> Vec<String> {
    let b = text_boxes(f);
    let mut out = Vec::new();
    for i in 0..b.len() {
        for j in i + 1..b.len() {
            let (p, q) = (&b[i], &b[j]);
            let w = p.2.min(q.2) - p.0.max(q.0);
            let h = p.3.min(q.3) - p.1.max(q.1);
            if w > 1.0 && h > 1.0 {
                out.push(format!("{}: {:?} and {:?}", f.file(), p.5, q.5));
            }
        }
    }
    out
}

fn small(mut s: Settings, w: u32, h: u32) -> Settings {
    s.render.width = w;
    s.render.height = h;
    s
}

/// One of every kind of figure: a dump's (photons, kd-tree views and steps, the gather
/// heatmaps, the cache), explain's (gathers, final gather, cache lookup), query's steps,
/// trace's, SPPM's (heatmaps, convergence, disc) and check's.
fn every_kind() -> Vec<Figure> {
    let mut figs = Vec::new();
    // The Cornell box at its defaults (final gathering through the cache), small.
    let (sc, s) = shipped("cornell.json");
    let mut s = small(s, 96, 96);
    s.photons.global = 20_000;
    let run = Run::new(&sc, &s, &Silent);
    let with_steps = DumpOptions {
        steps: true,
        ..DumpOptions::default()
    };
    figs.extend(dump_figure_list(&run, &with_steps).unwrap());
    let ctx = Context::with_cache(&sc, &s, &run.maps, run.cache.as_ref());
    let a = explain_answer(&ctx, (30, 80), 0).unwrap();
    let name = run.scene_name();
    figs.extend(
        photonscope::final_gather_figure(&ctx, &a, &name, photonscope::Backdrop::Rendered).unwrap(),
    );
    figs.extend(
        photonscope::cache_lookup_figure(&ctx, &a, &name, photonscope::Backdrop::Rendered).unwrap(),
    );
    // The global map read directly: the gather pictures and the search's steps.
    let mut direct = s.clone();
    direct.photons.final_gather = 0;
    let dctx = Context::new(&sc, &direct, &run.maps);
    let e = photonscope::explain_pixel(&dctx, 30, 80);
    figs.extend(photonscope::gather_figures(&dctx, &e, 0, &name).unwrap());
    let q = search_in_order(
        &dctx,
        MapKind::Global,
        QueryAt::Pixel(30, 80),
        SearchOrder::Book,
    )
    .unwrap();
    figs.extend(query_figures(&q, &run.maps.global, &name, StepPictures::Grouped).unwrap());
    if let TraceReply::Life(l) =
        trace_answer(&sc, &s, &run.maps, MapKind::Global, TraceWhat::Photon(7)).unwrap()
    {
        let view = View::new(&run);
        figs.extend(
            photonscope::trace_figures(&l, &view, &photonscope::Plan::of(&sc), &name).unwrap(),
        );
    }
    // The caustic scene's dump (both maps' views).
    let (csc, cs) = shipped("caustic.json");
    let mut cs = small(cs, 64, 48);
    cs.photons.global = 2000;
    cs.photons.caustic = 2000;
    cs.photons.final_gather = 0;
    let crun = Run::new(&csc, &cs, &Silent);
    figs.extend(dump_figure_list(&crun, &DumpOptions::default()).unwrap());
    // SPPM: the heatmaps of one dump, the convergence plot and one pixel's disc.
    let mut ss = small(shipped("cornell.json").1, 48, 48);
    ss.render.method = photonscope::method_name("sppm");
    ss.sppm.iterations = 4;
    ss.sppm.photons_per_iteration = 3000;
    let opts = photonscope::SppmOptions {
        snapshot_every: Some(2),
        ..Default::default()
    };
    let sr = photonscope::render_sppm(&sc, &ss, &opts, &Silent).unwrap();
    use photonscope::{convergence_plot, heatmap, shared_range, SnapshotMap};
    for m in SnapshotMap::ALL {
        let range = shared_range(&sr.snapshots, m);
        for snap in &sr.snapshots {
            figs.push(
                heatmap(
                    snap,
                    (48, 48),
                    m,
                    range,
                    "cornell.json",
                    (&ss, sr.initial_radius),
                )
                .unwrap(),
            );
        }
    }
    figs.push(convergence_plot(&sr, &ss, "cornell.json").unwrap());
    let srun = Run::new(&sc, &ss, &Silent);
    let sa = explain_answer(
        &Context::with_cache(&sc, &ss, &srun.maps, srun.cache.as_ref()),
        (24, 40),
        0,
    )
    .unwrap();
    if let Some(v) = &sa.sppm {
        figs.extend(photonscope::sppm_disc_figure(v, [24, 40], "cornell.json").unwrap());
    }
    figs.extend(check_figures());
    figs
}

/// check's pictures (check.png, zscore.png): a path-traced image of another seed
/// against photonscope's own, small.
fn check_figures() -> Vec<Figure> {
    use photonscope::{render_seed, CheckOptions, Encoding, InputImage, Reference};
    let (sc, mut s) = shipped("cornell.json");
    s.render.method = photonscope::method_name("pathtrace");
    let mut s = small(s, 32, 32);
    s.render.spp = 4;
    let opts = CheckOptions {
        block: 8,
        ..CheckOptions::default()
    };
    let r = Reference::new(&sc, &s, opts, Encoding::Linear, &Silent).unwrap();
    let frame = render_seed(&sc, &s, 5);
    let image = InputImage {
        frame: frame.clone(),
        encoding: Encoding::Linear,
    };
    let rep = r.check(&["image0".to_string()], &[image], "").unwrap();
    vec![
        photonscope::check_figure(&rep, &frame, &r.mean_frame, s.render.exposure).unwrap(),
        photonscope::zscore_figure(&rep, &r).unwrap(),
    ]
}

/// Every text box of `figs` that overlaps another of its figure.
fn all_overlaps(figs: &[Figure]) -> Vec<String> {
    figs.iter().flat_map(overlaps).collect()
}

/// Every text of `figs` set below `floor` pixels.
fn smaller_than(figs: &[Figure], floor: f32) -> Vec<String> {
    figs.iter()
        .flat_map(|f| {
            text_boxes(f)
                .into_iter()
                .filter(|b| b.4 < floor)
                .map(|b| format!("{}: {:?} at {} px", f.file(), b.5, b.4))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The texts of `c` whose box runs out of its `w` × `h` area by more than a pixel,
/// described as `file`'s, `area` naming the area.
fn out_of(c: &photonscope::Canvas, file: &str, area: &str) -> Vec<String> {
    let (w, h) = (c.width() as f32, c.height() as f32);
    boxes(c)
        .into_iter()
        .filter(|b| b.0 < -1.0 || b.1 < -1.0 || b.2 > w + 1.0 || b.3 > h + 1.0)
        .map(|b| {
            let (x0, y0, x1, y1) = (b.0, b.1, b.2, b.3);
            format!(
                "{file}: {:?} at ({x0}, {y0})..({x1}, {y1}) out of the {w}x{h} {area}",
                b.5
            )
        })
        .collect()
}

/// Every text of `figs` whose box runs out of its picture, or out of the plot when it
/// was drawn on the plot (by more than a pixel).
fn cut_off(figs: &[Figure]) -> Vec<String> {
    figs.iter()
        .flat_map(|f| {
            let mut out = out_of(&f.canvas, f.file(), "picture");
            out.extend(out_of(&f.plot, f.file(), "plot"));
            out
        })
        .collect()
}

#[test]
fn no_text_of_any_figure_overlaps_another() {
    let figs = every_kind();
    let mut kinds: Vec<&str> = figs.iter().map(|f| f.file()).collect();
    kinds.sort();
    kinds.dedup();
    let mut sizes: Vec<(String, f32)> = figs
        .iter()
        .map(|f| {
            let min = text_boxes(f)
                .iter()
                .map(|b| b.4)
                .fold(f32::INFINITY, f32::min);
            (f.file().to_string(), min)
        })
        .collect();
    sizes.sort_by(|a, b| a.1.total_cmp(&b.1));
    eprintln!(
        "{} figures; smallest text sizes: {:?}",
        figs.len(),
        &sizes[..sizes.len().min(40)]
    );
    eprintln!("{} kinds: {kinds:?}", kinds.len());
    let bad = all_overlaps(&figs);
    assert!(bad.is_empty(), "{} overlapping texts: {bad:#?}", bad.len());
    let cut = cut_off(&figs);
    assert!(cut.is_empty(), "{} texts cut off: {cut:#?}", cut.len());
}

/// The smallest text of the default (`screen`) style, in pixels at full size: sized for
/// reading the picture at full size (in-plot labels of the query views 13 px, ticks and
/// notes 16 px). Shown at half size, use `--style slide` (below).
const SMALLEST_SCREEN_PX: f32 = 13.0;

#[test]
fn no_text_of_any_screen_figure_is_smaller_than_its_floor() {
    let small = smaller_than(&every_kind(), SMALLEST_SCREEN_PX);
    assert!(small.is_empty(), "{small:#?}");
}

/// Issue 19 part 5 under `--style slide`: every text of every kind of figure at least
/// 22 px (11 px when the picture is shown at half its size), none overlapping another,
/// none cut off by the picture's edge.
#[test]
fn every_slide_figure_sets_every_text_at_11_px_at_half_size_and_none_overlaps() {
    let figs = with_style(FigureStyle::Slide, every_kind);
    assert!(figs.len() > 90, "{} figures", figs.len());
    let small = smaller_than(&figs, 2.0 * 11.0);
    assert!(
        small.is_empty(),
        "{} texts below 22 px: {small:#?}",
        small.len()
    );
    let bad = all_overlaps(&figs);
    assert!(bad.is_empty(), "{} overlapping texts: {bad:#?}", bad.len());
    let cut = cut_off(&figs);
    assert!(cut.is_empty(), "{} texts cut off: {cut:#?}", cut.len());
}

//! Snapshot tests of the figures (issue 8, part 9): each figure's manifest entry (its
//! description: title, legend, colour bar, axes) and its display list (what was drawn
//! where, in which colour), so that a changed legend entry, tick or colour shows as a
//! reviewable diff. The PNG bytes themselves are compared across thread counts in
//! determinism.rs and against docs/ in docs_pictures.rs.

use crate::common::shipped;
use crate::snapshots::Snaps;
use photonscope::Figure;
use photonscope::Silent;
use photonscope::{dump_figure_list, DumpOptions, MapChoice, Run};

/// The figures of a small dump of caustic.json (both maps), in manifest order.
pub const CAUSTIC: [&str; 17] = [
    "photons.png",
    "kdtree.png",
    "kdtree-xy.png",
    "kdtree-xz.png",
    "kdtree-yz.png",
    "caustic-kdtree.png",
    "caustic-kdtree-xy.png",
    "caustic-kdtree-xz.png",
    "caustic-kdtree-yz.png",
    "radius.png",
    "count.png",
    "estimate.png",
    "bound.png",
    "caustic-radius.png",
    "caustic-count.png",
    "caustic-estimate.png",
    "caustic-bound.png",
];

/// The kd-tree step figures of cornell.json whose full display list is kept (the deeper
/// levels and the sheet keep only their description: their lists are hundreds of planes).
pub const STEPS: [&str; 4] = [
    "kdtree-steps-level-0.png",
    "kdtree-steps-level-1.png",
    "kdtree-steps-level-2.png",
    "kdtree-steps-level-3.png",
];

fn name(scene: &str, file: &str) -> String {
    format!("figure-{scene}-{}", file.trim_end_matches(".png"))
}

/// Every snapshot name this module uses.
pub fn snapshot_names() -> Vec<String> {
    let mut v: Vec<String> = CAUSTIC.iter().map(|f| name("caustic", f)).collect();
    v.extend(STEPS.iter().map(|f| name("cornell", f)));
    v.push(name("cornell", "kdtree-steps-sheet.png"));
    v
}

fn text(f: &Figure, display: bool) -> String {
    let mut s = serde_json::to_string_pretty(&f.description_json()).unwrap();
    if display {
        s.push_str("\n--- display list ---\n");
        s.push_str(&f.display_text());
    }
    s
}

#[test]
fn caustic_figures_describe_themselves() {
    let (sc, mut settings) = shipped("caustic.json");
    settings.render.width = 64;
    settings.render.height = 48;
    settings.photons.global = 400;
    settings.photons.caustic = 400;
    // Without final gathering (the shipped scene's default), so that the global map's
    // gathers come from the eye pass itself rather than from a second, direct pass.
    settings.photons.final_gather = 0;
    let run = Run::new(&sc, &settings, &Silent);
    let figs = dump_figure_list(&run, &DumpOptions::default()).unwrap();
    let files: Vec<&str> = figs.iter().map(|f| f.file()).collect();
    assert_eq!(files, CAUSTIC);
    let mut snaps = Snaps::default();
    for f in &figs {
        let d = &f.description;
        // Every picture says what it shows and what its colours mean.
        assert!(
            !d.title.is_empty() && d.subtitle.contains("caustic.json"),
            "{}",
            d.file
        );
        assert!(!d.legend.is_empty() || d.colour_bar.is_some(), "{}", d.file);
        assert!(d.map.is_some(), "{}", d.file);
        snaps.snap(&name("caustic", f.file()), &text(f, true));
    }
    snaps.finish();
}

#[test]
fn kdtree_steps_add_one_level_per_picture() {
    let (sc, mut settings) = shipped("cornell.json");
    settings.render.width = 32;
    settings.render.height = 32;
    settings.photons.global = 100;
    let run = Run::new(&sc, &settings, &Silent);
    let opts = DumpOptions {
        steps: true,
        maps: MapChoice::Global,
        ..DumpOptions::default()
    };
    let figs = dump_figure_list(&run, &opts).unwrap();
    let steps: Vec<&Figure> = figs
        .iter()
        .filter(|f| f.file().starts_with("kdtree-steps-level-"))
        .collect();
    let mut snaps = Snaps::default();
    // One picture per level the tree has, and no more.
    let n = run.maps.global.map.len();
    let levels = (usize::BITS - n.leading_zeros()) as usize;
    assert_eq!(steps.len(), levels, "{n} photons");
    for (l, f) in steps.iter().enumerate() {
        // Level l's legend lists the levels 0..=l that have planes, and no deeper one.
        let listed: Vec<&str> = f
            .description
            .legend
            .iter()
            .filter(|e| e.label.starts_with("level "))
            .map(|e| e.label.as_str())
            .collect();
        assert!(listed.len() <= l + 1, "{}: {listed:?}", f.file());
        assert!(
            !listed
                .iter()
                .any(|e| e.starts_with(&format!("level {} ", l + 1))),
            "{listed:?}"
        );
        if l < STEPS.len() {
            snaps.snap(&name("cornell", f.file()), &text(f, true));
        }
    }
    let sheet = figs
        .iter()
        .find(|f| f.file() == "kdtree-steps-sheet.png")
        .unwrap();
    snaps.snap(&name("cornell", sheet.file()), &text(sheet, false));
    snaps.finish();
}

/// Under final gathering the eye pass searches no global map at the eye hits; a dump
/// then reads it directly in a second pass, so its global gathers are exactly those of
/// the same dump with `--final-gather 0`, while its image is the final-gathered one.
#[test]
fn a_final_gathering_dump_shows_the_global_gather_it_replaces() {
    let (sc, mut fg) = shipped("cornell.json");
    fg.render.width = 24;
    fg.render.height = 24;
    fg.photons.global = 2_000;
    assert!(fg.photons.final_gather > 0);
    let mut direct = fg.clone();
    direct.photons.final_gather = 0;
    let a = Run::new(&sc, &fg, &Silent);
    let b = Run::new(&sc, &direct, &Silent);
    assert!(a.global_read_directly && !b.global_read_directly);
    let globals = |r: &Run| -> Vec<_> {
        r.pixels
            .iter()
            .map(|p| p.as_ref().and_then(|g| g.global))
            .collect()
    };
    assert!(globals(&a).iter().filter(|g| g.is_some()).count() > 400);
    assert_eq!(globals(&a), globals(&b));
    // The picture is still final gathering's.
    assert_ne!(a.frame.pixels, b.frame.pixels);
}

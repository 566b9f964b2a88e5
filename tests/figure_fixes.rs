//! The figures a student found hard to read (issue 31, part 6), each held to what it
//! now shows: the scene's edges on the nearly one-coloured count and bound maps, the
//! room under a photon's top view, contact-sheet tiles without cut words, the caustic
//! focus in the caustic map's colour, and a log bar where a range spans a decade.

use crate::common::{scene_from, shipped};
use photonscope::{build_maps, BuildOptions, Context, MapKind, Silent};
use photonscope::{dump_figure_list, DumpOptions, Figure, MapChoice, Plan, Run};
use photonscope::{query_figures, search_in_order, QueryAt, SearchOrder, StepPictures};

/// One square quad on the floor and one sphere above it.
const QUAD_AND_SPHERE: &str = r#"{
  "camera": {"eye": [0, 5, -8], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40, "width": 16, "height": 16, "spp": 1},
  "lights": [{"type": "point", "position": [0, 4, 0], "power": [100, 100, 100]}],
  "materials": {"white": {"type": "diffuse", "albedo": [0.8, 0.8, 0.8]}},
  "objects": [
    {"type": "quad", "vertices": [[-2, 0, -2], [2, 0, -2], [2, 0, 2], [-2, 0, 2]], "material": "white"},
    {"type": "sphere", "center": [0, 1, 0], "radius": 0.5, "material": "white"}
  ],
  "photons": {"global": 100}
}"#;

#[test]
fn a_plan_draws_a_quads_four_sides_and_not_its_diagonal() {
    let (sc, _) = scene_from("plan.json", QUAD_AND_SPHERE);
    let plan = Plan::of(&sc);
    assert_eq!(plan.edges.len(), 4, "{:?}", plan.edges);
    for (a, b) in &plan.edges {
        // Each side runs along x or along z: a diagonal would change both.
        let d = *b - *a;
        assert!(d.x == 0.0 || d.z == 0.0, "a diagonal {a} → {b}");
        assert!((d.length() - 4.0).abs() < 1e-5);
    }
    assert_eq!(plan.spheres, [(glam::Vec3::new(0.0, 1.0, 0.0), 0.5)]);
}

#[test]
fn the_cornell_plan_holds_the_room_and_both_blocks() {
    let (sc, _) = shipped("cornell.json");
    let plan = Plan::of(&sc);
    // Five walls, the light and two blocks of five faces: every quad's four sides
    // (shared sides between separate quads are drawn once per quad).
    assert!(
        plan.edges.len() >= 4 * (5 + 1 + 2 * 5),
        "{}",
        plan.edges.len()
    );
    // Some edges lie inside the room, away from its walls: the blocks.
    let inside = plan
        .edges
        .iter()
        .filter(|(a, _)| a.x > 50.0 && a.x < 500.0 && a.z > 50.0 && a.z < 500.0)
        .count();
    assert!(inside >= 8, "{inside} edges inside the room");
}

fn cornell_dump() -> Vec<Figure> {
    let (sc, mut settings) = shipped("cornell.json");
    settings.render.width = 64;
    settings.render.height = 64;
    settings.photons.global = 4_000;
    settings.photons.final_gather = 0;
    let run = Run::new(&sc, &settings, &Silent);
    let opts = DumpOptions {
        maps: MapChoice::Global,
        ..DumpOptions::default()
    };
    dump_figure_list(&run, &opts).unwrap()
}

#[test]
fn count_and_bound_maps_draw_the_scenes_edges() {
    let figs = cornell_dump();
    for file in ["count.png", "bound.png"] {
        let f = figs.iter().find(|f| f.file() == file).unwrap();
        assert!(
            f.description
                .legend
                .iter()
                .any(|e| e.label.starts_with("scene edges")),
            "{file}: no legend entry for the edges"
        );
        assert!(
            f.display_text().contains("scene edges"),
            "{file}: the edges are not drawn"
        );
    }
    // A radius map gets the edges exactly when most of its pixels sit at the maximum
    // radius (one flat colour), and then says how many do.
    let r = figs.iter().find(|f| f.file() == "radius.png").unwrap();
    let flat = r
        .description
        .notes
        .iter()
        .any(|n| n.contains("the search reached the maximum radius"));
    assert_eq!(r.display_text().contains("scene edges"), flat);
}

#[test]
fn contact_sheet_tiles_carry_no_cut_words() {
    let (sc, mut settings) = shipped("cornell.json");
    settings.render.width = 64;
    settings.render.height = 64;
    // A small n: the search stops at n photons well inside the maximum radius, whose
    // circle then leaves the view zoomed to the found radius.
    settings.photons.global = 50_000;
    settings.photons.gather = 10;
    settings.photons.final_gather = 0;
    let maps = build_maps(&sc, &settings, BuildOptions::DEBUG, &Silent);
    let ctx = Context::new(&sc, &settings, &maps);
    let q = search_in_order(
        &ctx,
        MapKind::Global,
        QueryAt::Pixel(32, 60),
        SearchOrder::Renderer,
    )
    .unwrap();
    let figs = query_figures(&q, &maps.global, "cornell.json", StepPictures::Grouped).unwrap();
    let sheet = figs
        .iter()
        .find(|f| f.file() == "query-steps-sheet.png")
        .unwrap();
    let step = figs
        .iter()
        .find(|f| f.file().starts_with("query-step-"))
        .unwrap();
    // The full-size step picture has room for the words; the sheet's tiles do not, and
    // the sheet's note says it once instead.
    assert!(step.display_text().contains("reaches beyond this view"));
    assert!(!sheet.display_text().contains("reaches beyond this view"));
    assert!(
        sheet
            .description
            .notes
            .iter()
            .any(|n| n.contains("reaches beyond the tiles' view")),
        "{:?}",
        sheet.description.notes
    );
}

#[test]
fn a_colour_bar_spanning_more_than_a_decade_is_logarithmic() {
    use photonscope_figure::ticks::Scale;
    // docs/figures/caustic-caustic-radius.png's range: r from 0.0891 at the focus to the
    // maximum radius 8 everywhere else, which a linear bar painted one yellow.
    assert_eq!(Scale::for_range(0.0891, 8.0), Scale::Log);
    // The global map's radius over the Cornell box (5.3 to 28) stays linear.
    assert_eq!(Scale::for_range(5.28, 28.0), Scale::Linear);
    // And a heatmap's bar follows the rule.
    let (sc, mut settings) = shipped("caustic.json");
    settings.render.width = 64;
    settings.render.height = 48;
    settings.photons.global = 2_000;
    settings.photons.caustic = 20_000;
    settings.photons.final_gather = 0;
    let run = Run::new(&sc, &settings, &Silent);
    let figs = dump_figure_list(&run, &DumpOptions::default()).unwrap();
    for f in figs.iter().filter(|f| f.file().ends_with("radius.png")) {
        let bar = f.description.colour_bar.as_ref().unwrap();
        assert_eq!(
            bar.scale == Scale::Log,
            bar.min > 0.0 && bar.max / bar.min > 10.0,
            "{}: {} to {} on a {:?} bar",
            f.file(),
            bar.min,
            bar.max,
            bar.scale
        );
    }
}

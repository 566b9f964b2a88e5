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
    for (name, _) in texts::TEXT_CASES {
        v.push(format!("explain-text-{name}"));
        v.push(format!("query-text-{name}"));
    }
    v.push("query-text-cornell-book".into());
    v
}

mod agreement;
mod final_gather;
mod pictures;
mod search;
mod texts;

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

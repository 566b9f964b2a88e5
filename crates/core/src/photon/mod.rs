//! Photons: tracing them from the lights, storing them in balanced kd-trees, and
//! estimating radiance from the nearest ones.

mod emitter;
mod estimate;
pub mod file;
mod irradiance;
mod kdtree;
mod persist;
mod point_grid;
mod stored;
mod trace;

pub use crate::record::{Bound, MapKind, PhotonFlags};
pub use emitter::{CausticEmitter, GlobalEmitter};
pub use estimate::{
    admit, irradiance_estimate, planted_irradiance_estimate, radiance_estimate,
    radiance_estimate_with, GatherParams, Lookup, Use, NORMAL_COS_MIN,
};
pub use irradiance::{disc_coverage, disc_fraction, disc_is_whole, IrradianceMap};
pub use kdtree::{
    depth_of, left_subtree_size, Consider, Found, NearestHeap, Neighbor, NoSearchRecord, NodeInfo,
    PhotonMap, Reject, SearchRecorder,
};
pub use point_grid::{GridPoint, PointGrid};
pub use stored::Photon;
pub use trace::{
    trace_pass, trace_pass_in, trace_photon, Emitters, LightLedger, PassSource, PhotonAnomalies,
    PhotonPass, TracedPhoton, CHUNK,
};

use crate::progress::Progress;
use crate::scene::Scene;
use crate::settings::{MethodName, Planted, Settings};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// One map and how it was made.
#[derive(Clone, Debug, Default)]
pub struct MapStage {
    /// The photon pass (its full-precision photons are kept only when asked for).
    pub pass: PhotonPass,
    /// Number of photons the pass stored (also when `pass.photons` was dropped).
    pub stored: usize,
    /// Total stored power.
    pub stored_power: glam::DVec3,
    /// The balanced tree.
    pub map: PhotonMap,
    /// For each heap node, the index of its photon in `pass.photons` (kept with them).
    pub order: Vec<u32>,
    /// Time spent tracing.
    pub trace_time: Duration,
    /// Time spent balancing.
    pub balance_time: Duration,
    /// Why the map is not used or empty, if it is.
    pub note: Option<String>,
}

/// The photon maps of a render.
#[derive(Clone, Debug, Default)]
pub struct PhotonMaps {
    /// The global map.
    pub global: MapStage,
    /// The caustic map.
    pub caustic: MapStage,
    /// Irradiance precomputed at every fourth global-map photon, for final gathering.
    pub irradiance: IrradianceMap,
    /// Time spent precomputing irradiance.
    pub irradiance_time: Duration,
    /// Where the maps' photons came from when they are another program's
    /// ([`file::maps_from_file`]); `None` for photonscope's own passes.
    pub origin: Option<file::MapOrigin>,
}

impl PhotonMaps {
    /// The stage of `map`.
    pub fn stage(&self, map: MapKind) -> &MapStage {
        match map {
            MapKind::Global => &self.global,
            MapKind::Caustic => &self.caustic,
        }
    }
}

/// What to build beyond what the render method needs.
#[derive(Clone, Copy, Debug, Default)]
pub struct BuildOptions {
    /// Keep the full-precision traced photons and heap order (for dumps and debuggers).
    pub keep_traced: bool,
    /// Build both maps whatever the method uses.
    pub all_maps: bool,
    /// Most photons both maps may store together (the memory budget's); a pass that
    /// would store more stops and reports `PhotonPass::over_limit`. `None`: no limit.
    pub max_stored: Option<u64>,
    /// Leave out the precomputed irradiance that final gathering reads: for what reads
    /// only the maps and their passes (`query`, `trace`).
    pub skip_irradiance: bool,
}

impl BuildOptions {
    /// What the dumps and debugger commands build: both maps, traced photons kept.
    pub const DEBUG: BuildOptions = BuildOptions {
        keep_traced: true,
        all_maps: true,
        max_stored: None,
        skip_irradiance: false,
    };

    /// What `query` and `trace` build: the debugger's maps without the precomputed
    /// irradiance, which neither reads.
    pub const MAPS_ONLY: BuildOptions = BuildOptions {
        skip_irradiance: true,
        ..BuildOptions::DEBUG
    };
}

/// Converts a traced photon into the compact stored record.
pub fn compact(p: &TracedPhoton) -> Photon {
    Photon::new(p.p, p.power, p.wi, p.n, p.flags)
}

fn build_stage(
    scene: &Scene,
    kind: MapKind,
    emitted: u64,
    seed: u64,
    opts: BuildOptions,
    max_stored: u64,
    progress: &dyn Progress,
) -> MapStage {
    let t0 = Instant::now();
    progress.begin(
        if kind == MapKind::Global {
            "tracing global photons"
        } else {
            "tracing caustic photons"
        },
        emitted,
    );
    let mut pass = trace_pass_in(scene, kind, emitted, seed, max_stored, progress);
    progress.end();
    let trace_time = t0.elapsed();
    let t1 = Instant::now();
    progress.begin(
        if kind == MapKind::Global {
            "balancing global map"
        } else {
            "balancing caustic map"
        },
        1,
    );
    let records: Vec<Photon> = pass.photons.par_iter().map(compact).collect();
    let stored = pass.photons.len();
    let stored_power = pass.stored_power();
    let stop = || progress.cancelled();
    let (map, order) = if progress.cancelled() {
        // A cancelled run is thrown away: nothing is balanced.
        pass.photons = Vec::new();
        (PhotonMap::default(), Vec::new())
    } else if opts.keep_traced {
        PhotonMap::build_with_order_until(records, &stop)
    } else {
        pass.photons = Vec::new();
        (PhotonMap::build_until(records, &stop), Vec::new())
    };
    progress.advance(1);
    progress.end();
    let note = pass.empty_reason.clone().or_else(|| {
        (stored == 0).then(|| "no photon reached a surface where it is stored".to_string())
    });
    MapStage {
        pass,
        stored,
        stored_power,
        map,
        order,
        trace_time,
        balance_time: t1.elapsed(),
        note,
    }
}

/// Gather settings of the global map with every photon used.
pub fn global_params(settings: &Settings, use_photons: Use) -> GatherParams {
    GatherParams {
        n: settings.photons.gather,
        max_radius: settings.photons.max_radius,
        estimator: settings.photons.estimator,
        filter: settings.photons.filter,
        use_photons,
    }
}

/// Gather settings of the caustic map.
pub fn caustic_params(settings: &Settings) -> GatherParams {
    GatherParams {
        n: settings.photons.caustic_gather,
        max_radius: settings.photons.caustic_max_radius,
        estimator: settings.photons.estimator,
        filter: settings.photons.filter,
        use_photons: Use::All,
    }
}

/// Which photon maps a render method reads before its eye pass, and whether it
/// final-gathers from the global one: the method's implementation says
/// (`crate::method`), the photon passes read it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapNeeds {
    /// The method, for the note on a map it does not read.
    pub method: MethodName,
    /// Whether it reads the global map.
    pub global: bool,
    /// Whether it reads the caustic map.
    pub caustic: bool,
    /// Whether it final-gathers where `--final-gather` is above 0 (which reads the
    /// global map's precomputed irradiance).
    pub final_gathers: bool,
    /// The mistakes planted in the photon passes: the scene's and the method's own.
    pub planted: Planted,
}

/// Runs the photon passes that `needs` names and balances their maps.
pub fn build_maps_for(
    scene: &Scene,
    settings: &Settings,
    needs: MapNeeds,
    opts: BuildOptions,
    progress: &dyn Progress,
) -> PhotonMaps {
    let method = needs.method;
    let p = &settings.photons;
    let unused = |why: &str| MapStage {
        note: Some(why.to_string()),
        ..MapStage::default()
    };
    // sppm traces its own photons, a pass per iteration.
    let want_global = opts.all_maps || needs.global;
    // seed-as-written plants the seed's cube directions in the photon pass.
    let planted_scene;
    let scene = if needs.planted != scene.planted {
        planted_scene = Scene {
            planted: needs.planted,
            ..scene.clone()
        };
        &planted_scene
    } else {
        scene
    };
    let want_caustic = opts.all_maps || needs.caustic;
    let limit = opts.max_stored.unwrap_or(u64::MAX);
    let global = if want_global {
        build_stage(
            scene,
            MapKind::Global,
            p.global,
            p.seed,
            opts,
            limit,
            progress,
        )
    } else {
        unused(&format!("not used by the {} method", method.name()))
    };
    let left = limit.saturating_sub(global.stored as u64);
    let caustic = if want_caustic && !progress.cancelled() {
        build_stage(
            scene,
            MapKind::Caustic,
            p.caustic,
            p.seed,
            opts,
            left,
            progress,
        )
    } else {
        unused(&format!("not used by the {} method", method.name()))
    };
    let mut maps = PhotonMaps {
        global,
        caustic,
        ..PhotonMaps::default()
    };
    if needs.final_gathers
        && p.final_gather > 0
        && !opts.skip_irradiance
        && !maps.global.map.is_empty()
        && !progress.cancelled()
    {
        let t = Instant::now();
        maps.irradiance = IrradianceMap::precompute_planted(
            &maps.global.map,
            Some(&scene.geometry),
            &global_params(
                settings,
                if scene.planted.direct_twice {
                    Use::All
                } else {
                    Use::AllButDirect
                },
            ),
            scene.planted,
            progress,
        );
        maps.irradiance_time = t.elapsed();
    }
    maps
}

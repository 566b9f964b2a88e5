//! photonscope: a photon-mapping renderer that shows its work.
//!
//! The pipeline is a chain of plain values, each a pure function of the one before:
//!
//! ```text
//! scene file ─load─▶ Scene ─trace─▶ PhotonPass ─balance─▶ PhotonMap ─gather─▶ Frame
//! ```
//!
//! [`load_scene`] reads a scene, [`build_maps`] runs the photon passes and balances the
//! kd-trees, [`render_frame`] runs the eye pass (as the method's registry entry says), and [`write_image`] writes the result.
//! The debugger commands read the same values and call the same functions with a
//! [`Recorder`] attached.
//!
//! photonscope is a workspace of four crates, one per layer (ARCHITECTURE.md), so that an
//! import can only point down:
//!
//! ```text
//! photonscope (this package)   cli/, commands/ (the binary's main), serve/, check/,
//!                              export/, schema (the list of every published schema)
//! photonscope-inspect          one model per answer (explain, trace, query, the stage
//!                              dumps, SPPM) with its text, JSON and figures
//! photonscope-core             scene to frame: geometry, settings, scene, input files,
//!                              record, photon, budget, render, method (the registry),
//!                              settings_table, load, estimate, output
//! photonscope-figure           the plotting kit over tiny-skia; knows no photons
//! ```
//!
//! This package's own modules are private; what a program may use is the list of
//! re-exports below, grouped by what it is for (the scene and its settings, photon maps,
//! rendering, the debugger's answers and figures, dumps, checking, schemas). [`main`]
//! is the `photonscope` binary, and [`run_cli`] runs a command line in-process.

#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is how this code says "not positive, or NaN"; the lint would hide the NaN case.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod check;
mod cli;
mod commands;
mod export;
mod photon_map;
pub mod run_cache;
mod schema;
mod serve;
mod snapshot;

// Snapshots of a scene (`photonscope snapshot`): the visual diff of a changed picture,
// which photonscope's own picture snapshots draw too.
pub use snapshot::diff_picture::{diff_figure, DiffPictures};
pub use snapshot::pictures::{diff_unjudged as picture_diff, PixelDiff};

// The command line.
pub use commands::{main, run_cli};

// Errors.
pub use photonscope_core::error::{Error, Result};

// The scene and its settings.
pub use photonscope_core::geometry::Ray;
pub use photonscope_core::light::Light;
pub use photonscope_core::load::{load_scene, parse_scene};
pub use photonscope_core::material::{Material, Rgb};
pub use photonscope_core::scene::Scene;
pub use photonscope_core::settings::{
    Estimator, Filter, MethodName, Planted, Settings, SppmDirect,
};
pub use photonscope_core::settings_table::{
    Kind, SettingSpec, SettingValue, SettingsEcho, SETTINGS,
};

// Random numbers and the directions drawn with them.
pub use photonscope_core::rng::{Sampler, Stream};
pub use photonscope_core::sampling::{cosine_hemisphere, Frame as Basis};

// Photon maps: tracing, the kd-tree and its searches, the density estimate.
pub use photonscope_core::photon::{
    admit, compact, radiance_estimate, trace_pass, Bound, BuildOptions, Consider, Found,
    GatherParams, Lookup, MapKind, NearestHeap, NoSearchRecord, Photon, PhotonFlags, PhotonMap,
    PhotonMaps, SearchRecorder, TracedPhoton, Use, NORMAL_COS_MIN,
};
pub use photonscope_core::photon::{GridPoint, PointGrid};

// Rendering: the methods, the eye pass's parts, SPPM, images.
pub use photonscope_core::method::{
    build_maps, get as method, named as method_name, pixel_story, render_frame, render_frame_with,
    Method, PixelStory, METHODS,
};
pub use photonscope_core::output::{encode_image, write_image, ImageFormat, OutputDir};
pub use photonscope_core::render::edges::edge_surfaces;
pub use photonscope_core::render::sppm::{
    initial_radius, render_sppm, watch_pixel, IterationStats, SppmOptions, SppmRun,
};
pub use photonscope_core::render::{
    direct_light, gather_ray, light_mask, linear_to_srgb8, Context, Frame, Scratch, ShadingPoint,
    ShadowRays, LIGHT_MARGIN, PILOT_SHADOW_RAYS,
};
pub use photonscope_core::render::{render_pixel, render_sample};

// Running: memory, threads, progress and the recorder the debugger attaches.
pub use photonscope_core::budget::Budget;
pub use photonscope_core::progress::{Progress, Silent};
pub use photonscope_core::record::{Event, EventLog, GatherOutcome, NoRecord, Recorder};
pub use photonscope_inspect::pool::pool;

// The debugger's answers and their view models.
pub use photonscope_core::render::pixel_gather::PixelGatherRecorder;
pub use photonscope_inspect::answers::{
    explain_answer, query_answer, search_in_order, trace_answer, QueryAt, TraceReply, TraceWhat,
};
pub use photonscope_inspect::explain::text::to_text as explain_text;
pub use photonscope_inspect::explain::{answer as explain_model, explain_pixel};
pub use photonscope_inspect::gather::Formula;
pub use photonscope_inspect::query::{
    answer as query_model, run_query, run_query_in_order, to_text as query_text, QueryAnswer,
    SearchOrder, Step,
};
pub use photonscope_inspect::text::Names;
pub use photonscope_inspect::trace::{
    life_answer, resolve_photon, trace_one, trace_range, PhotonRef,
};
pub use photonscope_inspect::values::to_text as model_text;

// Figures: the plotting kit and the debugger's pictures.
pub use photonscope_figure::{
    font, okabe_ito, with_style, Canvas, DisplayList, Figure, FigureDescription, FigureStyle, Mark,
    MarkKind, Prim, BLACK, GREY,
};
pub use photonscope_inspect::figures::write_set;
pub use photonscope_inspect::gather_figure::gather_figures;
pub use photonscope_inspect::ortho::Ortho;
pub use photonscope_inspect::query::figure::{frames, query_figures, StepPictures, MAX_FRAMES};

// Dumps.
pub use photonscope_inspect::dump::sppm_layer::layer_figure;
pub use photonscope_inspect::dump::{
    dump_figure_list, dump_files, DumpOptions, MapChoice, Run, View,
};
pub use photonscope_inspect::final_gather_figure::{
    cache_lookup_figure, final_gather_figure, Backdrop,
};
pub use photonscope_inspect::plan::Plan;
pub use photonscope_inspect::sppm::disc_figure::sppm_disc_figure;
pub use photonscope_inspect::sppm::dump_files as sppm_dump_files;
pub use photonscope_inspect::sppm::{
    convergence_plot, heatmap, map_values, shared_range, SnapshotMap,
};
pub use photonscope_inspect::trace::figure::trace_figures;

// Checking another renderer, and exporting for one.
pub use check::cache::FrameCache;
pub use check::figure::{check_figure, zscore_figure};
pub use check::image::{quantised, read_image, Encoding, InputImage};
pub use check::labels::{Correction, SanityCheck, Sign, VarianceFrom};
pub use check::report::{to_text as check_text, CheckReport};
pub use check::welch::t_upper_tail;
pub use check::{render_seed, CheckOptions, Reference, FIRST_SEED};

// The published JSON Schemas.
pub use schema::{schemas, SchemaFile};

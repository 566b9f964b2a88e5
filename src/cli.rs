//! The command line: raw flags as clap parses them, and their conversion into
//! validated [`Settings`] on top of what the scene file says.

use crate::error::Result;
use crate::scene::{load_scene_with, Scene};
use crate::settings::{Estimator, Filter, Method, Settings, SppmDirect};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// photonscope renders scenes with Jensen's photon mapping and shows how every pixel,
/// photon and kd-tree search was computed.
#[derive(Debug, Parser)]
#[command(name = "photonscope", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene to an image (.png, .ppm, .pfm or .exr).
    Render(RenderArgs),
    /// Run the pipeline once and write every stage (photons, kd-tree, gather) as JSON
    /// and pictures into a folder.
    Dump(DumpArgs),
    /// Explain how one pixel was computed: every hit, shadow ray and photon gather,
    /// with the real numbers.
    Explain(ExplainArgs),
    /// Follow one photon (or summarise a range) from its light to where it ends.
    Trace(TraceArgs),
    /// Show one kd-tree search step by step.
    Query(QueryArgs),
    /// Serve the debugger in a browser: click a pixel, step its search, follow a photon,
    /// change the settings and render again (docs/web.md).
    Serve(ServeArgs),
    /// Check another renderer's images or photon map of a scene against photonscope's
    /// same estimator at the same settings (docs/check.md); exit 0 pass, 3 fail, 2 bad input.
    Check(CheckArgs),
    /// Write the scene for another renderer: pbrt-v4 or Mitsuba 3 (docs/check.md).
    Export(ExportArgs),
}

fn fraction(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v > 0.0 && v < 0.5 {
        Ok(v)
    } else {
        Err(format!("must lie strictly between 0 and 0.5, got {s}"))
    }
}

fn tolerance(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (0.0..1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be at least 0 and below 1, got {s}"))
    }
}

/// `photonscope check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Flags shared by every command that renders: photonscope's estimator and settings,
    /// which must be those the images were rendered with.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The other renderer's images of SCENE: .pfm or .exr (linear), .ppm or .png (8-bit
    /// sRGB after the exposure); several images rendered with different seeds give their
    /// own variance.
    #[arg(value_name = "IMAGE", required_unless_present = "photon_map")]
    pub images: Vec<PathBuf>,
    /// Check this photon map instead of images: CSV or JSON Lines (docs/check.md), or
    /// photonscope's own photons.json. (--photons stays the photon count, which must be
    /// the one the map was traced with.)
    #[arg(long, value_name = "FILE", conflicts_with = "images")]
    pub photon_map: Option<PathBuf>,
    /// K, photonscope's renders with independent seeds [default: 16].
    #[arg(long, value_name = "K", default_value_t = crate::check::DEFAULT_SEEDS, value_parser = clap::value_parser!(u32).range(2..=4096))]
    pub seeds: u32,
    /// Block side in pixels.
    #[arg(long, value_name = "PX", default_value_t = crate::check::DEFAULT_BLOCK, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub block: u32,
    /// Family-wise significance α: the chance of failing a correct renderer.
    #[arg(long, value_name = "A", default_value_t = crate::check::DEFAULT_SIGNIFICANCE, value_parser = fraction)]
    pub significance: f64,
    /// Relative tolerance T: a block fails only where its difference is significantly
    /// more than T times photonscope's value.
    #[arg(long, value_name = "T", default_value_t = crate::check::DEFAULT_TOLERANCE, value_parser = tolerance)]
    pub tolerance: f64,
    /// Do not try the classic mistakes when blocks fail (saves a few renders).
    #[arg(long)]
    pub no_diagnosis: bool,
    /// Print the report as JSON (schema: docs/schema/check.schema.json).
    #[arg(long)]
    pub json: bool,
    /// Also write check.png, zscore.png and manifest.json into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// A renderer `photonscope export` writes for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExportTarget {
    /// pbrt-v4's scene format.
    #[value(name = "pbrt-v4")]
    PbrtV4,
    /// Mitsuba 3's XML scene format.
    #[value(name = "mitsuba3")]
    Mitsuba3,
}

/// `photonscope export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Scene file (JSON, see docs/scene-format.md).
    #[arg(value_name = "SCENE")]
    pub scene: PathBuf,
    /// The renderer to write for.
    #[arg(long, value_enum)]
    pub to: ExportTarget,
    /// The file to write (.pbrt or .xml); OBJ meshes are written beside it.
    #[arg(short, long, value_name = "FILE")]
    pub out: PathBuf,
    /// Samples per pixel the exported scene asks for.
    #[arg(long, value_name = "N", default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub spp: u32,
    /// Refuse (exit 2, nothing written) when something does not translate exactly;
    /// without it each such thing is a printed warning.
    #[arg(long)]
    pub strict: bool,
}

/// `photonscope serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Flags shared by every command that renders: the first run's settings.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// TCP port; 0 picks a free one.
    #[arg(long, value_name = "P", default_value_t = 7878)]
    pub port: u16,
    /// Address to listen on. Only 127.0.0.1 by default; any other address lets other
    /// machines reach the debugger (a warning is printed).
    #[arg(long, value_name = "H")]
    pub host: Option<std::net::IpAddr>,
    /// Open the page in the system's browser (xdg-open or open), where there is one.
    #[arg(long)]
    pub open: bool,
}

fn pair(s: &str) -> std::result::Result<(u32, u32), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, got `{s}`"))?;
    let p = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{t}` is not a pixel coordinate"))
    };
    Ok((p(a)?, p(b)?))
}

fn triple(s: &str) -> std::result::Result<[f32; 3], String> {
    let v: Vec<&str> = s.split(',').collect();
    if v.len() != 3 {
        return Err(format!("expected X,Y,Z, got `{s}`"));
    }
    let mut out = [0.0; 3];
    for (o, t) in out.iter_mut().zip(v) {
        *o = t
            .trim()
            .parse::<f32>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("`{t}` is not a finite number"))?;
    }
    Ok(out)
}

fn range(s: &str) -> std::result::Result<(u32, u32), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("expected A..B, got `{s}`"))?;
    let p = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{t}` is not a photon index"))
    };
    let (a, b) = (p(a)?, p(b)?);
    if b <= a {
        return Err(format!("the range {a}..{b} is empty"));
    }
    Ok((a, b))
}

/// Which photon map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MapArg {
    /// The global map.
    Global,
    /// The caustic map.
    Caustic,
}

/// `photonscope explain`.
#[derive(Debug, Args)]
pub struct ExplainArgs {
    /// Flags shared by every command that renders.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The pixel, X,Y with 0,0 the top-left pixel as in the PNG.
    #[arg(long, value_name = "X,Y", value_parser = pair)]
    pub pixel: (u32, u32),
    /// With several samples per pixel, the one to show (the summary gives the mean).
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub sample: u32,
    /// Rows of each gathered-photon table in the text output.
    #[arg(long, value_name = "N", default_value_t = 15)]
    pub rows: usize,
    /// Also draw each gather (gather-MAP.png per map and diffuse hit) and manifest.json into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print JSON instead of text (schema in docs/dumps.md).
    #[arg(long)]
    pub json: bool,
    /// Explain the pixel with another renderer's photon map (CSV, JSON Lines or
    /// photons.json, docs/check.md) in place of photonscope's, balanced by photonscope's
    /// kd-tree.
    #[arg(long, value_name = "FILE")]
    pub photon_map: Option<PathBuf>,
}

/// `photonscope trace`.
#[derive(Debug, Args)]
pub struct TraceArgs {
    /// Flags shared by every command that renders.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Emission index of the photon.
    #[arg(long, value_name = "I", required_unless_present_any = ["range", "stored", "node"], conflicts_with_all = ["stored", "node"])]
    pub photon: Option<u32>,
    /// Stored index of the photon in the map (the "photon" column of explain and query, the index in photons.json).
    #[arg(long, value_name = "I", conflicts_with_all = ["node", "range"])]
    pub stored: Option<u32>,
    /// Heap index of the photon in the map's kd-tree (the "node" column of query).
    #[arg(long, value_name = "I", conflicts_with = "range")]
    pub node: Option<u32>,
    /// Summarise photons A..B (A included, B not) instead.
    #[arg(long, value_name = "A..B", value_parser = range, conflicts_with = "photon")]
    pub range: Option<(u32, u32)>,
    /// The map whose photon pass to trace [default: global].
    #[arg(long, value_enum)]
    pub map: Option<MapArg>,
    /// Print JSON instead of text (schema in docs/dumps.md).
    #[arg(long)]
    pub json: bool,
    /// Also draw the photon's path into DIR: over the render (trace-render.png, which
    /// renders the scene first) and seen from above (trace-top.png), each bounce with
    /// its Russian-roulette decision and power; written all at once or not at all.
    #[arg(long, value_name = "DIR", conflicts_with = "range")]
    pub out: Option<PathBuf>,
}

/// `photonscope query`.
#[derive(Debug, Args)]
pub struct QueryArgs {
    /// Flags shared by every command that renders (--gather and --radius set n and the
    /// maximum radius of a global-map search; --caustic-gather and --caustic-radius
    /// those of a caustic-map search).
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The query point X,Y,Z.
    #[arg(long, value_name = "X,Y,Z", value_parser = triple, required_unless_present = "pixel", conflicts_with = "pixel")]
    pub at: Option<[f32; 3]>,
    /// Surface normal at the point: photons from behind it or from other surfaces are refused.
    #[arg(long, value_name = "NX,NY,NZ", value_parser = triple)]
    pub normal: Option<[f32; 3]>,
    /// Query at this pixel's diffuse hit, exactly as the renderer's gather there.
    #[arg(long, value_name = "X,Y", value_parser = pair)]
    pub pixel: Option<(u32, u32)>,
    /// The map to search.
    #[arg(long, value_enum, default_value = "global")]
    pub map: MapArg,
    /// Print JSON instead of text (schema in docs/dumps.md).
    #[arg(long)]
    pub json: bool,
    /// Also draw the search into this folder (query-xy.png, query-xz.png, query-yz.png
    /// and manifest.json).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// With --out: also draw the search step by step (query-step-NN.png and a contact sheet).
    #[arg(long, requires = "out")]
    pub steps: bool,
    /// With --steps: one picture per step instead of groups (searches of at most 150
    /// steps: a small map, e.g. --photons 500 --gather 8).
    #[arg(long, requires = "steps")]
    pub per_step: bool,
    /// The order to walk the tree in: the renderer's search, or Jensen's as the book writes it.
    #[arg(long, value_enum, default_value = "renderer")]
    pub order: OrderArg,
}

/// The order of a recorded kd-tree search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OrderArg {
    /// The renderer's nearest-first search.
    Renderer,
    /// Jensen's locate_photons as the book writes it.
    Book,
}

/// A stage of `photonscope dump`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StageArg {
    /// photons.json and photons.png.
    Photons,
    /// kdtree.json, kdtree.png and the orthographic kdtree-xy/xz/yz.png.
    Kdtree,
    /// gather.json, radius.png, count.png and bound.png.
    Gather,
    /// Every stage.
    All,
}

/// `photonscope dump`.
#[derive(Debug, Args)]
pub struct DumpArgs {
    /// Flags shared by every command that renders.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Folder to write into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Stages to dump; repeat the flag for several [default: all].
    #[arg(long, value_enum)]
    pub stage: Vec<StageArg>,
    /// Most photons and kd-tree nodes listed per map; beyond it photons.json keeps every
    /// k-th photon and kdtree.json the top levels, and says so.
    #[arg(long, value_name = "N", default_value_t = 100_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub dump_limit: u64,
    /// kd-tree levels drawn in the kd-tree pictures (1 to 16: 2^16 planes is already a blur).
    #[arg(long, value_name = "LEVELS", default_value_t = 6, value_parser = clap::value_parser!(u32).range(1..=16))]
    pub depth: u32,
    /// Also draw, faintly, the photons that the camera cannot see.
    #[arg(long)]
    pub show_hidden: bool,
    /// sppm: keep the radius, N and τ maps of every K-th iteration (and the last)
    /// [default: a quarter of the iterations].
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    pub dump_every: Option<u32>,
    /// sppm: a reference image (.pfm from `photonscope render`) to measure each
    /// iteration's relative error against, for the convergence plot.
    #[arg(long, value_name = "FILE")]
    pub reference: Option<PathBuf>,
    /// The photon maps the pictures show.
    #[arg(long, value_enum, default_value_t = DumpMapArg::Both)]
    pub map: DumpMapArg,
    /// Also draw the kd-tree level by level (kdtree-steps-level-K.png and a contact
    /// sheet, kdtree-steps-sheet.png); best with a small map (--photons 500).
    #[arg(long)]
    pub steps: bool,
}

/// The maps `photonscope dump` draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DumpMapArg {
    /// The global map.
    Global,
    /// The caustic map.
    Caustic,
    /// Both maps.
    Both,
}

/// `photonscope render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Flags shared by every command that renders.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output image; the extension picks the format: .png and .ppm (8-bit sRGB after
    /// exposure), .pfm and .exr (linear float radiance).
    #[arg(short, long, value_name = "FILE")]
    pub out: PathBuf,
    /// Print the time of each stage.
    #[arg(long)]
    pub timings: bool,
}

/// Render method names on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Jensen's two-pass method: shadow rays, caustic map, global map or final gathering.
    Jensen,
    /// The seed's method: the global map read at the first diffuse hit, plus ambient.
    Seed,
    /// The seed's pseudo-code exactly as written: cube directions, k_d (N·L), 2π r².
    SeedAsWritten,
    /// Unbiased path tracing with next-event estimation (the reference).
    Pathtrace,
    /// Stochastic progressive photon mapping: iterations of eye paths and photons.
    Sppm,
}

/// Where sppm takes direct light from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SppmDirectArg {
    /// Shadow rays at each visible point; photons carry indirect light only.
    Shadow,
    /// The photons, first hits included.
    Photons,
}

fn alpha(s: &str) -> std::result::Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err(format!("must lie strictly between 0 and 1, got {s}"))
    }
}

/// Estimator names on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EstimatorArg {
    /// Σ f_r Φ / (π r²).
    Jensen,
    /// The same times (n − 1)/n when n photons were found.
    Unbiased,
}

/// Filter names on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FilterArg {
    /// No filter.
    None,
    /// Jensen's cone filter (k = 1.1).
    Cone,
    /// Jensen's Gaussian filter.
    Gaussian,
}

fn positive_f32(s: &str) -> std::result::Result<f32, String> {
    let wide: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    let v = wide as f32;
    if !wide.is_finite() || !(wide > 0.0) {
        Err(format!("must be a positive number, got {s}"))
    } else if !v.is_finite() {
        Err(format!(
            "{s} is too large for a 32-bit number (at most 3.4e38)"
        ))
    } else if !v.is_normal() {
        Err(format!(
            "{s} is too small for a 32-bit number (below 1.2e-38)"
        ))
    } else {
        Ok(v)
    }
}

fn cache_error(s: &str) -> std::result::Result<f32, String> {
    let a = positive_f32(s)?;
    if a <= 1.0 {
        Ok(a)
    } else {
        Err(format!("must be at most 1, got {s}"))
    }
}

/// The scene file and every flag that overrides its settings. Each flag's default is
/// the scene file's value, or, when the scene file does not give one, the default
/// documented in docs/scene-format.md (shown in brackets).
#[derive(Debug, Args, Clone, Default)]
pub struct SceneArgs {
    /// Scene file (JSON, see docs/scene-format.md).
    #[arg(value_name = "SCENE")]
    pub scene: PathBuf,
    /// Photons emitted for the global map [scene: photons.global, default 200000].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(0..=100_000_000))]
    pub photons: Option<u64>,
    /// Photons emitted for the caustic map [scene: photons.caustic, default 100000].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(0..=100_000_000))]
    pub caustic_photons: Option<u64>,
    /// Nearest photons gathered from the global map [scene: photons.gather, default 100].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub gather: Option<u64>,
    /// Nearest photons gathered from the caustic map [scene: photons.caustic_gather, default 50].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub caustic_gather: Option<u64>,
    /// Maximum global gather radius, in scene units [scene: photons.max_radius, default 5% of the scene's diagonal].
    #[arg(long, value_name = "R", value_parser = positive_f32)]
    pub radius: Option<f32>,
    /// Maximum caustic gather radius [scene: photons.caustic_max_radius, default 1% of the scene's diagonal].
    #[arg(long, value_name = "R", value_parser = positive_f32)]
    pub caustic_radius: Option<f32>,
    /// Final-gather rays per diffuse hit, 0 = off [scene: photons.final_gather, default 0].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=4096))]
    pub final_gather: Option<u32>,
    /// Final gathering through an irradiance cache, true or false [scene: photons.irradiance_cache, default true].
    #[arg(long, value_name = "BOOL", action = clap::ArgAction::Set)]
    pub irradiance_cache: Option<bool>,
    /// Error bound a of the irradiance cache, 0 < a ≤ 1: smaller is more records, less error [scene: photons.cache_error, default 0.2].
    #[arg(long, value_name = "A", value_parser = cache_error)]
    pub cache_error: Option<f32>,
    /// Smallest radius of validity of a cache record, in scene units [scene: photons.cache_min_spacing, default 0.5% of the scene's diagonal].
    #[arg(long, value_name = "R", value_parser = positive_f32)]
    pub cache_min_spacing: Option<f32>,
    /// Largest radius of validity of a cache record, in scene units [scene: photons.cache_max_spacing, default 10% of the scene's diagonal].
    #[arg(long, value_name = "R", value_parser = positive_f32)]
    pub cache_max_spacing: Option<f32>,
    /// Render method [scene: render.method, default jensen].
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Density estimator [scene: photons.estimator, default jensen].
    #[arg(long, value_enum)]
    pub estimator: Option<EstimatorArg>,
    /// Photon filter [scene: photons.filter, default none].
    #[arg(long, value_enum)]
    pub filter: Option<FilterArg>,
    /// Image width in pixels [scene: camera.width, default 512].
    #[arg(long, value_name = "PX", value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: Option<u32>,
    /// Image height in pixels [scene: camera.height, default 512].
    #[arg(long, value_name = "PX", value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: Option<u32>,
    /// Camera samples per pixel [scene: camera.spp, default 1].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub spp: Option<u32>,
    /// Seed of every random stream [scene: photons.seed, default 1].
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Exposure, a linear scale applied before 8-bit encoding [scene: render.exposure, default 1].
    #[arg(long, value_name = "X", value_parser = positive_f32)]
    pub exposure: Option<f32>,
    /// Longest eye path: at most N−1 specular bounces for jensen and seed, N vertices for pathtrace [scene: render.max_depth, default 16].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub max_depth: Option<u32>,
    /// Shadow rays per area light at each diffuse hit of jensen (pathtrace uses one per vertex) [scene: render.shadow_rays, default 16].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub shadow_rays: Option<u32>,
    /// Shadow rays per area light where a pilot of 4 finds a penumbra (0, or not above --shadow-rays: no pilot) [scene: render.penumbra_rays, default 64].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=4096))]
    pub penumbra_rays: Option<u32>,
    /// Samples of a pixel whose probe rays (centre and corners) meet more than one surface or normal: adaptive supersampling of geometric edges, jensen only (0, or not above --spp: off) [scene: render.edge_samples, default 16].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=4096))]
    pub edge_samples: Option<u32>,
    /// sppm: iterations, each an eye pass and a photon pass [default 64].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub iterations: Option<u32>,
    /// sppm: photons emitted per iteration, M [default 100000].
    #[arg(long, value_name = "M", value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub photons_per_iteration: Option<u64>,
    /// sppm: fraction α of each iteration's photons kept, in (0, 1) [default 2/3].
    #[arg(long, value_name = "A", value_parser = alpha)]
    pub alpha: Option<f32>,
    /// sppm: initial radius R0, in scene units [default: the median distance from a
    /// photon of the first pass to its 256th nearest, at most --radius].
    #[arg(long, value_name = "R", value_parser = positive_f32)]
    pub sppm_radius: Option<f32>,
    /// sppm: where direct light comes from [default shadow].
    #[arg(long, value_enum, value_name = "FROM")]
    pub sppm_direct: Option<SppmDirectArg>,
    /// Worker threads [default: one per core]; results are identical for any number.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// No progress bars and no summary.
    #[arg(short, long)]
    pub quiet: bool,
    /// Most memory the run may use, in bytes or with K, M, G (e.g. 2G); a run that
    /// needs more stops with exit code 2 before allocating it [default: the memory
    /// available, from /proc/meminfo].
    #[arg(long, value_name = "SIZE", value_parser = crate::budget::parse_size)]
    pub max_memory: Option<u64>,
}

impl SceneArgs {
    /// Loads the scene and applies the overrides.
    pub fn load(&self) -> Result<(Scene, Settings)> {
        let (scene, file_settings) = load_scene_with(&self.scene, self.budget().obj_limit())?;
        let settings = self.settings_over(&file_settings)?;
        Ok((scene, settings))
    }

    /// The settings these flags give on top of a scene file's `file` settings, checked:
    /// the one validation every command and the browser debugger's runs go through
    /// (each flag's own range is clap's; this checks what only the flags and the file
    /// together decide, such as the cache's pair of spacings).
    pub fn settings_over(&self, file: &Settings) -> Result<Settings> {
        let mut settings = file.clone();
        self.apply(&mut settings);
        let c = &settings.photons.cache;
        if c.min_spacing > c.max_spacing {
            let shown = |flag: Option<f32>, v: f32, key: &str| match flag {
                Some(f) => format!("{f} (--{key})"),
                None => format!("{v} (the scene's photons.{})", key.replace('-', "_")),
            };
            return Err(crate::Error::input(format!(
                "the cache's smallest spacing {} is larger than its largest {}: the smallest must not exceed the largest (--cache-min-spacing, --cache-max-spacing)",
                shown(self.cache_min_spacing, c.min_spacing, "cache-min-spacing"),
                shown(self.cache_max_spacing, c.max_spacing, "cache-max-spacing")
            )));
        }
        Ok(settings)
    }

    /// The memory budget (`--max-memory`, or what the system has available).
    pub fn budget(&self) -> crate::budget::Budget {
        crate::budget::Budget::new(self.max_memory)
    }

    /// Applies the overrides to `settings`.
    pub fn apply(&self, s: &mut Settings) {
        let p = &mut s.photons;
        if let Some(v) = self.photons {
            p.global = v;
        }
        if let Some(v) = self.caustic_photons {
            p.caustic = v;
        }
        if let Some(v) = self.gather {
            p.gather = v as usize;
        }
        if let Some(v) = self.caustic_gather {
            p.caustic_gather = v as usize;
        }
        if let Some(v) = self.radius {
            p.max_radius = v;
        }
        if let Some(v) = self.caustic_radius {
            p.caustic_max_radius = v;
        }
        if let Some(v) = self.final_gather {
            p.final_gather = v;
        }
        if let Some(v) = self.seed {
            p.seed = v;
        }
        if let Some(v) = self.irradiance_cache {
            p.cache.enabled = v;
        }
        if let Some(v) = self.cache_error {
            p.cache.error = v;
        }
        if let Some(v) = self.cache_min_spacing {
            p.cache.min_spacing = v;
        }
        if let Some(v) = self.cache_max_spacing {
            p.cache.max_spacing = v;
        }
        if let Some(v) = self.estimator {
            p.estimator = match v {
                EstimatorArg::Jensen => Estimator::Jensen,
                EstimatorArg::Unbiased => Estimator::Unbiased,
            };
        }
        if let Some(v) = self.filter {
            p.filter = match v {
                FilterArg::None => Filter::Box,
                FilterArg::Cone => Filter::Cone,
                FilterArg::Gaussian => Filter::Gaussian,
            };
        }
        let r = &mut s.render;
        if let Some(m) = self.method {
            r.method = match m {
                MethodArg::Jensen => Method::Jensen,
                MethodArg::Seed => Method::Seed,
                MethodArg::SeedAsWritten => Method::SeedAsWritten,
                MethodArg::Pathtrace => Method::Pathtrace,
                MethodArg::Sppm => Method::Sppm,
            };
        }
        let q = &mut s.sppm;
        if let Some(v) = self.iterations {
            q.iterations = v;
        }
        if let Some(v) = self.photons_per_iteration {
            q.photons_per_iteration = v;
        }
        if let Some(v) = self.alpha {
            q.alpha = v;
        }
        if let Some(v) = self.sppm_radius {
            q.initial_radius = Some(v);
        }
        if let Some(v) = self.sppm_direct {
            q.direct = match v {
                SppmDirectArg::Shadow => SppmDirect::ShadowRays,
                SppmDirectArg::Photons => SppmDirect::Photons,
            };
        }
        if let Some(v) = self.width {
            r.width = v;
        }
        if let Some(v) = self.height {
            r.height = v;
        }
        if let Some(v) = self.spp {
            r.spp = v;
        }
        if let Some(v) = self.exposure {
            r.exposure = v;
        }
        if let Some(v) = self.max_depth {
            r.max_depth = v;
        }
        if let Some(v) = self.shadow_rays {
            r.shadow_rays = v;
        }
        if let Some(v) = self.penumbra_rays {
            r.penumbra_rays = v;
        }
        if let Some(v) = self.edge_samples {
            r.edge_samples = v;
        }
    }

    /// The flags as they would be typed, to print commands that replay a computation.
    pub fn to_flags(&self) -> String {
        let mut f = Vec::new();
        let mut push = |name: &str, v: Option<String>| {
            if let Some(v) = v {
                f.push(format!("--{name} {v}"));
            }
        };
        push("photons", self.photons.map(|v| v.to_string()));
        push(
            "caustic-photons",
            self.caustic_photons.map(|v| v.to_string()),
        );
        push("gather", self.gather.map(|v| v.to_string()));
        push("caustic-gather", self.caustic_gather.map(|v| v.to_string()));
        push("radius", self.radius.map(|v| v.to_string()));
        push("caustic-radius", self.caustic_radius.map(|v| v.to_string()));
        push("final-gather", self.final_gather.map(|v| v.to_string()));
        push(
            "irradiance-cache",
            self.irradiance_cache.map(|v| v.to_string()),
        );
        push("cache-error", self.cache_error.map(|v| v.to_string()));
        push(
            "cache-min-spacing",
            self.cache_min_spacing.map(|v| v.to_string()),
        );
        push(
            "cache-max-spacing",
            self.cache_max_spacing.map(|v| v.to_string()),
        );
        push(
            "method",
            self.method
                .and_then(|v| v.to_possible_value())
                .map(|v| v.get_name().to_string()),
        );
        push(
            "estimator",
            self.estimator
                .and_then(|v| v.to_possible_value())
                .map(|v| v.get_name().to_string()),
        );
        push(
            "filter",
            self.filter
                .and_then(|v| v.to_possible_value())
                .map(|v| v.get_name().to_string()),
        );
        push("width", self.width.map(|v| v.to_string()));
        push("height", self.height.map(|v| v.to_string()));
        push("spp", self.spp.map(|v| v.to_string()));
        push("seed", self.seed.map(|v| v.to_string()));
        push("exposure", self.exposure.map(|v| v.to_string()));
        push("max-depth", self.max_depth.map(|v| v.to_string()));
        push("shadow-rays", self.shadow_rays.map(|v| v.to_string()));
        push("penumbra-rays", self.penumbra_rays.map(|v| v.to_string()));
        push("edge-samples", self.edge_samples.map(|v| v.to_string()));
        push("iterations", self.iterations.map(|v| v.to_string()));
        push(
            "photons-per-iteration",
            self.photons_per_iteration.map(|v| v.to_string()),
        );
        push("alpha", self.alpha.map(|v| v.to_string()));
        push("sppm-radius", self.sppm_radius.map(|v| v.to_string()));
        push(
            "sppm-direct",
            self.sppm_direct
                .and_then(|v| v.to_possible_value())
                .map(|v| v.get_name().to_string()),
        );
        f.join(" ")
    }

    /// Runs `f` on a thread pool of `--threads` workers (all cores by default).
    pub fn with_threads<T: Send>(&self, f: impl FnOnce() -> T + Send) -> Result<T> {
        Ok(crate::pool::pool(self.threads)?.install(f))
    }
}

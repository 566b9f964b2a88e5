//! The subcommands' own flags (the settings they share are in [`super::SceneArgs`]).

use super::SceneArgs;
use clap::{Args, ValueEnum};
use photonscope_figure::FigureStyle;
use photonscope_inspect::query::SearchOrder;
use std::path::PathBuf;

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

fn encoding(s: &str) -> std::result::Result<crate::check::encoding::EncodingChoice, String> {
    crate::check::encoding::EncodingChoice::parse(s)
}

/// `photonscope check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Flags shared by every command that renders: photonscope's estimator and settings,
    /// which must be those the images were rendered with.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The other renderer's images of SCENE: .pfm or .exr (linear), .ppm (P6 or P3) or
    /// .png (8-bit, after the exposure, in the --encoding); several images rendered with
    /// different seeds give their own variance.
    #[arg(value_name = "IMAGE", required_unless_present = "photon_map")]
    pub images: Vec<PathBuf>,
    /// Check this photon map instead of images: CSV or JSON Lines (docs/check.md), or
    /// photonscope's own photons.json. (--photons stays the photon count, which must be
    /// the one the map was traced with.)
    #[arg(long, value_name = "FILE", conflicts_with = "images")]
    pub photon_map: Option<PathBuf>,
    /// K, photonscope's renders with independent seeds.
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
    /// How 8-bit images (.ppm, .png) encode radiance: srgb, linear, gamma2.2, or a number
    /// (the gamma) [default: srgb].
    #[arg(long, value_name = "E", value_parser = encoding)]
    pub encoding: Option<crate::check::encoding::EncodingChoice>,
    /// Do not try the classic mistakes when blocks fail (saves a few renders).
    #[arg(long)]
    pub no_diagnosis: bool,
    /// Keep photonscope's renders (the reference seeds and the diagnosis's) in this
    /// folder and read them from it when the same scene and settings come again
    /// [default: .photonscope-cache beside the --out folder; none without --out].
    #[arg(long, value_name = "DIR", conflicts_with = "no_cache")]
    pub cache: Option<PathBuf>,
    /// Render everything afresh and keep nothing (no cache folder).
    #[arg(long)]
    pub no_cache: bool,
    /// Print the report as JSON (schema: docs/schema/check.schema.json).
    #[arg(long)]
    pub json: bool,
    /// Also write check.png, zscore.png (with --photon-map: photons.png, and
    /// photons-caustic.png for a caustic map) and manifest.json into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The figures' type: `slide` sets every text at least 22 px, so that it is still
    /// 11 px when a picture is shown at half its size.
    #[arg(long, value_name = "STYLE", default_value = "screen", value_parser = style())]
    pub style: FigureStyle,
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
    /// The file to write (.pbrt or .xml); meshes are written beside it (PLY for pbrt-v4,
    /// OBJ for Mitsuba), all files at once or none.
    #[arg(short, long, value_name = "FILE")]
    pub out: PathBuf,
    /// Samples per pixel the exported scene asks for (not the scene file's camera.spp:
    /// the other renderer's image is a reference, with many samples).
    #[arg(long, value_name = "N", default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub spp: u32,
    /// Refuse (exit 2, nothing written) when something does not translate exactly;
    /// without it each such thing is a printed warning.
    #[arg(long)]
    pub strict: bool,
    /// The image size and depth to write, over the scene file's (the flags `render` and
    /// `check` take, from the same table).
    #[command(flatten)]
    pub overrides: super::Overrides,
}

/// `photonscope serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Flags shared by every command that renders: the first run's settings.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Where the runs are kept (the run cache): a run the commands already made is read
    /// from it, and each run the page starts is kept for them.
    #[command(flatten)]
    pub run_cache: super::CacheArgs,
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
    /// Serve another renderer's photon map (CSV, JSON Lines or photonscope's
    /// photons.json, docs/your-photon-map.md) beside photonscope's run: every layer and
    /// the clicked pixel for either, and after every re-render.
    #[arg(long, value_name = "FILE")]
    pub photon_map: Option<PathBuf>,
    /// With --photon-map: the other renderer's image of the scene (.pfm or .exr linear,
    /// .ppm or .png 8-bit sRGB), for the difference layer against photonscope's render.
    #[arg(long, value_name = "IMAGE", requires = "photon_map")]
    pub image: Option<PathBuf>,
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

/// Most photons one `trace --stored` answers.
pub const STORED_MAX: usize = 10_000;

/// `trace --stored`'s photons: one index (`5`), or a list of indices and ranges
/// (`3,17,40..60`), in the order given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StoredList {
    /// The stored indices.
    pub indices: Vec<u32>,
    /// Whether more than a single index was given (a list or a range): the answer is a
    /// batch even when it names one photon.
    pub batch: bool,
}

fn stored_list(s: &str) -> std::result::Result<StoredList, String> {
    let mut indices = Vec::new();
    let index = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{}` is not a photon index", t.trim()))
    };
    for part in s.split(',') {
        if part.contains("..") {
            let (a, b) = range(part)?;
            if indices.len() + (b - a) as usize > STORED_MAX {
                return Err(format!("at most {STORED_MAX} photons in one call"));
            }
            indices.extend(a..b);
        } else {
            indices.push(index(part)?);
        }
        if indices.len() > STORED_MAX {
            return Err(format!("at most {STORED_MAX} photons in one call"));
        }
    }
    let batch = s.contains(',') || s.contains("..");
    Ok(StoredList { indices, batch })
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
    /// Where the run is kept (the run cache).
    #[command(flatten)]
    pub run_cache: super::CacheArgs,
    /// The pixel, X,Y with 0,0 the top-left pixel as in the PNG (with --from-json: the
    /// pixel the saved answer must be of).
    #[arg(long, value_name = "X,Y", value_parser = pair, required_unless_present = "from_json")]
    pub pixel: Option<(u32, u32)>,
    /// With several samples per pixel, the one to show (the summary gives the mean).
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub sample: u32,
    /// Rows of each gathered-photon table in the text output.
    #[arg(long, value_name = "N", default_value_t = 15)]
    pub rows: usize,
    /// Also draw each gather (gather-MAP.png per map and diffuse hit) and manifest.json into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The figures' type: `slide` sets every text at least 22 px, so that it is still
    /// 11 px when a picture is shown at half its size.
    #[arg(long, value_name = "STYLE", default_value = "screen", value_parser = style())]
    pub style: FigureStyle,
    /// Print JSON instead of text (schema in docs/dumps.md).
    #[arg(long)]
    pub json: bool,
    /// Explain the pixel with another renderer's photon map (CSV, JSON Lines or
    /// photons.json, docs/check.md) in place of photonscope's, balanced by photonscope's
    /// kd-tree.
    #[arg(long, value_name = "FILE")]
    pub photon_map: Option<PathBuf>,
    /// Read the answer saved by `--json` in FILE (made from this SCENE) and print it
    /// again, as text or with --json, without tracing a photon or reading the run cache.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["out", "photon_map"])]
    pub from_json: Option<PathBuf>,
}

/// `photonscope trace`.
#[derive(Debug, Args)]
pub struct TraceArgs {
    /// Flags shared by every command that renders.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Where the run is kept (the run cache).
    #[command(flatten)]
    pub run_cache: super::CacheArgs,
    /// Emission index of the photon.
    #[arg(long, value_name = "I", required_unless_present_any = ["range", "stored", "node", "from_json"], conflicts_with_all = ["stored", "node"])]
    pub photon: Option<u32>,
    /// Stored index of the photon in the map (the "photon" column of explain and query, the index in photons.json); several from one run: a list of indices and ranges, e.g. 3,17,40..60 (40 to 59).
    #[arg(long, value_name = "I", value_parser = stored_list, conflicts_with_all = ["node", "range"])]
    pub stored: Option<StoredList>,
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
    /// renders the scene first, at the render settings below) and seen from above
    /// (trace-top.png), each bounce with its Russian-roulette decision and power;
    /// written all at once or not at all.
    #[arg(long, value_name = "DIR", conflicts_with = "range")]
    pub out: Option<PathBuf>,
    /// The figures' type: `slide` sets every text at least 22 px, so that it is still
    /// 11 px when a picture is shown at half its size.
    #[arg(long, value_name = "STYLE", default_value = "screen", value_parser = style())]
    pub style: FigureStyle,
    /// Read the answer saved by `--json` in FILE (made from this SCENE) and print it
    /// again, as text or with --json, without tracing a photon or reading the run cache.
    #[arg(long, value_name = "FILE", conflicts_with = "out")]
    pub from_json: Option<PathBuf>,
}

/// `photonscope query`.
#[derive(Debug, Args)]
pub struct QueryArgs {
    /// Flags shared by every command that renders (--gather and --radius set n and the
    /// maximum radius of a global-map search; --caustic-gather and --caustic-radius
    /// those of a caustic-map search).
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Where the run is kept (the run cache).
    #[command(flatten)]
    pub run_cache: super::CacheArgs,
    /// The query point X,Y,Z.
    #[arg(long, value_name = "X,Y,Z", value_parser = triple, required_unless_present_any = ["pixel", "from_json"], conflicts_with = "pixel")]
    pub at: Option<[f32; 3]>,
    /// Surface normal at the point: photons from behind it or from other surfaces are refused.
    #[arg(long, value_name = "NX,NY,NZ", value_parser = triple)]
    pub normal: Option<[f32; 3]>,
    /// Query at this pixel's diffuse hit, exactly as the renderer's gather there (found
    /// at the pixel settings below).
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
    /// The figures' type: `slide` sets every text at least 22 px, so that it is still
    /// 11 px when a picture is shown at half its size.
    #[arg(long, value_name = "STYLE", default_value = "screen", value_parser = style())]
    pub style: FigureStyle,
    /// With --out: also draw the search step by step (query-step-NN.png and a contact sheet).
    #[arg(long, requires = "out")]
    pub steps: bool,
    /// With --steps: one picture per step instead of groups (searches of at most 150
    /// steps: a small map, e.g. --photons 500 --gather 8).
    #[arg(long, requires = "steps")]
    pub per_step: bool,
    /// The order to walk the tree in: the renderer's search, or Jensen's as the book writes it.
    #[arg(long, value_name = "ORDER", default_value = "renderer", value_parser = order())]
    pub order: SearchOrder,
    /// Search another renderer's photon map (CSV, JSON Lines or photonscope's
    /// photons.json, docs/your-photon-map.md) in place of photonscope's, balanced by
    /// photonscope's kd-tree.
    #[arg(long, value_name = "FILE")]
    pub photon_map: Option<PathBuf>,
    /// Read the answer saved by `--json` in FILE (made from this SCENE) and print it
    /// again, as text or with --json, without tracing a photon or reading the run cache.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["out", "photon_map"])]
    pub from_json: Option<PathBuf>,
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
    /// Where the run is kept (the run cache).
    #[command(flatten)]
    pub run_cache: super::CacheArgs,
    /// Folder to write into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The figures' type: `slide` sets every text at least 22 px, so that it is still
    /// 11 px when a picture is shown at half its size.
    #[arg(long, value_name = "STYLE", default_value = "screen", value_parser = style())]
    pub style: FigureStyle,
    /// Stages to dump; repeat the flag for several [default: all].
    #[arg(long, value_enum)]
    pub stage: Vec<StageArg>,
    /// Most photons and kd-tree nodes listed per map; beyond it photons.json keeps every
    /// k-th photon and kdtree.json the top levels, and says so.
    #[arg(long, value_name = "N", default_value_t = 100_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub dump_limit: u64,
    /// kd-tree levels drawn in the orthographic kd-tree pictures, kdtree-xy/xz/yz.png (1
    /// to 16: 2^16 planes is already a blur); kdtree.png, on the camera view, draws at
    /// most the top 4 of them and says how many it drew.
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
    /// Dump another renderer's photon map (CSV, JSON Lines or photonscope's photons.json,
    /// docs/your-photon-map.md) in place of photonscope's: every stage over its photons,
    /// in photonscope's kd-tree.
    #[arg(long, value_name = "FILE")]
    pub photon_map: Option<PathBuf>,
    /// With --photon-map: also photonscope's own map, and per stage both on one shared
    /// scale with their difference (compare-*.png); the manifest names the surfaces where
    /// the two disagree most.
    #[arg(long, requires = "photon_map")]
    pub compare: bool,
}

/// `photonscope snapshot`.
#[derive(Debug, Args)]
pub struct SnapshotArgs {
    /// Flags shared by every command that renders. With --check they override the
    /// flags the snapshot was recorded with.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Where the run is kept (the run cache): a check of an unchanged scene reads the
    /// run its recording made.
    #[command(flatten)]
    pub run_cache: super::CacheArgs,
    /// The snapshot folder: written whole by a recording (replacing an earlier
    /// snapshot), read by --check.
    #[arg(long, value_name = "DIR")]
    pub dir: PathBuf,
    /// Compare a new run of SCENE with the snapshot in DIR instead of recording one:
    /// a report per field and a diff picture for every changed picture.
    #[arg(long)]
    pub check: bool,
    /// With --check: the folder for report.txt and the diff pictures [default: DIR/diff].
    #[arg(long, value_name = "DIR", requires = "check")]
    pub out: Option<PathBuf>,
    /// With --check: print the report as JSON (docs/schema/snapshot-report.schema.json).
    #[arg(long, requires = "check")]
    pub json: bool,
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
    /// Where the run is kept (the run cache).
    #[command(flatten)]
    pub run_cache: super::CacheArgs,
    /// Output image; the extension picks the format: .png and .ppm (8-bit sRGB after
    /// exposure), .pfm and .exr (linear float radiance).
    #[arg(short, long, value_name = "FILE")]
    pub out: PathBuf,
    /// Print the time of each stage.
    #[arg(long)]
    pub timings: bool,
}

/// `--order`: a name of [`SearchOrder`], its choices and their help from the enum.
fn order() -> impl clap::builder::TypedValueParser<Value = SearchOrder> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(
        SearchOrder::ALL.map(|o| PossibleValue::new(o.name()).help(o.describe())),
    )
    .map(|s| SearchOrder::parse(&s).expect("a name of SearchOrder::ALL"))
}

/// `--style`: a name of [`FigureStyle`], its choices and their help from the enum.
fn style() -> impl clap::builder::TypedValueParser<Value = FigureStyle> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(FigureStyle::ALL.map(|s| PossibleValue::new(s.name()).help(s.help())))
        .map(|s| FigureStyle::parse(&s).expect("a name of FigureStyle::ALL"))
}

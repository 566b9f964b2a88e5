//! `photonscope dump`: every stage of one run as JSON and as pictures.
//!
//! The pipeline runs once — photon passes, balanced maps, the eye pass with a
//! per-pixel gather recorder — and each stage's plain data is turned into files. The
//! command streams photons.json and gather.json into an [`OutputDir`], which appears
//! complete or not at all, so a failure leaves nothing half-written.

mod cache;
pub mod compare;
mod gather;
mod kdtree;
mod manifest;
pub mod model;
mod outline;
mod photons;
pub mod sppm_layer;
mod view;

use crate::OrInput;
pub use gather::{bound_figure, heatmap_figure, Quantity};
pub use kdtree::{
    axis_name, kdtree_orthographic_figure, kdtree_perspective_figure, kdtree_step_figures,
};
pub use manifest::settings_json;
pub use model::PhotonRecord;
pub use photons::{photons_figure, visible};
pub use view::View;

use crate::figures::ManifestFile;
use photonscope_core::error::Result;
use photonscope_core::method::build_maps;
use photonscope_core::method::{render_frame_map_keeping, render_frame_rows};
use photonscope_core::output::OutputDir;
use photonscope_core::photon::{BuildOptions, MapKind, MapStage, PhotonMaps};
use photonscope_core::progress::Progress;
use photonscope_core::render::pixel_gather::{PixelGather, PixelGatherRecorder};
use photonscope_core::render::{Context, Frame};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_figure::{with_style, Figure, FigureJson};

/// Version of the dump files' layout, recorded in manifest.json.
pub use super::SCHEMA_VERSION;

/// Which stages to dump.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stages {
    /// photons.json, photons.png.
    pub photons: bool,
    /// kdtree.json and the kd-tree pictures.
    pub kdtree: bool,
    /// gather.json and the heatmaps.
    pub gather: bool,
}

impl Stages {
    /// Every stage.
    pub const ALL: Stages = Stages {
        photons: true,
        kdtree: true,
        gather: true,
    };

    /// Names of the stages asked for.
    pub fn names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        if self.photons {
            v.push("photons");
        }
        if self.kdtree {
            v.push("kdtree");
        }
        if self.gather {
            v.push("gather");
        }
        v
    }
}

/// What to dump and how.
#[derive(Clone, Debug, PartialEq)]
pub struct DumpOptions {
    /// Stages.
    pub stages: Stages,
    /// Most photons (and kd-tree nodes) listed per map; beyond it every k-th is kept.
    pub dump_limit: usize,
    /// kd-tree levels drawn.
    pub depth: u32,
    /// Draw photons hidden from the camera, faintly.
    pub show_hidden: bool,
    /// The maps drawn.
    pub maps: MapChoice,
    /// Also draw the kd-tree level by level (kdtree-steps-*.png and a contact sheet).
    pub steps: bool,
}

/// Which photon maps the pictures show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapChoice {
    /// The global map only.
    Global,
    /// The caustic map only.
    Caustic,
    /// Both maps.
    Both,
}

impl MapChoice {
    /// Whether `map` is shown.
    pub fn has(self, map: MapKind) -> bool {
        matches!(
            (self, map),
            (MapChoice::Both, _)
                | (MapChoice::Global, MapKind::Global)
                | (MapChoice::Caustic, MapKind::Caustic)
        )
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            MapChoice::Global => "global",
            MapChoice::Caustic => "caustic",
            MapChoice::Both => "both",
        }
    }
}

impl Default for DumpOptions {
    fn default() -> Self {
        DumpOptions {
            stages: Stages::ALL,
            dump_limit: 100_000,
            depth: 6,
            show_hidden: false,
            maps: MapChoice::Both,
            steps: false,
        }
    }
}

/// The stage values a dump draws from.
pub struct Run<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Settings after overrides.
    pub settings: &'a Settings,
    /// Both photon maps, with their traced photons.
    pub maps: PhotonMaps,
    /// The rendered frame.
    pub frame: Frame,
    /// Each pixel's gather at its main diffuse hit.
    pub pixels: Vec<Option<PixelGather>>,
    /// The irradiance cache the eye pass interpolated, if it used one.
    pub cache: Option<photonscope_core::render::IrradianceCache>,
    /// Whether the global-map gathers in `pixels` come from a second eye pass that
    /// reads the global map directly (as `--final-gather 0` does): under final gathering
    /// the eye pass searches no global map at the eye hits, and a dump that teaches the
    /// gather shows the estimate final gathering replaces.
    pub global_read_directly: bool,
    /// Under SPPM, every pixel's R, N and τ after the last iteration, as the render left
    /// them (the server's SPPM layers draw them); `None` for the other methods.
    pub sppm: Option<photonscope_core::render::sppm::Snapshot>,
    /// The maps' provenance when they are another program's (`--photon-map`), made
    /// once from [`PhotonMaps::origin`]; `None` for photonscope's own.
    pub origin: Option<crate::origin::OtherMap>,
    /// photonscope's own run of the same scene and settings, beside another program's
    /// map (`dump --photon-map FILE --compare`); `None` otherwise.
    pub own: Option<Box<Run<'a>>>,
}

impl<'a> Run<'a> {
    /// The stage of `map`.
    pub fn stage(&self, map: MapKind) -> &MapStage {
        self.maps.stage(map)
    }

    /// The scene file's name, for titles; with another program's photons, also whose
    /// they are (`cornell.json · photons of map.csv (csv)`), so that every subtitle says.
    pub fn scene_name(&self) -> String {
        let name = self
            .scene
            .path
            .file_name()
            .map_or_else(|| "scene".to_string(), |n| n.to_string_lossy().into_owned());
        match &self.origin {
            Some(o) => format!("{name} · {}", o.subtitle),
            None => name,
        }
    }

    /// Runs the pipeline once, keeping what the dumps need.
    pub fn new(scene: &'a Scene, settings: &'a Settings, progress: &dyn Progress) -> Self {
        Self::with_limit(scene, settings, u64::MAX, progress)
    }

    /// [`Run::new`] with the maps storing at most `max_stored` photons (the caller
    /// checks `photonscope_core::photon::PhotonPass::over_limit` before using the run).
    pub fn with_limit(
        scene: &'a Scene,
        settings: &'a Settings,
        max_stored: u64,
        progress: &dyn Progress,
    ) -> Self {
        let opts = BuildOptions {
            max_stored: Some(max_stored),
            ..BuildOptions::DEBUG
        };
        let maps = build_maps(scene, settings, opts, progress);
        Self::with_maps(scene, settings, maps, progress)
    }

    /// The run of the eye pass over `maps` as they are given: photonscope's own from
    /// [`build_maps`], or another program's from
    /// [`photonscope_core::photon::file::maps_from_file`] (whose provenance the run keeps
    /// in `origin`). Maps over the memory limit are kept unrendered, for the caller to
    /// report.
    pub fn with_maps(
        scene: &'a Scene,
        settings: &'a Settings,
        maps: PhotonMaps,
        progress: &dyn Progress,
    ) -> Self {
        Self::with_maps_and_cache(scene, settings, maps, None, progress)
    }

    /// [`Run::with_maps`] with the irradiance cache already placed over `maps` (the run
    /// cache's, which a fresh placement would make bit for bit), or placed here (`None`).
    pub fn with_maps_and_cache(
        scene: &'a Scene,
        settings: &'a Settings,
        maps: PhotonMaps,
        placed: Option<photonscope_core::render::IrradianceCache>,
        progress: &dyn Progress,
    ) -> Self {
        let origin = maps
            .origin
            .as_ref()
            .map(|o| crate::origin::OtherMap::of(o, scene, settings));
        if maps.global.pass.over_limit.is_some() || maps.caustic.pass.over_limit.is_some() {
            // The caller reports the limit; rendering from partial maps would be wrong.
            return Run {
                scene,
                settings,
                maps,
                frame: Frame::new(1, 1),
                pixels: Vec::new(),
                cache: None,
                global_read_directly: false,
                sppm: None,
                origin,
                own: None,
            };
        }
        let mut ctx = match &placed {
            Some(c) => Context::with_cache(scene, settings, &maps, Some(c)),
            None => Context::with_progress(scene, settings, &maps, progress),
        };
        // Only each pixel's best gather is kept, as soon as the pixel is done.
        let (frame, mut pixels, sppm) =
            render_frame_map_keeping(&ctx, PixelGatherRecorder::default, |r| r.best, progress);
        let cache = ctx.cache.take().map(std::borrow::Cow::into_owned);
        // Another program's map has no precomputed irradiance: the eye pass read it
        // directly already.
        let final_gathers = ctx.shading.final_gathers
            && settings.photons.final_gather > 0
            && !maps.global.map.is_empty()
            && !maps.irradiance.is_empty();
        drop(ctx);
        if final_gathers {
            // The same eye pass reading the global map directly; only each pixel's
            // global-map gather is kept (the image, the caustic gathers and the radiance
            // stay those of final gathering).
            let mut direct = settings.clone();
            direct.photons.final_gather = 0;
            // Each pixel's record is updated in place as the pixel is done.
            use rayon::prelude::*;
            let ctx = Context::with_progress(scene, &direct, &maps, progress);
            let w = settings.render.width.max(1) as usize;
            render_frame_rows(
                &ctx,
                pixels.par_chunks_mut(w),
                PixelGatherRecorder::default,
                |row, x, r| {
                    // Beyond the glass interfaces where both lobes are followed, an eye
                    // path picks its lobe at random, and the two passes draw different
                    // numbers: a gather is taken only where both passes reached the
                    // same point.
                    if let (Some(px), Some(b)) = (&mut row[x as usize], r.best) {
                        if px.p == b.p {
                            px.global = b.global;
                        }
                    }
                },
                progress,
            );
        }
        Run {
            scene,
            settings,
            maps,
            frame,
            pixels,
            cache,
            global_read_directly: final_gathers,
            sppm,
            origin,
            own: None,
        }
    }
}

/// A file of the dump: its bytes and, for a picture, its description for the manifest.
pub type DumpFile = (String, Vec<u8>, Option<FigureJson>);

/// Writes one JSON file of the dump into the writer it is given.
type JsonWriter<'j> =
    Box<dyn Fn(&mut dyn std::io::Write) -> std::io::Result<()> + Send + Sync + 'j>;

/// How to make the files of one job: a JSON file streamed into its file (so that its
/// records are never all held at once), or files made in memory (pictures, in parallel).
enum Job<'j> {
    Json(&'static str, JsonWriter<'j>),
    Files(Box<dyn Fn() -> Result<Vec<DumpFile>> + Send + Sync + 'j>),
    Figures(Box<dyn Fn() -> Result<Vec<Figure>> + Send + Sync + 'j>),
}

impl Job<'_> {
    /// The job's files made in memory; `None` for a streamed JSON file.
    fn files(&self) -> Option<Result<Vec<DumpFile>>> {
        match self {
            Job::Json(..) => None,
            Job::Files(make) => Some(make()),
            Job::Figures(make) => Some(make().and_then(|figs| {
                figs.into_iter()
                    .map(|f| {
                        Ok((
                            f.file().to_string(),
                            f.png().or_input()?,
                            Some(f.described()),
                        ))
                    })
                    .collect()
            })),
        }
    }
}

/// A job that makes one JSON file from a string.
fn data<'j>(name: &'static str, make: impl Fn() -> String + Send + Sync + 'j) -> Job<'j> {
    Job::Files(Box::new(move || {
        Ok(vec![(name.to_string(), make().into_bytes(), None)])
    }))
}

/// A job that streams one JSON file.
fn streamed<'j>(
    name: &'static str,
    write: impl Fn(&mut dyn std::io::Write) -> std::io::Result<()> + Send + Sync + 'j,
) -> Job<'j> {
    Job::Json(name, Box::new(write))
}

/// A job that makes figures.
fn figures<'j>(make: impl Fn() -> Result<Vec<Figure>> + Send + Sync + 'j) -> Job<'j> {
    Job::Figures(Box::new(make))
}

/// Every figure of the dump, drawn in parallel and returned in manifest order (for
/// tests and tools that want the descriptions and display lists, not only the PNGs).
pub fn dump_figure_list(run: &Run, opts: &DumpOptions) -> Result<Vec<Figure>> {
    use rayon::prelude::*;
    let view = View::new(run);
    // The pool's threads draw in this thread's figure style.
    let style = photonscope_figure::style::current();
    let made: Vec<Result<Vec<Figure>>> = jobs(run, opts, &view)
        .par_iter()
        .filter_map(|job| match job {
            Job::Figures(make) => Some(with_style(style, make)),
            _ => None,
        })
        .collect();
    let mut out = Vec::new();
    for m in made {
        out.extend(m?);
    }
    Ok(out)
}

/// Produces every file of the dump, in the order they are listed in the manifest. The
/// files are made in parallel; each is a pure function of `run`, so the bytes do not
/// depend on the number of threads.
pub fn dump_files(run: &Run, opts: &DumpOptions) -> Result<Vec<(String, Vec<u8>)>> {
    Ok(dump_figures(run, opts)?
        .into_iter()
        .map(|(n, b, _)| (n, b))
        .collect())
}

/// The maps drawn: those asked for, less an empty caustic map (whose pictures would be blank).
fn drawn_maps(run: &Run, opts: &DumpOptions) -> Vec<MapKind> {
    [MapKind::Global, MapKind::Caustic]
        .into_iter()
        .filter(|&m| opts.maps.has(m) && (m == MapKind::Global || run.maps.caustic.stored > 0))
        .collect()
}

/// The jobs of a dump, in the order the manifest lists their files.
fn jobs<'j>(run: &'j Run, opts: &'j DumpOptions, view: &'j View) -> Vec<Job<'j>> {
    let maps = drawn_maps(run, opts);
    let mut jobs: Vec<Job> = Vec::new();
    if opts.stages.photons {
        jobs.push(streamed("photons.json", move |w| {
            photons::json(run, opts, w)
        }));
        jobs.push(figures(move || Ok(vec![photons_figure(run, view, opts)?])));
        if photons::draws_depth(run, opts) {
            jobs.push(figures(move || {
                photons::photons_depth_figure(run, view, opts)
                    .into_iter()
                    .collect()
            }));
        }
    }
    if opts.stages.kdtree {
        jobs.push(streamed("kdtree.json", move |w| kdtree::json(run, opts, w)));
        for &m in &maps {
            jobs.push(figures(move || {
                Ok(vec![kdtree_perspective_figure(run, view, opts, m)?])
            }));
            for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                jobs.push(figures(move || {
                    Ok(vec![kdtree_orthographic_figure(run, opts, m, a, b)?])
                }));
            }
            if opts.steps {
                jobs.push(figures(move || kdtree_step_figures(run, opts, m)));
            }
        }
    }
    if opts.stages.gather {
        jobs.push(streamed("gather.json", move |w| gather::json(run, w)));
        for &m in &maps {
            for q in Quantity::ALL {
                jobs.push(figures(move || Ok(vec![heatmap_figure(run, view, m, q)?])));
            }
            jobs.push(figures(move || Ok(vec![bound_figure(run, view, m)?])));
        }
        if let Some(cache) = &run.cache {
            jobs.push(data("cache.json", move || cache::json(run, cache)));
            jobs.push(figures(move || Ok(vec![cache::figure(run, view, cache)?])));
        }
    }
    if let Some(own) = &run.own {
        jobs.push(figures(move || {
            compare::figures(own, &View::new(own), run, view, opts)
        }));
    }
    jobs.push(Job::Files(Box::new(move || {
        Ok(vec![(
            "render.png".to_string(),
            photonscope_core::output::encode_png_rgb8(
                &run.frame.to_srgb8(run.settings.render.exposure),
                run.frame.width,
                run.frame.height,
            )?,
            None,
        )])
    })));
    jobs
}

/// [`dump_files`] with each picture's description (manifest.json last, with none), all
/// in memory (tests and benchmarks; the command streams with [`write_dump`]).
pub fn dump_figures(run: &Run, opts: &DumpOptions) -> Result<Vec<DumpFile>> {
    use rayon::prelude::*;
    let view = View::new(run);
    let style = photonscope_figure::style::current();
    let made: Vec<Result<Vec<DumpFile>>> = jobs(run, opts, &view)
        .par_iter()
        .map(|job| {
            with_style(style, || match job {
                Job::Json(name, write) => {
                    let mut b = Vec::new();
                    write(&mut b).map_err(|e| {
                        photonscope_core::Error::io(std::path::Path::new(name), "make", e)
                    })?;
                    Ok(vec![(name.to_string(), b, None)])
                }
                made => made.files().unwrap_or_else(|| Ok(Vec::new())),
            })
        })
        .collect();
    let mut files: Vec<DumpFile> = Vec::new();
    for m in made {
        files.extend(m?);
    }
    let entries: Vec<ManifestFile> = files
        .iter()
        .map(|(n, b, d)| ManifestFile::new(n, b.len(), d.clone()))
        .collect();
    let manifest = manifest::json(run, opts, &entries);
    files.push(("manifest.json".into(), manifest.into_bytes(), None));
    Ok(files)
}

/// Writes every file of the dump into `out` (not committed): the streamed JSON files
/// one after the other while the others are made in parallel, then those and
/// manifest.json. Returns each file's name and size, manifest last. The bytes are
/// those of [`dump_files`].
pub fn write_dump(
    run: &Run,
    opts: &DumpOptions,
    out: &mut OutputDir,
) -> Result<Vec<(String, u64)>> {
    use rayon::prelude::*;
    let view = View::new(run);
    let jobs = jobs(run, opts, &view);
    let style = photonscope_figure::style::current();
    let mut entries: Vec<Vec<ManifestFile>> = vec![Vec::new(); jobs.len()];
    // The pictures are written as they are made (a few at a time, one per thread),
    // never all held at once; the JSON files stream beside them.
    let shared = std::sync::Mutex::new(&mut *out);
    let dir = || shared.lock().unwrap_or_else(|e| e.into_inner());
    let (streamed, made) = rayon::join(
        || -> Result<Vec<(usize, ManifestFile)>> {
            let mut done = Vec::new();
            for (i, job) in jobs.iter().enumerate() {
                if let Job::Json(name, write) = job {
                    let mut file = dir().file(name)?;
                    let written = {
                        let mut counted = Counted(&mut file, 0);
                        write(&mut counted).map(|()| counted.1)
                    };
                    let n = written.map_err(|e| file.error(e))?;
                    file.finish()?;
                    done.push((
                        i,
                        ManifestFile {
                            name: name.to_string(),
                            bytes: n,
                            figure: None,
                        },
                    ));
                }
            }
            Ok(done)
        },
        || -> Result<Vec<(usize, Vec<ManifestFile>)>> {
            jobs.par_iter()
                .enumerate()
                .filter_map(|(i, job)| match job {
                    Job::Json(..) => None,
                    made => match photonscope_core::interrupt::check() {
                        Err(e) => Some(Err(e)),
                        Ok(()) => with_style(style, || made.files()).map(|files| {
                            let mut written = Vec::new();
                            for (name, bytes, desc) in files? {
                                dir().write(&name, &bytes)?;
                                written.push(ManifestFile::new(&name, bytes.len(), desc));
                            }
                            Ok((i, written))
                        }),
                    },
                })
                .collect()
        },
    );
    for (i, e) in streamed? {
        entries[i].push(e);
    }
    for (i, files) in made? {
        entries[i].extend(files);
    }
    let entries: Vec<ManifestFile> = entries.into_iter().flatten().collect();
    let manifest = manifest::json(run, opts, &entries);
    out.write("manifest.json", manifest.as_bytes())?;
    let mut list: Vec<(String, u64)> = entries.into_iter().map(|e| (e.name, e.bytes)).collect();
    list.push(("manifest.json".into(), manifest.len() as u64));
    Ok(list)
}

/// A writer that counts the bytes passed through it.
struct Counted<'w, W: std::io::Write>(&'w mut W, u64);

impl<W: std::io::Write> std::io::Write for Counted<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.0.write(buf)?;
        self.1 += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

/// The figure named `name` among those drawn over the camera view (photons.png,
/// kdtree.png, and the heatmaps, with the caustic map's prefixed `caustic-`).
pub fn view_figure(
    run: &Run,
    view: &View,
    opts: &DumpOptions,
    name: &str,
) -> Option<Result<Figure>> {
    if name == "photons.png" {
        return Some(photons_figure(run, view, opts));
    }
    if let Some(map) = crate::sppm::SnapshotMap::of_layer(name) {
        return Some(sppm_layer::layer_figure(run, view.scale(), map));
    }
    for map in [MapKind::Global, MapKind::Caustic] {
        let Some(rest) = name.strip_prefix(kdtree::prefix(map)) else {
            continue;
        };
        let q = Quantity::ALL
            .into_iter()
            .find(|q| rest == format!("{}.png", q.stem()));
        let made = match (rest, q) {
            ("kdtree.png", _) => kdtree_perspective_figure(run, view, opts, map),
            ("bound.png", _) => bound_figure(run, view, map),
            (_, Some(q)) => heatmap_figure(run, view, map, q),
            _ => continue,
        };
        return Some(made);
    }
    None
}

/// Most kd-tree levels that kdtree.png draws (`--depth` beyond it changes only the
/// orthographic views): the browser debugger's level slider goes up to it.
pub fn kdtree_levels_drawn() -> u32 {
    kdtree::PERSPECTIVE_LEVELS
}

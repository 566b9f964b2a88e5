//! What the server holds between requests: the scene, the last two finished runs of
//! the pipeline (current and previous, for the A/B toggle), and the one run in progress.
//!
//! A run is exactly `dump`'s [`Run::new`]: both photon maps with their traced photons,
//! the frame and every pixel's gather summary. One pipeline runs at a time, on the one
//! worker thread (`super::worker`): a new request raises the running one's cancel flag
//! (read by every stage through [`Progress::cancelled`]) and puts its run in the
//! worker's slot, replacing any run still waiting there; requests that arrive meanwhile
//! are answered from the last finished run.

use super::memory;
use super::worker::Worker;
use crate::cli::SceneArgs;
use photonscope_core::error::Result;
use photonscope_core::progress::Progress;
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_core::timings::Timings;
use photonscope_inspect::dump::{Run, View};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

/// The overlays drawn most recently (at most [`photonscope_core::estimate::OVERLAYS_KEPT`], oldest
/// first), by name and kd-tree depth.
pub type OverlayCache = Mutex<Vec<((String, u32), Arc<super::overlay::Overlay>)>>;

/// The latest and the previous finished runs.
type Runs = (Option<Arc<Finished>>, Option<Arc<Finished>>);

/// A run waiting for the worker: its job, flags and checked settings.
type Queued = (Arc<Job>, SceneArgs, Settings);

/// A finished run of the pipeline.
pub struct Finished {
    /// 1 for the run made at start-up, then counting up.
    pub id: u64,
    /// The command-line flags that reproduce this run.
    pub flags: SceneArgs,
    /// The stage values, as `dump` holds them.
    pub run: Run<'static>,
    /// The camera view the overlays draw on.
    pub view: View,
    /// Each stage's time, in pipeline order, and the total.
    pub timings: Timings,
    /// render.png, as `dump` writes it.
    pub render_png: Vec<u8>,
    /// Overlays drawn so far, by name and kd-tree depth.
    pub overlays: OverlayCache,
    /// The clicks' pictures drawn so far (the most recent, within a bound).
    pub kept: super::kept::Kept,
    /// With `serve --photon-map`: the other program's map run with this run's settings,
    /// as `dump --photon-map` makes it (its `run.origin` says whose).
    pub other: Option<Arc<Finished>>,
}

impl Finished {
    /// The eye pass's context over this run, with the run's own irradiance cache: every
    /// question is answered from the run as computed, nothing is placed again.
    pub fn context(&self) -> photonscope_core::render::Context<'_> {
        photonscope_core::render::Context::with_cache(
            self.run.scene,
            self.run.settings,
            &self.run.maps,
            self.run.cache.as_ref(),
        )
    }
}

/// What a run in progress has done so far; the pipeline reports into it.
#[derive(Default)]
pub struct Job {
    /// The run's id.
    pub id: u64,
    /// The settings it runs with: the page's panel shows them before the first run ends.
    pub settings: Option<Settings>,
    cancel: AtomicBool,
    stage: Mutex<&'static str>,
    done: AtomicU64,
    total: AtomicU64,
    started: Mutex<Option<Instant>>,
    /// Seconds the run took, once it has ended.
    took: Mutex<Option<f64>>,
    /// The run's end: `Some(Ok(()))` finished, `Some(Err(message))` refused or cancelled.
    pub outcome: Mutex<Option<std::result::Result<(), String>>>,
}

impl Job {
    /// Asks the pipeline to stop.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Stage name, units done and total, seconds since the run started.
    pub fn status(&self) -> (&'static str, u64, u64, f64) {
        let t = self.took.lock().unwrap().unwrap_or_else(|| {
            self.started
                .lock()
                .unwrap()
                .map_or(0.0, |t| t.elapsed().as_secs_f64())
        });
        (
            *self.stage.lock().unwrap(),
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
            t,
        )
    }
}

impl Progress for Job {
    fn begin(&self, stage: &'static str, total: u64) {
        *self.stage.lock().unwrap() = stage;
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
    }
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }
    fn end(&self) {}
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed) || photonscope_core::interrupt::requested()
    }
}

/// The server's state.
pub struct Session {
    /// The scene given on the command line, loaded once.
    pub scene: &'static Scene,
    /// The scene file's own settings, before any flag.
    pub file_settings: Settings,
    /// The flags given on the command line.
    pub base: SceneArgs,
    pool: rayon::ThreadPool,
    /// (current, previous) finished runs.
    runs: Mutex<Runs>,
    job: Mutex<Option<Arc<Job>>>,
    /// Held by the thread that runs the pipeline: one run at a time.
    pipeline: Mutex<()>,
    next_id: AtomicU64,
    /// Every distinct [`Settings`] a run was made with (see [`Session::intern`]).
    interned: Mutex<Vec<&'static Settings>>,
    /// The one thread that runs the pipeline, started with the first run.
    worker: OnceLock<Arc<Worker<Queued>>>,
    /// With `serve --photon-map`: the other program's photons, read once; every run
    /// balances them into its own maps beside photonscope's.
    pub other_map: Option<photonscope_core::photon::file::PhotonFile>,
    /// With `serve --image`: the other program's image, by its file's name.
    pub image: Option<(String, photonscope_core::render::Frame)>,
    /// The run cache (`--cache`, `--no-cache`): a run the commands made with the same
    /// scene and settings is read from it rather than made again, and each run the
    /// page starts is kept for them.
    pub run_cache: Option<crate::run_cache::Store>,
    /// Without a run cache (`--no-cache`), the folder the session records its SPPM runs'
    /// passes in (`run-<id>.sppm`, a file per run kept for the A/B toggle; removed with
    /// the session): a click under SPPM reads the photons near the pixel from it
    /// instead of tracing every pass again. Made with the first SPPM run.
    sppm_dir: OnceLock<Option<tempfile::TempDir>>,
}

impl Session {
    /// A session over `scene` with the command line's flags.
    pub fn new(scene: Scene, file_settings: Settings, base: SceneArgs) -> Result<Self> {
        let pool = photonscope_inspect::pool::pool(base.threads)?;
        Ok(Session {
            // The scene lives as long as the server, which is the whole process.
            scene: Box::leak(Box::new(scene)),
            file_settings,
            base,
            pool,
            runs: Mutex::new((None, None)),
            job: Mutex::new(None),
            pipeline: Mutex::new(()),
            next_id: AtomicU64::new(1),
            interned: Mutex::new(Vec::new()),
            worker: OnceLock::new(),
            other_map: None,
            image: None,
            run_cache: None,
            sppm_dir: OnceLock::new(),
        })
    }

    /// The settings that `flags` give on top of the scene file, made and checked
    /// exactly as [`SceneArgs::load`] makes and checks them for `render`.
    pub fn settings_for(&self, flags: &SceneArgs) -> Result<Settings> {
        flags.settings_over(&self.file_settings)
    }

    /// A `'static` copy of `s` for a [`Run`] to borrow. Runs outlive any one request,
    /// so their settings are kept for the life of the process; identical settings share
    /// one copy, so memory grows only with the number of distinct settings tried (a few
    /// hundred bytes each).
    fn intern(&self, s: Settings) -> &'static Settings {
        let mut v = self.interned.lock().unwrap();
        if let Some(found) = v.iter().find(|x| ***x == s) {
            return found;
        }
        let leaked: &'static Settings = Box::leak(Box::new(s));
        v.push(leaked);
        leaked
    }

    /// The current finished run, if one has finished.
    pub fn current(&self) -> Option<Arc<Finished>> {
        self.runs.lock().unwrap().0.clone()
    }

    /// The run before the current one.
    pub fn previous(&self) -> Option<Arc<Finished>> {
        self.runs.lock().unwrap().1.clone()
    }

    /// The run in progress or the last one started.
    pub fn job(&self) -> Option<Arc<Job>> {
        self.job.lock().unwrap().clone()
    }

    /// Runs `f` on the session's thread pool (`--threads` workers).
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        self.pool.install(f)
    }

    /// Starts a run with `flags` on the worker, cancelling the one in progress and
    /// replacing one still waiting. A run whose settings `render` would refuse, or that
    /// would not fit in the memory budget, is refused here, before it starts.
    pub fn start(self: &Arc<Self>, flags: SceneArgs) -> Result<Arc<Job>> {
        let settings = self.settings_for(&flags)?;
        // The runs kept for the A/B toggle stay while this one is made.
        let kept: u64 = [self.current(), self.previous()]
            .iter()
            .flatten()
            .map(|f| memory::reserved(f.run.settings))
            .sum();
        memory::check(self.scene, &settings, flags.budget(), kept)?;
        let worker = match self.worker.get() {
            Some(w) => w.clone(),
            None => {
                let me = self.clone();
                let w = Worker::spawn(move |(job, flags, settings): Queued| {
                    me.run(job, flags, settings)
                })
                .map_err(|e| {
                    photonscope_core::Error::input(format!("cannot start the run's thread: {e}"))
                })?;
                self.worker.get_or_init(|| w).clone()
            }
        };
        let job = Arc::new(Job {
            id: self.next_id.fetch_add(1, Ordering::Relaxed),
            settings: Some(settings.clone()),
            ..Job::default()
        });
        // Held while the run is queued, so that concurrent requests queue in the
        // order they become the current job.
        let mut current = self.job.lock().unwrap();
        if let Some(old) = current.replace(job.clone()) {
            old.cancel();
        }
        if let Some((replaced, _, _)) = worker.submit((job.clone(), flags, settings)) {
            replaced.cancel();
            *replaced.outcome.lock().unwrap() =
                Some(Err("replaced by a newer run before it started".into()));
        }
        drop(current);
        Ok(job)
    }

    fn run(&self, job: Arc<Job>, flags: SceneArgs, settings: Settings) {
        let run = std::panic::AssertUnwindSafe(|| self.pipeline_run(&job, flags, settings));
        if let Err(panic) = std::panic::catch_unwind(run) {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            *job.outcome.lock().unwrap_or_else(|e| e.into_inner()) =
                Some(Err(format!("internal error: the run failed ({why})")));
        }
        let (_, _, _, t) = job.status();
        *job.took.lock().unwrap_or_else(|e| e.into_inner()) = Some(t);
    }

    fn pipeline_run(&self, job: &Arc<Job>, flags: SceneArgs, settings: Settings) {
        let _one_at_a_time = self.pipeline.lock().unwrap_or_else(|e| e.into_inner());
        if job.cancelled() {
            *job.outcome.lock().unwrap() = Some(Err("cancelled by a newer run".into()));
            return;
        }
        *job.started.lock().unwrap() = Some(Instant::now());
        let settings = self.intern(settings);
        let t0 = Instant::now();
        let scene = self.scene;
        let budget = flags.budget();
        self.record_sppm_passes(job.id, settings);
        let (run, eye) = self.pool.install(|| {
            let limit = budget.photon_limit_kept(memory::reserved(settings));
            let run = crate::run_cache::dump_run(
                self.run_cache.as_ref(),
                scene,
                settings,
                limit,
                job.as_ref(),
            );
            (run, Instant::now())
        });
        // The other program's map, in kd-trees of its own, rendered with the same settings.
        let other = self.other_map.as_ref().map(|file| {
            self.pool.install(|| {
                photonscope_core::photon::file::maps_from_file(file.clone())
                    .map(|maps| Run::with_maps(scene, settings, maps, job.as_ref()))
            })
        });
        let other = match other.transpose() {
            Ok(o) => o,
            Err(e) => {
                *job.outcome.lock().unwrap() = Some(Err(e.to_string()));
                return;
            }
        };
        if job.cancelled() {
            *job.outcome.lock().unwrap() = Some(Err("cancelled by a newer run".into()));
            return;
        }
        if let Err(e) = budget.check_maps(&run.maps) {
            *job.outcome.lock().unwrap() = Some(Err(e.to_string()));
            return;
        }
        let total = t0.elapsed();
        let eye_pass = (eye - t0).saturating_sub(Timings::photon_time(&run.maps));
        let mut timings = Timings::new();
        timings
            .photon_stages(&run.maps)
            .push("eye pass", eye_pass)
            .push("total", total);
        let view = View::new(&run);
        let png = photonscope_core::output::encode_png_rgb8(
            &run.frame.to_srgb8(settings.render.exposure),
            run.frame.width,
            run.frame.height,
        );
        let render_png = match png {
            Ok(p) => p,
            Err(e) => {
                *job.outcome.lock().unwrap() = Some(Err(e.to_string()));
                return;
            }
        };
        let other = match other.map(|o| self.other_finished(job.id, &flags, o, &timings)) {
            None => None,
            Some(Ok(o)) => Some(Arc::new(o)),
            Some(Err(e)) => {
                *job.outcome.lock().unwrap() = Some(Err(e.to_string()));
                return;
            }
        };
        let done = Arc::new(Finished {
            id: job.id,
            flags,
            run,
            view,
            timings,
            render_png,
            overlays: Mutex::new(Vec::new()),
            kept: Default::default(),
            other,
        });
        {
            let mut runs = self.runs.lock().unwrap();
            let old = runs.0.replace(done);
            runs.1 = old;
            let kept: Vec<u64> = [&runs.0, &runs.1]
                .iter()
                .filter_map(|r| r.as_ref().map(|f| f.id))
                .collect();
            self.forget_sppm_passes(&kept);
        }
        *job.outcome.lock().unwrap() = Some(Ok(()));
    }

    /// Without a run cache, under SPPM: run `id`'s render records its passes in the
    /// session's folder (with a run cache, the cache names the file:
    /// `run_cache::Runs`). A folder that cannot be made leaves the clicks to compute
    /// their stories afresh.
    fn record_sppm_passes(&self, id: u64, settings: &Settings) {
        use photonscope_core::render::sppm::recorded;
        if self.run_cache.is_some() || settings.render.method.name() != "sppm" {
            return;
        }
        // A run at the same settings recorded the same passes already.
        if recorded::recorded(self.scene, settings).is_some() {
            return;
        }
        let dir = self.sppm_dir.get_or_init(|| {
            tempfile::Builder::new()
                .prefix("photonscope-sppm-")
                .tempdir()
                .ok()
        });
        if let Some(d) = dir {
            let path = d.path().join(format!("run-{id}.sppm"));
            recorded::record_into(self.scene, settings, &path, 0);
        }
    }

    /// Removes the recorded passes of the runs no longer kept (`kept`: the ids of the
    /// current and previous runs). A story that has the file open still reads it.
    fn forget_sppm_passes(&self, kept: &[u64]) {
        let Some(Some(d)) = self.sppm_dir.get() else {
            return;
        };
        let Ok(rd) = std::fs::read_dir(d.path()) else {
            return;
        };
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            let id = name
                .strip_prefix("run-")
                .and_then(|n| n.strip_suffix(".sppm"))
                .and_then(|n| n.parse::<u64>().ok());
            if id.is_some_and(|id| !kept.contains(&id)) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }

    /// The other program's side of run `id`: its run, view and render.png.
    fn other_finished(
        &self,
        id: u64,
        flags: &SceneArgs,
        run: Run<'static>,
        timings: &Timings,
    ) -> Result<Finished> {
        let view = View::new(&run);
        let render_png = photonscope_core::output::encode_png_rgb8(
            &run.frame.to_srgb8(run.settings.render.exposure),
            run.frame.width,
            run.frame.height,
        )?;
        Ok(Finished {
            id,
            flags: flags.clone(),
            run,
            view,
            timings: timings.clone(),
            render_png,
            overlays: Mutex::new(Vec::new()),
            kept: Default::default(),
            other: None,
        })
    }

    /// Stops the run in progress and the worker (at shut-down).
    pub fn cancel(&self) {
        if let Some(w) = self.worker.get() {
            w.close();
        }
        if let Some(j) = self.job() {
            j.cancel();
        }
    }
}

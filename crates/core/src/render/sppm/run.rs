//! The SPPM run: iteration after iteration, the eye pass, the photon pass and the
//! pixels' gathers, with each iteration's statistics and snapshots.

use super::*;

/// Renders `scene` by SPPM with `settings.sppm`, from the initial radius
/// [`initial_radius`].
///
/// It stops with [`Error::Interrupted`] when `progress` is cancelled (Ctrl-C, a newer
/// run in the debugger; checked in every pass of every iteration), and with the
/// budget's message (exit code 2) when the pixels or an iteration's photons would not fit
/// in `opts.budget`. A caller that wants to stop after a time budget says so in `opts.stop_early`
/// (examples/sppm_time.rs).
pub fn render_sppm(
    scene: &Scene,
    settings: &Settings,
    opts: &SppmOptions,
    progress: &dyn Progress,
) -> Result<SppmRun> {
    render_sppm_recording(scene, settings, opts, None, progress)
}

/// Where a render writes its passes: the file and the key it carries.
pub type Recording = (std::path::PathBuf, u128);

/// [`render_sppm`], writing every iteration's photons to `record` as it goes
/// ([`recorded`]: the file a pixel's story then reads); when the whole run is in, the
/// file answers this scene at these settings ([`recorded::registry::ready`]). The image
/// and statistics are the same with and without: the record only reads the photons.
/// A record that cannot be written is given up (its temporary file removed) and the
/// render goes on; stories are then computed afresh.
pub fn render_sppm_recording(
    scene: &Scene,
    settings: &Settings,
    opts: &SppmOptions,
    record: Option<Recording>,
    progress: &dyn Progress,
) -> Result<SppmRun> {
    let (w, h) = (settings.render.width, settings.render.height);
    let budget = check_budget(settings, opts)?;
    let sp = &settings.sppm;
    let alpha = sp.alpha as f64;
    let r0 = initial_radius(scene, settings);
    let mut pixels = vec![SppmPixel::new(r0); (w * h) as usize];
    let mut wholes = vec![WholeDisc::default(); (w * h) as usize];
    let mut run = SppmRun {
        frame: Frame::new(w, h),
        stats: Vec::new(),
        snapshots: Vec::new(),
        history: Vec::new(),
        times: [Duration::ZERO; 3],
        initial_radius: r0,
    };
    let mut writer = record.as_ref().and_then(|(path, key)| {
        let header = recorded::write::RunHeader {
            iterations: sp.iterations,
            photons_per_iteration: sp.photons_per_iteration,
            key: *key,
            r0,
        };
        recorded::PassWriter::create(path, header).ok()
    });
    let mut prev = Frame::new(w, h);
    // The error leaves out the pixels that see a light (crates/core/src/render/error.rs).
    let mask = match opts.reference {
        Some(_) => light_mask(scene, w, h, LIGHT_MARGIN),
        None => Vec::new(),
    };
    let t0 = Instant::now();
    progress.begin("sppm iterations", sp.iterations as u64);
    for i in 0..sp.iterations {
        if progress.cancelled() {
            return Err(Error::Interrupted);
        }
        if i > 0 && opts.stop_early.is_some_and(|stop| stop()) {
            break;
        }
        // 1. Eye pass: this iteration's visible points.
        let t = Instant::now();
        let eye = eye_pass(scene, settings, i, progress);
        run.times[0] += t.elapsed();
        if progress.cancelled() {
            return Err(Error::Interrupted);
        }
        // 2. Photon pass.
        let t = Instant::now();
        let photons = iteration_photons_within(scene, settings, i, budget, progress)?;
        run.times[1] += t.elapsed();
        // 3. Each pixel gathers within its own radius and updates R, N, τ.
        let t = Instant::now();
        let (gathers, cell) = gather_pass(scene, &eye, &pixels, &mut wholes, &photons);
        let watched = opts
            .watch
            .filter(|&(x, y)| x < w && y < h)
            .map(|(x, y)| (y * w + x) as usize);
        let r_before = watched.map(|k| pixels[k].r);
        update_pixels(&mut pixels, &eye, &gathers, alpha);
        run.times[2] += t.elapsed();
        if let Some(wr) = writer.as_mut() {
            if wr.iteration(&photons, cell).is_err() {
                writer = None;
            }
        }
        let k = i + 1;
        let frame = image(&pixels, k, w, h);
        if let (Some(j), Some(r)) = (watched, r_before) {
            run.history.push(PixelStep {
                iteration: k,
                visible: eye[j].1.is_some(),
                r_gather: r,
                gathered: gathers[j],
                after: pixels[j],
                radiance: frame.pixels[j],
            });
        }
        let error = opts
            .reference
            .and_then(|r| masked_relative_rms(&frame, r, &mask));
        let seconds = t0.elapsed().as_secs_f64();
        let stats = iteration_stats(
            k, seconds, sp, &photons, &eye, &pixels, &prev, &frame, error,
        );
        run.stats.push(stats);
        let snap = opts
            .snapshot_every
            .is_some_and(|e| k % e.max(1) == 0 || k == sp.iterations);
        if snap {
            run.snapshots.push(snapshot(k, &pixels, &frame));
        }
        if let Some(f) = opts.on_iteration {
            f(k, &frame);
        }
        prev = frame;
        progress.advance(1);
    }
    progress.end();
    run.frame = prev;
    // A run stopped early is not every iteration: `finish` refuses it.
    if let Some(path) = writer.and_then(|wr| wr.finish().ok()) {
        if let Ok(file) = recorded::PassFile::open(&path) {
            recorded::registry::ready(scene, settings, file);
        }
    }
    Ok(run)
}

/// Checks that the pixels' state fits in the caller's memory budget; the budget and the
/// number of photons an iteration may store within it.
fn check_budget(
    settings: &Settings,
    opts: &SppmOptions,
) -> Result<Option<(crate::budget::Budget, u64)>> {
    let (w, h) = (settings.render.width, settings.render.height);
    let held = crate::render::sppm::memory::sppm_bytes(settings, opts.snapshot_every);
    if let Some(b) = opts.budget {
        b.check(
            &format!("sppm over {w}x{h} pixels"),
            held,
            "lower --width and --height",
        )?;
    }
    Ok(opts.budget.map(|b| (b, b.photon_limit_traced(held))))
}

/// The end of an iteration at every pixel: its direct light added, R, N and τ updated
/// from its gather (α the fraction of new photons kept).
fn update_pixels(
    pixels: &mut [SppmPixel],
    eye: &[(Rgb, Option<VisiblePoint>)],
    gathers: &[IterationGather],
    alpha: f64,
) {
    pixels
        .par_iter_mut()
        .zip(eye.par_iter().zip(gathers.par_iter()))
        .for_each(|(px, ((l, _), g))| {
            px.direct += l.as_dvec3();
            px.update(g, alpha);
        });
}

/// Step 1 of SPPM iteration `i`: every pixel's direct light and visible point.
fn eye_pass(
    scene: &Scene,
    settings: &Settings,
    i: u32,
    progress: &dyn Progress,
) -> Vec<(Rgb, Option<VisiblePoint>)> {
    let (w, h) = (settings.render.width, settings.render.height);
    (0..w * h)
        .into_par_iter()
        .with_min_len(64)
        .map(|p| {
            if progress.cancelled() {
                return (Rgb::ZERO, None);
            }
            trace_visible(scene, settings, p % w, p / w, i, &mut NoRecord)
        })
        .collect()
}

/// Step 3 of an iteration: each pixel with a visible point gathers this iteration's
/// `photons` within its own radius (through a grid of the photons); with the grid's
/// cell edge, which the recorded passes bucket by too.
fn gather_pass(
    scene: &Scene,
    eye: &[(Rgb, Option<VisiblePoint>)],
    pixels: &[SppmPixel],
    wholes: &mut [WholeDisc],
    photons: &[TracedPhoton],
) -> (Vec<IterationGather>, f32) {
    // Cells as large as the median radius: a typical search reads 3 × 3 × 3 cells,
    // a pixel with a larger radius more. (Cells as large as the largest radius,
    // which a few dark pixels keep near R0, made every search read a box of (3
    // R_max)³: measured at R0 = 40 on the Cornell box, the gathers took 60% of the
    // time.) The sums do not depend on the cells (emission order, see `gather`).
    let mut radii: Vec<f32> = pixels
        .iter()
        .zip(eye)
        .filter(|(_, e)| e.1.is_some())
        .map(|(p, _)| p.r)
        .collect();
    let cell = if radii.is_empty() {
        0.0
    } else {
        let mid = radii.len() / 2;
        *radii.select_nth_unstable_by(mid, f32::total_cmp).1
    };
    let cell = cell.max(f32::MIN_POSITIVE);
    let grid = PhotonGrid::build(photons, cell);
    let gathers = eye
        .par_iter()
        .zip(pixels.par_iter().zip(wholes.par_iter_mut()))
        .with_min_len(64)
        .map(|((_, vp), (px, whole))| match vp {
            Some(vp) => gather(scene, vp, px.r, Some(&grid), photons, whole),
            None => IterationGather::default(),
        })
        .collect();
    (gathers, cell)
}

/// The statistics of iteration `k` (1-based), `seconds` into the run, whose image
/// `frame` follows `prev`.
#[allow(clippy::too_many_arguments)]
fn iteration_stats(
    k: u32,
    seconds: f64,
    sp: &crate::settings::SppmSettings,
    photons: &[TracedPhoton],
    eye: &[(Rgb, Option<VisiblePoint>)],
    pixels: &[SppmPixel],
    prev: &Frame,
    frame: &Frame,
    error: Option<f64>,
) -> IterationStats {
    // The pixels that have gathered a photon, counted and summed without a list of them.
    let gathered = || pixels.iter().filter(|p| p.n > 0.0);
    IterationStats {
        iteration: k,
        seconds,
        emitted: k as u64 * sp.photons_per_iteration,
        photons: photons.len(),
        visible: eye.iter().filter(|e| e.1.is_some()).count(),
        mean_radius: gathered().map(|p| p.r as f64).sum::<f64>() / gathered().count().max(1) as f64,
        mean_n: pixels.iter().map(|p| p.n).sum::<f64>() / pixels.len().max(1) as f64,
        change: relative_rms(prev, frame),
        error,
    }
}

/// The snapshot of the pixels' state after iteration `k`.
fn snapshot(k: u32, pixels: &[SppmPixel], frame: &Frame) -> Snapshot {
    Snapshot {
        iteration: k,
        radius: pixels.iter().map(|p| p.r).collect(),
        n: pixels.iter().map(|p| p.n as f32).collect(),
        tau: pixels.iter().map(|p| p.tau.as_vec3()).collect(),
        frame: frame.clone(),
    }
}

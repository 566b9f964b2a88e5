//! What the debugger shows of progressive photon mapping: the radius, N and τ maps of
//! chosen iterations as heatmaps and JSON, the convergence plot, and one pixel's
//! statistics over the iterations (`explain --pixel`).
//!
//! Everything here reads an [`SppmRun`] or a list of [`PixelStep`]s; nothing
//! re-implements a step of the method.

pub mod convergence;
pub mod disc_figure;
pub mod heatmap;
pub mod model;

pub use convergence::convergence_plot;
pub use heatmap::{heatmap, map_values, shared_range, SnapshotMap};

use crate::figures::ManifestFile;
use crate::json::write_model;
use crate::text::sig;
use crate::values::{c3, d3, sum3, t3, Num, Num3};
use crate::OrInput;
use model::{SppmFile, SppmManifest, SppmSettings, SppmSnapshotFile};
use photonscope_core::error::{Error, Result};
use photonscope_core::render::sppm::{PixelStep, Snapshot, SppmRun};
use photonscope_core::render::Frame;
use photonscope_core::settings::Settings;
use photonscope_core::settings_table::SettingsEcho;
use std::path::Path;

/// Reads a reference image written by `photonscope render -o FILE.pfm` (linear float
/// RGB, bottom row first), checking its size against `w` × `h`.
///
/// Like every input it is read through [`photonscope_core::input::InputFile`]: only a regular file
/// (a FIFO, a device or a folder is refused before it is opened, so the read can neither
/// hang nor grow without bound), its header read first and the file's size checked
/// against it before the pixels are read: a file that is missing, unreadable, not a
/// regular file, of another size than its header says, or not a PFM of the render's size
/// is an input error (exit code 2) naming the file.
pub fn read_reference(path: &Path, w: u32, h: u32) -> Result<Frame> {
    use photonscope_core::input::pnm;
    let prefix = |e: Error| match e {
        Error::Input(m) => Error::input(format!("--reference {m}")),
        other => other,
    };
    let file = photonscope_core::input::InputFile::open(path, "reference image").map_err(prefix)?;
    let hint = " (write one with `photonscope render -o FILE.pfm`)";
    let shown = photonscope_core::input::shown_path(path);
    let image = pnm::read(file, 4, "reference image", hint, |f| {
        let (bytes, what) = pnm::pfm_bytes(f, u32::MAX)?;
        let (fw, fh) = pnm::side(f, u32::MAX)?;
        if (fw, fh) != (w, h) {
            return Err(format!(
                "the reference is {fw}x{fh} pixels but the render is {w}x{h}"
            ));
        }
        Ok((bytes, what))
    })
    .map_err(prefix)?;
    let mut f = Frame::new(w, h);
    let mut finite = true;
    pnm::pfm_pixels(&image, |i, c| {
        finite &= c.iter().all(|v| v.is_finite());
        f.pixels[i] = glam::Vec3::from_array(c);
    });
    if !finite {
        return Err(Error::input(format!(
            "--reference {shown}: not a reference image: it holds a NaN or infinite value{hint}"
        )));
    }
    Ok(f)
}

/// sppm.json: the settings and every iteration's figures (the convergence plot's data).
pub fn run_json(run: &SppmRun, settings: &Settings, reference: Option<&Path>) -> String {
    model_text(&SppmFile::of(run, settings, reference))
}

/// sppm-iter-K.json: the radius, N and τ of every pixel after iteration K.
pub fn snapshot_json(s: &Snapshot, width: u32, height: u32) -> String {
    model_text(&SppmSnapshotFile::of(s, width, height))
}

/// A model in the dumps' layout.
fn model_text<T: serde::Serialize>(m: &T) -> String {
    let mut out = Vec::new();
    // Writing into memory cannot fail; a model always serialises.
    let _ = write_model(&mut out, m);
    String::from_utf8(out).unwrap_or_default()
}

/// One iteration of one SPPM pixel: what it gathered and its statistics after the
/// update (Hachisuka and Jensen 2009).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SppmIterationView {
    /// Iterations done (1-based).
    pub iteration: u32,
    /// Whether this iteration's eye path left a visible point.
    pub visible: bool,
    /// The radius R_i this iteration gathered within.
    pub r_gather: Num,
    /// Photons gathered, M_i.
    pub m: u32,
    /// Their flux Φ_i.
    pub phi: Num3,
    /// N_{i+1}.
    pub n: Num,
    /// R_{i+1}.
    pub r: Num,
    /// τ_{i+1}.
    pub tau: Num3,
    /// The pixel's radiance after the update.
    pub radiance: Num3,
}

/// One SPPM pixel over its iterations (explain under `--method sppm`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SppmPixelView {
    /// The update rules, in one line.
    pub formula: String,
    /// Every iteration.
    pub iterations: Vec<SppmIterationView>,
}

impl SppmPixelView {
    /// The view of a pixel's steps.
    pub fn of(steps: &[PixelStep]) -> Self {
        SppmPixelView {
            formula: "N_{i+1} = N_i + α M_i,  R_{i+1} = R_i √((N_i + α M_i)/(N_i + M_i)),  τ_{i+1} = (τ_i + Φ_i) R_{i+1}²/R_i²,  L = direct/i + τ/(π R² i)".to_string(),
            iterations: steps
                .iter()
                .map(|s| SppmIterationView {
                    iteration: s.iteration,
                    visible: s.visible,
                    r_gather: Num::new(s.r_gather),
                    m: s.gathered.m,
                    phi: d3(s.gathered.phi),
                    n: Num::new(s.after.n),
                    r: Num::new(s.after.r),
                    tau: d3(s.after.tau),
                    radiance: c3(s.radiance),
                })
                .collect(),
        }
    }

    /// explain's table of the pixel over the iterations. At most about `rows` rows:
    /// beyond that every k-th iteration is shown, and always the last.
    pub fn table(&self, rows: usize) -> String {
        let mut out = String::new();
        out.push_str("sppm: this pixel over the iterations (Hachisuka and Jensen 2009):\n");
        out.push_str(&format!("  {}\n", self.formula));
        out.push_str("  iter  visible  R_i (gathered within)    M_i  Φ_i (mean of RGB)      N_{i+1}    R_{i+1}   τ_{i+1} (mean)  L (RGB)\n");
        let steps = &self.iterations;
        let k = steps.len().div_ceil(rows.max(1)).max(1);
        for (j, s) in steps.iter().enumerate() {
            if j % k != 0 && j + 1 != steps.len() {
                continue;
            }
            out.push_str(&format!(
                "  {:>4}  {:<7}  {:>21}  {:>5}  {:>17}  {:>11}  {:>9}  {:>14}  {}\n",
                s.iteration,
                if s.visible { "yes" } else { "no" },
                s.r_gather.to_string(),
                s.m,
                sig(sum3(&s.phi) / 3.0),
                s.n.to_string(),
                s.r.to_string(),
                sig(sum3(&s.tau) / 3.0),
                t3(&s.radiance)
            ));
        }
        out
    }
}

/// Every file of an sppm dump, in manifest order: sppm.json and convergence.png, then
/// for each kept iteration K (every `every`-th and the last) sppm-iter-K.json with
/// radius-K.png, n-K.png, tau-K.png and render-K.png, then render.png and
/// manifest.json.
pub fn dump_files(
    scene: &photonscope_core::scene::Scene,
    settings: &Settings,
    every: u32,
    reference: Option<(&Path, &Frame)>,
    budget: photonscope_core::budget::Budget,
    progress: &dyn photonscope_core::progress::Progress,
) -> Result<Vec<(String, Vec<u8>)>> {
    use photonscope_core::render::sppm::{render_sppm, SppmOptions};
    let opts = SppmOptions {
        snapshot_every: Some(every.max(1)),
        watch: None,
        reference: reference.map(|r| r.1),
        budget: Some(budget),
        on_iteration: None,
        stop_early: None,
    };
    let run = render_sppm(scene, settings, &opts, progress)?;
    let name = scene
        .path
        .file_name()
        .map_or("scene".to_string(), |n| n.to_string_lossy().to_string());
    let (w, h) = (settings.render.width, settings.render.height);
    let exposure = settings.render.exposure;
    let png = |f: &Frame| {
        photonscope_core::output::encode_png_rgb8(&f.to_srgb8(exposure), f.width, f.height)
    };
    let mut files = vec![(
        "sppm.json".to_string(),
        run_json(&run, settings, reference.map(|r| r.0)).into_bytes(),
    )];
    let mut figures = vec![convergence_plot(&run, settings, &name)?];
    let maps = [SnapshotMap::Radius, SnapshotMap::Count, SnapshotMap::Flux];
    let ranges = maps.map(|m| shared_range(&run.snapshots, m));
    for s in &run.snapshots {
        let k = format!("{:04}", s.iteration);
        files.push((
            format!("sppm-iter-{k}.json"),
            snapshot_json(s, w, h).into_bytes(),
        ));
        for (m, range) in maps.iter().zip(ranges) {
            figures.push(heatmap(
                s,
                (w, h),
                *m,
                range,
                &name,
                (settings, run.initial_radius),
            )?);
        }
        files.push((format!("render-{k}.png"), png(&s.frame)?));
    }
    files.push(("render.png".to_string(), png(&run.frame)?));
    let mut list: Vec<ManifestFile> = files
        .iter()
        .map(|(n, b)| ManifestFile::new(n, b.len(), None))
        .collect();
    for f in &figures {
        let png = f.png().or_input()?;
        list.push(ManifestFile::new(f.file(), png.len(), Some(f.described())));
        files.push((f.file().to_string(), png));
    }
    let manifest = SppmManifest {
        schema_version: crate::SCHEMA_VERSION,
        scene: scene.path.display().to_string(),
        settings: SettingsEcho::of(settings),
        sppm: SppmSettings::of(settings, run.initial_radius),
        dump_every: every.max(1),
        files: list,
    };
    files.push((
        "manifest.json".to_string(),
        crate::values::to_text(&manifest).into_bytes(),
    ));
    Ok(files)
}

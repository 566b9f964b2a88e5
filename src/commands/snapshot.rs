//! `photonscope snapshot`: records a scene's stages into a folder, or with `--check`
//! runs again and compares (src/snapshot/).

use super::Bars;
use crate::cli::{SceneArgs, SnapshotArgs};
use crate::snapshot::manifest::SnapshotManifest;
use crate::snapshot::{self, NamedFile, NewRun, RunFacts};
use photonscope_core::error::{Error, Result};
use photonscope_core::input::{shown_path, InputFile};
use photonscope_core::output::{check_folder_target, OutputDir};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_core::settings_table::SettingsEcho;
use photonscope_inspect::dump::{dump_files, DumpOptions};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Runs `photonscope snapshot`.
pub fn snapshot(a: &SnapshotArgs) -> Result<()> {
    if a.check {
        check(a)
    } else {
        record(a)
    }
}

/// Largest scene file hashed, in bytes (the loader has read it already).
const SCENE_LIMIT: u64 = 1 << 30;

/// The facts of a run of `args`'s scene.
fn facts<'a>(args: &SceneArgs, settings: &Settings, bytes: &'a [u8]) -> RunFacts<'a> {
    RunFacts {
        scene_file: args
            .scene
            .file_name()
            .map_or_else(|| "scene".to_string(), |n| n.to_string_lossy().into_owned()),
        scene_bytes: bytes,
        flags: args
            .overrides
            .iter()
            .map(|(spec, v)| (spec.flag.to_string(), v.to_string()))
            .collect::<BTreeMap<_, _>>(),
        settings: SettingsEcho::of(settings).0,
    }
}

/// Every file of a dump of the scene at the dump's defaults, in memory, as a snapshot
/// keeps them; the run is made as `photonscope dump` makes it.
fn run_files(
    args: &SceneArgs,
    store: Option<&crate::run_cache::Store>,
    scene: &Scene,
    settings: &Settings,
) -> Result<Vec<NamedFile>> {
    let budget = args.budget();
    let bars = Bars::new(args.quiet);
    let files = args.with_threads(|| -> Result<Vec<NamedFile>> {
        if photonscope_core::method::get(settings.render.method).renders_whole_frames() {
            budget.check_run(scene, settings, photonscope_core::estimate::Holds::Dump)?;
            let every = (settings.sppm.iterations / 4).max(1);
            return photonscope_inspect::sppm::dump_files(
                scene, settings, every, None, budget, &bars,
            );
        }
        let frame_bytes = photonscope_core::estimate::dump_bytes(settings);
        budget.check(
            &format!(
                "a snapshot of {}x{} pixels",
                settings.render.width, settings.render.height
            ),
            frame_bytes,
            "lower --width and --height",
        )?;
        budget.check_run(scene, settings, photonscope_core::estimate::Holds::Dump)?;
        let run = crate::run_cache::dump_run(
            store,
            scene,
            settings,
            budget.photon_limit_kept(frame_bytes),
            &bars,
        );
        photonscope_core::interrupt::check()?;
        budget.check_maps(&run.maps)?;
        dump_files(&run, &DumpOptions::default())
    })??;
    photonscope_core::interrupt::check()?;
    Ok(snapshot::snapshot_files(files))
}

fn scene_bytes(args: &SceneArgs) -> Result<Vec<u8>> {
    InputFile::open(&args.scene, "scene file")?.read_all(SCENE_LIMIT, "")
}

fn record(a: &SnapshotArgs) -> Result<()> {
    let (scene, settings) = a.scene.load()?;
    let bytes = scene_bytes(&a.scene)?;
    check_folder_target(&a.dir)?;
    let store = crate::run_cache::open(&a.run_cache.to_where(), a.scene.quiet)?;
    let files = run_files(&a.scene, store.as_ref(), &scene, &settings)?;
    let manifest = snapshot::manifest_of(&facts(&a.scene, &settings, &bytes), &files);
    let text = manifest.text();
    // The folder appears complete or not at all; the manifest, which makes it a
    // snapshot, is its last file.
    let mut out = OutputDir::create(&a.dir)?;
    for (name, b) in &files {
        out.write(name, b)?;
    }
    out.write("manifest.json", text.as_bytes())?;
    out.commit()?;
    if !a.scene.quiet {
        for (name, b) in &files {
            println!("{:>12} bytes  {}", b.len(), a.dir.join(name).display());
        }
        println!(
            "{:>12} bytes  {}",
            text.len(),
            a.dir.join("manifest.json").display()
        );
    }
    Ok(())
}

fn check(a: &SnapshotArgs) -> Result<()> {
    let m = SnapshotManifest::read(&a.dir)?;
    // The recorded flags again, the command line's over them.
    let mut recorded = crate::cli::Overrides::default();
    for (flag, text) in &m.flags {
        recorded = recorded.with_text(flag, text).map_err(|e| {
            Error::input(format!(
                "{}: flags.{flag}: {e} (record the snapshot again)",
                shown_path(&a.dir.join("manifest.json"))
            ))
        })?;
    }
    let mut args = a.scene.clone();
    args.overrides = recorded.merged(&a.scene.overrides);
    let (scene, settings) = args.load()?;
    let bytes = scene_bytes(&args)?;
    let out: PathBuf = a.out.clone().unwrap_or_else(|| a.dir.join("diff"));
    // The report's folder replaces what is at its name: never the snapshot itself.
    let within = |inner: &std::path::Path, outer: &std::path::Path| match (
        inner.canonicalize(),
        outer.canonicalize(),
    ) {
        (Ok(i), Ok(o)) => i.starts_with(o),
        _ => false,
    };
    if within(&a.dir, &out) {
        return Err(Error::input(format!(
            "--out {}: the report's folder would replace the snapshot {} it reports on; choose another folder",
            shown_path(&out),
            shown_path(&a.dir)
        )));
    }
    check_folder_target(&out)?;
    let store = crate::run_cache::open(&a.run_cache.to_where(), a.scene.quiet)?;
    let files = run_files(&args, store.as_ref(), &scene, &settings)?;
    let run = NewRun {
        facts: facts(&args, &settings, &bytes),
        files: &files,
        out_shown: shown_path(&out),
    };
    let (report, diffs) = args.with_threads(|| snapshot::check(&a.dir, &m, &run))??;
    let text = report.text();
    let mut dir = OutputDir::create(&out)?;
    dir.write("report.txt", text.as_bytes())?;
    for (name, png) in &diffs {
        dir.write(name, png)?;
    }
    dir.commit()?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).unwrap_or_default()
        );
    } else {
        print!("{text}");
    }
    match report.verdict {
        snapshot::report::Outcome::Pass => Ok(()),
        snapshot::report::Outcome::Fail => Err(Error::CheckFailed(format!(
            "the new run differs from the snapshot {}: {} fields or pictures beyond their tolerance (report and diff pictures in {})",
            shown_path(&a.dir),
            report.failures(),
            shown_path(&out)
        ))),
    }
}

//! Helpers shared by the test modules.

use photonscope::{parse_scene, Scene, Settings};
use std::path::{Path, PathBuf};

/// Parses scene JSON text as if it were the file `name`.
pub fn scene_from(name: &str, json: &str) -> (Scene, Settings) {
    parse_scene(Path::new(name), json).unwrap_or_else(|e| panic!("{e}"))
}

/// Loads a shipped scene.
pub fn shipped(name: &str) -> (Scene, Settings) {
    photonscope::load_scene(&repo().join("scenes").join(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// The snapshots of seed.json show the seed's own method, as `--method seed` selects it
/// (the scene file defaults to jensen with final gathering, the clean picture).
pub fn seed_method(scene: &str, settings: &mut Settings) {
    if scene == "seed" {
        settings.render.method = photonscope::method_name("seed");
    }
}

/// The photonscope binary, ready for its arguments.
pub fn cli() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_photonscope"))
}

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh empty folder under the system's temporary folder.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("photonscope-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `f` on a pool of `threads` workers.
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The run cache of every photonscope the tests start, and of the commands they run in
/// this process: a folder of this test run's own under the target folder, emptied as
/// the test binary starts, so that no test reads or writes the user's cache (tests that
/// mean to use a cache give `--cache DIR`). Set before `main`, while the process has one
/// thread, from the ELF constructors (`.init_array`), since the harness has no hook
/// that runs before the tests' threads; children inherit it.
#[used]
#[link_section = ".init_array"]
static HERMETIC_RUN_CACHE: extern "C" fn() = hermetic_run_cache;

extern "C" fn hermetic_run_cache() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("run-cache");
    let _ = std::fs::remove_dir_all(&dir);
    std::env::set_var("PHOTONSCOPE_CACHE", &dir);
    std::env::set_var("PHOTONSCOPE_CACHE_LIMIT", "1G");
}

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

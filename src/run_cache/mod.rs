//! The run cache: a run (the photon maps, the irradiance cache's records, render's
//! frame) computed once and kept on disk, keyed by the scene's content, every setting
//! and photonscope's version and pipeline source, so that a second `render`, `dump`,
//! `explain`, `query`, `trace` or `serve` of the same settings reads it instead of
//! tracing, balancing and placing again. `check` keeps its reference frames in the
//! same store.
//!
//! What is read from the cache is, bit for bit, what a fresh run computes: the
//! outputs are the same bytes with and without it (tests/run_cache.rs). Only times
//! differ, and a run read from the cache says so rather than claiming fresh times.
//! See docs/performance.md ("The run cache") for the key, the folder and the limit.

pub mod hash;
mod runs;
pub mod store;

pub use runs::{dump_run, runs, Cached, Placed, RenderedFrame, Runs};
pub use store::{Lookup, Store, DEFAULT_LIMIT};

use photonscope_core::error::Result;
use std::path::{Path, PathBuf};

/// The environment variable that names the cache folder.
pub const DIR_VAR: &str = "PHOTONSCOPE_CACHE";

/// The environment variable that sets the size limit (bytes, or with K, M, G).
pub const LIMIT_VAR: &str = "PHOTONSCOPE_CACHE_LIMIT";

/// Where a command keeps its runs, from its flags.
#[derive(Clone, Debug, Default)]
pub struct Where {
    /// `--cache DIR`.
    pub dir: Option<PathBuf>,
    /// `--no-cache`.
    pub off: bool,
    /// `--cache-limit SIZE`.
    pub limit: Option<u64>,
}

/// The default folder: `$PHOTONSCOPE_CACHE`, else `$XDG_CACHE_HOME/photonscope`, else
/// `~/.cache/photonscope`; `None` when none of them is set.
pub fn default_dir() -> Option<PathBuf> {
    let var = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var(DIR_VAR)
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("photonscope")))
        .or_else(|| var("HOME").map(|d| d.join(".cache").join("photonscope")))
}

/// The size limit: `--cache-limit`, else `$PHOTONSCOPE_CACHE_LIMIT`, else 2 GiB.
pub fn limit(given: Option<u64>) -> Result<u64> {
    if let Some(l) = given {
        return Ok(l);
    }
    match std::env::var(LIMIT_VAR) {
        Ok(v) if !v.trim().is_empty() => photonscope_core::budget::parse_size(&v)
            .map_err(|e| photonscope_core::Error::input(format!("{LIMIT_VAR}={v}: {e}"))),
        _ => Ok(DEFAULT_LIMIT),
    }
}

/// The store a command uses: none with `--no-cache`; `--cache DIR` (an error when it
/// cannot be a folder); else the default folder, or none with a one-line note (unless
/// `quiet`) when there is no default or it cannot be created.
pub fn open(w: &Where, quiet: bool) -> Result<Option<Store>> {
    if w.off {
        return Ok(None);
    }
    let limit = limit(w.limit)?;
    if let Some(d) = &w.dir {
        return Store::open(d, limit).map(Some);
    }
    let note = |why: String| {
        if !quiet {
            eprintln!("photonscope: note: {why}; the run is computed afresh (give --cache DIR, or set {DIR_VAR})");
        }
        Ok(None)
    };
    match default_dir() {
        None => note(format!(
            "no run cache: none of {DIR_VAR}, XDG_CACHE_HOME and HOME is set"
        )),
        Some(d) => match Store::open(&d, limit) {
            Ok(s) => Ok(Some(s)),
            Err(_) => note(format!(
                "no run cache: cannot create the folder {}",
                display(&d)
            )),
        },
    }
}

fn display(p: &Path) -> String {
    photonscope_core::input::shown_path(p).to_string()
}

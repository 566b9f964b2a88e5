//! The run cache's flags, shared by every command that builds a run.

use clap::Args;
use std::path::PathBuf;

/// Where the run (photon maps, irradiance cache, frame) is kept and read from.
#[derive(Debug, Args, Clone, Default)]
pub struct CacheArgs {
    /// Keep the run (photon maps, irradiance cache, frame) in this folder and read it
    /// from there when the same scene, settings and photonscope come again [default:
    /// $PHOTONSCOPE_CACHE, else $XDG_CACHE_HOME/photonscope, else ~/.cache/photonscope].
    #[arg(long, value_name = "DIR", conflicts_with = "no_cache")]
    pub cache: Option<PathBuf>,
    /// Compute the run afresh and keep nothing.
    #[arg(long)]
    pub no_cache: bool,
    /// Most bytes the cache folder may hold (e.g. 500M, 2G); the least recently used
    /// entries are removed beyond it [default: $PHOTONSCOPE_CACHE_LIMIT, else 2G].
    #[arg(long, value_name = "SIZE", value_parser = photonscope_core::budget::parse_size)]
    pub cache_limit: Option<u64>,
}

impl CacheArgs {
    /// The flags as the run cache takes them.
    pub fn to_where(&self) -> crate::run_cache::Where {
        crate::run_cache::Where {
            dir: self.cache.clone(),
            off: self.no_cache,
            limit: self.cache_limit,
        }
    }
}

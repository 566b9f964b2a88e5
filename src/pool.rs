//! The one way photonscope makes its thread pool: `--threads` workers, or one per core.

use crate::error::{Error, Result};

/// A pool of `threads` workers (one per core when `None`).
pub fn pool(threads: Option<u32>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        b = b.num_threads(t as usize);
    }
    b.build().map_err(|e| {
        Error::input(format!(
            "cannot start {} threads: {e}",
            threads.unwrap_or(0)
        ))
    })
}

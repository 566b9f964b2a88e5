//! Ctrl-C and SIGTERM: a flag that the pipeline reads at its progress points.
//!
//! A signal never kills a run in the middle of a write. The handler only sets a flag;
//! photon tracing, the eye pass and every output writer check it between chunks of
//! work and stop with [`Error::Interrupted`], whose unwinding through ordinary `Drop`
//! removes the temporary files and folders (see [`crate::output`]). The output name
//! and its folder are then exactly as they were before the run.

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler for SIGINT, SIGTERM and SIGHUP (once per process; later calls do
/// nothing). The command-line tool calls it first thing; a library user who wants its
/// own handling can call [`request`] from theirs instead.
pub fn install() {
    // An error means a handler is already installed (a second call): nothing to do.
    let _ = ctrlc::set_handler(request);
}

/// Asks the running pipeline to stop at its next check.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether a stop was asked for.
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// `Err(Error::Interrupted)` once a stop was asked for.
#[inline]
pub fn check() -> Result<()> {
    if requested() {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}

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

/// The test suite's pause (`PHOTONSCOPE_FAULT=pause=PHASE`, docs/reliability.md): the
/// first time the run reaches the phase the variable names, prints `photonscope: paused
/// at PHASE` to stderr and waits until a signal arrives or 20 s pass, so that a test
/// can send its signal in that phase. Phases: `read:WHAT` (an input file being read,
/// src/input/: after its first chunk, or its 1024th line; WHAT is `scene file`, `OBJ
/// file`, `image`, `reference image` or `photon map`), `balance` (before a photon
/// file's kd-trees are built), and
/// the writers' `write`, `rename`, `commit` and `swap` (src/output.rs). Unset, each call
/// after the first is one load.
pub fn pause_at(phase: &str) {
    use std::sync::OnceLock;
    static PAUSE: OnceLock<Option<String>> = OnceLock::new();
    static DONE: AtomicBool = AtomicBool::new(false);
    let wanted = PAUSE.get_or_init(|| {
        let spec = std::env::var("PHOTONSCOPE_FAULT").unwrap_or_default();
        spec.split(',')
            .find_map(|item| item.strip_prefix("pause="))
            .map(str::to_string)
    });
    if wanted.as_deref() != Some(phase) || DONE.swap(true, Ordering::SeqCst) {
        return;
    }
    eprintln!("photonscope: paused at {phase}");
    let t = std::time::Instant::now();
    while !requested() && t.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

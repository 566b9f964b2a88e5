//! Progress reporting, as a trait so the library never prints: the command-line tool
//! plugs in progress bars, tests and library users plug in nothing.

/// Receives progress of the long stages (photon tracing, balancing, rendering).
pub trait Progress: Sync {
    /// A stage starts with `total` units of work.
    fn begin(&self, stage: &'static str, total: u64);
    /// `n` more units are done (called from any thread).
    fn advance(&self, n: u64);
    /// The stage is over.
    fn end(&self);
    /// Whether the caller no longer wants the result. The pipeline checks it between
    /// stages and between rows of the eye pass, and skips the rest of the work: what it
    /// returns then is incomplete and must be thrown away (the browser debugger cancels
    /// a run this way when a new one is asked for). By default: whether Ctrl-C or
    /// SIGTERM asked the process to stop (`crate::interrupt::requested`), so that every
    /// stage that looks at its progress also stops at a signal.
    fn cancelled(&self) -> bool {
        crate::interrupt::requested()
    }
}

/// Reports nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn begin(&self, _stage: &'static str, _total: u64) {}
    fn advance(&self, _n: u64) {}
    fn end(&self) {}
}

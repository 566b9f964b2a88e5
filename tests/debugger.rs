//! The debugger commands' snapshots and checks (issue 4).

/// Snapshot names used by this module.
pub fn snapshot_names() -> Vec<String> {
    Vec::new()
}

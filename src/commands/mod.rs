//! The subcommands: each loads the scene, runs the library's pipeline, and reports.

mod bars;
mod check;
mod check_photons;
mod dump;
mod explain;
mod export;
mod render;
mod summary;

pub use bars::Bars;
pub use check::check;
pub use dump::dump;
pub use explain::{explain, query, trace};
pub use export::export;
pub use render::render;
pub use summary::{energy_report, maps_report, radius_warnings};

use crate::cli::{Cli, Command};
use crate::error::Result;

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(a) => render(&a),
        Command::Dump(a) => dump(&a),
        Command::Explain(a) => explain(&a),
        Command::Trace(a) => trace(&a),
        Command::Query(a) => query(&a),
        Command::Serve(a) => crate::serve::serve(&a),
        Command::Check(a) => check(&a),
        Command::Export(a) => export(&a),
    }
}

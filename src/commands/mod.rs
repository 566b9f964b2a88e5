//! The subcommands: each loads the scene, runs the library's pipeline, and reports.

mod bars;
mod check;
mod check_photons;
mod dump;
mod entry;
mod explain;
mod export;
mod render;
mod snapshot;
mod summary;

pub use bars::Bars;
pub use check::check;
pub use dump::dump;
pub use entry::{main, run_cli};
pub use explain::{explain, query, trace};
pub use export::export;
pub use render::render;
pub use snapshot::snapshot;
pub use summary::{energy_report, maps_report, radius_warnings};

use crate::cli::{Cli, Command};
use photonscope_core::error::Result;

/// Runs the parsed command line. A command that draws figures draws them in its
/// `--style` (the figure kit's ambient style, set for the whole command).
pub fn run(cli: Cli) -> Result<()> {
    use photonscope_figure::with_style;
    match cli.command {
        Command::Render(a) => render(&a),
        Command::Dump(a) => with_style(a.style, || dump(&a)),
        Command::Explain(a) => with_style(a.style, || explain(&a)),
        Command::Trace(a) => with_style(a.style, || trace(&a)),
        Command::Query(a) => with_style(a.style, || query(&a)),
        Command::Serve(a) => crate::serve::serve(&a),
        Command::Check(a) => with_style(a.style, || check(&a)),
        Command::Export(a) => export(&a),
        Command::Snapshot(a) => snapshot(&a),
    }
}

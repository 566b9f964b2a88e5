//! The command line: raw flags as clap parses them, and their conversion into
//! validated [`Settings`](photonscope_core::settings::Settings) on top of what the scene file says.
//! The settings' flags are made from the one table of settings
//! ([`photonscope_core::settings_table::SETTINGS`]).

mod args;
mod cache_args;
pub mod command_settings;
mod overrides;
mod scene_args;

pub use args::*;
pub use cache_args::CacheArgs;
pub use overrides::Overrides;
pub use scene_args::SceneArgs;

use clap::{Parser, Subcommand};

/// photonscope renders scenes with Jensen's photon mapping and shows how every pixel,
/// photon and kd-tree search was computed.
#[derive(Debug, Parser)]
#[command(name = "photonscope", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene to an image (.png, .ppm, .pfm or .exr).
    Render(RenderArgs),
    /// Run the pipeline once and write every stage (photons, kd-tree, gather) as JSON
    /// and pictures into a folder.
    Dump(DumpArgs),
    /// Explain how one pixel was computed: every hit, shadow ray and photon gather,
    /// with the real numbers.
    Explain(ExplainArgs),
    /// Follow one photon (or summarise a range) from its light to where it ends.
    Trace(TraceArgs),
    /// Show one kd-tree search step by step.
    Query(QueryArgs),
    /// Serve the debugger in a browser: click a pixel, step its search, follow a photon,
    /// change the settings and render again (docs/web.md).
    Serve(ServeArgs),
    /// Check another renderer's images or photon map of a scene against photonscope's
    /// same estimator at the same settings (docs/check.md); exit 0 pass, 3 fail, 2 bad input.
    Check(CheckArgs),
    /// Write the scene for another renderer: pbrt-v4 or Mitsuba 3 (docs/check.md).
    Export(ExportArgs),
    /// Record a scene's stages (JSON and pictures) into a folder, or with --check compare
    /// a new run with them field by field within the estimator's noise (docs/dumps.md);
    /// exit 0 within tolerance, 3 when something differs, 2 bad input.
    Snapshot(SnapshotArgs),
}

#[cfg(test)]
mod tests;

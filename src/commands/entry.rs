//! The one way into the command line from outside the library: the `photonscope`
//! binary's `main`, and [`run_cli`] for programs that run a command in-process (the
//! examples). The command plumbing (clap's types, the commands, the server's glue and
//! signal handling) is private to the crate.

use clap::Parser;
use photonscope_core::error::{Error, Result};
use std::ffi::OsString;
use std::process::ExitCode;

/// The `photonscope` command: parses the process's flags (printing help, the version or
/// a usage error as clap does), installs the Ctrl-C handler, runs the command and
/// reports an error once (exit code 2 for bad input, 3 for a failed check, 130 when
/// interrupted).
pub fn main() -> ExitCode {
    let cli = crate::cli::Cli::parse();
    photonscope_core::interrupt::install();
    match super::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("photonscope: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Runs the command line `args` (the program's name first) in this process, as the
/// binary would: a refused flag is an input error with clap's message.
pub fn run_cli<I, T>(args: I) -> Result<()>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = crate::cli::Cli::try_parse_from(args)
        .map_err(|e| Error::input(e.render().to_string().trim_end().to_string()))?;
    photonscope_core::interrupt::install();
    super::run(cli)
}

//! Errors, sorted by who has to act on them.
//!
//! Every failure photonscope reports is one of two kinds: the input is wrong (a scene
//! file, an OBJ file, a flag), which the user must fix and which exits with code 2, or
//! the machine refused a read or write, which exits with code 1. A run stopped by
//! Ctrl-C or SIGTERM exits with code 130 after removing its temporary files. The message is one
//! line that names the file, the place in it and the field.

use std::fmt;
use std::path::{Path, PathBuf};

/// A failure that ends a photonscope command.
#[derive(Debug)]
pub enum Error {
    /// The input is wrong: a scene file, an OBJ file or a command-line value (exit code 2).
    Input(String),
    /// A file could not be read or written (exit code 1).
    Io {
        /// The file that failed.
        path: PathBuf,
        /// What photonscope was doing with it ("read", "write", ...).
        action: &'static str,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// Ctrl-C or SIGTERM stopped the run; nothing was written (exit code 130).
    Interrupted,
    /// `photonscope check` ran and the images or photons failed it (exit code 3); the
    /// report was printed already.
    CheckFailed(String),
}

impl Error {
    /// An input error with the given message.
    pub fn input(message: impl Into<String>) -> Self {
        Error::Input(message.into())
    }

    /// An I/O error on `path` while doing `action`.
    pub fn io(path: &Path, action: &'static str, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            action,
            source,
        }
    }

    /// The process exit code for this error: 2 for bad input, 1 for I/O, 3 for a failed
    /// check, 130 for an interrupt.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_) => 2,
            Error::Io { .. } => 1,
            Error::Interrupted => 130,
            Error::CheckFailed(_) => 3,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Input(m) => f.write_str(m),
            Error::Io {
                path,
                action,
                source,
            } => write!(f, "cannot {action} {}: {source}", path.display()),
            Error::CheckFailed(m) => f.write_str(m),
            Error::Interrupted => f.write_str(
                "interrupted: stopped before finishing; no output was written or changed",
            ),
        }
    }
}

impl std::error::Error for Error {}

/// Shorthand for results whose error is [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

//! The figure kit's errors: a figure that cannot be made or encoded.

use std::fmt;

/// A figure that cannot be made or encoded; the message says which and why. The rest
/// of photonscope reports it as an input error.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureError(pub String);

impl fmt::Display for FigureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FigureError {}

/// The figure kit's result.
pub type Result<T> = std::result::Result<T, FigureError>;

//! The library's error type: every variant names the input that was wrong.

use std::path::PathBuf;

/// Errors of the contour-grouping core and its shells.
///
/// `anyhow` is used only at the binary's edge (`main`); everything below returns this.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration key is unknown, of the wrong type, or out of range.
    #[error("config key `{key}`: {reason}")]
    Param { key: String, reason: String },

    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// An image could not be decoded, or is unusable (empty, wrong size, ...).
    #[error("image {what}: {reason}")]
    Image { what: String, reason: String },

    /// A shape (binary mask or line drawing) cannot become a shape model.
    #[error("shape {what}: {reason}")]
    Shape { what: String, reason: String },

    /// A model file is malformed or of an unsupported format version.
    #[error("model {what}: {reason}")]
    Model { what: String, reason: String },

    /// Any other input that does not fit what the operation needs.
    #[error("{what}: {reason}")]
    Input { what: String, reason: String },
}

/// Result alias of the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Wraps an I/O error with the path it happened on.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// An out-of-range or otherwise invalid parameter.
    pub fn param(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Param {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// An unusable image.
    pub fn image(what: impl Into<String>, reason: impl std::fmt::Display) -> Self {
        Error::Image {
            what: what.into(),
            reason: reason.to_string(),
        }
    }

    /// Any other bad input.
    pub fn input(what: impl Into<String>, reason: impl std::fmt::Display) -> Self {
        Error::Input {
            what: what.into(),
            reason: reason.to_string(),
        }
    }
}

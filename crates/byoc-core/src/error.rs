//! One error type for the core. The C ABI maps each variant to a stable status code; the
//! command line wraps it with its own (external tools) and prints the message.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The caller passed something unusable (sizes, NaN, out-of-range values...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),

    /// An image could not be decoded or has unusable dimensions.
    #[error("image {path}: {message}")]
    Image { path: String, message: String },

    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// ONNX Runtime could not be found or loaded.
    #[error("ONNX Runtime: {0}")]
    Runtime(String),

    /// A model file is missing, unreadable or does not have the expected tensors.
    #[error("model {}: {message}", path.display())]
    Model { path: PathBuf, message: String },

    /// Inference itself failed.
    #[error("inference failed: {0}")]
    Inference(String),

    /// A data file (JSON, manifest, ...) is malformed or of another version.
    #[error("{what}: {message}")]
    Format { what: String, message: String },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub fn invalid(msg: impl Into<String>) -> Self {
        Error::InvalidArgument(msg.into())
    }
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
    pub fn format(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Format { what: what.into(), message: message.into() }
    }
}

impl From<ort::Error> for Error {
    fn from(e: ort::Error) -> Self {
        Error::Inference(e.to_string())
    }
}

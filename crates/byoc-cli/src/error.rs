//! The command line's errors: the core's, and the external tools it runs (ffmpeg for
//! videos, the provisioned Python for the MediaPipe references), which the core never
//! touches.

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Core(#[from] byoc_core::Error),

    /// An external tool (ffmpeg, python) is missing or failed.
    #[error("{tool}: {message}")]
    Tool { tool: String, message: String },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub fn invalid(msg: impl Into<String>) -> Self {
        byoc_core::Error::invalid(msg).into()
    }
    pub fn io(path: impl Into<std::path::PathBuf>, source: std::io::Error) -> Self {
        byoc_core::Error::io(path, source).into()
    }
    pub fn format(what: impl Into<String>, message: impl Into<String>) -> Self {
        byoc_core::Error::format(what, message).into()
    }
}

//! The crate's single error type: what went wrong and where (the field of an edit, the address
//! that could not be bound, the file that could not be read).

/// Result alias of `editor`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of the editing session and the server.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The scene, its preprocess or a solve failed (the source names the piece, keyframe or
    /// field).
    #[error(transparent)]
    Spacetime(#[from] spacetime::Error),
    /// An edit is invalid at a field (`keyframes[0].time`, `stiffness_scale`); the session is
    /// unchanged.
    #[error("{field}: {reason}")]
    Edit {
        /// The field of the edit.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The server could not listen at the address.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address asked for.
        addr: String,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// A serve option is invalid (`fps`, the host).
    #[error("{name}: {reason}")]
    Option {
        /// The option.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The server stopped with an error.
    #[error("server: {0}")]
    Server(std::io::Error),
}

/// An [`Error::Edit`].
pub(crate) fn edit_error(field: impl Into<String>, reason: impl Into<String>) -> Error {
    Error::Edit { field: field.into(), reason: reason.into() }
}

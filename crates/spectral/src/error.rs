//! The crate's single error type.

/// Result alias of `spectral`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of operator assembly, the signatures and the feature distance; the eigensolver's own
/// errors arrive as [`Error::Eigen`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error from mesh-core (invalid mesh, sparse assembly).
    #[error(transparent)]
    Mesh(#[from] mesh_core::Error),
    /// An error of the eigensolver (`eigen`: no convergence, singular mass, a missed pair, …).
    #[error(transparent)]
    Eigen(#[from] eigen::Error),
    /// Matrix shapes do not agree.
    #[error("{what}: expected {expected}, got {got}")]
    Shape {
        /// Which quantity.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        got: usize,
    },
    /// A Dirichlet problem with no free vertex.
    #[error("the Dirichlet problem has no interior vertex")]
    NoInteriorVertex,
    /// A parameter is out of range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Why.
        reason: String,
    },
}

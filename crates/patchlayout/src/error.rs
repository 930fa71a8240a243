//! The crate's single error type.

/// Result alias of `patchlayout`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of the curvature estimate, the feature graph and the patch layout.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error from mesh-core: an invalid mesh, or one the curvature of
    /// [`mesh_core::curvature`] is undefined on (a non-manifold edge, inconsistent orientation).
    #[error(transparent)]
    Mesh(#[from] mesh_core::Error),
    /// A parameter outside its range.
    #[error("{name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as spelled in the options struct.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// No triangle is flat at the given τ (Algorithm 3 needs at least one flat primitive).
    #[error(
        "no flat region at tau = {tau:e}: per-triangle |kmax| ranges over [{min:e}, {max:e}] (raise --tau)"
    )]
    NoFlatRegion {
        /// The flatness threshold.
        tau: f64,
        /// Smallest per-triangle |κmax|.
        min: f64,
        /// Largest per-triangle |κmax|.
        max: f64,
    },
    /// A connected component of the mesh holds no flat primitive, so region growing cannot
    /// reach it.
    #[error(
        "triangle {face} lies in a connected component with no flat region at tau = {tau:e} (raise --tau or split the mesh)"
    )]
    UnreachedComponent {
        /// A triangle of that component.
        face: usize,
        /// The flatness threshold.
        tau: f64,
    },
}

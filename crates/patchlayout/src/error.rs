//! The crate's single error type.

/// Result alias of `patchlayout`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of the feature graph, the feature-curve smoothing and the patch layout.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error from mesh-core: an invalid mesh, or one the curvature of
    /// [`mesh_core::curvature`] is undefined on (a non-manifold edge, inconsistent orientation).
    #[error(transparent)]
    Mesh(#[from] mesh_core::Error),
    /// Two inputs that must match in length do not (per-triangle curvatures of another mesh, a
    /// topology built from another mesh).
    #[error("{what}: expected {expected}, got {got}")]
    LengthMismatch {
        /// What was being checked.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A vertex index outside the mesh.
    #[error("{what}: vertex {vertex} is out of range (the mesh has {n_vertices} vertices)")]
    VertexOutOfRange {
        /// Where the index was given.
        what: &'static str,
        /// The offending index.
        vertex: usize,
        /// Number of vertices of the mesh.
        n_vertices: usize,
    },
    /// A curve passes through a vertex that belongs to no triangle, so it has no surface to lie
    /// on (an unreferenced vertex).
    #[error("{what}: vertex {vertex} belongs to no triangle")]
    IsolatedVertex {
        /// Where the vertex was given.
        what: &'static str,
        /// The vertex.
        vertex: usize,
    },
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

//! The crate's single error type.

/// Result alias of `cmc`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of the Jacobi operator, the index counts and the threshold search.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error from the spectral crate (operator assembly).
    #[error(transparent)]
    Spectral(#[from] spectral::Error),
    /// An error from the eigensolver or a factorisation (`eigen`).
    #[error(transparent)]
    Eigen(#[from] eigen::Error),
    /// An error from mesh-core (invalid mesh, sparse assembly).
    #[error(transparent)]
    Mesh(#[from] mesh_core::Error),
    /// The index is defined on manifold surfaces only.
    #[error(
        "the mesh is not a manifold surface: {edges} edge(s) with more than two triangles (first: vertices {first_edge:?}) and {vertices} non-manifold vertex(es) (first: {first_vertex:?})"
    )]
    NonManifold {
        /// Number of edges used by three or more triangles.
        edges: usize,
        /// Number of vertices whose triangles do not form one fan.
        vertices: usize,
        /// The end points of the first such edge.
        first_edge: Option<[usize; 2]>,
        /// The first such vertex.
        first_vertex: Option<usize>,
    },
    /// Supplied normals do not match the mesh.
    #[error("{got} normals were supplied for a mesh with {expected} vertices")]
    NormalCount {
        /// Vertices of the mesh.
        expected: usize,
        /// Normals supplied.
        got: usize,
    },
    /// A supplied normal is not a finite non-zero vector.
    #[error("the normal of vertex {vertex} is {reason}")]
    BadNormal {
        /// The vertex.
        vertex: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A parameter is out of range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// The dense method was asked for a problem too large for memory.
    #[error(
        "the dense method needs {n}² doubles for {n} interior vertices; it is limited to {limit} (use the inertia or eigen method)"
    )]
    TooLargeForDense {
        /// Unknowns.
        n: usize,
        /// The limit.
        limit: usize,
    },
    /// An LDLᵀ factor failed its accuracy check, so its inertia cannot be trusted.
    #[error(
        "the LDLᵀ factor of B − τM at τ = {tau:e} is inaccurate (relative residual {residual:e} after refinement): its pivot signs cannot be trusted"
    )]
    UnreliableFactor {
        /// The shift.
        tau: f64,
        /// The relative residual of a test solve.
        residual: f64,
    },
    /// Two counting methods gave different answers.
    #[error("the methods disagree: {}", describe(.counts))]
    Disagree {
        /// (method, index, nullity) for every method run.
        counts: Vec<(crate::Method, usize, usize)>,
    },
    /// The root search needs a sign change of λ₁ over its bracket.
    #[error(
        "λ₁ does not change sign over [{lo}, {hi}] (λ₁ = {f_lo:e} and {f_hi:e}): no threshold in the bracket"
    )]
    NoSignChange {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// λ₁ at `lo`.
        f_lo: f64,
        /// λ₁ at `hi`.
        f_hi: f64,
    },
    /// The root search did not reach its tolerance.
    #[error(
        "the threshold search did not converge in {iterations} steps (bracket width {width:e})"
    )]
    RootNotConverged {
        /// Steps taken.
        iterations: usize,
        /// Final bracket width.
        width: f64,
    },
}

fn describe(counts: &[(crate::Method, usize, usize)]) -> String {
    counts
        .iter()
        .map(|(m, i, n)| format!("{} gives index {i}, nullity {n}", m.name()))
        .collect::<Vec<_>>()
        .join("; ")
}

//! The crate's single error type.

/// Result alias of `eigen`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of the eigensolver, its factorisations and its sparse input.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Sparse assembly failed (an index outside the declared shape, or a non-finite entry).
    #[error("sparse assembly: {reason}")]
    Sparse {
        /// Why.
        reason: String,
    },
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
    /// More eigenpairs were requested than the problem can give.
    #[error(
        "asked for {k} eigenpairs of a problem of size {n}: k must be at most n (below n for the Lanczos method)"
    )]
    TooManyPairs {
        /// Requested count.
        k: usize,
        /// Problem size.
        n: usize,
    },
    /// The mass matrix is not positive definite.
    #[error("the mass matrix is singular or not positive definite (row {row}: {reason})")]
    SingularMass {
        /// First offending row.
        row: usize,
        /// What was found.
        reason: String,
    },
    /// A factorisation failed.
    #[error("factorisation of {what} failed: {reason}")]
    Factorization {
        /// Which matrix.
        what: String,
        /// faer's reason.
        reason: String,
    },
    /// An LDLᵀ factor whose pivots were to be counted failed its test solve
    /// ([`crate::FACTOR_CHECK`]): its inertia cannot be trusted.
    #[error(
        "the LDLᵀ factor for an inertia count is unreliable (test-solve residual {residual:e})"
    )]
    UnreliableFactor {
        /// The relative residual of the test solve.
        residual: f64,
    },
    /// No shift below the spectrum was found.
    #[error("could not find a shift below the spectrum (last tried σ = {sigma:e})")]
    NoShift {
        /// The last shift tried.
        sigma: f64,
    },
    /// The iteration did not converge.
    #[error(
        "eigensolver did not converge: {converged} of {wanted} pairs after {iterations} restarts (worst residual {worst_residual:e})"
    )]
    NotConverged {
        /// Pairs converged.
        converged: usize,
        /// Pairs wanted.
        wanted: usize,
        /// Restarts performed.
        iterations: usize,
        /// Largest residual among the wanted pairs.
        worst_residual: f64,
    },
    /// The inertia count disagrees with the computed pairs: a pair was missed.
    #[error(
        "completeness check failed: LDLᵀ inertia counts {inertia} eigenvalues below {tau:e}, the solver found {found}"
    )]
    Incomplete {
        /// The probe point.
        tau: f64,
        /// Count from Sylvester's law of inertia.
        inertia: usize,
        /// Count found by the iteration.
        found: usize,
    },
    /// A parameter is out of range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Why.
        reason: String,
    },
}

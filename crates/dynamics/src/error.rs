//! The crate's single error type.

/// Result alias of `dynamics`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of energy assembly, constraints, linearisation and reduction.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error from mesh-core (invalid mesh, sparse assembly, I/O).
    #[error(transparent)]
    Mesh(#[from] mesh_core::Error),
    /// An error from the eigensolver (includes non-convergence, which is never ignored).
    #[error(transparent)]
    Eigen(#[from] eigen::Error),
    /// An error from the spectral crate (operator assembly).
    #[error(transparent)]
    Spectral(#[from] spectral::Error),
    /// An element is degenerate at the rest state (or, for a keyframe pose, inverted against
    /// the rest mesh).
    #[error("{kind} {element} is {reason} at the rest state")]
    DegenerateElement {
        /// Element kind ("tetrahedron", "triangle", "edge", "hinge", "link").
        kind: &'static str,
        /// Element index.
        element: usize,
        /// What is wrong (with the offending value).
        reason: String,
    },
    /// A material or model parameter is invalid.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// A state vector or pose has the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    Shape {
        /// Which quantity (e.g. "pose 3").
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A constraint names a vertex or coordinate that does not exist.
    #[error("constraint {what} index {index} is out of range (there are {count})")]
    IndexOutOfRange {
        /// "vertex" or "coordinate".
        what: &'static str,
        /// The offending index.
        index: usize,
        /// The number of vertices or coordinates.
        count: usize,
    },
    /// The constraints leave no (or too few) degrees of freedom.
    #[error("over-constrained: {reason}")]
    OverConstrained {
        /// What happened.
        reason: String,
    },
    /// A plane given as text does not read as `AXIS=VALUE` (see `constraints::Plane`).
    #[error("plane `{text}`: {reason}")]
    PlaneSyntax {
        /// The text as given.
        text: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A value that must be finite is not.
    #[error("non-finite value in {what} at index {index}")]
    NonFinite {
        /// Which quantity.
        what: String,
        /// First offending index.
        index: usize,
    },
}

/// Reject a parameter that is not finite and ≥ 0 (bending weights, gravity).
pub(crate) fn check_non_negative(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name, reason: format!("must be ≥ 0, got {v}") })
    }
}

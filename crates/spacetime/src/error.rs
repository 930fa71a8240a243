//! The crate's single error type. Every variant says where the problem is (which piece, which
//! keyframe, which vertex, which field), so a caller can point the user at it. Nothing in this
//! crate panics on user data.

/// Result alias of `spacetime`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of model validation, preprocessing, the interaction solve and evaluation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scene file (or a file it names) is invalid at a field or line.
    #[error("{}: {field}: {reason}", file.display())]
    Scene {
        /// The file.
        file: std::path::PathBuf,
        /// The field (`keyframes[2].pose`) or the line (`line 4`).
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// The preview picture could not be drawn (crate `render`).
    #[error("preview: {0}")]
    Preview(String),
    /// An error from `mesh-core` (reading a mesh, writing a frame); it names the file.
    #[error(transparent)]
    Mesh(#[from] mesh_core::Error),
    /// An error from `dynamics` (assembly, constraints, Algorithm 2, dense modes).
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
    /// An error from the eigensolver.
    #[error(transparent)]
    Eigen(#[from] eigen::Error),
    /// A wiggly-spline solve failed for a piece (the source names the spline = mode).
    #[error("piece {piece}: {source}")]
    Spline {
        /// Index of the piece.
        piece: usize,
        /// What the spline solver reported.
        #[source]
        source: wiggly::Error,
    },
    /// A vector or matrix has the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    Shape {
        /// Which quantity, with its context (e.g. "piece 0 keyframe 2 pose").
        what: String,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A value that must be finite is not.
    #[error("{what}: value at index {index} is not finite")]
    NonFinite {
        /// Which quantity, with its context.
        what: String,
        /// First offending index.
        index: usize,
    },
    /// A parameter is outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter ("alpha", "stiffness scale", "piece 1 keyframe 0 weight", …).
        name: String,
        /// Its value.
        value: f64,
        /// The valid range.
        reason: &'static str,
    },
    /// A vertex (point) index is out of range.
    #[error("{what}: vertex {vertex} is out of range (the model has {count})")]
    VertexOutOfRange {
        /// Which field, with its context.
        what: String,
        /// The offending index.
        vertex: usize,
        /// Number of points of the model.
        count: usize,
    },
    /// Two keyframes of a piece share a time.
    #[error("piece {piece}: keyframes {first} and {second} have the same time {time}")]
    DuplicateTime {
        /// Piece index.
        piece: usize,
        /// Index of the first keyframe (in the piece's list).
        first: usize,
        /// Index of the second keyframe.
        second: usize,
        /// The shared time.
        time: f64,
    },
    /// A piece needs more keyframes.
    #[error("piece {piece} has {got} keyframes; it needs at least {needed}")]
    TooFewKeyframes {
        /// Piece index.
        piece: usize,
        /// Keyframes given.
        got: usize,
        /// Keyframes needed (2 for the first piece, 1 after a joint).
        needed: usize,
    },
    /// A later piece has a keyframe at or before the joint it starts from.
    #[error("piece {piece} keyframe {keyframe}: time {time} is not after the joint at {joint}")]
    PieceOrder {
        /// Piece index.
        piece: usize,
        /// Keyframe index in the piece.
        keyframe: usize,
        /// Its time.
        time: f64,
        /// Time of the joint (the previous piece's last keyframe).
        joint: f64,
    },
    /// A joint keyframe (the last keyframe of a piece followed by another) must be a hard,
    /// full pose: both pieces interpolate it.
    #[error("piece {piece} keyframe {keyframe}: a joint keyframe must be a hard full pose")]
    SoftJoint {
        /// Piece index.
        piece: usize,
        /// Keyframe index in the piece.
        keyframe: usize,
    },
    /// A multi-point piece (§2.8) cannot be solved as given: models and knots do not match, a
    /// keyframe coupling cannot take (soft or partial), or the coupled system failed.
    #[error("piece {piece}: multi-point dynamics: {reason}")]
    MultiPoint {
        /// Piece index.
        piece: usize,
        /// What is wrong.
        reason: String,
    },
    /// An end condition is misplaced: an acceleration on a keyframe that is not an end of its
    /// piece (the first keyframe of the first piece or the last keyframe of a piece), or an end
    /// with both a velocity and an acceleration.
    #[error("piece {piece} keyframe {keyframe}: {reason}")]
    EndCondition {
        /// Piece index.
        piece: usize,
        /// Keyframe index in the piece.
        keyframe: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A piece names a model that does not exist.
    #[error("piece {piece}: model {model} does not exist (there are {count})")]
    ModelIndex {
        /// Piece index.
        piece: usize,
        /// Model index given.
        model: usize,
        /// Number of models.
        count: usize,
    },
    /// Models of one animation must share the coordinate layout.
    #[error("model {model}: {what} is {got}, model 0 has {expected}")]
    ModelMismatch {
        /// Model index.
        model: usize,
        /// What differs ("coordinates", "coordinates per point").
        what: &'static str,
        /// Model 0's value.
        expected: usize,
        /// This model's value.
        got: usize,
    },
    /// A partial keyframe needs a weight (it is a least-squares term) and a lumped mass.
    #[error("piece {piece} keyframe {keyframe}: {reason}")]
    PartialKeyframe {
        /// Piece index.
        piece: usize,
        /// Keyframe index.
        keyframe: usize,
        /// What is missing.
        reason: &'static str,
    },
    /// A pose used to build the reduced space moves a constrained (fixed or sliding) vertex,
    /// so the space would leave the constraint subspace.
    #[error("pose {pose}: vertex {vertex} leaves its constraint by {distance:e}")]
    PoseOffConstraints {
        /// Pose index (the base point is reported as `usize::MAX`).
        pose: usize,
        /// The vertex (point).
        vertex: usize,
        /// Distance from the constraint set.
        distance: f64,
    },
    /// The full space is dense: too many free coordinates.
    #[error("full space of dimension {dim} exceeds the dense limit {limit}; use a reduced space")]
    FullSpaceTooLarge {
        /// Free coordinates.
        dim: usize,
        /// The limit ([`crate::FULL_MAX_DIM`] unless changed in the options).
        limit: usize,
    },
    /// The reduced space needs the per-pose modes (a `PoseModes` implementation).
    #[error("reduced space: {reason}")]
    ReducedSpace {
        /// What is missing.
        reason: &'static str,
    },
    /// The coupled soft/partial system of a piece is singular (e.g. weights 0 on a free knot
    /// at a resonance).
    #[error("piece {piece}: the soft-keyframe system is singular")]
    Singular {
        /// Piece index.
        piece: usize,
    },
    /// An evaluation time is outside the motion.
    #[error("time {time} is outside the motion's range [{start}, {end}]")]
    TimeOutOfRange {
        /// Requested time.
        time: f64,
        /// First keyframe time.
        start: f64,
        /// Last keyframe time.
        end: f64,
    },
    /// Saving or loading a preprocess failed (JSON syntax, an unknown format version, or a
    /// loaded value that fails validation).
    #[error("preprocess file: {reason}")]
    Format {
        /// What is wrong.
        reason: String,
    },
}

pub(crate) fn check_finite(what: impl FnOnce() -> String, xs: &[f64]) -> Result<()> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite { what: what(), index }),
        None => Ok(()),
    }
}

pub(crate) fn check_len(what: impl FnOnce() -> String, expected: usize, got: usize) -> Result<()> {
    if expected == got { Ok(()) } else { Err(Error::Shape { what: what(), expected, got }) }
}

/// A finite, non-negative parameter.
pub(crate) fn check_non_negative(name: impl FnOnce() -> String, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name(), value, reason: "must be finite and >= 0" })
    }
}

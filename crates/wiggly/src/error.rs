//! The crate's single error type.
//!
//! Every variant says what was wrong and where (knot index, constraint index, spline index in a
//! batch), so that the caller can fix the input. Library code never panics on user data and never
//! prints.

/// Result alias used throughout `wiggly`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of input validation and of the linear solves.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Fewer than two knots: a spline needs at least one segment `[t1, t2]`.
    #[error("need at least 2 knots, got {got}")]
    TooFewKnots {
        /// Number of knots given.
        got: usize,
    },
    /// Knots must be strictly increasing: `t[index] <= t[index - 1]` (a duplicate or a reversal).
    #[error("knots must be strictly increasing: t[{index}] = {value} <= t[{prev_index}] = {prev}", prev_index = .index - 1)]
    KnotsNotIncreasing {
        /// Index of the offending knot (always ≥ 1).
        index: usize,
        /// Its value.
        value: f64,
        /// The value of the knot before it.
        prev: f64,
    },
    /// Two inputs that must have related lengths do not.
    #[error("length mismatch for {what}: expected {expected}, got {got}")]
    LengthMismatch {
        /// Which input (for example `"values"`).
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A NaN or infinite number in the input.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which input (for example `"knots"`, `"values"`, `"lambda"`).
        what: &'static str,
        /// Index in that input (0 for scalars).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A parameter is outside the range this crate supports, e.g. a negative damping coefficient
    /// or regularisation weight, or a magnitude so large that `λ²` would overflow.
    #[error("{what} = {value} is out of range: {reason}")]
    OutOfRange {
        /// Which parameter (for example `"alpha"`, `"soft weight"`).
        what: &'static str,
        /// The offending value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// A soft constraint's time lies outside `[t1, tm]`.
    #[error("soft constraint {index}: time {time} is outside [{start}, {end}]")]
    SoftConstraintOutOfRange {
        /// Index of the constraint in the list given.
        index: usize,
        /// Its time.
        time: f64,
        /// First knot.
        start: f64,
        /// Last knot.
        end: f64,
    },
    /// An evaluation time lies outside `[t1, tm]` (or is NaN).
    #[error("time {time} is outside the spline's range [{start}, {end}]")]
    TimeOutOfRange {
        /// The requested time.
        time: f64,
        /// First knot.
        start: f64,
        /// Last knot.
        end: f64,
    },
    /// A periodic spline needs equal first and last keyframe values (`values[0] == values[m-1]`).
    #[error("periodic spline: first value {first} and last value {last} differ")]
    PeriodicMismatch {
        /// `values[0]`.
        first: f64,
        /// `values[m-1]`.
        last: f64,
    },
    /// The linear system has no unique solution. This is a property of the problem, not a
    /// rounding accident: e.g. an undamped mode with acceleration end conditions at a resonance
    /// (`λ = (π/h)²`), a periodic spline whose loop length is a multiple of the period, or the
    /// unregularised energy form when a free vibration vanishes at every knot. Add damping,
    /// regularisation (`l2 > 0`) or other end conditions.
    #[error("singular system ({context}): pivot {pivot:e} at row {row}")]
    Singular {
        /// Which system (`"boundary conditions"`, `"energy"`, `"periodic"`).
        context: &'static str,
        /// Row of the vanishing pivot.
        row: usize,
        /// The pivot after row equilibration (relative to 1).
        pivot: f64,
    },
    /// A computed coefficient is NaN or infinite (the input is so extreme that an intermediate
    /// overflowed).
    #[error("non-finite result in segment {segment}")]
    NonFiniteResult {
        /// Index of the segment `[t_k, t_{k+1}]`.
        segment: usize,
    },
    /// An [`crate::EvalPlan`] was built for other knots than the batch it is used with.
    #[error("evaluation plan was built for different knots than the batch")]
    PlanMismatch,
    /// An error in one spline of a batch.
    #[error("spline {spline}: {source}")]
    Batch {
        /// Index of the spline in the batch.
        spline: usize,
        /// What went wrong with it.
        #[source]
        source: Box<Error>,
    },
    /// An error in the data of one linear model of a coupled problem (its parameters, keyframe
    /// values, end conditions or prescribed velocities; thesis §2.8.2).
    #[error("model {model}: {source}")]
    InModel {
        /// Index `j` of the model (= of its keyframe `t_j`, 0-based).
        model: usize,
        /// What went wrong with it.
        #[source]
        source: Box<Error>,
    },
    /// An error in the change of basis `ω_{j+1} = T_j ω_j + b_j` at switch `j` of a coupled
    /// problem (its shape or a non-finite entry; thesis §2.8.2).
    #[error("transition {switch}: {source}")]
    InTransition {
        /// Index `j` of the switch between keyframes `j` and `j + 1` (0-based).
        switch: usize,
        /// What went wrong with it.
        #[source]
        source: Box<Error>,
    },
    /// A switch time of a coupled problem does not lie strictly between its two keyframes.
    #[error("switch {index}: time {time} is not strictly inside ({start}, {end})")]
    SwitchOutOfRange {
        /// Index `j` of the switch (between keyframes `j` and `j + 1`, 0-based).
        index: usize,
        /// The switch time given (or the midpoint, when it rounds onto a keyframe).
        time: f64,
        /// Keyframe `t_j`.
        start: f64,
        /// Keyframe `t_{j+1}`.
        end: f64,
    },
    /// A linear solve finished, but its relative residual (componentwise backward error) is
    /// above the tolerance: the system is numerically singular or too ill-conditioned for the
    /// result to be trusted.
    #[error("{context}: relative residual {residual:e} exceeds {tolerance:e}")]
    ResidualTooLarge {
        /// Which system (for example `"coupled KKT"`).
        context: &'static str,
        /// The residual reached.
        residual: f64,
        /// The tolerance.
        tolerance: f64,
    },
}

impl Error {
    /// Wraps an error with the index of the spline it belongs to.
    pub(crate) fn in_spline(self, spline: usize) -> Error {
        Error::Batch { spline, source: Box::new(self) }
    }

    /// Wraps an error with the index of the coupled problem's model it belongs to.
    pub(crate) fn in_model(self, model: usize) -> Error {
        Error::InModel { model, source: Box::new(self) }
    }

    /// Wraps an error with the index of the coupled problem's transition it belongs to.
    pub(crate) fn in_transition(self, switch: usize) -> Error {
        Error::InTransition { switch, source: Box::new(self) }
    }
}

/// Checks that every entry of `xs` is finite.
pub(crate) fn check_finite(what: &'static str, xs: &[f64]) -> Result<()> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite { what, index, value: xs[index] }),
        None => Ok(()),
    }
}

/// Checks a list of knots: at least two, finite, strictly increasing.
pub(crate) fn check_knots(knots: &[f64]) -> Result<()> {
    if knots.len() < 2 {
        return Err(Error::TooFewKnots { got: knots.len() });
    }
    check_finite("knots", knots)?;
    for i in 1..knots.len() {
        if knots[i] <= knots[i - 1] {
            return Err(Error::KnotsNotIncreasing {
                index: i,
                value: knots[i],
                prev: knots[i - 1],
            });
        }
    }
    Ok(())
}

/// Checks that a slice has the expected length.
pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got { Ok(()) } else { Err(Error::LengthMismatch { what, expected, got }) }
}

/// Checks that a weight is finite and non-negative.
pub(crate) fn check_weight(what: &'static str, w: f64) -> Result<()> {
    if !w.is_finite() {
        return Err(Error::NonFinite { what, index: 0, value: w });
    }
    if w < 0.0 {
        return Err(Error::OutOfRange { what, value: w, reason: "must be >= 0" });
    }
    Ok(())
}

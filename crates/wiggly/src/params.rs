//! Mode parameters `(λ, δ, g)` and the thesis' classification into cases (§2.5.1).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Largest supported `|λ|` and `|g|` (so that `λ²`, `λ g` and the energy stay finite).
pub const MAX_LAMBDA: f64 = 1e100;
/// Largest supported `|δ|` (so that `δ⁴` stays finite).
pub const MAX_DELTA: f64 = 1e50;

/// The parameters of one decoupled mode: `ω̈ + 2δ ω̇ + λ ω + g = f` (thesis eq. 2.20–2.22).
///
/// * `lambda` — the eigenvalue `λ_i` of the linearised stiffness (`K φ = λ M φ`); negative when
///   the model is linearised at a point that is not a minimum of the potential.
/// * `delta` — the damping `δ_i = ½(α + β λ_i)` of Rayleigh damping `αM + βK`
///   (see [`ModeParams::from_rayleigh`]); `δ < 0` is allowed (it can only come from `λ < 0`).
/// * `g` — the modal component of the constant force `G` (the gradient of the potential at the
///   linearisation point); the rest position of the mode is `−g/λ` (docs/errata.md §4:
///   `c = g/λ`, not `g/|λ|`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModeParams {
    /// Stiffness eigenvalue `λ`.
    pub lambda: f64,
    /// Damping `δ = ½(α + βλ)`.
    pub delta: f64,
    /// Constant force component `g`.
    pub g: f64,
}

impl ModeParams {
    /// Parameters from `λ`, `δ` and `g` directly. Errors on NaN/inf and on magnitudes above
    /// [`MAX_LAMBDA`] (`λ`, `g`) or [`MAX_DELTA`] (`δ`).
    pub fn new(lambda: f64, delta: f64, g: f64) -> Result<Self> {
        let p = ModeParams { lambda, delta, g };
        p.validate()?;
        Ok(p)
    }

    /// Parameters from Rayleigh damping coefficients: `δ = ½(α + βλ)` (thesis eq. 2.22).
    /// `α` and `β` must be finite and non-negative.
    pub fn from_rayleigh(lambda: f64, alpha: f64, beta: f64, g: f64) -> Result<Self> {
        crate::error::check_weight("alpha", alpha)?;
        crate::error::check_weight("beta", beta)?;
        if !lambda.is_finite() {
            return Err(Error::NonFinite { what: "lambda", index: 0, value: lambda });
        }
        Self::new(lambda, 0.5 * (alpha + beta * lambda), g)
    }

    /// The stiffness-scaled parameters `(s λ, δ, s g)` of the scaled potential `s·V` (thesis
    /// §2.6, "stiffness control"). The rest position `−g/λ` is unchanged. With Rayleigh damping
    /// the damping changes too; use [`ModeParams::from_rayleigh`] with `s λ` in that case.
    ///
    /// Exact time-scaling law (tested): the spline for `(σ²λ, σδ, σ²g)` on knots `t_k/σ` with
    /// end velocities `σ v` is `t ↦ ω(σ t)`. So scaling the stiffness by `s` *and* the damping by
    /// `√s` plays the same motion `√s` times faster.
    pub fn scaled(self, s: f64) -> Result<Self> {
        Self::new(s * self.lambda, self.delta, s * self.g)
    }

    /// Checks finiteness and magnitude limits.
    pub fn validate(&self) -> Result<()> {
        for (what, v, max) in [
            ("lambda", self.lambda, MAX_LAMBDA),
            ("delta", self.delta, MAX_DELTA),
            ("g", self.g, MAX_LAMBDA),
        ] {
            if !v.is_finite() {
                return Err(Error::NonFinite { what, index: 0, value: v });
            }
            if v.abs() > max {
                return Err(Error::OutOfRange {
                    what,
                    value: v,
                    reason: "magnitude too large (|lambda|, |g| <= 1e100, |delta| <= 1e50)",
                });
            }
        }
        Ok(())
    }

    /// The rest position `−c = −g/λ` of the free vibration (0 when `λ = 0`, where no
    /// equilibrium exists unless `g = 0`).
    pub fn rest_position(&self) -> f64 {
        if self.lambda == 0.0 { 0.0 } else { -self.g / self.lambda }
    }

    /// The thesis case of these parameters (exact comparisons; for reporting only — the
    /// numerics never branch on it).
    pub fn case(&self) -> Case {
        Case::classify(self.lambda, self.delta)
    }
}

/// The six cases of the thesis' §2.5.1 (two main cases, four special cases; the special case 2
/// is split into its two sub-cases), decided by exact comparisons of `λ` and `δ`.
///
/// The computation does **not** switch on these cases: it uses entire (power-series-continued)
/// bases that are valid on both sides of each boundary, so the spline depends continuously on
/// `(λ, δ, g)`. The case is reported to say which closed form the spline is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Case {
    /// I. `δ² < λ`, `δ ≠ 0`: `e^{∓δt} cos ηt`, `e^{∓δt} sin ηt`, `η = √(λ − δ²)`.
    Oscillating,
    /// II. `δ² > λ`, `δ ≠ 0`, `λ ≠ 0`: `e^{(±δ±η)t}`, `η = √(δ² − λ)`.
    Exponential,
    /// 1. `δ = 0`, `λ > 0`: `cos ηt`, `sin ηt`, `t cos ηt`, `t sin ηt`.
    Undamped,
    /// 2b. `δ² = λ > 0` (`η = 0`): `e^{±δt}`, `t e^{±δt}`.
    CriticallyDamped,
    /// 2a. `δ = 0`, `λ < 0`: `e^{±√|λ| t}`, `t e^{±√|λ| t}`.
    UndampedUnstable,
    /// 3. `λ = 0`, `δ ≠ 0`: `1`, `t`, `e^{±2δt}`.
    ZeroStiffness,
    /// 4. `λ = δ = 0`: the cubic spline `1, t, t², t³`.
    Cubic,
}

impl Case {
    /// Classifies `(λ, δ)` by exact comparisons.
    pub fn classify(lambda: f64, delta: f64) -> Case {
        if lambda == 0.0 && delta == 0.0 {
            Case::Cubic
        } else if lambda == 0.0 {
            Case::ZeroStiffness
        } else if delta == 0.0 {
            if lambda > 0.0 { Case::Undamped } else { Case::UndampedUnstable }
        } else {
            let mu = delta * delta - lambda;
            if mu == 0.0 {
                Case::CriticallyDamped
            } else if mu < 0.0 {
                Case::Oscillating
            } else {
                Case::Exponential
            }
        }
    }

    /// The kebab-case name (`"oscillating"`, `"critically-damped"`, …), as in serde.
    pub fn name(self) -> &'static str {
        match self {
            Case::Oscillating => "oscillating",
            Case::Exponential => "exponential",
            Case::Undamped => "undamped",
            Case::CriticallyDamped => "critically-damped",
            Case::UndampedUnstable => "undamped-unstable",
            Case::ZeroStiffness => "zero-stiffness",
            Case::Cubic => "cubic",
        }
    }
}

impl std::fmt::Display for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classification() {
        assert_eq!(Case::classify(0.0, 0.0), Case::Cubic);
        assert_eq!(Case::classify(0.0, 1.0), Case::ZeroStiffness);
        assert_eq!(Case::classify(4.0, 0.0), Case::Undamped);
        assert_eq!(Case::classify(-4.0, 0.0), Case::UndampedUnstable);
        assert_eq!(Case::classify(4.0, 2.0), Case::CriticallyDamped);
        assert_eq!(Case::classify(4.0, -2.0), Case::CriticallyDamped);
        assert_eq!(Case::classify(5.0, 2.0), Case::Oscillating);
        assert_eq!(Case::classify(3.0, 2.0), Case::Exponential);
        assert_eq!(Case::classify(-3.0, 2.0), Case::Exponential);
        assert_eq!(Case::Cubic.to_string(), "cubic");
    }

    #[test]
    fn rayleigh() {
        let p = ModeParams::from_rayleigh(4.0, 0.2, 0.1, 1.0).unwrap();
        assert!((p.delta - 0.3).abs() < 1e-15);
        assert!(matches!(
            ModeParams::from_rayleigh(4.0, -0.1, 0.1, 1.0),
            Err(Error::OutOfRange { what: "alpha", .. })
        ));
        assert!(matches!(
            ModeParams::from_rayleigh(4.0, 0.1, -0.1, 1.0),
            Err(Error::OutOfRange { what: "beta", .. })
        ));
        assert!(ModeParams::new(f64::NAN, 0.0, 0.0).is_err());
        assert!(ModeParams::new(1e200, 0.0, 0.0).is_err());
    }
}

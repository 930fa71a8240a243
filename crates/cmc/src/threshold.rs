//! Where a family of surfaces becomes unstable: the zero crossing of the lowest Jacobi eigenvalue
//! λ₁ over a generator parameter (the catenoid's a* = t₀, Enneper's r* = 1, …).
//!
//! λ₁(p) of a mesh family at fixed resolution is a smooth function of the parameter p, so the
//! crossing is found by Brent's method (inverse quadratic interpolation safeguarded by
//! bisection; Brent 1973, ch. 4), which converges superlinearly and never leaves its bracket.

use crate::error::{Error, Result};
use crate::jacobi::JacobiOperator;
use eigen::{EigenOptions, Mass, lowest_eigenpairs};

/// The lowest eigenvalue λ₁ of `B φ = λ M φ`.
pub fn lowest_eigenvalue(op: &JacobiOperator, opts: &EigenOptions) -> Result<f64> {
    let info = lowest_eigenpairs(&op.b, Mass::Diagonal(&op.mass), 1, opts)?;
    Ok(info.values[0])
}

/// A located zero crossing.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// The parameter value.
    pub x: f64,
    /// The function value there.
    pub value: f64,
    /// Final bracket `[lo, hi]` (contains the crossing).
    pub bracket: (f64, f64),
    /// Function evaluations (parameter, value), in order.
    pub evaluations: Vec<(f64, f64)>,
}

/// A zero of `f` in `[lo, hi]` (where `f` changes sign) to within `xtol`, by Brent's method, in at
/// most `max_evals` evaluations.
pub fn zero_crossing<F>(mut f: F, lo: f64, hi: f64, xtol: f64, max_evals: usize) -> Result<Crossing>
where
    F: FnMut(f64) -> Result<f64>,
{
    if !(lo.is_finite() && hi.is_finite() && lo < hi && xtol > 0.0) {
        return Err(Error::InvalidParameter {
            name: "bracket",
            reason: format!("[{lo}, {hi}] with tolerance {xtol} is not a valid bracket"),
        });
    }
    let mut evals = Vec::new();
    let mut eval = |x: f64, evals: &mut Vec<(f64, f64)>| -> Result<f64> {
        let v = f(x)?;
        evals.push((x, v));
        Ok(v)
    };
    let (mut a, mut b) = (lo, hi);
    let (mut fa, mut fb) = (eval(a, &mut evals)?, eval(b, &mut evals)?);
    if fa == 0.0 || fb == 0.0 {
        let (x, v) = if fa == 0.0 { (a, fa) } else { (b, fb) };
        return Ok(Crossing { x, value: v, bracket: (x, x), evaluations: evals });
    }
    if fa.signum() == fb.signum() {
        return Err(Error::NoSignChange { lo, hi, f_lo: fa, f_hi: fb });
    }
    // Brent: b is the best estimate, a the previous one, c the contrapoint (f(b)f(c) < 0).
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    while evals.len() < max_evals {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, b, c) = (b, c, b);
            (fa, fb, fc) = (fb, fc, fb);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            let br = if b < c { (b, c) } else { (c, b) };
            return Ok(Crossing { x: b, value: fb, bracket: br, evaluations: evals });
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // Interpolation: secant (a = c) or inverse quadratic.
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let q0 = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * m * q0 * (q0 - r) - (b - a) * (r - 1.0)),
                    (q0 - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = eval(b, &mut evals)?;
    }
    Err(Error::RootNotConverged { iterations: evals.len(), width: (c - b).abs() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_t_tanh_t_equals_one() {
        // t₀ tanh t₀ = 1 at t₀ = 1.1996786402577337 (docs/oracles.md §3).
        let c = zero_crossing(|t| Ok(t * t.tanh() - 1.0), 0.5, 2.0, 1e-13, 60).unwrap();
        assert!((c.x - 1.199_678_640_257_733_7).abs() < 1e-12, "{}", c.x);
        // Superlinear: far fewer evaluations than bisection's ~44.
        assert!(c.evaluations.len() < 15, "{} evaluations", c.evaluations.len());
        assert!(c.bracket.0 <= c.x && c.x <= c.bracket.1);
    }

    #[test]
    fn brent_reports_a_missing_sign_change_and_bad_brackets() {
        assert!(matches!(
            zero_crossing(|x| Ok(x * x + 1.0), -1.0, 1.0, 1e-9, 50),
            Err(Error::NoSignChange { .. })
        ));
        assert!(zero_crossing(Ok, 1.0, -1.0, 1e-9, 50).is_err());
        assert!(matches!(
            zero_crossing(|x| Ok(x.powi(3) - 0.3), 0.0, 1.0, 1e-15, 3),
            Err(Error::RootNotConverged { .. })
        ));
    }
}

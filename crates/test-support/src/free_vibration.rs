//! An exact damped free vibration of a linear model, the reference that the spacetime oracles
//! (docs/spacetime.md §6) reproduce from keyframes: with `M`-orthonormal modes `φ_j`,
//! `K φ_j = λ_j M φ_j`, and Rayleigh damping `C = αM + βK`,
//!
//! `u(t) = x̂ + Σ_j e^{−δ_j t} (a_j cos η_j t + b_j sin η_j t) φ_j`,
//! `δ_j = ½(α + β λ_j)`, `η_j = √(λ_j − δ_j²)`,
//!
//! solves `M ü + C u̇ + K (u − x̂) = 0` exactly (each term is one underdamped mode). The modes
//! are taken from `dynamics::linear::linearise`, a code path independent of the spacetime
//! preprocess.

use dynamics::Result;
use dynamics::constraints::Subspace;
use dynamics::linear::{LinearOptions, linearise};
use dynamics::model::MeshModel;

/// A sum of underdamped modal free vibrations about `base` (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct FreeVibration {
    /// The equilibrium `x̂` (full coordinates).
    pub base: Vec<f64>,
    /// The excited modes `φ_j` (full coordinates, `M`-orthonormal).
    pub modes: Vec<Vec<f64>>,
    /// Their eigenvalues `λ_j > δ_j²` (underdamped).
    pub lambda: Vec<f64>,
    /// Rayleigh mass coefficient α.
    pub alpha: f64,
    /// Rayleigh stiffness coefficient β.
    pub beta: f64,
    /// `(a_j, b_j)`: the cosine and sine amplitudes of each mode.
    pub coef: Vec<(f64, f64)>,
}

impl FreeVibration {
    /// The vibration of `model` (no gravity: its rest state is the equilibrium) in the modes
    /// `pick` of its `k` lowest modes in `subspace` (`dynamics::linear::linearise` at the rest
    /// state), with amplitudes `coef[j]` for mode `pick[j]`.
    ///
    /// # Panics
    ///
    /// When `pick` names a mode beyond the ones computed or `coef` has another length.
    pub fn of_modes(
        model: &MeshModel,
        subspace: &Subspace,
        k: usize,
        pick: &[usize],
        coef: Vec<(f64, f64)>,
        alpha: f64,
        beta: f64,
    ) -> Result<FreeVibration> {
        assert_eq!(pick.len(), coef.len(), "one (a, b) pair per picked mode");
        let lin =
            linearise(model, &model.rest, subspace, &LinearOptions { k, ..Default::default() })?;
        Ok(FreeVibration {
            base: model.rest.clone(),
            modes: pick.iter().map(|&j| lin.modes[j].clone()).collect(),
            lambda: pick.iter().map(|&j| lin.eigenvalues[j]).collect(),
            alpha,
            beta,
            coef,
        })
    }

    /// Mode coordinate `ω_j(t)` and its velocity `ω_j'(t)`.
    pub fn omega(&self, j: usize, t: f64) -> (f64, f64) {
        let l = self.lambda[j];
        let d = 0.5 * (self.alpha + self.beta * l);
        let eta = (l - d * d).sqrt();
        let (a, b) = self.coef[j];
        let (s, c) = (eta * t).sin_cos();
        let e = (-d * t).exp();
        let w = e * (a * c + b * s);
        let wd = e * ((-d * a + eta * b) * c + (-d * b - eta * a) * s);
        (w, wd)
    }

    /// `ω_j(t)`, `ω̇_j(t)`, `ω̈_j(t)`: each derivative of `e^{−δt}(A cos ηt + B sin ηt)` maps
    /// `(A, B) → (−δA + ηB, −δB − ηA)`.
    pub fn omega_derivatives(&self, j: usize, t: f64) -> (f64, f64, f64) {
        let l = self.lambda[j];
        let d = 0.5 * (self.alpha + self.beta * l);
        let eta = (l - d * d).sqrt();
        let (a, b) = self.coef[j];
        let (s, c) = (eta * t).sin_cos();
        let e = (-d * t).exp();
        let (a1, b1) = (-d * a + eta * b, -d * b - eta * a);
        let (a2, b2) = (-d * a1 + eta * b1, -d * b1 - eta * a1);
        (e * (a * c + b * s), e * (a1 * c + b1 * s), e * (a2 * c + b2 * s))
    }

    /// Position `u(t)`, velocity `u̇(t)` and acceleration `ü(t)` in full coordinates.
    pub fn motion(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut x = self.base.clone();
        let mut v = vec![0.0; x.len()];
        let mut a = vec![0.0; x.len()];
        for (j, mode) in self.modes.iter().enumerate() {
            let (w, wd, wdd) = self.omega_derivatives(j, t);
            for (i, p) in mode.iter().enumerate() {
                x[i] += w * p;
                v[i] += wd * p;
                a[i] += wdd * p;
            }
        }
        (x, v, a)
    }

    /// Position `u(t)` and velocity `u̇(t)` in full coordinates.
    pub fn state(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        let mut x = self.base.clone();
        let mut v = vec![0.0; x.len()];
        for (j, mode) in self.modes.iter().enumerate() {
            let (w, wd) = self.omega(j, t);
            for (i, p) in mode.iter().enumerate() {
                x[i] += w * p;
                v[i] += wd * p;
            }
        }
        (x, v)
    }

    /// The largest eigenvalue of the excited modes.
    pub fn lambda_max(&self) -> f64 {
        self.lambda.iter().fold(0.0f64, |a, l| a.max(*l))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modal_coordinate_solves_the_damped_oscillator() {
        // ω'' + 2δω' + λω = 0 by central differences of the closed form, h = 1e-4: the second
        // difference's truncation h²|ω''''|/12 ≈ 1e-8 · 625 · 0.7 / 12 ≈ 4e-7 plus rounding
        // 4ε|ω|/h² ≈ 6e-8, bound 1e-5; the first difference's h²|ω'''|/6 ≈ 1.5e-7, bound 1e-6.
        let fv = FreeVibration {
            base: vec![0.0],
            modes: vec![vec![1.0]],
            lambda: vec![25.0],
            alpha: 0.3,
            beta: 0.01,
            coef: vec![(0.7, -0.2)],
        };
        let d = 0.5 * (0.3 + 0.01 * 25.0);
        let h = 1e-4;
        for t in [0.0, 0.37, 1.2] {
            let (w, wd) = fv.omega(0, t);
            let (wp, wm) = (fv.omega(0, t + h).0, fv.omega(0, t - h).0);
            let wdd = (wp - 2.0 * w + wm) / (h * h);
            assert!((wdd + 2.0 * d * wd + 25.0 * w).abs() < 1e-5, "t = {t}");
            assert!((wd - (wp - wm) / (2.0 * h)).abs() < 1e-6);
            // The closed-form acceleration is the oscillator's: ω'' = −2δω' − λω (rounding).
            let (_, _, wdd_exact) = fv.omega_derivatives(0, t);
            assert!((wdd_exact + 2.0 * d * wd + 25.0 * w).abs() < 1e-12, "t = {t}");
        }
    }
}

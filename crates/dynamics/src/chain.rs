//! Planar n-chains (thesis §2.3.1, Appendix, docs/errata.md §9): the rod.
//!
//! Points `p₀ … p_n ∈ ℝ²` with point masses `m_i`, `p_i = p_{i−1} + l_i (cos θ_i, sin θ_i)`.
//! Generalized coordinates `x = (θ₁ … θ_n)` with the root `p₀` fixed at the origin, or
//! `x = (x₁, y₁, θ₁ … θ_n)` with a free root `p₀ = (x₁, y₁)`.
//!
//! - Metric: `M(x) = D(x)ᵀ N D(x)`, `D = ∂p/∂x` the Jacobian of the point positions
//!   (`∂p_i/∂θ_j = l_j (−sin θ_j, cos θ_j)` for `j ≤ i`, `∂p_i/∂(x₁, y₁) = I`), `N = diag(m_i I₂)`.
//! - Potential: bending as eq. (2.13), `½ ω Σ (f_i − f̄_i)²` with `f₁ = θ₁` (fixed root only: the
//!   clamp) and `f_i = θ_i − θ_{i−1}`, plus gravity `g Σ m_i y_i` (acceleration along −y).
//!
//! Derivatives of `V` come from num-dual with dynamic dual vectors (chains are small and dense).

use crate::error::{Error, Result, check_non_negative};
use nalgebra::{DMatrix, DVector};
use num_dual::{Dual2DVec64, DualDVec64, DualNum};

/// A planar rod.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Rod {
    /// Link lengths `l₁ … l_n`, positive.
    pub lengths: Vec<f64>,
    /// Point masses `m₀ … m_n` (`m₀` at the root), non-negative, `m_i > 0` for `i ≥ 1`.
    pub masses: Vec<f64>,
    /// Bending weight ω.
    pub bending: f64,
    /// Gravitational acceleration g (along −y).
    pub gravity: f64,
    /// Rest angles `θ̄₁ … θ̄_n` of the bending energy.
    pub rest_angles: Vec<f64>,
    /// Whether the root is free (coordinates `(x₁, y₁, θ…)`).
    pub free_root: bool,
}

impl Rod {
    /// `n` equal links of length `length / n`, unit point masses `mass` at `p₁ … p_n` (and at the
    /// root), straight rest shape hanging down (`θ̄ = −π/2`).
    pub fn uniform(
        n: usize,
        length: f64,
        mass: f64,
        bending: f64,
        gravity: f64,
        free_root: bool,
    ) -> Result<Self> {
        let rod = Rod {
            lengths: vec![length / n as f64; n],
            masses: vec![mass; n + 1],
            bending,
            gravity,
            rest_angles: vec![-std::f64::consts::FRAC_PI_2; n],
            free_root,
        };
        rod.validate()?;
        Ok(rod)
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<()> {
        let n = self.lengths.len();
        if n == 0 {
            return Err(Error::InvalidParameter {
                name: "links",
                reason: "need at least one link".into(),
            });
        }
        if self.masses.len() != n + 1 || self.rest_angles.len() != n {
            return Err(Error::Shape {
                what: "rod masses (n + 1)".into(),
                expected: n + 1,
                got: self.masses.len(),
            });
        }
        if let Some(i) = self.lengths.iter().position(|l| !(l.is_finite() && *l > 0.0)) {
            return Err(Error::DegenerateElement {
                kind: "link",
                element: i,
                reason: format!("of length {}", self.lengths[i]),
            });
        }
        if let Some(i) = self
            .masses
            .iter()
            .enumerate()
            .position(|(i, m)| !(m.is_finite() && (*m > 0.0 || (i == 0 && *m == 0.0))))
        {
            return Err(Error::InvalidParameter {
                name: "mass",
                reason: format!("point {i} has mass {}", self.masses[i]),
            });
        }
        check_non_negative("bending", self.bending)?;
        check_non_negative("gravity", self.gravity)
    }

    /// Number of generalized coordinates.
    pub fn dim(&self) -> usize {
        self.lengths.len() + if self.free_root { 2 } else { 0 }
    }

    fn offset(&self) -> usize {
        if self.free_root { 2 } else { 0 }
    }

    /// The rest state: root at the origin, rest angles.
    pub fn rest_state(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.offset()];
        x.extend(&self.rest_angles);
        x
    }

    /// Point positions `p₀ … p_n` (generic in the number type).
    pub fn points<D: DualNum<Primitive = f64>>(&self, x: &[D]) -> Vec<[D; 2]> {
        let o = self.offset();
        let mut p = if self.free_root {
            [x[0].clone(), x[1].clone()]
        } else {
            [D::from(0.0), D::from(0.0)]
        };
        let mut out = vec![p.clone()];
        for (j, &l) in self.lengths.iter().enumerate() {
            p = [p[0].clone() + x[o + j].cos() * l, p[1].clone() + x[o + j].sin() * l];
            out.push(p.clone());
        }
        out
    }

    /// `V(x)`: bending plus gravity.
    pub fn potential<D: DualNum<Primitive = f64>>(&self, x: &[D]) -> D {
        let o = self.offset();
        let mut v = D::from(0.0);
        for i in 0..self.lengths.len() {
            let (f, fbar) = if i == 0 {
                if self.free_root {
                    continue;
                }
                (x[o].clone(), self.rest_angles[0])
            } else {
                (
                    x[o + i].clone() - x[o + i - 1].clone(),
                    self.rest_angles[i] - self.rest_angles[i - 1],
                )
            };
            let d = f - fbar;
            v += d.clone() * d * (0.5 * self.bending);
        }
        for (p, &m) in self.points(x).iter().zip(&self.masses) {
            v += p[1].clone() * (m * self.gravity);
        }
        v
    }

    fn check(&self, x: &[f64]) -> Result<()> {
        if x.len() != self.dim() {
            return Err(Error::Shape {
                what: "rod state".into(),
                expected: self.dim(),
                got: x.len(),
            });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite { what: "rod state".into(), index: i });
        }
        Ok(())
    }

    /// `V(x)` as a number.
    pub fn value(&self, x: &[f64]) -> Result<f64> {
        self.check(x)?;
        Ok(self.potential(x))
    }

    /// `dV(x)` (num-dual, first order).
    pub fn gradient(&self, x: &[f64]) -> Result<Vec<f64>> {
        self.check(x)?;
        let (_, g) = num_dual::gradient(
            |v: DVector<DualDVec64>| self.potential(v.as_slice()),
            &DVector::from_column_slice(x),
        );
        Ok(g.iter().copied().collect())
    }

    /// `d²V(x)` (num-dual, second order), dense.
    pub fn hessian(&self, x: &[f64]) -> Result<DMatrix<f64>> {
        self.check(x)?;
        let (_, _, h) = num_dual::hessian(
            |v: DVector<Dual2DVec64>| self.potential(v.as_slice()),
            &DVector::from_column_slice(x),
        );
        Ok(h)
    }

    /// The Jacobian `D(x) = ∂p/∂x` (`2(n+1) × dim`, rows `(x₀, y₀, x₁, y₁, …)`), derived by hand.
    pub fn jacobian(&self, x: &[f64]) -> Result<DMatrix<f64>> {
        self.check(x)?;
        let n = self.lengths.len();
        let o = self.offset();
        let mut d = DMatrix::zeros(2 * (n + 1), self.dim());
        for i in 0..=n {
            if self.free_root {
                d[(2 * i, 0)] = 1.0;
                d[(2 * i + 1, 1)] = 1.0;
            }
            for j in 0..i {
                let (s, c) = x[o + j].sin_cos();
                d[(2 * i, o + j)] = -self.lengths[j] * s;
                d[(2 * i + 1, o + j)] = self.lengths[j] * c;
            }
        }
        Ok(d)
    }

    /// The metric `M(x) = D(x)ᵀ N D(x)`.
    pub fn mass_matrix(&self, x: &[f64]) -> Result<DMatrix<f64>> {
        let d = self.jacobian(x)?;
        let nd = DMatrix::from_fn(d.nrows(), d.ncols(), |r, c| self.masses[r / 2] * d[(r, c)]);
        Ok(d.transpose() * nd)
    }
}

//! The Luxo lamp (Witkin and Kass 1988; thesis §2.3.1 and Appendix 5.2): six planar rigid links
//! with linearly varying density.
//!
//! Coordinates `x = (x₁, y₁, θ₁, θ₂, θ₃, θ₄)`: links 1–4 form a chain from `p₁ = (x₁, y₁)`
//! (`p_{i+1} = p_i + l_i (cos θ_i, sin θ_i)`); links 5 and 6 (the foot) start at `p₁` with the
//! fixed angles `θ₁ + α₅`, `θ₁ + α₆`. A link from `a` of length `l` with density
//! `ρ(r) = ρ_a + (r/l)(ρ_b − ρ_a)` has `m = l(ρ_a + ρ_b)/2`, `I₁ = ∫rρ = l²(ρ_a/6 + ρ_b/3)`,
//! `I₂ = ∫r²ρ = l³(ρ_a/12 + ρ_b/4)`, and kinetic energy
//! `½ (m |Ṙ|² + 2 θ̇ Ṙ·(I₁ (−sin θ, cos θ)) + I₂ θ̇²)` with `R = a` (Appendix: the rigid-body terms),
//! so the metric is `M(x) = Σ_i J_iᵀ B_i(θ_i) J_i`, `J_i = ∂(R_i, θ_i)/∂x`,
//! `B = [[m, 0, −I₁ sin θ], [0, m, I₁ cos θ], [−I₁ sin θ, I₁ cos θ, I₂]]`.
//! Potential: bending `½ ω Σ_{i=2..4} ((θ_i − θ_{i−1}) − (θ̄_i − θ̄_{i−1}))²` and gravity
//! `g Σ_i (m_i R_{i,y} + I₁ sin θ_i)`. Rigid planar motions leave the bending invariant; gravity
//! removes the rotation, so the kernel of `d²V` is the two translations.

use crate::error::{Error, Result, check_non_negative};
use nalgebra::{DMatrix, Matrix3};
use num_dual::{Dual2DVec64, DualNum};

/// The lamp.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Luxo {
    /// Link lengths (links 1–4: the chain, 5–6: the foot).
    pub lengths: [f64; 6],
    /// Densities `(ρ_a, ρ_b)` at the start and end of every link, positive.
    pub densities: [(f64, f64); 6],
    /// Fixed angles of links 5 and 6 relative to link 1.
    pub foot_angles: [f64; 2],
    /// Bending weight ω.
    pub bending: f64,
    /// Gravitational acceleration (along −y).
    pub gravity: f64,
    /// Rest angles `θ̄₁ … θ̄₄`.
    pub rest_angles: [f64; 4],
}

impl Luxo {
    /// A lamp with unit links of equal, uniform density `rho` (thesis fig. 2.3), an arm zig-zag
    /// rest shape and a foot at ±150° from link 1.
    pub fn standard(rho: f64, bending: f64, gravity: f64) -> Result<Self> {
        let l = Luxo {
            lengths: [1.0, 1.0, 1.0, 0.6, 0.8, 0.8],
            densities: [(rho, rho); 6],
            foot_angles: [2.6, -2.6],
            bending,
            gravity,
            rest_angles: [1.2, 0.4, 1.5, -0.3],
        };
        l.validate()?;
        Ok(l)
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<()> {
        for (i, (&l, &(a, b))) in self.lengths.iter().zip(&self.densities).enumerate() {
            if !(l.is_finite() && l > 0.0) {
                return Err(Error::DegenerateElement {
                    kind: "link",
                    element: i,
                    reason: format!("of length {l}"),
                });
            }
            if !(a.is_finite() && b.is_finite() && a > 0.0 && b > 0.0) {
                return Err(Error::InvalidParameter {
                    name: "density",
                    reason: format!("link {i}: ({a}, {b}) must be positive"),
                });
            }
        }
        check_non_negative("bending", self.bending)?;
        check_non_negative("gravity", self.gravity)
    }

    /// The rest state `(0, 0, θ̄)`.
    pub fn rest_state(&self) -> Vec<f64> {
        let mut x = vec![0.0, 0.0];
        x.extend(self.rest_angles);
        x
    }

    /// `(m, I₁, I₂)` of link `i`.
    pub fn moments(&self, i: usize) -> (f64, f64, f64) {
        let (l, (a, b)) = (self.lengths[i], self.densities[i]);
        (l * (a + b) / 2.0, l * l * (a / 6.0 + b / 3.0), l.powi(3) * (a / 12.0 + b / 4.0))
    }

    /// Reference point `R_i` and angle `θ_i` of every link (generic in the number type).
    pub fn frames<D: DualNum<Primitive = f64>>(&self, x: &[D]) -> Vec<([D; 2], D)> {
        let mut p = [x[0].clone(), x[1].clone()];
        let mut out = Vec::with_capacity(6);
        for i in 0..4 {
            let th = x[2 + i].clone();
            out.push((p.clone(), th.clone()));
            p = [
                p[0].clone() + th.cos() * self.lengths[i],
                p[1].clone() + th.sin() * self.lengths[i],
            ];
        }
        for k in 0..2 {
            out.push(([x[0].clone(), x[1].clone()], x[2].clone() + self.foot_angles[k]));
        }
        out
    }

    /// `V(x)`.
    pub fn potential<D: DualNum<Primitive = f64>>(&self, x: &[D]) -> D {
        let mut v = D::from(0.0);
        for i in 1..4 {
            let d = x[2 + i].clone()
                - x[1 + i].clone()
                - (self.rest_angles[i] - self.rest_angles[i - 1]);
            v += d.clone() * d * (0.5 * self.bending);
        }
        for (i, (r, th)) in self.frames(x).into_iter().enumerate() {
            let (m, i1, _) = self.moments(i);
            v += (r[1].clone() * m + th.sin() * i1) * self.gravity;
        }
        v
    }

    fn check(&self, x: &[f64]) -> Result<()> {
        if x.len() != 6 {
            return Err(Error::Shape { what: "Luxo state".into(), expected: 6, got: x.len() });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite { what: "Luxo state".into(), index: i });
        }
        Ok(())
    }

    /// `dV(x)` and `d²V(x)` (num-dual).
    pub fn derivatives(&self, x: &[f64]) -> Result<(Vec<f64>, DMatrix<f64>)> {
        self.check(x)?;
        let (_, g, h) = num_dual::hessian(
            |v: nalgebra::DVector<Dual2DVec64>| self.potential(v.as_slice()),
            &nalgebra::DVector::from_column_slice(x),
        );
        Ok((g.iter().copied().collect(), h))
    }

    /// `J_i = ∂(R_i, θ_i)/∂x` (3 × 6) of every link, derived by hand.
    pub fn frame_jacobians(&self, x: &[f64]) -> Result<Vec<DMatrix<f64>>> {
        self.check(x)?;
        let mut out = Vec::with_capacity(6);
        let mut dp = DMatrix::<f64>::zeros(2, 6);
        dp[(0, 0)] = 1.0;
        dp[(1, 1)] = 1.0;
        for i in 0..4 {
            let mut j = DMatrix::zeros(3, 6);
            j.view_mut((0, 0), (2, 6)).copy_from(&dp);
            j[(2, 2 + i)] = 1.0;
            out.push(j);
            let (s, c) = x[2 + i].sin_cos();
            dp[(0, 2 + i)] -= self.lengths[i] * s;
            dp[(1, 2 + i)] += self.lengths[i] * c;
        }
        for _ in 0..2 {
            let mut j = DMatrix::zeros(3, 6);
            j[(0, 0)] = 1.0;
            j[(1, 1)] = 1.0;
            j[(2, 2)] = 1.0;
            out.push(j);
        }
        Ok(out)
    }

    /// The metric `M(x) = Σ J_iᵀ B_i J_i` (module docs).
    pub fn mass_matrix(&self, x: &[f64]) -> Result<DMatrix<f64>> {
        let js = self.frame_jacobians(x)?;
        let mut m = DMatrix::zeros(6, 6);
        for (i, j) in js.iter().enumerate() {
            let th = if i < 4 { x[2 + i] } else { x[2] + self.foot_angles[i - 4] };
            let (mi, i1, i2) = self.moments(i);
            let (s, c) = th.sin_cos();
            let b = Matrix3::new(mi, 0.0, -i1 * s, 0.0, mi, i1 * c, -i1 * s, i1 * c, i2);
            let b = DMatrix::from_fn(3, 3, |r, q| b[(r, q)]);
            m += j.transpose() * b * j;
        }
        // Exactly symmetric (the products round differently in the two triangles).
        Ok((&m + m.transpose()) * 0.5)
    }
}

/// The linearised lamp at `base`: `G`, `K = d²V`, `M(x_b)` and all six modes (kernel by the
/// relative gap among the values of smallest magnitude, `kernel`: at the rest angles under
/// gravity `K` is indefinite and the two zero translations lie above three negative values).
pub fn luxo_linear_model(
    lamp: &Luxo,
    base: &[f64],
    kernel: &crate::kernel::KernelOptions,
) -> Result<crate::linear::LinearModel> {
    let start = std::time::Instant::now();
    lamp.validate()?;
    let (g, k) = lamp.derivatives(base)?;
    let m = lamp.mass_matrix(base)?;
    crate::dense_modes::dense_linear_model(base, g, &k, &m, kernel, start)
}

//! Modal reduction, thesis §2.7.2 (Algorithm 2) and §2.7.1.
//!
//! From poses `x_i`, a base point `x_b` and `k`: collect `S = {x_i − x_b} ∪ {Φ_{i,1…k}}` with
//! `Φ_{i,j}` the `k` lowest vibration modes of `d²E(x_i, x_i)` (the energy with rest state `x_i`,
//! supplied by the caller), orthonormalise `S` in the M inner product by an SVD, and project:
//! `M_r = VᵀMV (= I)`, `K_r = VᵀK(x_b)V`, `G_r = VᵀG(x_b)`; decouple the reduced system
//! (dense). Reduced coordinates map back as `x = x_b + V q`.
//!
//! Orthonormalisation: every column is scaled to unit M-norm, the matrix `M^{½} S` (n × |S|) is
//! factored by a thin SVD `U Σ Wᵀ`, and `V = M^{−½} U_{:, σ_j > τ σ₁}` with the documented
//! rank tolerance `τ` ([`ReductionOptions::rank_tol`], default `10⁻⁸`: the columns are computed
//! to about `10⁻¹²`, so a singular value below `10⁻⁸ σ₁` is a dependency, not a direction).
//! Only `n × |S|` dense matrices are formed, never `n × n`.

use crate::dense_modes::dense_generalized;
use crate::error::{Error, Result};
use faer::Mat;
use mesh_core::sparse::SparseMatrix;
use nalgebra::DMatrix;

/// Options of [`reduced_space`].
#[derive(Debug, Clone, Copy)]
pub struct ReductionOptions {
    /// Relative singular-value threshold `τ` (module docs).
    pub rank_tol: f64,
}

impl Default for ReductionOptions {
    fn default() -> Self {
        ReductionOptions { rank_tol: 1e-8 }
    }
}

/// An M-orthonormal basis `V` of the affine reduced space `x_b + span V`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ReducedSpace {
    /// The base point `x_b`.
    pub base: Vec<f64>,
    /// Basis vectors `v_j` (each of length n), M-orthonormal.
    pub basis: Vec<Vec<f64>>,
    /// All singular values of `M^{½} S` (descending), for the rank decision.
    pub singular_values: Vec<f64>,
    /// Number of collected directions `|S|`.
    pub collected: usize,
}

/// The projected, decoupled reduced model.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ReducedModel {
    /// `M_r = VᵀMV` (row-major `d̄ × d̄`).
    pub mass: Vec<f64>,
    /// `K_r = VᵀKV` (row-major).
    pub stiffness: Vec<f64>,
    /// `G_r = VᵀG`.
    pub gradient: Vec<f64>,
    /// Reduced eigenvalues `Λ_r`, ascending (Rayleigh–Ritz upper bounds of the full ones).
    pub eigenvalues: Vec<f64>,
    /// Reduced modes as coefficient vectors in the basis (`φ = V c`), `M_r`-orthonormal.
    pub modes: Vec<Vec<f64>>,
    /// `g_r = Φ_rᵀ G_r`.
    pub modal_gradient: Vec<f64>,
}

/// Algorithm 2: the reduced space from `poses`, `base`, and the `k` modes of every pose given by
/// `modes_at(i, x_i)` (full coordinates). `mass` is the diagonal metric.
pub fn reduced_space<F>(
    poses: &[Vec<f64>],
    base: &[f64],
    mass: &[f64],
    mut modes_at: F,
    opts: &ReductionOptions,
) -> Result<ReducedSpace>
where
    F: FnMut(usize, &[f64]) -> Result<Vec<Vec<f64>>>,
{
    let n = base.len();
    if mass.len() != n {
        return Err(Error::Shape { what: "mass".into(), expected: n, got: mass.len() });
    }
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for (i, x) in poses.iter().enumerate() {
        if x.len() != n {
            return Err(Error::Shape { what: format!("pose {i}"), expected: n, got: x.len() });
        }
        cols.push(x.iter().zip(base).map(|(a, b)| a - b).collect());
        for (j, phi) in modes_at(i, x)?.into_iter().enumerate() {
            if phi.len() != n {
                return Err(Error::Shape {
                    what: format!("mode {j} of pose {i}"),
                    expected: n,
                    got: phi.len(),
                });
            }
            cols.push(phi);
        }
    }
    let sq: Vec<f64> = mass.iter().map(|m| m.sqrt()).collect();
    let cols: Vec<Vec<f64>> = cols
        .into_iter()
        .filter_map(|c| {
            let norm = c.iter().zip(mass).map(|(v, m)| v * v * m).sum::<f64>().sqrt();
            (norm > 0.0 && norm.is_finite())
                .then(|| c.iter().zip(&sq).map(|(v, s)| v * s / norm).collect())
        })
        .collect();
    if cols.is_empty() {
        return Err(Error::InvalidParameter {
            name: "poses",
            reason: "no non-zero direction collected".into(),
        });
    }
    let collected = cols.len();
    let a = Mat::<f64>::from_fn(n, collected, |i, j| cols[j][i]);
    let svd = a
        .thin_svd()
        .map_err(|e| Error::InvalidParameter { name: "svd", reason: format!("{e:?}") })?;
    let s = svd.S().column_vector();
    let sv: Vec<f64> = (0..s.nrows()).map(|i| s[i]).collect();
    let rank = sv.iter().filter(|&&v| v > opts.rank_tol * sv[0]).count();
    let u = svd.U();
    let mut basis = Vec::with_capacity(rank);
    for j in 0..rank {
        let mut v: Vec<f64> = (0..n).map(|i| u[(i, j)] / sq[i]).collect();
        // Deterministic sign: the largest-magnitude entry is positive.
        let best =
            (0..n).fold(0, |b, i| if v[i].abs() > v[b].abs() * (1.0 + 1e-12) { i } else { b });
        if v[best] < 0.0 {
            v.iter_mut().for_each(|x| *x = -*x);
        }
        basis.push(v);
    }
    Ok(ReducedSpace { base: base.to_vec(), basis, singular_values: sv, collected })
}

impl ReducedSpace {
    /// Reduced dimension `d̄`.
    pub fn dim(&self) -> usize {
        self.basis.len()
    }

    /// `x = x_b + V q`.
    pub fn state(&self, q: &[f64]) -> Vec<f64> {
        let mut x = self.base.clone();
        for (qj, v) in q.iter().zip(&self.basis) {
            x.iter_mut().zip(v).for_each(|(a, b)| *a += qj * b);
        }
        x
    }

    /// Reduced coordinates of `x` (M-orthogonal projection): `q = Vᵀ M (x − x_b)`.
    pub fn coordinates(&self, x: &[f64], mass: &[f64]) -> Vec<f64> {
        self.basis
            .iter()
            .map(|v| {
                v.iter()
                    .zip(x)
                    .zip(&self.base)
                    .zip(mass)
                    .map(|(((v, x), b), m)| v * m * (x - b))
                    .sum()
            })
            .collect()
    }

    /// Project `K`, `M` (diagonal) and `G` and decouple the reduced system.
    pub fn project(
        &self,
        k: &SparseMatrix,
        mass: &[f64],
        gradient: &[f64],
    ) -> Result<ReducedModel> {
        let (n, d) = (self.base.len(), self.dim());
        if k.nrows() != n || gradient.len() != n || mass.len() != n {
            return Err(Error::Shape {
                what: "operators of the reduced space".into(),
                expected: n,
                got: k.nrows(),
            });
        }
        let v = Mat::<f64>::from_fn(n, d, |i, j| self.basis[j][i]);
        let mut kv = Mat::<f64>::zeros(n, d);
        eigen::sparse_apply(k, v.as_ref(), kv.as_mut());
        let dot = |a: &dyn Fn(usize) -> f64, b: &dyn Fn(usize) -> f64| {
            (0..n).map(|i| a(i) * b(i)).sum::<f64>()
        };
        let kr = DMatrix::from_fn(d, d, |a, b| {
            let x = dot(&|i| v[(i, a)], &|i| kv[(i, b)]);
            let y = dot(&|i| v[(i, b)], &|i| kv[(i, a)]);
            0.5 * (x + y)
        });
        let mr = DMatrix::from_fn(d, d, |a, b| dot(&|i| v[(i, a)] * mass[i], &|i| v[(i, b)]));
        let gr: Vec<f64> = (0..d).map(|a| dot(&|i| v[(i, a)], &|i| gradient[i])).collect();
        let (values, phi, _) = dense_generalized(&kr, &mr)?;
        let modes: Vec<Vec<f64>> =
            (0..d).map(|j| phi.column(j).iter().copied().collect()).collect();
        let g = modes.iter().map(|c| c.iter().zip(&gr).map(|(a, b)| a * b).sum()).collect();
        Ok(ReducedModel {
            mass: mr.transpose().iter().copied().collect(),
            stiffness: kr.transpose().iter().copied().collect(),
            gradient: gr,
            eigenvalues: values,
            modes,
            modal_gradient: g,
        })
    }
}

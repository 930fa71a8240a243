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
//! Only `n × |S|` dense matrices are formed, never `n × n`. For a dense metric ([`Metric::Dense`],
//! the generalized coordinates of chains, `M = DᵀND`) `M^{½}` is the Cholesky factor: with
//! `M = LLᵀ`, the SVD is of `LᵀS` and `V = L⁻ᵀU`, so again `VᵀMV = I`.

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

/// The metric `M` of a reduced space.
#[derive(Debug, Clone, Copy)]
pub enum Metric<'a> {
    /// Diagonal (lumped) masses, one per coordinate (mesh models).
    Lumped(&'a [f64]),
    /// A dense symmetric positive definite `n × n` matrix (chains: `M(x) = DᵀND`).
    Dense(&'a DMatrix<f64>),
}

impl Metric<'_> {
    fn dim(&self) -> usize {
        match self {
            Metric::Lumped(d) => d.len(),
            Metric::Dense(m) => m.nrows(),
        }
    }

    /// `M x`.
    fn apply(&self, x: &[f64]) -> Vec<f64> {
        match self {
            Metric::Lumped(d) => d.iter().zip(x).map(|(m, v)| m * v).collect(),
            Metric::Dense(m) => {
                (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)] * x[j]).sum()).collect()
            }
        }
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
/// `modes_at(i, x_i)` (full coordinates). `mass` is the diagonal metric
/// ([`reduced_space_with_metric`] with [`Metric::Lumped`]).
pub fn reduced_space<F>(
    poses: &[Vec<f64>],
    base: &[f64],
    mass: &[f64],
    modes_at: F,
    opts: &ReductionOptions,
) -> Result<ReducedSpace>
where
    F: FnMut(usize, &[f64]) -> Result<Vec<Vec<f64>>>,
{
    reduced_space_with_metric(poses, base, Metric::Lumped(mass), modes_at, opts)
}

/// Algorithm 2 in the metric `mass`, lumped or dense (module docs): `S = {x_i − x_b} ∪
/// {modes_at(i, x_i)}`, columns of zero or non-finite M-norm dropped, the rest scaled to unit
/// M-norm, orthonormalised by the thin SVD of `M^{½} S` with the rank tolerance of `opts`.
/// Errors: shapes, a dense metric that is not symmetric positive definite (Cholesky fails), no
/// non-zero direction.
pub fn reduced_space_with_metric<F>(
    poses: &[Vec<f64>],
    base: &[f64],
    mass: Metric<'_>,
    mut modes_at: F,
    opts: &ReductionOptions,
) -> Result<ReducedSpace>
where
    F: FnMut(usize, &[f64]) -> Result<Vec<Vec<f64>>>,
{
    let n = base.len();
    if mass.dim() != n {
        return Err(Error::Shape { what: "mass".into(), expected: n, got: mass.dim() });
    }
    if let Metric::Dense(m) = mass
        && m.ncols() != n
    {
        return Err(Error::Shape { what: "mass columns".into(), expected: n, got: m.ncols() });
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
    // `M^{½}` and its inverse transpose: diag(√m) (the mesh path, unchanged bit for bit), or
    // the Cholesky factor `M = LLᵀ` (`Lᵀ` applied, `L⁻ᵀ` solved).
    enum Half<'m> {
        Diagonal { mass: &'m [f64], sq: Vec<f64> },
        Cholesky(DMatrix<f64>),
    }
    let half = match mass {
        Metric::Lumped(d) => Half::Diagonal { mass: d, sq: d.iter().map(|m| m.sqrt()).collect() },
        Metric::Dense(m) => {
            let sym = (m + m.transpose()) * 0.5;
            let l = sym.cholesky().ok_or(Error::InvalidParameter {
                name: "mass",
                reason: "the dense metric is not symmetric positive definite".into(),
            })?;
            Half::Cholesky(l.l())
        }
    };
    let cols: Vec<Vec<f64>> = cols
        .into_iter()
        .filter_map(|c| match &half {
            Half::Diagonal { mass, sq } => {
                let norm = c.iter().zip(mass.iter()).map(|(v, m)| v * v * m).sum::<f64>().sqrt();
                (norm > 0.0 && norm.is_finite())
                    .then(|| c.iter().zip(sq).map(|(v, s)| v * s / norm).collect())
            }
            Half::Cholesky(l) => {
                // w = Lᵀ c, |w| = the M-norm of c.
                let w: Vec<f64> =
                    (0..n).map(|j| (j..n).map(|i| l[(i, j)] * c[i]).sum::<f64>()).collect();
                let norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
                (norm > 0.0 && norm.is_finite()).then(|| w.iter().map(|v| v / norm).collect())
            }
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
        let mut v: Vec<f64> = match &half {
            Half::Diagonal { sq, .. } => (0..n).map(|i| u[(i, j)] / sq[i]).collect(),
            Half::Cholesky(l) => {
                // Back substitution Lᵀ v = u_j.
                let mut v = vec![0.0; n];
                for i in (0..n).rev() {
                    let r: f64 = (i + 1..n).map(|q| l[(q, i)] * v[q]).sum();
                    v[i] = (u[(i, j)] - r) / l[(i, i)];
                }
                v
            }
        };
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

    /// Project `K`, `M` (diagonal) and `G` and decouple the reduced system
    /// ([`ReducedSpace::project_with_metric`] with [`Metric::Lumped`]).
    pub fn project(
        &self,
        k: &SparseMatrix,
        mass: &[f64],
        gradient: &[f64],
    ) -> Result<ReducedModel> {
        self.project_with_metric(k, Metric::Lumped(mass), gradient)
    }

    /// Project `K`, `M` (lumped or dense) and `G` — `K_r = VᵀKV` and `M_r = VᵀMV` symmetrised
    /// (`M_r` exactly as `Σ v_a m v_b` for a lumped metric), `G_r = VᵀG` — and decouple the
    /// reduced system densely.
    pub fn project_with_metric(
        &self,
        k: &SparseMatrix,
        mass: Metric<'_>,
        gradient: &[f64],
    ) -> Result<ReducedModel> {
        let (n, d) = (self.base.len(), self.dim());
        if k.nrows() != n || gradient.len() != n || mass.dim() != n {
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
        let mr = match mass {
            Metric::Lumped(mass) => {
                DMatrix::from_fn(d, d, |a, b| dot(&|i| v[(i, a)] * mass[i], &|i| v[(i, b)]))
            }
            Metric::Dense(_) => {
                let mv: Vec<Vec<f64>> = self.basis.iter().map(|c| mass.apply(c)).collect();
                DMatrix::from_fn(d, d, |a, b| {
                    let x = dot(&|i| v[(i, a)], &|i| mv[b][i]);
                    let y = dot(&|i| v[(i, b)], &|i| mv[a][i]);
                    0.5 * (x + y)
                })
            }
        };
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

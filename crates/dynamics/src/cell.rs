//! Cell-based deformation energies, thesis eq. (2.13):
//!
//! `E_D(x̄, x) = ½ Σ_σ Σ_k ω_{σ,k}(x̄) (f_{σ,k}(x) − f_{σ,k}(x̄))²`,
//!
//! where every cell σ depends on `N` coordinates of the state (its `s` points, `N = 3s` for
//! meshes) and carries `R` component functions `f_{σ,k}` with weights `ω_{σ,k}` fixed at the
//! rest state `x̄`. The thesis writes one function per cell; grouping the `R` functions that
//! share a cell's points (the six strains and the trace of a tetrahedron, say) lets one autodiff
//! pass serve them all and is the same energy.
//!
//! Derivatives come from num-dual over the cell's `N` coordinates:
//! - gradient `∂V/∂x_j = Σ ω (f − f̄) ∂f/∂x_j` from first-order duals (the Jacobian of `f`);
//! - full Hessian from second-order duals (`Dual2`), the exact second derivative of the energy;
//! - at the rest state, where `f = f̄`, Lemma 1 / §2.2.3: `∂²V = Σ ω ∇f ∇fᵀ`, first derivatives
//!   only ([`CellEnergy::rest_hessian`]).

use crate::assembly::LocalHessians;
use crate::block_assembly::HessianAssembler;
use crate::error::{Error, Result};
use nalgebra::{SMatrix, SVector};
use num_dual::{Dual2SVec64, DualNum, DualSVec64};

/// The component functions of one cell family (thesis eq. 2.13: `f_σ = h_σ ∘ π_σ`).
///
/// `N` is the number of coordinates a cell reads (`π_σ`), `R` the number of component functions
/// per cell (`h_σ`). Implementations must be pure functions of `x`, written once for any dual
/// number type.
pub trait CellFunctions<const N: usize, const R: usize>: Send + Sync {
    /// Number of cells.
    fn n_cells(&self) -> usize;
    /// The global coordinate indices the cell reads, in the order `components` expects them.
    fn coords(&self, cell: usize) -> [usize; N];
    /// The component functions `f_{σ,k}(x)` on the cell's coordinates.
    fn components<D: DualNum<Primitive = f64> + Copy>(&self, cell: usize, x: &[D; N]) -> [D; R];
    /// The gradients `∇f_{σ,k}(x)` in closed form, generic in the number type, if the family
    /// has them (`None`: it does not). Then the exact Hessian takes first-order duals only —
    /// the Jacobian of this gradient, `O(N)` per operation instead of the `O(N²)` of
    /// second-order duals ([`CellEnergy::hessian`]).
    fn gradients<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _cell: usize,
        _x: &[D; N],
    ) -> Option<[[D; N]; R]> {
        None
    }
}

/// A deformation energy (eq. 2.13) built from [`CellFunctions`], with its weights and rest values
/// evaluated once at the rest state.
#[derive(Debug, Clone)]
pub struct CellEnergy<F, const N: usize, const R: usize> {
    functions: F,
    weights: Vec<[f64; R]>,
    rest: Vec<[f64; R]>,
    dim: usize,
}

impl<F: CellFunctions<N, R>, const N: usize, const R: usize> CellEnergy<F, N, R> {
    /// Build the energy over a state of `dim` coordinates with rest state `rest_state`, and per-cell
    /// weights `ω_σ(x̄)`. The rest values `f(x̄)` are evaluated here.
    pub fn new(functions: F, weights: Vec<[f64; R]>, rest_state: &[f64]) -> Result<Self> {
        let n = functions.n_cells();
        if weights.len() != n {
            return Err(Error::Shape {
                what: "cell weights".into(),
                expected: n,
                got: weights.len(),
            });
        }
        let dim = rest_state.len();
        let mut rest = Vec::with_capacity(n);
        for (c, w) in weights.iter().enumerate() {
            let idx = functions.coords(c);
            if let Some(&bad) = idx.iter().find(|&&i| i >= dim) {
                return Err(Error::IndexOutOfRange { what: "coordinate", index: bad, count: dim });
            }
            let x: [f64; N] = std::array::from_fn(|a| rest_state[idx[a]]);
            let f = functions.components(c, &x);
            if let Some(k) = f.iter().chain(w.iter()).position(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    what: format!("cell {c} rest value or weight"),
                    index: k,
                });
            }
            rest.push(f);
        }
        Ok(CellEnergy { functions, weights, rest, dim })
    }

    /// The underlying component functions.
    pub fn functions(&self) -> &F {
        &self.functions
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.weights.len()
    }

    fn local(&self, c: usize, x: &[f64]) -> SVector<f64, N> {
        let idx = self.functions.coords(c);
        SVector::from_fn(|a, _| x[idx[a]])
    }

    /// `½ Σ_k ω_k (f_k − f̄_k)²` of one cell, generic in the number type.
    fn cell_energy<D: DualNum<Primitive = f64> + Copy>(&self, c: usize, x: &[D; N]) -> D {
        let f = self.functions.components(c, x);
        let mut e = D::from(0.0);
        for (k, &fk) in f.iter().enumerate() {
            let d = fk - self.rest[c][k];
            e += d * d * (0.5 * self.weights[c][k]);
        }
        e
    }

    /// `f` and its Jacobian `∂f/∂x` (R × N) on one cell.
    fn jacobian(&self, c: usize, x: &[f64]) -> (SVector<f64, R>, SMatrix<f64, R, N>) {
        num_dual::jacobian(
            |v: SVector<DualSVec64<N>, N>| {
                let a: [DualSVec64<N>; N] = std::array::from_fn(|i| v[i]);
                SVector::from(self.functions.components(c, &a))
            },
            &self.local(c, x),
        )
    }

    /// Cell-local Hessians at the state `x`, exact: `Σ_k ω_k (∇f_k ∇f_kᵀ + (f_k − f̄_k) ∇²f_k)`.
    /// With closed-form gradients ([`CellFunctions::gradients`]) `∇²f_k` is the Jacobian of
    /// the gradient (first-order duals; the second term is the Jacobian of
    /// `Σ_k ω_k r_k ∇f_k` with the residuals `r_k` held at their values), otherwise the
    /// Hessian of the cell energy by second-order duals ([`Dual2SVec64`]); both agree to
    /// rounding (`tests` of `shell`).
    pub fn hessian(&self, x: &[f64]) -> LocalHessians<N> {
        let probe: [f64; N] = [0.0; N];
        if self.n_cells() > 0 && self.functions.gradients(0, &probe).is_some() {
            return self.hessian_from_gradients(x);
        }
        self.hessian_dual2(x)
    }

    /// [`CellEnergy::hessian`] by second-order duals of the cell energy.
    pub fn hessian_dual2(&self, x: &[f64]) -> LocalHessians<N> {
        LocalHessians::build(self.n_cells(), |c| self.hessian_dual2_cell(c, x))
    }

    /// [`CellEnergy::hessian`] from the closed-form gradients (their Jacobian by first-order
    /// duals); a cell without them falls back to second-order duals.
    fn hessian_from_gradients(&self, x: &[f64]) -> LocalHessians<N> {
        LocalHessians::build(self.n_cells(), |c| {
            let local = self.local(c, x);
            let a: [f64; N] = std::array::from_fn(|i| local[i]);
            let f = self.functions.components(c, &a);
            let Some(g) = self.functions.gradients(c, &a) else {
                return self.hessian_dual2_cell(c, x);
            };
            let r: [f64; R] =
                std::array::from_fn(|k| self.weights[c][k] * (f[k] - self.rest[c][k]));
            let (_, second): (SVector<f64, N>, SMatrix<f64, N, N>) = num_dual::jacobian(
                |v: SVector<DualSVec64<N>, N>| -> SVector<DualSVec64<N>, N> {
                    let xd: [DualSVec64<N>; N] = std::array::from_fn(|i| v[i]);
                    let gd =
                        self.functions.gradients(c, &xd).unwrap_or([[DualSVec64::from(0.0); N]; R]);
                    SVector::from_fn(|i, _| {
                        let mut acc = DualSVec64::from(0.0);
                        for k in 0..R {
                            acc += gd[k][i] * r[k];
                        }
                        acc
                    })
                },
                &local,
            );
            let mut h = SMatrix::<f64, N, N>::zeros();
            for (gk, &w) in g.iter().zip(&self.weights[c]) {
                for i in 0..N {
                    for j in 0..N {
                        h[(i, j)] += w * gk[i] * gk[j];
                    }
                }
            }
            for i in 0..N {
                for j in 0..N {
                    h[(i, j)] += 0.5 * (second[(i, j)] + second[(j, i)]);
                }
            }
            (self.functions.coords(c), h)
        })
    }

    fn hessian_dual2_cell(&self, c: usize, x: &[f64]) -> ([usize; N], SMatrix<f64, N, N>) {
        let (_, _, h) = num_dual::hessian(
            |v: SVector<Dual2SVec64<N>, N>| {
                let a: [Dual2SVec64<N>; N] = std::array::from_fn(|i| v[i]);
                self.cell_energy(c, &a)
            },
            &self.local(c, x),
        );
        (self.functions.coords(c), h)
    }

    /// Cell-local Hessians at the rest state by Lemma 1: `Σ_k ω_k ∇f_k ∇f_kᵀ` (first derivatives
    /// only; equal to [`CellEnergy::hessian`] at `x̄` because `f = f̄` there).
    pub fn rest_hessian(&self, rest_state: &[f64]) -> LocalHessians<N> {
        LocalHessians::build(self.n_cells(), |c| {
            let (_, j) = self.jacobian(c, rest_state);
            let w = SMatrix::<f64, R, R>::from_diagonal(&SVector::from(self.weights[c]));
            (self.functions.coords(c), j.transpose() * w * j)
        })
    }
}

/// An energy over a global state vector, object safe so several can be summed
/// ([`crate::potential::Potential`]).
pub trait Energy: Send + Sync {
    /// Number of coordinates of the state.
    fn dim(&self) -> usize;
    /// `V(x)`.
    fn value(&self, x: &[f64]) -> f64;
    /// Add `dV(x)` to `g`.
    fn add_gradient(&self, x: &[f64], g: &mut [f64]);
    /// Add `d²V(x)` (exact second derivatives) to `acc`.
    fn add_hessian(&self, x: &[f64], acc: &mut HessianAssembler);
    /// Add `d²V(x̄)` at the energy's own rest state by Lemma 1 (first derivatives only).
    fn add_rest_hessian(&self, acc: &mut HessianAssembler);
    /// Add `dV(x̄)` to `g` and `d²V(x̄)` (Lemma 1) to `acc` at the rest state `rest` (the
    /// energy's own, by the contract of [`crate::potential::Potential::rest_hessian`]), bit
    /// for bit as [`Energy::add_gradient`] at `rest` and [`Energy::add_rest_hessian`]; cell
    /// energies evaluate each cell's Jacobian once for both.
    fn add_rest_gradient_and_hessian(
        &self,
        rest: &[f64],
        g: &mut [f64],
        acc: &mut HessianAssembler,
    ) {
        self.add_gradient(rest, g);
        self.add_rest_hessian(acc);
    }
}

/// A [`CellEnergy`] together with its rest state, as an [`Energy`].
#[derive(Debug, Clone)]
pub struct RestedCells<F, const N: usize, const R: usize> {
    /// The energy.
    pub energy: CellEnergy<F, N, R>,
    /// Its rest state `x̄`.
    pub rest_state: Vec<f64>,
}

impl<F: CellFunctions<N, R>, const N: usize, const R: usize> RestedCells<F, N, R> {
    /// Evaluate weights and rest values at `rest_state`.
    pub fn new(functions: F, weights: Vec<[f64; R]>, rest_state: Vec<f64>) -> Result<Self> {
        let energy = CellEnergy::new(functions, weights, &rest_state)?;
        Ok(RestedCells { energy, rest_state })
    }
}

impl<F: CellFunctions<N, R>, const N: usize, const R: usize> Energy for RestedCells<F, N, R> {
    fn dim(&self) -> usize {
        self.energy.dim
    }

    fn value(&self, x: &[f64]) -> f64 {
        let e = &self.energy;
        crate::assembly::ordered_map(e.n_cells(), |c| {
            let l = e.local(c, x);
            let a: [f64; N] = std::array::from_fn(|i| l[i]);
            e.cell_energy(c, &a)
        })
        .iter()
        .sum()
    }

    fn add_gradient(&self, x: &[f64], g: &mut [f64]) {
        let e = &self.energy;
        let local = crate::assembly::ordered_map(e.n_cells(), |c| {
            let (f, j) = e.jacobian(c, x);
            let r = SVector::<f64, R>::from_fn(|k, _| e.weights[c][k] * (f[k] - e.rest[c][k]));
            (e.functions.coords(c), j.transpose() * r)
        });
        for (idx, v) in local {
            for a in 0..N {
                g[idx[a]] += v[a];
            }
        }
    }

    fn add_hessian(&self, x: &[f64], acc: &mut HessianAssembler) {
        self.energy.hessian(x).accumulate(acc);
    }

    fn add_rest_gradient_and_hessian(
        &self,
        _rest: &[f64],
        g: &mut [f64],
        acc: &mut HessianAssembler,
    ) {
        let e = &self.energy;
        // The arithmetic of `add_gradient` and `CellEnergy::rest_hessian` on one Jacobian.
        let local = crate::assembly::ordered_map(e.n_cells(), |c| {
            let (f, j) = e.jacobian(c, &self.rest_state);
            let r = SVector::<f64, R>::from_fn(|k, _| e.weights[c][k] * (f[k] - e.rest[c][k]));
            let w = SMatrix::<f64, R, R>::from_diagonal(&SVector::from(e.weights[c]));
            (e.functions.coords(c), j.transpose() * r, j.transpose() * w * j)
        });
        acc.reserve(local.len(), N);
        for (idx, v, h) in &local {
            for a in 0..N {
                g[idx[a]] += v[a];
            }
            acc.add_cell(idx, h.as_slice());
        }
    }

    fn add_rest_hessian(&self, acc: &mut HessianAssembler) {
        self.energy.rest_hessian(&self.rest_state).accumulate(acc);
    }
}

//! Deterministic parallel evaluation of per-cell quantities and their sparse assembly.
//!
//! Cells are evaluated in parallel (rayon, feature `parallel`) but collected **in cell order**,
//! and accumulated sequentially ([`HessianAssembler`]), so the assembled matrix
//! is bit-identical for any number of threads (`mesh_core::sparse::symmetric_from_pairs` sums
//! duplicates in input order).

use crate::block_assembly::HessianAssembler;
use crate::error::Result;
use mesh_core::sparse::{SparseMatrix, symmetric_from_pairs};
use nalgebra::SMatrix;

/// `f(0), …, f(n−1)` in order, evaluated in parallel when the `parallel` feature is on.
pub fn ordered_map<T: Send, F: Fn(usize) -> T + Sync + Send>(n: usize, f: F) -> Vec<T> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..n).into_par_iter().with_min_len(256).map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..n).map(f).collect()
    }
}

/// Per-cell `N × N` Hessians with the global coordinates they belong to.
#[derive(Debug, Clone)]
pub struct LocalHessians<const N: usize> {
    /// One entry per cell, in cell order.
    pub cells: Vec<([usize; N], SMatrix<f64, N, N>)>,
}

impl<const N: usize> LocalHessians<N> {
    /// Evaluate `f` on every cell (in parallel, collected in order).
    pub fn build<F>(n: usize, f: F) -> Self
    where
        F: Fn(usize) -> ([usize; N], SMatrix<f64, N, N>) + Sync + Send,
    {
        LocalHessians { cells: ordered_map(n, f) }
    }

    /// Add every cell to `acc` in cell order.
    pub fn accumulate(&self, acc: &mut HessianAssembler) {
        acc.reserve(self.cells.len(), N);
        for (idx, h) in &self.cells {
            acc.add_cell(idx, h.as_slice());
        }
    }
}

/// Assemble a symmetric sparse matrix from scattered pairs and diagonal.
pub fn assemble(n: usize, pairs: &[(usize, usize, f64)], diag: &[f64]) -> Result<SparseMatrix> {
    Ok(symmetric_from_pairs(n, pairs, diag)?)
}

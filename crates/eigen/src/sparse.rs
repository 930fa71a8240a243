//! Compressed-sparse-column matrices as the solver takes them, and the small utilities it needs
//! on them: assembly from triplets, the triplets back, and the symmetry check that guards every
//! solve. `mesh_core::sparse` re-exports these and adds the mesh-operator assembly on top.
//!
//! Matrices are `faer::sparse::SparseColMat<usize, f64>`. Assembly sums duplicate triplets in
//! their input order, so a fixed triplet order gives bit-identical matrices whatever the number
//! of threads that produced the triplets.

use crate::error::{Error, Result};
use faer::sparse::{SparseColMat, Triplet};

/// The sparse matrix type of the solver (and of the whole `modal` workspace).
pub type SparseMatrix = SparseColMat<usize, f64>;

/// Assemble an `nrows × ncols` matrix from `(row, col, value)` triplets, summing duplicates.
pub fn from_triplets(
    nrows: usize,
    ncols: usize,
    triplets: &[Triplet<usize, usize, f64>],
) -> Result<SparseMatrix> {
    for (k, t) in triplets.iter().enumerate() {
        if t.row >= nrows || t.col >= ncols {
            return Err(Error::Sparse {
                reason: format!(
                    "triplet {k} at ({}, {}) lies outside the {nrows}×{ncols} shape",
                    t.row, t.col
                ),
            });
        }
        if !t.val.is_finite() {
            return Err(Error::Sparse {
                reason: format!("triplet {k} at ({}, {}) is not finite", t.row, t.col),
            });
        }
    }
    SparseColMat::try_new_from_triplets(nrows, ncols, triplets)
        .map_err(|e| Error::Sparse { reason: format!("{e:?}") })
}

/// True when every column's row indices are strictly increasing (sorted, no repeats), as faer
/// builds them from triplets.
pub fn columns_strictly_sorted(m: &SparseMatrix) -> bool {
    let sym = m.symbolic();
    (0..m.ncols()).all(|j| sym.row_idx()[sym.col_range(j)].windows(2).all(|w| w[0] < w[1]))
}

/// Entries of `m` as triplets in column-major order.
pub fn to_triplets(m: &SparseMatrix) -> Vec<Triplet<usize, usize, f64>> {
    let mut out = Vec::with_capacity(m.compute_nnz());
    let (sym, val) = m.parts();
    for j in 0..m.ncols() {
        let range = sym.col_range(j);
        for (p, &i) in range.clone().zip(&sym.row_idx()[range]) {
            out.push(Triplet::new(i, j, val[p]));
        }
    }
    out
}

/// Largest asymmetry `max |a_ij − a_ji|` of a square matrix (`∞` when not square); an entry
/// stored on one side only counts against 0. Each stored `(i, j)` is looked up in column `i` by
/// binary search, `O(nnz log d)` without building `Aᵀ`; a matrix with an unsorted or repeated
/// row index in some column goes through the triplet transpose instead (duplicates summed).
pub fn symmetry_error(m: &SparseMatrix) -> f64 {
    if m.nrows() != m.ncols() {
        return f64::INFINITY;
    }
    let (sym, val) = m.parts();
    let n = m.ncols();
    if !columns_strictly_sorted(m) {
        // Rare (matrices built by hand with unsorted or repeated rows): the transpose route.
        let t = to_triplets(m);
        let tt: Vec<_> = t.iter().map(|x| Triplet::new(x.col, x.row, -x.val)).collect();
        let all: Vec<_> = t.into_iter().chain(tt).collect();
        return match SparseColMat::try_new_from_triplets(n, n, &all) {
            Ok(d) => d.val().iter().fold(0.0f64, |a, &x| a.max(x.abs())),
            Err(_) => f64::INFINITY,
        };
    }
    // The stored entry `(i, j)`, if any.
    let stored = |i: usize, j: usize| -> Option<f64> {
        let range = sym.col_range(j);
        sym.row_idx()[range.clone()].binary_search(&i).ok().map(|p| val[range.start + p])
    };
    // Each stored entry of the strict triangle `keep(i, j)` against its mirror (0 when absent);
    // how many mirrors were stored, and how many entries the other strict triangle holds.
    let pass = |keep: fn(usize, usize) -> bool| {
        let (mut err, mut mirrored, mut other) = (0.0f64, 0usize, 0usize);
        for j in 0..n {
            let range = sym.col_range(j);
            for (p, &i) in range.clone().zip(&sym.row_idx()[range]) {
                if keep(i, j) {
                    let mirror = stored(j, i);
                    mirrored += usize::from(mirror.is_some());
                    err = err.max((val[p] - mirror.unwrap_or(0.0)).abs());
                } else if i != j {
                    other += 1;
                }
            }
        }
        (err, mirrored, other)
    };
    // The strictly lower entries against their mirrors. When every strictly upper entry is such
    // a mirror (as many found as the upper triangle stores: distinct lower entries have distinct
    // mirrors), that covers every pair; otherwise an upper entry stands alone and the upper
    // triangle is checked too. Half the lookups of checking both triangles.
    let (err, mirrored, upper) = pass(|i, j| i > j);
    if mirrored == upper {
        return err;
    }
    err.max(pass(|i, j| i < j).0)
}

/// True when `m` is square and `|a_ij − a_ji| <= tol · max |a_ij|` for all entries.
pub fn is_symmetric(m: &SparseMatrix, tol: f64) -> bool {
    let scale = m.val().iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    symmetry_error(m) <= tol * scale
}

//! The mass matrix of a generalized eigenproblem `K φ = λ M φ`, diagonal (lumped) or sparse SPD
//! (consistent), and the block products `M X` the solver needs.

use crate::error::{Error, Result};
use faer::{MatMut, MatRef};
use mesh_core::sparse::SparseMatrix;

/// The mass matrix `M`: symmetric positive definite.
#[derive(Debug, Clone, Copy)]
pub enum Mass<'a> {
    /// Diagonal (lumped) masses, all positive.
    Diagonal(&'a [f64]),
    /// A sparse symmetric positive definite matrix (for example the consistent mass).
    Sparse(&'a SparseMatrix),
}

impl Mass<'_> {
    /// Dimension.
    pub fn n(&self) -> usize {
        match self {
            Mass::Diagonal(d) => d.len(),
            Mass::Sparse(m) => m.nrows(),
        }
    }

    /// Check what can be checked cheaply: positive finite diagonal entries (for the sparse case,
    /// positive diagonal; definiteness itself is checked by the factorisation).
    pub fn check(&self) -> Result<()> {
        match self {
            Mass::Diagonal(d) => {
                for (i, &m) in d.iter().enumerate() {
                    if !(m.is_finite() && m > 0.0) {
                        return Err(Error::SingularMass {
                            row: i,
                            reason: format!("diagonal mass {m}"),
                        });
                    }
                }
            }
            Mass::Sparse(m) => {
                if m.nrows() != m.ncols() {
                    return Err(Error::Shape {
                        what: "mass matrix columns",
                        expected: m.nrows(),
                        got: m.ncols(),
                    });
                }
                let d = diagonal_of(m);
                for (i, &x) in d.iter().enumerate() {
                    if !(x.is_finite() && x > 0.0) {
                        return Err(Error::SingularMass {
                            row: i,
                            reason: format!("diagonal entry {x}"),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// `out = M x` for a block of columns.
    pub fn apply(&self, x: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        match self {
            Mass::Diagonal(d) => {
                let mut out = out;
                for c in 0..x.ncols() {
                    let xc = col(x, c);
                    for ((o, &xi), &di) in col_mut(out.as_mut(), c).iter_mut().zip(xc).zip(d.iter())
                    {
                        *o = di * xi;
                    }
                }
            }
            Mass::Sparse(m) => sparse_apply(m, x, out),
        }
    }

    /// Entries `M_ij` as triplets (for building `K − σM`).
    pub fn triplets(&self) -> Vec<faer::sparse::Triplet<usize, usize, f64>> {
        match self {
            Mass::Diagonal(d) => {
                d.iter().enumerate().map(|(i, &v)| faer::sparse::Triplet::new(i, i, v)).collect()
            }
            Mass::Sparse(m) => mesh_core::sparse::to_triplets(m),
        }
    }

    /// Frobenius norm.
    pub fn frobenius(&self) -> f64 {
        match self {
            Mass::Diagonal(d) => d.iter().map(|x| x * x).sum::<f64>().sqrt(),
            Mass::Sparse(m) => frobenius(m),
        }
    }
}

/// `out = A x` for a sparse matrix and a block of columns (column-major CSC traversal; the sum
/// order is fixed, so the result does not depend on threads). With faer's global parallelism at
/// two or more threads and at least 8 columns, the two halves of the block run side by side
/// (each column is computed exactly as on one thread).
pub fn sparse_apply(a: &SparseMatrix, x: MatRef<'_, f64>, out: MatMut<'_, f64>) {
    let nc = x.ncols();
    let threads = nc >= 8 && faer::get_global_parallelism().degree() >= 2;
    let half = nc / 2;
    let (left, right) = out.split_at_col_mut(half);
    super::side_by_side(
        threads,
        || sparse_apply_seq(a, x.subcols(0, half), left),
        || sparse_apply_seq(a, x.subcols(half, nc - half), right),
    );
}

fn sparse_apply_seq(a: &SparseMatrix, x: MatRef<'_, f64>, out: MatMut<'_, f64>) {
    let mut out = out;
    let (sym, val) = a.parts();
    let rows = sym.row_idx();
    for c in 0..x.ncols() {
        let xc = col(x, c);
        let oc = col_mut(out.as_mut(), c);
        oc.fill(0.0);
        for (j, &xj) in xc.iter().enumerate() {
            if xj == 0.0 {
                continue;
            }
            let r = sym.col_range(j);
            for (&i, &v) in rows[r.clone()].iter().zip(&val[r]) {
                oc[i] += v * xj;
            }
        }
    }
}

/// Column `c` of a column-major block as a slice.
pub(crate) fn col<'a>(x: MatRef<'a, f64>, c: usize) -> &'a [f64] {
    x.col(c).try_as_col_major().expect("column-major block").as_slice()
}

/// Column `c` of a column-major block as a mutable slice.
pub(crate) fn col_mut<'a>(x: MatMut<'a, f64>, c: usize) -> &'a mut [f64] {
    x.col_mut(c).try_as_col_major_mut().expect("column-major block").as_slice_mut()
}

/// Diagonal of a sparse matrix (zeros where absent).
pub fn diagonal_of(a: &SparseMatrix) -> Vec<f64> {
    let (sym, val) = a.parts();
    let mut d = vec![0.0; a.nrows().min(a.ncols())];
    for (j, dj) in d.iter_mut().enumerate() {
        for p in sym.col_range(j) {
            if sym.row_idx()[p] == j {
                *dj += val[p];
            }
        }
    }
    d
}

/// Frobenius norm of a sparse matrix.
pub fn frobenius(a: &SparseMatrix) -> f64 {
    a.val().iter().map(|x| x * x).sum::<f64>().sqrt()
}

//! Sparse assembly into faer matrices, and small sparse utilities shared by the operator crates.
//!
//! Matrices are `faer::sparse::SparseColMat<usize, f64>` (compressed sparse columns). Assembly
//! sums duplicate triplets in their input order, so a fixed triplet order gives bit-identical
//! matrices whatever the number of threads that produced the triplets.

use crate::error::{Error, Result};
use faer::sparse::{SparseColMat, Triplet};

/// The sparse matrix type used throughout the workspace.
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

/// Assemble a symmetric `n × n` matrix from off-diagonal pairs and a diagonal: each `(i, j, v)`
/// (with `i ≠ j`) adds `v` at `(i, j)` and at `(j, i)`, and `diag[i]` is the diagonal (stored
/// even when 0). Duplicates are summed in input order, so the result is bit-identical for a fixed
/// input. Runs in `O(nnz)` by a counting sort over columns and a small stable sort inside each
/// column, several times faster than [`from_triplets`] for mesh operators.
pub fn symmetric_from_pairs(
    n: usize,
    pairs: &[(usize, usize, f64)],
    diag: &[f64],
) -> Result<SparseMatrix> {
    if diag.len() != n {
        return Err(Error::LengthMismatch { what: "diagonal", expected: n, got: diag.len() });
    }
    for (k, &(i, j, v)) in pairs.iter().enumerate() {
        if i >= n || j >= n || i == j || !v.is_finite() {
            return Err(Error::Sparse {
                reason: format!(
                    "pair {k} ({i}, {j}, {v}) must be off-diagonal, finite and inside {n}×{n}"
                ),
            });
        }
    }
    if let Some(i) = diag.iter().position(|d| !d.is_finite()) {
        return Err(Error::Sparse { reason: format!("diagonal entry {i} is not finite") });
    }
    // Column counts: one per pair per endpoint, plus the diagonal.
    let mut start = vec![0usize; n + 1];
    for &(i, j, _) in pairs {
        start[i + 1] += 1;
        start[j + 1] += 1;
    }
    for c in 0..n {
        start[c + 1] += start[c] + 1;
    }
    let total = start[n];
    let mut fill = start.clone();
    let mut rows = vec![0usize; total];
    let mut vals = vec![0.0f64; total];
    for (c, &d) in diag.iter().enumerate() {
        rows[fill[c]] = c;
        vals[fill[c]] = d;
        fill[c] += 1;
    }
    for &(i, j, v) in pairs {
        rows[fill[j]] = i;
        vals[fill[j]] = v;
        fill[j] += 1;
        rows[fill[i]] = j;
        vals[fill[i]] = v;
        fill[i] += 1;
    }
    // Sort each column by row (stable: duplicates keep input order) and merge duplicates.
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut out_rows = Vec::with_capacity(total);
    let mut out_vals = Vec::with_capacity(total);
    let mut buf: Vec<(usize, f64)> = Vec::new();
    col_ptr.push(0usize);
    for c in 0..n {
        buf.clear();
        buf.extend((start[c]..start[c + 1]).map(|p| (rows[p], vals[p])));
        buf.sort_by_key(|e| e.0);
        for &(r, v) in &buf {
            if out_rows.len() > col_ptr[c] && out_rows.last() == Some(&r) {
                if let Some(last) = out_vals.last_mut() {
                    *last += v;
                }
            } else {
                out_rows.push(r);
                out_vals.push(v);
            }
        }
        col_ptr.push(out_rows.len());
    }
    let symbolic = faer::sparse::SymbolicSparseColMat::new_checked(n, n, col_ptr, None, out_rows);
    Ok(SparseColMat::new(symbolic, out_vals))
}

/// A diagonal matrix with the given entries (for lumped masses).
pub fn diagonal(values: &[f64]) -> Result<SparseMatrix> {
    let t: Vec<_> = values.iter().enumerate().map(|(i, &v)| Triplet::new(i, i, v)).collect();
    from_triplets(values.len(), values.len(), &t)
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

/// Largest asymmetry `max |a_ij − a_ji|` of a square matrix (`∞` when not square).
pub fn symmetry_error(m: &SparseMatrix) -> f64 {
    if m.nrows() != m.ncols() {
        return f64::INFINITY;
    }
    let t = to_triplets(m);
    let tt: Vec<_> = t.iter().map(|x| Triplet::new(x.col, x.row, -x.val)).collect();
    let all: Vec<_> = t.into_iter().chain(tt).collect();
    match SparseColMat::try_new_from_triplets(m.nrows(), m.ncols(), &all) {
        Ok(d) => d.val().iter().fold(0.0f64, |a, &x| a.max(x.abs())),
        Err(_) => f64::INFINITY,
    }
}

/// True when `m` is square and `|a_ij − a_ji| <= tol · max |a_ij|` for all entries.
pub fn is_symmetric(m: &SparseMatrix, tol: f64) -> bool {
    let scale = m.val().iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    symmetry_error(m) <= tol * scale
}

/// `y = A x` for a sparse matrix and a dense vector.
pub fn mul_vec(m: &SparseMatrix, x: &[f64]) -> Result<Vec<f64>> {
    if x.len() != m.ncols() {
        return Err(Error::LengthMismatch {
            what: "vector in sparse product",
            expected: m.ncols(),
            got: x.len(),
        });
    }
    let mut y = vec![0.0; m.nrows()];
    let (sym, val) = m.parts();
    for (j, &xj) in x.iter().enumerate() {
        let range = sym.col_range(j);
        for (p, &i) in range.clone().zip(&sym.row_idx()[range]) {
            y[i] += val[p] * xj;
        }
    }
    Ok(y)
}

/// The principal submatrix on the rows and columns where `keep` is true (a Dirichlet
/// restriction), with the map from new index to old index.
pub fn principal_submatrix(m: &SparseMatrix, keep: &[bool]) -> Result<(SparseMatrix, Vec<usize>)> {
    if keep.len() != m.nrows() || m.nrows() != m.ncols() {
        return Err(Error::LengthMismatch {
            what: "kept-index mask",
            expected: m.nrows(),
            got: keep.len(),
        });
    }
    let map: Vec<usize> = (0..keep.len()).filter(|&i| keep[i]).collect();
    let mut new_of = vec![usize::MAX; keep.len()];
    for (k, &i) in map.iter().enumerate() {
        new_of[i] = k;
    }
    let t: Vec<_> = to_triplets(m)
        .into_iter()
        .filter(|x| keep[x.row] && keep[x.col])
        .map(|x| Triplet::new(new_of[x.row], new_of[x.col], x.val))
        .collect();
    Ok((from_triplets(map.len(), map.len(), &t)?, map))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_summed_and_symmetry_checked() {
        let t = [Triplet::new(0, 1, 1.0), Triplet::new(0, 1, 2.0), Triplet::new(1, 0, 3.0)];
        let m = from_triplets(2, 2, &t).unwrap();
        assert_eq!(mul_vec(&m, &[1.0, 1.0]).unwrap(), vec![3.0, 3.0]);
        assert_eq!(symmetry_error(&m), 0.0);
        let m = from_triplets(2, 2, &[Triplet::new(0, 1, 1.0)]).unwrap();
        assert_eq!(symmetry_error(&m), 1.0);
        assert!(!is_symmetric(&m, 1e-12));
    }

    #[test]
    fn rejects_out_of_shape_and_nan() {
        assert!(from_triplets(2, 2, &[Triplet::new(2, 0, 1.0)]).is_err());
        assert!(from_triplets(2, 2, &[Triplet::new(0, 0, f64::NAN)]).is_err());
    }

    #[test]
    fn symmetric_pairs_match_triplets() {
        let pairs = [(0, 1, 1.5), (2, 0, -0.5), (1, 0, 0.25), (2, 1, 3.0)];
        let diag = [1.0, 2.0, 0.0];
        let a = symmetric_from_pairs(3, &pairs, &diag).unwrap();
        let mut t: Vec<_> = diag.iter().enumerate().map(|(i, &d)| Triplet::new(i, i, d)).collect();
        for &(i, j, v) in &pairs {
            t.push(Triplet::new(i, j, v));
            t.push(Triplet::new(j, i, v));
        }
        let b = from_triplets(3, 3, &t).unwrap();
        let key = |m: &SparseMatrix| {
            to_triplets(m).into_iter().map(|x| (x.row, x.col, x.val.to_bits())).collect::<Vec<_>>()
        };
        assert_eq!(key(&a), key(&b));
        assert!(symmetric_from_pairs(3, &[(1, 1, 1.0)], &diag).is_err());
        assert!(symmetric_from_pairs(3, &[(0, 3, 1.0)], &diag).is_err());
    }

    #[test]
    fn submatrix_keeps_interior() {
        let m = diagonal(&[1.0, 2.0, 3.0]).unwrap();
        let (s, map) = principal_submatrix(&m, &[true, false, true]).unwrap();
        assert_eq!(map, vec![0, 2]);
        assert_eq!(mul_vec(&s, &[1.0, 1.0]).unwrap(), vec![1.0, 3.0]);
    }
}

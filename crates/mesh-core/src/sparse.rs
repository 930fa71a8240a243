//! Sparse assembly into faer matrices, and small sparse utilities shared by the operator crates.
//!
//! Matrices are `faer::sparse::SparseColMat<usize, f64>` (compressed sparse columns). Assembly
//! sums duplicate triplets in their input order, so a fixed triplet order gives bit-identical
//! matrices whatever the number of threads that produced the triplets.

use crate::error::{Error, Result};
use faer::sparse::{SparseColMat, Triplet};

pub use eigen::sparse::{
    SparseMatrix, columns_strictly_sorted, is_symmetric, symmetry_error, to_triplets,
};

/// Assemble an `nrows × ncols` matrix from `(row, col, value)` triplets, summing duplicates
/// ([`eigen::sparse::from_triplets`], with a mesh-core error).
pub fn from_triplets(
    nrows: usize,
    ncols: usize,
    triplets: &[Triplet<usize, usize, f64>],
) -> Result<SparseMatrix> {
    eigen::sparse::from_triplets(nrows, ncols, triplets).map_err(|e| match e {
        eigen::Error::Sparse { reason } => Error::Sparse { reason },
        other => Error::Sparse { reason: other.to_string() },
    })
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
    let mut entries = vec![(0usize, 0.0f64); total];
    for (c, &d) in diag.iter().enumerate() {
        entries[fill[c]] = (c, d);
        fill[c] += 1;
    }
    for &(i, j, v) in pairs {
        entries[fill[j]] = (i, v);
        fill[j] += 1;
        entries[fill[i]] = (j, v);
        fill[i] += 1;
    }
    // Sort each column by row (stable: duplicates keep input order; columns are independent,
    // so sorting them in parallel changes nothing), then merge duplicates in order.
    sort_columns_by_row(&mut entries, &start);
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut out_rows = Vec::with_capacity(total);
    let mut out_vals = Vec::with_capacity(total);
    col_ptr.push(0usize);
    for c in 0..n {
        for &(r, v) in &entries[start[c]..start[c + 1]] {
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

/// Stable sort by row of each column of bucketed entries: column `c` is
/// `entries[start[c]..start[c + 1]]`, each entry a `(row, payload)` pair. Equal rows keep their
/// input order, so a later in-order merge sums duplicates in input order. Columns are sorted in
/// parallel with the `parallel` feature; each is sorted on its own, so the result is the same for
/// any thread count. Shared by [`symmetric_from_pairs`] and block assemblers built on the same
/// bucket sort.
pub fn sort_columns_by_row<T: Send>(entries: &mut [(usize, T)], start: &[usize]) {
    let mut columns: Vec<&mut [(usize, T)]> = Vec::with_capacity(start.len().saturating_sub(1));
    let mut rest = entries;
    for w in start.windows(2) {
        let (col, tail) = std::mem::take(&mut rest).split_at_mut(w[1] - w[0]);
        columns.push(col);
        rest = tail;
    }
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        columns.par_iter_mut().with_min_len(512).for_each(|c| c.sort_by_key(|e| e.0));
    }
    #[cfg(not(feature = "parallel"))]
    for c in columns.iter_mut() {
        c.sort_by_key(|e| e.0);
    }
}

/// A diagonal matrix with the given entries (for lumped masses).
pub fn diagonal(values: &[f64]) -> Result<SparseMatrix> {
    let t: Vec<_> = values.iter().enumerate().map(|(i, &v)| Triplet::new(i, i, v)).collect();
    from_triplets(values.len(), values.len(), &t)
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
    let (sym, val) = m.parts();
    if !columns_strictly_sorted(m) {
        // Unsorted or repeated rows: through triplets (duplicates summed).
        let t: Vec<_> = to_triplets(m)
            .into_iter()
            .filter(|x| keep[x.row] && keep[x.col])
            .map(|x| Triplet::new(new_of[x.row], new_of[x.col], x.val))
            .collect();
        return Ok((from_triplets(map.len(), map.len(), &t)?, map));
    }
    // Direct CSC extraction: the map is increasing, so kept rows stay sorted.
    let mut col_ptr = Vec::with_capacity(map.len() + 1);
    let (mut rows, mut vals) = (Vec::new(), Vec::new());
    col_ptr.push(0);
    for &j in &map {
        let range = sym.col_range(j);
        for (p, &i) in range.clone().zip(&sym.row_idx()[range]) {
            if keep[i] {
                rows.push(new_of[i]);
                vals.push(val[p]);
            }
        }
        col_ptr.push(rows.len());
    }
    let k = map.len();
    let symbolic = faer::sparse::SymbolicSparseColMat::new_checked(k, k, col_ptr, None, rows);
    Ok((SparseColMat::new(symbolic, vals), map))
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

    /// Deterministic pseudo-random 64-bit stream for the randomized checks below.
    fn stream(seed: u64) -> impl FnMut() -> u64 {
        let mut g = crate::rng::SplitMix64::new(seed);
        move || g.next_u64()
    }

    #[test]
    fn symmetry_error_matches_a_dense_reference() {
        for seed in 0..40u64 {
            let mut next = stream(seed);
            let n = 1 + (next() % 30) as usize;
            let mut t = Vec::new();
            for _ in 0..(next() % 120) {
                let (i, j) = ((next() % n as u64) as usize, (next() % n as u64) as usize);
                let v = (next() % 7) as f64 - 3.0;
                t.push(Triplet::new(i, j, v));
                // Most entries get a mirror, some an unequal one, some none.
                match next() % 4 {
                    0 => {}
                    1 => t.push(Triplet::new(j, i, v + 0.5)),
                    _ => t.push(Triplet::new(j, i, v)),
                }
            }
            let m = from_triplets(n, n, &t).unwrap();
            let mut d = vec![vec![0.0f64; n]; n];
            for x in to_triplets(&m) {
                d[x.row][x.col] += x.val;
            }
            let want = (0..n * n)
                .map(|e| (d[e / n][e % n] - d[e % n][e / n]).abs())
                .fold(0.0f64, f64::max);
            assert_eq!(symmetry_error(&m), want, "seed {seed}");
        }
        // As many strictly lower as strictly upper entries, none mirrored: the larger lone
        // entry is the upper one, which the lower-triangle pass alone would miss.
        let t = [Triplet::new(2, 0, 1.0), Triplet::new(0, 1, 2.0), Triplet::new(1, 1, 5.0)];
        assert_eq!(symmetry_error(&from_triplets(3, 3, &t).unwrap()), 2.0);
    }

    #[test]
    fn symmetric_pairs_match_triplets_on_many_columns() {
        // Enough columns and duplicates for the parallel column sort to split the work.
        let mut next = stream(7);
        let n = 3000;
        let pairs: Vec<(usize, usize, f64)> = (0..60_000)
            .map(|_| {
                let i = (next() % n as u64) as usize;
                let j = (i + 1 + (next() % 40) as usize) % n;
                (i, j, (next() % 1024) as f64 / 1024.0 - 0.5)
            })
            .collect();
        let diag: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let a = symmetric_from_pairs(n, &pairs, &diag).unwrap();
        let mut t: Vec<_> = diag.iter().enumerate().map(|(i, &d)| Triplet::new(i, i, d)).collect();
        for &(i, j, v) in &pairs {
            t.push(Triplet::new(i, j, v));
            t.push(Triplet::new(j, i, v));
        }
        let b = from_triplets(n, n, &t).unwrap();
        let key = |m: &SparseMatrix| {
            to_triplets(m).into_iter().map(|x| (x.row, x.col, x.val.to_bits())).collect::<Vec<_>>()
        };
        // Dyadic values: every summation order gives the same bits.
        assert_eq!(key(&a), key(&b));
        assert_eq!(symmetry_error(&a), 0.0);
    }

    #[test]
    fn submatrix_keeps_interior() {
        let m = diagonal(&[1.0, 2.0, 3.0]).unwrap();
        let (s, map) = principal_submatrix(&m, &[true, false, true]).unwrap();
        assert_eq!(map, vec![0, 2]);
        assert_eq!(mul_vec(&s, &[1.0, 1.0]).unwrap(), vec![1.0, 3.0]);
    }
}

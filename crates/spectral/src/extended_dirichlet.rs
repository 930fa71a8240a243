//! The extended Dirichlet family (thesis §3.4): `E(t) = t A + (1 − t) S` for real t.
//!
//! `E(0) = S`, `E(1) = A`. For t ∈ [0, 1] it is PSD (a convex combination of PSD matrices); for
//! t < 0 it is indefinite in general: `E(−1) = 2S − A` is the discrete Jacobi operator of
//! minimal surfaces (docs/errata.md §1; the printed t = −2 is wrong).

use crate::error::{Error, Result};
use faer::sparse::Triplet;
use mesh_core::sparse::{SparseMatrix, from_triplets, to_triplets};

/// `t A + (1 − t) S` (entries of both patterns; `A` and `S` must have the same size).
pub fn extended_dirichlet(s: &SparseMatrix, a: &SparseMatrix, t: f64) -> Result<SparseMatrix> {
    if s.nrows() != a.nrows() || s.ncols() != a.ncols() {
        return Err(Error::Shape { what: "A and S sizes", expected: s.nrows(), got: a.nrows() });
    }
    if !t.is_finite() {
        return Err(Error::InvalidParameter {
            name: "t",
            reason: format!("must be finite, got {t}"),
        });
    }
    // A is assembled on S's pattern (a_ij = ⟨N_i, N_j⟩ s_ij): combine the values directly.
    if s.col_ptr() == a.col_ptr() && s.row_idx() == a.row_idx() {
        let mut out = s.clone();
        for (e, &x) in out.val_mut().iter_mut().zip(a.val()) {
            *e = t * x + (1.0 - t) * *e;
        }
        return Ok(out);
    }
    let mut trips: Vec<_> =
        to_triplets(s).into_iter().map(|x| Triplet::new(x.row, x.col, (1.0 - t) * x.val)).collect();
    trips.extend(to_triplets(a).into_iter().map(|x| Triplet::new(x.row, x.col, t * x.val)));
    Ok(from_triplets(s.nrows(), s.ncols(), &trips)?)
}

//! The mass matrix of a generalized eigenproblem `K φ = λ M φ`, diagonal (lumped) or sparse SPD
//! (consistent), and the block products `M X` the solver needs.

use crate::error::{Error, Result};
use crate::sparse::SparseMatrix;
use faer::{MatMut, MatRef};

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
    ///
    /// # Panics
    /// If `x` does not have [`Mass::n`] rows or `out` does not have the shape of `x` (a kernel
    /// of the solver's inner loop; [`Mass::check`] and the solver check user input).
    #[track_caller]
    pub fn apply(&self, x: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        assert_product_shapes("Mass::apply", self.n(), self.n(), x, &out);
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
            Mass::Sparse(m) => crate::sparse::to_triplets(m),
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

/// `out = A x` for a sparse matrix and a block of columns (CSC traversal; every entry of `out`
/// sums its terms in the order of the columns of `A`, so the result does not depend on
/// threads). The columns of `x` are taken eight at a time as rows of 8 values, so `A` is read
/// once per eight columns and each scattered update touches one cache line. With faer's global
/// parallelism at two or more threads and at least 8 columns, the two halves of the block run
/// side by side (each column is computed exactly as on one thread).
///
/// # Panics
/// If `x` does not have as many rows as `A` has columns, or `out` is not `A.nrows() × x.ncols()`.
#[track_caller]
pub fn sparse_apply(a: &SparseMatrix, x: MatRef<'_, f64>, out: MatMut<'_, f64>) {
    assert_product_shapes("sparse_apply", a.nrows(), a.ncols(), x, &out);
    sparse_apply_on(a, x, out, faer::get_global_parallelism().degree() >= 2);
}

/// [`sparse_apply`] with the thread choice given. The split point depends on the column count
/// only (at a multiple of 8 from 16 columns on, so both halves keep whole groups; in the middle
/// below), and each half is the same computation on either thread count.
fn sparse_apply_on(a: &SparseMatrix, x: MatRef<'_, f64>, out: MatMut<'_, f64>, threads: bool) {
    let nc = x.ncols();
    let half = if nc >= 2 * APPLY_GROUP {
        ((nc / 2).div_ceil(APPLY_GROUP) * APPLY_GROUP).min(nc)
    } else {
        nc / 2
    };
    let (left, right) = out.split_at_col_mut(half);
    super::side_by_side(
        threads && nc >= APPLY_GROUP,
        || sparse_apply_seq(a, x.subcols(0, half), left),
        || sparse_apply_seq(a, x.subcols(half, nc - half), right),
    );
}

/// Assert that `out = A x` is well formed for an `nrows × ncols` operator `A`.
#[track_caller]
fn assert_product_shapes(
    what: &str,
    nrows: usize,
    ncols: usize,
    x: MatRef<'_, f64>,
    out: &MatMut<'_, f64>,
) {
    assert!(
        x.nrows() == ncols && out.nrows() == nrows && out.ncols() == x.ncols(),
        "{what}: a {nrows} × {ncols} operator cannot map a {} × {} block into {} × {}",
        x.nrows(),
        x.ncols(),
        out.nrows(),
        out.ncols()
    );
}

/// Columns of `x` per pass over `A` in [`sparse_apply`] (one cache line of each row).
const APPLY_GROUP: usize = 8;

fn sparse_apply_seq(a: &SparseMatrix, x: MatRef<'_, f64>, out: MatMut<'_, f64>) {
    let mut out = out;
    let nc = x.ncols();
    let mut c0 = 0;
    while c0 < nc {
        let g = (nc - c0).min(APPLY_GROUP);
        apply_group(a, x.subcols(c0, g), out.as_mut().subcols_mut(c0, g));
        c0 += g;
    }
}

/// `out = A x` for at most [`APPLY_GROUP`] columns, through rows of 8 values (zero padded).
fn apply_group(a: &SparseMatrix, x: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
    let g = x.ncols();
    let (sym, val) = a.parts();
    let rows = sym.row_idx();
    let xcols: Vec<&[f64]> = (0..g).map(|l| col(x, l)).collect();
    let xs: Vec<[f64; APPLY_GROUP]> = (0..x.nrows())
        .map(|j| std::array::from_fn(|l| if l < g { xcols[l][j] } else { 0.0 }))
        .collect();
    // Zeroed by writing, not by `vec!` (calloc): the scatter reads each row before writing it,
    // and a calloc'd page read first maps the shared zero page, so its first write takes a
    // second fault and a TLB shootdown on the other core (20 columns of the 84k-dof shell's K:
    // 50 → 27 ms).
    let mut acc: Vec<[f64; APPLY_GROUP]> = Vec::with_capacity(a.nrows());
    acc.resize(a.nrows(), [0.0; APPLY_GROUP]);
    for (j, xj) in xs.iter().enumerate() {
        if xj.iter().all(|&v| v == 0.0) {
            continue;
        }
        let r = sym.col_range(j);
        for (&i, &v) in rows[r.clone()].iter().zip(&val[r]) {
            let o = &mut acc[i];
            for l in 0..APPLY_GROUP {
                o[l] += v * xj[l];
            }
        }
    }
    for l in 0..g {
        let oc = col_mut(out.as_mut(), l);
        for (o, a) in oc.iter_mut().zip(&acc) {
            *o = a[l];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use faer::Mat;

    #[test]
    #[should_panic(expected = "Mass::apply: a 3 × 3 operator cannot map a 2 × 1 block")]
    fn mass_apply_panics_on_a_short_block() {
        let d = [1.0, 2.0, 3.0];
        let (x, mut out) = (Mat::<f64>::zeros(2, 1), Mat::<f64>::zeros(3, 1));
        Mass::Diagonal(&d).apply(x.as_ref(), out.as_mut());
    }

    #[test]
    #[should_panic(expected = "sparse_apply: a 2 × 3 operator cannot map a 3 × 2 block into 2 × 1")]
    fn sparse_apply_panics_on_a_narrow_output() {
        let t = [faer::sparse::Triplet::new(0, 2, 1.0)];
        let a = crate::sparse::from_triplets(2, 3, &t).unwrap();
        let (x, mut out) = (Mat::<f64>::zeros(3, 2), Mat::<f64>::zeros(2, 1));
        sparse_apply(&a, x.as_ref(), out.as_mut());
    }

    /// The grouped product (rows of 8 values, 8 columns per pass over `A`) against one column at
    /// a time skipping zero entries of `x` (the previous code): equal bits, for column counts
    /// below, at and past one group, with zero rows of `x`, on one and two threads, on a
    /// non-symmetric pattern.
    #[test]
    fn grouped_sparse_product_matches_column_at_a_time() {
        let mut rng = SplitMix64::new(11);
        let (nr, nc) = (37, 29);
        let mut t = Vec::new();
        for j in 0..nc {
            for i in 0..nr {
                if (i * 7 + j * 3) % 5 == 0 {
                    t.push(faer::sparse::Triplet::new(i, j, rng.next_signed()));
                }
            }
        }
        let a = crate::sparse::from_triplets(nr, nc, &t).unwrap();
        let (sym, val) = a.parts();
        for cols in [1, 7, 8, 11, 16, 21] {
            // Rows 0..5 of x are zero in every column and row 6 in some: the group-level skip.
            let x = Mat::<f64>::from_fn(nc, cols, |j, l| match j {
                0..=4 => 0.0,
                6 if l % 2 == 0 => 0.0,
                _ => rng.next_signed(),
            });
            for threads in [false, true] {
                let mut out = Mat::<f64>::zeros(nr, cols);
                sparse_apply_on(&a, x.as_ref(), out.as_mut(), threads);
                for l in 0..cols {
                    let mut want = vec![0.0f64; nr];
                    for j in 0..nc {
                        if x[(j, l)] == 0.0 {
                            continue;
                        }
                        for p in sym.col_range(j) {
                            want[sym.row_idx()[p]] += val[p] * x[(j, l)];
                        }
                    }
                    for i in 0..nr {
                        let got = out[(i, l)].to_bits();
                        assert_eq!(got, want[i].to_bits(), "row {i}, column {l} of {cols}");
                    }
                }
            }
        }
    }
}

//! Factorisations of the shifted matrix `K − σM`: sparse Cholesky for the shift-and-invert
//! operator, and a sparse LDLᵀ whose negative pivots count the eigenvalues below σ (Sylvester's
//! law of inertia).

use super::mass::Mass;
use crate::error::{Error, Result};
use faer::Side;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::Triplet;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use mesh_core::sparse::{SparseMatrix, from_triplets, to_triplets};

/// `K − σM` assembled as a sparse matrix.
pub fn shifted(k: &SparseMatrix, m: &Mass<'_>, sigma: f64) -> Result<SparseMatrix> {
    let mut t = to_triplets(k);
    t.extend(m.triplets().into_iter().map(|x| Triplet::new(x.row, x.col, -sigma * x.val)));
    Ok(from_triplets(k.nrows(), k.ncols(), &t)?)
}

/// Sparse Cholesky `K − σM = LLᵀ` (AMD ordering, simplicial or supernodal chosen by faer).
/// `Ok(None)` when the matrix is not positive definite (σ is not below the spectrum).
pub fn cholesky(a: &SparseMatrix) -> Result<Option<Llt<usize, f64>>> {
    let sym = SymbolicLlt::try_new(a.symbolic(), Side::Lower)
        .map_err(|e| Error::Factorization { what: "K − σM (symbolic)".into(), reason: format!("{e:?}") })?;
    match Llt::try_new_with_symbolic(sym, a.as_ref(), Side::Lower) {
        Ok(l) => Ok(Some(l)),
        Err(faer::sparse::linalg::LltError::Numeric(_)) => Ok(None),
        Err(e) => Err(Error::Factorization { what: "K − σM".into(), reason: format!("{e:?}") }),
    }
}

/// Number of negative pivots of a sparse LDLᵀ of the symmetric matrix `a` (no pivoting, AMD
/// ordering, simplicial). By Sylvester's law of inertia, for `a = K − τM` with `M` SPD this is the
/// number of eigenvalues of `K φ = λ M φ` below τ. Also returns the number of pivots whose
/// magnitude is below `1e-13 · max|pivot|` (a near-singular probe: move τ).
pub fn negative_pivots(a: &SparseMatrix) -> Result<(usize, usize)> {
    let n = a.nrows();
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
        ..Default::default()
    };
    let fail = |e: String| Error::Factorization { what: "K − τM (LDLᵀ)".into(), reason: e };
    let sym = factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)
        .map_err(|e| fail(format!("{e:?}")))?;
    let mut lval = vec![0.0f64; sym.len_val()];
    let par = faer::get_global_parallelism();
    let mut mem = MemBuffer::new(StackReq::any_of(&[sym.factorize_numeric_ldlt_scratch::<f64>(par, Default::default())]));
    sym.factorize_numeric_ldlt(
        &mut lval,
        a.as_ref(),
        Side::Lower,
        LdltRegularization::default(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| fail(format!("{e:?}")))?;
    let SymbolicCholeskyRaw::Simplicial(s) = sym.raw() else {
        return Err(fail("expected a simplicial factorisation".into()));
    };
    let d: Vec<f64> = (0..n).map(|j| lval[s.col_ptr()[j]]).collect();
    let dmax = d.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    let neg = d.iter().filter(|&&x| x < 0.0).count();
    let tiny = d.iter().filter(|&&x| x.abs() <= 1e-13 * dmax).count();
    Ok((neg, tiny))
}

/// A sparse LDLᵀ factorisation of a symmetric, possibly indefinite `K − σM` (AMD ordering,
/// supernodal or simplicial as faer chooses, no pivoting), used as the shift-and-invert solver
/// inside the spectrum. Without pivoting the factorisation can be inaccurate when a pivot is
/// tiny; the eigensolver's residual check catches that.
pub struct Ldlt {
    symbolic: faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    values: Vec<f64>,
    matrix: SparseMatrix,
}

impl Ldlt {
    /// Factorise `a`.
    pub fn new(a: &SparseMatrix) -> Result<Ldlt> {
        let fail = |e: String| Error::Factorization { what: "K − σM (LDLᵀ)".into(), reason: e };
        let symbolic = factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, Default::default())
            .map_err(|e| fail(format!("{e:?}")))?;
        let mut values = vec![0.0f64; symbolic.len_val()];
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::new(symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()));
        symbolic
            .factorize_numeric_ldlt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                LdltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| fail(format!("{e:?}")))?;
        Ok(Ldlt { symbolic, values, matrix: a.clone() })
    }

    fn raw_solve(&self, rhs: faer::MatMut<'_, f64>) {
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), par));
        faer::sparse::linalg::cholesky::LdltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            faer::Conj::No,
            rhs,
            par,
            MemStack::new(&mut mem),
        );
    }

    /// Solve `(K − σM) X = B` in place for a block of right-hand sides, with one step of
    /// iterative refinement (`X += LDLᵀ⁻¹ (B − (K − σM) X)`): without pivoting, the factor of an
    /// indefinite matrix can lose digits to element growth, and a Lanczos run on an inexact
    /// operator stagnates above its tolerance (measured: unrefined relative residuals 1e-12 to
    /// 8e-11 on a 122k-unknown grid Laplacian, and a slice that never converged). One step
    /// restores working accuracy for moderate growth at the cost of one more solve and one sparse
    /// product.
    pub fn solve_in_place(&self, rhs: faer::MatMut<'_, f64>) {
        let mut rhs = rhs;
        let b = rhs.to_owned();
        self.raw_solve(rhs.as_mut());
        let mut r = faer::Mat::<f64>::zeros(b.nrows(), b.ncols());
        super::mass::sparse_apply(&self.matrix, rhs.as_ref(), r.as_mut());
        for j in 0..b.ncols() {
            for i in 0..b.nrows() {
                r[(i, j)] = b[(i, j)] - r[(i, j)];
            }
        }
        self.raw_solve(r.as_mut());
        for j in 0..b.ncols() {
            for i in 0..b.nrows() {
                rhs[(i, j)] += r[(i, j)];
            }
        }
    }
}

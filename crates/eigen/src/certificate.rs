//! The speculative inertia certificate: the LDLᵀ count of eigenvalues below τ computed on a
//! second thread while Lanczos is still converging.
//!
//! The certificate of completeness (module docs of [`super`], step 4) is a second sparse
//! factorisation, as expensive as the first. Its τ is only known once the Ritz values have settled,
//! but it need not be the final midpoint: **any** τ certifies the computed set if the number of
//! eigenvalues below τ (Sylvester's law of inertia) equals the number of computed eigenvalues below
//! τ and τ lies above the last returned one. So at the first Rayleigh–Ritz step where the returned
//! set and the next pair have relative residuals below [`SETTLED`] (Ritz values then within a few
//! 10⁻³ θ² / gap: error ≈ residual² / gap), τ is placed in that gap and the count starts on a
//! scoped thread (one thread, `Par::Seq`). Thick-restart Ritz values of the shift-inverted
//! operator from below the spectrum only decrease toward the eigenvalues, so the last returned
//! eigenvalue stays below τ; the final check in `solve_lanczos` verifies both conditions, and
//! falls back to a count at the final midpoint when the guess does not certify.
//!
//! Used only when faer's global parallelism has at least two threads; the answer does not depend
//! on whether it ran (a certificate either holds or the fallback decides).

use super::factor::{Analysis, count_below_on, shifted};
use super::mass::Mass;
use crate::error::{Error, Result};
use crate::sparse::SparseMatrix;
use faer::Par;
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::thread::{Scope, ScopedJoinHandle};
use std::time::Instant;

/// Relative Ritz residual `‖r_i‖/θ_i` (not floored; see [`super::lanczos`]'s observer) below
/// which the Ritz values around the gap are trusted for τ: small enough that the guess
/// certifies, large enough that the count starts early and overlaps Lanczos (the rules tried on
/// the two 20-mode benchmarks: docs/spectral.md). With a rigid kernel and a shift just below it,
/// the convergence test's floor (10⁻³ θ_max) hides how far the other pairs are from converged. A
/// guess that misses only costs the fallback count; `solve_lanczos` checks every guess.
pub(super) const SETTLED: f64 = 0.06;

/// A count running on its own thread.
pub(super) struct Speculative<'scope> {
    tau: f64,
    handle: ScopedJoinHandle<'scope, Result<(usize, f64)>>,
}

/// A finished speculative certificate that holds for the final values.
pub(super) struct Certified {
    /// Where the count was taken.
    pub tau: f64,
    /// Eigenvalues below τ by inertia.
    pub count: usize,
    /// Thread time of the factorisation.
    pub seconds: f64,
    /// Time the caller waited for it after Lanczos had finished.
    pub waited: f64,
}

/// The pencil `(K, M)` a count is taken on, and the flag that tells Lanczos, while set, that
/// the counting thread holds the second core.
pub(super) struct Pencil<'env> {
    pub k_mat: &'env SparseMatrix,
    pub m: &'env Mass<'env>,
    pub busy: &'env AtomicBool,
}

/// Start the count if the Ritz values (`values` ascending, `rel` their relative residuals) have
/// settled around the gap after the first `r`; `None` when they have not yet.
pub(super) fn speculate<'scope, 'env>(
    scope: &'scope Scope<'scope, 'env>,
    pencil: &Pencil<'env>,
    analysis: &Analysis,
    values: &[f64],
    rel: &[f64],
    r: usize,
) -> Option<Speculative<'scope>> {
    let Pencil { k_mat, m, busy } = *pencil;
    if r == 0 || r >= values.len() || !rel[..=r].iter().all(|&x| x <= SETTLED) {
        return None;
    }
    let tau = 0.5 * (values[r - 1] + values[r]);
    let analysis = analysis.clone();
    busy.store(true, AtomicOrdering::Relaxed);
    let handle = scope.spawn(move || {
        let t = Instant::now();
        let count = shifted(k_mat, m, tau).and_then(|a| count_below_on(&a, &analysis, Par::Seq));
        busy.store(false, AtomicOrdering::Relaxed);
        Ok((count?, t.elapsed().as_secs_f64()))
    });
    Some(Speculative { tau, handle })
}

impl Speculative<'_> {
    /// Wait for the count; `Some` when it certifies the final `values` (ascending, the first
    /// `r` returned): τ above the last returned value and as many computed values below τ as
    /// the inertia count.
    pub(super) fn finish(self, values: &[f64], r: usize) -> Result<Option<Certified>> {
        let t = Instant::now();
        let joined = self.handle.join();
        let waited = t.elapsed().as_secs_f64();
        let (count, seconds) = match joined.map_err(|_| Error::Factorization {
            what: "speculative inertia count".into(),
            reason: "the counting thread panicked".into(),
        })? {
            Ok(x) => x,
            // A τ too close to an eigenvalue can break the unpivoted LDLᵀ
            // (`Error::UnreliableFactor`): the guess only loses, to the count at the final
            // midpoint.
            Err(_) => return Ok(None),
        };
        let below = values.iter().filter(|&&l| l < self.tau).count();
        let holds = r > 0 && values[r - 1] < self.tau && below == count;
        Ok(holds.then_some(Certified { tau: self.tau, count, seconds, waited }))
    }
}

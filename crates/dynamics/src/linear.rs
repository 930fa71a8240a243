//! The linearised model and its vibration modes (thesis §2.2.3–2.2.4): at a base state `x_b`,
//! `G = dV(x_b)`, `K = d²V(x_b)`, `M`; the decoupled system `λ_i M φ_i = K φ_i` with
//! M-orthonormal `Φ`, `Λ = diag(λ_i)` and `g = ΦᵀG`. Constraints enter through the subspace
//! `P` ([`crate::constraints`]): the problem solved is `PᵀKP y = λ PᵀMP y`, `φ = P y`.

use crate::constraints::Subspace;
use crate::error::{Error, Result};
use crate::kernel::{KernelOptions, kernel_dim, kernel_dim_complete, spectral_scale};
use crate::model::MeshModel;
use eigen::{EigenOptions, Mass, lowest_eigenpairs_with_progress};
use mesh_core::sparse::SparseMatrix;
use mesh_core::{NoProgress, Progress};
use std::time::Instant;

/// Options of [`linearise`].
#[derive(Debug, Clone)]
pub struct LinearOptions {
    /// Number of modes wanted (the solver may return a whole cluster, so possibly more).
    pub k: usize,
    /// The kernel decision ([`crate::kernel::kernel_dim`]: the relative gap after the values
    /// of smallest magnitude, with the spectral scale `s = max_i |K_ii| / M_ii`). An absolute
    /// threshold `c · s` fails on graded meshes: the computed kernel values are rounding noise
    /// of size `ε · λ_max`, and `λ_max` is set by the smallest elements.
    pub kernel: KernelOptions,
    /// When every computed eigenvalue lies within the kernel cap (`k` at most the kernel
    /// dimension, e.g. `k ≤ 6` on a free body), the gap cannot be seen: `true` (default)
    /// repeats the solve with twice as many pairs until a value above the cap appears (see
    /// [`decouple`]); `false` keeps the first solve and counts all its values as kernel (a lower
    /// bound) — for callers that only want the `k` lowest modes, like the per-pose modes of
    /// Algorithm 2.
    pub kernel_extend: bool,
    /// Eigensolver options.
    pub eigen: EigenOptions,
    /// At a rest state `K` is positive semi-definite, so any σ < 0 lies below the spectrum. The
    /// automatic shift starts at `σ = −10⁻⁴ tr K / tr M`, far below the lowest non-rigid modes of
    /// a stiff membrane, and Lanczos then needs over three times the solves (28k-vertex torus
    /// shell: 672 against 200). `Some(c)` uses `σ = −c · tr K / tr M` at rest states (default
    /// `c = 10⁻⁸`: the computed kernel eigenvalues are about `10⁻¹⁷ tr K / tr M`, so `K − σM`
    /// stays definite); a failed factorisation falls back to the automatic shift. `None`: always
    /// the solver's own choice ([`LinearOptions::eigen`]).
    pub rest_shift: Option<f64>,
}

impl Default for LinearOptions {
    fn default() -> Self {
        LinearOptions {
            k: 20,
            kernel: KernelOptions::default(),
            kernel_extend: true,
            eigen: EigenOptions::default(),
            rest_shift: Some(1e-8),
        }
    }
}

/// Where the preprocessing time went (seconds).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    /// Gradient and Hessian assembly (and constraint projection).
    pub assembly: f64,
    /// The eigensolve.
    pub eigensolve: f64,
    /// Total preprocessing time.
    pub total: f64,
}

/// The linearised, decoupled model: what the animation issues consume (serde).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct LinearModel {
    /// Full coordinates of the state.
    pub n_full: usize,
    /// Free coordinates after constraints.
    pub dofs: usize,
    /// The base state `x_b` (full coordinates).
    pub base: Vec<f64>,
    /// `G = dV(x_b)`, full coordinates.
    pub gradient: Vec<f64>,
    /// Eigenvalues `λ_i`, ascending.
    pub eigenvalues: Vec<f64>,
    /// Modes `φ_i` in full coordinates (`P y_i`), M-orthonormal, deterministic sign.
    pub modes: Vec<Vec<f64>>,
    /// `g_i = φ_iᵀ G`.
    pub modal_gradient: Vec<f64>,
    /// Number of kernel eigenvalues (rigid motions, zero up to rounding) among those computed,
    /// decided by the relative spectral gap ([`crate::kernel::kernel_dim`],
    /// [`LinearOptions::kernel`]); on the dense path of a complete spectrum
    /// ([`crate::kernel::kernel_dim_complete`]).
    pub kernel_dim: usize,
    /// Per-pair backward errors reported by the solver (empty on the dense path).
    pub residuals: Vec<f64>,
    /// Eigensolver restarts (0 on the dense path).
    pub iterations: usize,
    /// The preprocessing cost.
    pub timing: Timing,
}

impl LinearModel {
    /// `x = x_b + Σ_i q_i φ_i`.
    pub fn state(&self, q: &[f64]) -> Vec<f64> {
        let mut x = self.base.clone();
        for (qi, phi) in q.iter().zip(&self.modes) {
            x.iter_mut().zip(phi).for_each(|(a, b)| *a += qi * b);
        }
        x
    }

    /// Keep only the `k` lowest modes: `eigenvalues`, `modes`, `modal_gradient` and `residuals`
    /// are cut to their first `k` entries (nothing changes when there are at most `k`). Exactly
    /// `k` are kept, even when that splits a cluster of equal eigenvalues. `kernel_dim`,
    /// `iterations` and `timing` describe the solve and are kept as they are, so `kernel_dim`
    /// can exceed the number of modes left.
    pub fn truncate(&mut self, k: usize) {
        self.eigenvalues.truncate(k);
        self.modes.truncate(k);
        self.modal_gradient.truncate(k);
        self.residuals.truncate(k);
    }

    /// Serialise to JSON.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string(self)
            .map_err(|e| Error::InvalidParameter { name: "model", reason: e.to_string() })
    }
}

/// Eigensolver options with the rest shift of [`LinearOptions::rest_shift`], if it applies.
fn rest_shift(k: &SparseMatrix, m: &Mass<'_>, opts: &LinearOptions) -> Option<EigenOptions> {
    let c = opts.rest_shift?;
    if !matches!(opts.eigen.shift, eigen::Shift::Auto) {
        return None;
    }
    let kd: f64 = eigen::diagonal_of(k).iter().sum();
    let md: f64 = match m {
        Mass::Diagonal(d) => d.iter().sum(),
        Mass::Sparse(s) => eigen::diagonal_of(s).iter().sum(),
    };
    let s = kd / md;
    (s.is_finite() && s > 0.0).then(|| opts.eigen.clone().with_shift(eigen::Shift::Below(-c * s)))
}

/// Solve `K y = λ M y` (constrained coordinates) and assemble the [`LinearModel`].
///
/// The kernel is decided by [`crate::kernel::kernel_dim`] on the computed values, which needs
/// a value after the kernel: when every computed value lies within the kernel cap
/// (`max_relative · s`, e.g. `k ≤ 6` on a free body) and [`LinearOptions::kernel_extend`] is
/// set, the solve is repeated with twice as many pairs (up to `dim P − 1`) until a value above
/// the cap appears, and the result is cut back to as many pairs as the first solve returned
/// (`kernel_dim` is kept, so it can exceed them). Values that remain all within the cap are all
/// counted as kernel.
#[allow(clippy::too_many_arguments)]
pub fn decouple(
    k_c: &SparseMatrix,
    m_c: Mass<'_>,
    subspace: &Subspace,
    base: Vec<f64>,
    gradient: Vec<f64>,
    opts: &LinearOptions,
    start: Instant,
    assembly: f64,
    at_rest: bool,
    progress: &dyn Progress,
) -> Result<LinearModel> {
    let te = Instant::now();
    let most = subspace.dim().saturating_sub(1).max(1);
    let shifted = rest_shift(k_c, &m_c, opts).filter(|_| at_rest);
    let solve = |k: usize| -> Result<eigen::EigenInfo> {
        Ok(match &shifted {
            Some(eigen) => match lowest_eigenpairs_with_progress(k_c, m_c, k, eigen, progress) {
                Err(eigen::Error::NoShift { .. }) => {
                    lowest_eigenpairs_with_progress(k_c, m_c, k, &opts.eigen, progress)?
                }
                r => r?,
            },
            None => lowest_eigenpairs_with_progress(k_c, m_c, k, &opts.eigen, progress)?,
        })
    };
    let mut k = opts.k.min(most).max(1);
    let mut info = solve(k)?;
    let returned = info.values.len();
    let s = spectral_scale(k_c, &m_c);
    let cap = opts.kernel.max_relative * s;
    while opts.kernel_extend && k < most && info.values.iter().all(|l| l.abs() <= cap) {
        k = (2 * k).min(most);
        info = solve(k)?;
    }
    // After the loop, values all within the cap mean every pair but at most one was computed
    // without finding a value above the cap (or no extension was wanted): everything computed
    // is kernel.
    let decision =
        if info.values.len() >= subspace.dim() || info.values.iter().all(|l| l.abs() <= cap) {
            kernel_dim_complete(&info.values, s, &opts.kernel)?
        } else {
            kernel_dim(&info.values, s, &opts.kernel)?
        };
    let kernel_dim = decision.dim;
    // Cut back to the first solve's pairs (the columns beyond are not read below).
    info.values.truncate(returned);
    info.residuals.truncate(returned);
    let eigensolve = te.elapsed().as_secs_f64();
    let gc = subspace.restrict(&gradient)?;
    let r = info.values.len();
    let mut modes = Vec::with_capacity(r);
    let mut g = Vec::with_capacity(r);
    for j in 0..r {
        let y: Vec<f64> = (0..subspace.dim()).map(|i| info.vectors[(i, j)]).collect();
        g.push(y.iter().zip(&gc).map(|(a, b)| a * b).sum());
        modes.push(subspace.expand(&y)?);
    }
    Ok(LinearModel {
        n_full: subspace.n_full,
        dofs: subspace.dim(),
        base,
        gradient,
        eigenvalues: info.values,
        modes,
        modal_gradient: g,
        kernel_dim,
        residuals: info.residuals,
        iterations: info.iterations,
        timing: Timing { assembly, eigensolve, total: start.elapsed().as_secs_f64() },
    })
}

/// The linearised model of a mesh model at `base` (Lemma 1 fast path when `base` is the rest
/// state, bit for bit), constrained to `subspace`.
pub fn linearise(
    model: &MeshModel,
    base: &[f64],
    subspace: &Subspace,
    opts: &LinearOptions,
) -> Result<LinearModel> {
    linearise_with_progress(model, base, subspace, opts, &NoProgress)
}

/// [`linearise`], reporting stage `"hessian"` (0 of 1, then 1 of 1 when `G` and `K` are
/// assembled) and then the eigensolver's `"eigenpairs"` (converged of wanted).
pub fn linearise_with_progress(
    model: &MeshModel,
    base: &[f64],
    subspace: &Subspace,
    opts: &LinearOptions,
    progress: &dyn Progress,
) -> Result<LinearModel> {
    let start = Instant::now();
    progress.report("hessian", 0, 1);
    if subspace.n_full != model.rest.len() {
        return Err(Error::Shape {
            what: "constraint subspace".into(),
            expected: model.rest.len(),
            got: subspace.n_full,
        });
    }
    let at_rest = base == model.rest.as_slice();
    let (gradient, k) = if at_rest {
        model.potential.rest_gradient_and_hessian(base)?
    } else {
        (model.potential.gradient(base)?, model.potential.hessian(base)?)
    };
    // P = I: K itself (the copy of an 84k-dof shell Hessian cost 0.05 s).
    let k_c = if subspace.is_identity() { k } else { subspace.project(&k)? };
    let m_c = subspace.project_diagonal(&model.mass)?;
    let assembly = start.elapsed().as_secs_f64();
    progress.report("hessian", 1, 1);
    decouple(
        &k_c,
        Mass::Diagonal(&m_c),
        subspace,
        base.to_vec(),
        gradient,
        opts,
        start,
        assembly,
        at_rest,
        progress,
    )
}

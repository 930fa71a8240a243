//! The preprocess of Algorithm 1 (thesis §2.6) in the full space or in the reduced space of
//! Algorithm 2 (§2.7): the decoupled model `(Λ, Φ, g)` with `x = x_b + Φ ω`.
//!
//! * **Full** — the constrained coordinates `x = x̂ + P y` (`P` the `dynamics` constraint
//!   subspace), the dense eigenproblem `PᵀKP y = λ PᵀMP y`, all `r = dim P` modes, `Φ = P Y`,
//!   `x_b = x̂`, `g = ΦᵀG`. Dense, so `r ≤` [`FULL_MAX_DIM`] (an `O(r³)` solve and an `n × r`
//!   basis).
//! * **Reduced** — Algorithm 2 (`dynamics::reduction::reduced_space`): `S = {x_i − x_b} ∪ {the
//!   k lowest modes of d²E(x_i, x_i)}`, every eigensolve in the constraint subspace (a
//!   [`PoseModes`] implementation builds the energy with rest state `x_i` and solves in `P`:
//!   [`ShellPoseModes`], [`StvkPoseModes`], [`RodPoseModes`], [`LuxoPoseModes`]), `S`
//!   M-orthonormalised by an SVD to `V` (lumped `M`, or the Cholesky factor of a chain's dense
//!   `M`); then (§2.7.1, eq. 2.35–2.36) `M_r = VᵀMV`,
//!   `K_r = VᵀKV`, `G_r = Vᵀ(G + K(x_b − x̂))` (the linear force at `x_b`; `= VᵀG` when
//!   `x_b = x̂`), decoupled densely: `K_r C = M_r C Λ`, `Φ = V C`.
//!
//! In both cases `Φ` is M-orthonormal and lies in `range P`, so the interaction phase works
//! with the mode coordinates `ω = Φᵀ M (x − x_b)` alone and a fixed vertex never moves.

use crate::error::{Error, Result, check_finite, check_len};
use crate::model::{LinearisedModel, MassMatrix};
use dynamics::chain::Rod;
use dynamics::constraints::Subspace;
use dynamics::kernel::{KernelDecision, KernelOptions, kernel_dim_complete, spectral_scale};
use dynamics::linear::{LinearOptions, linearise_with_progress};
use dynamics::luxo::Luxo;
use dynamics::model::MeshModel;
use dynamics::reduction::{Metric, ReducedSpace, ReductionOptions, reduced_space_with_metric};
use dynamics::shell::ShellParams;
use dynamics::stvk::StvkParams;
use eigen::{Mass, Progress};
use faer::Mat;
use mesh_core::{TetMesh, TriMesh, Vec3};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Largest number of free coordinates of a [`Space::Full`] preprocess (the dense eigensolve
/// costs `O(r³)`: about 3 s at `r = 2000` on one core; the thesis' full-space block has 1350).
pub const FULL_MAX_DIM: usize = 2000;

/// Format version written by [`DecoupledModel::to_json`].
pub const FORMAT_VERSION: u32 = 1;

/// Which space the animation lives in.
#[derive(Debug, Clone)]
pub enum Space {
    /// All modes of the constrained coordinates (dense; small models).
    Full,
    /// The reduced space of Algorithm 2.
    Reduced(ReducedSpec),
}

/// The data of Algorithm 2 (thesis §2.7.2).
#[derive(Debug, Clone)]
pub struct ReducedSpec {
    /// The poses `x_i` (full coordinates; normally the keyframe poses).
    pub poses: Vec<Vec<f64>>,
    /// The base point `x_b` (default: the linearisation state `x̂`).
    pub base: Option<Vec<f64>>,
    /// `k`: vibration modes per pose (thesis: 5 to 30).
    pub modes_per_keyframe: usize,
    /// Further directions for `V` without modes of their own: the prescribed velocities and
    /// accelerations of the keyframes, so that `Φᵀ M v` loses nothing of them and a joint
    /// between two pieces keeps its velocity exactly (C¹) in both spaces. Projected onto the
    /// constraint subspace first.
    pub directions: Vec<Vec<f64>>,
    /// Relative singular-value threshold of the orthonormalisation (default `10⁻⁸`, see
    /// `dynamics::reduction`).
    pub rank_tol: f64,
}

impl ReducedSpec {
    /// Poses and `k`, base point `x̂`, default rank tolerance.
    pub fn new(poses: Vec<Vec<f64>>, modes_per_keyframe: usize) -> Self {
        ReducedSpec {
            poses,
            base: None,
            directions: Vec::new(),
            modes_per_keyframe,
            rank_tol: ReductionOptions::default().rank_tol,
        }
    }
}

/// The `k` lowest vibration modes of the deformation energy `E(x_i, ·)` whose rest state is
/// the pose `x_i` (Algorithm 2: `λ M(x_i) Φ = d²E(x_i, x_i) Φ`), computed **in the constraint
/// subspace** (modes in full coordinates, `Φ = P Y`).
pub trait PoseModes {
    /// Modes of pose `index` (at most `k` are used).
    fn modes(
        &self,
        index: usize,
        pose: &[f64],
        subspace: &Subspace,
        k: usize,
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<f64>>>;
}

fn points(pose: &[f64]) -> Vec<Vec3> {
    pose.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
}

/// The `k` lowest modes of a mesh model at its rest state, in `subspace` (`dynamics::linear`;
/// no extra pairs for a kernel decision, which Algorithm 2 does not need).
fn lowest(
    model: &MeshModel,
    subspace: &Subspace,
    k: usize,
    opts: &LinearOptions,
    progress: &dyn Progress,
) -> Result<Vec<Vec<f64>>> {
    if k == 0 {
        return Ok(Vec::new());
    }
    let o = LinearOptions { k, kernel_extend: false, ..opts.clone() };
    let mut modes = linearise_with_progress(model, &model.rest, subspace, &o, progress)?.modes;
    modes.truncate(k);
    Ok(modes)
}

/// The one code path of the mesh [`PoseModes`] (Algorithm 2 for [`ShellPoseModes`] and
/// [`StvkPoseModes`]): check the pose length, rebuild the model on the pose's positions
/// (`build`: the mesh with those positions and the material, no gravity — the deformation
/// energy `E(x_i, ·)`), and take its `k` lowest rest-state modes in `subspace`.
fn mesh_pose_modes(
    n_vertices: usize,
    pose: &[f64],
    build: impl FnOnce(Vec<Vec3>) -> Result<MeshModel>,
    subspace: &Subspace,
    k: usize,
    opts: &LinearOptions,
    progress: &dyn Progress,
) -> Result<Vec<Vec<f64>>> {
    check_len(|| "pose".into(), 3 * n_vertices, pose.len())?;
    let model = build(points(pose))?;
    lowest(&model, subspace, k, opts, progress)
}

/// [`PoseModes`] of a discrete shell: the shell rebuilt on the pose (its rest state), rest
/// Hessian by Lemma 1, the lowest modes by `dynamics::linear`.
#[derive(Debug, Clone)]
pub struct ShellPoseModes<'a> {
    /// The mesh (connectivity; its positions are replaced by each pose).
    pub mesh: &'a TriMesh,
    /// Material.
    pub params: ShellParams,
    /// Eigensolver options (`k` is set per call).
    pub options: LinearOptions,
}

/// The eigensolver options of Algorithm 2's per-pose modes: `dynamics::linear`'s defaults
/// without the LDLᵀ inertia certificate, and with one [`eigen::AnalysisCache`] for all poses.
/// The modes only add directions to the span `V` (a mode missed below would change the space,
/// not the correctness of the animation in it), and the certificate is a second factorisation
/// per pose: on one thread it took 1.0 of the 4.1 s of a 27k-vertex pose solve. Every pose has
/// the mesh's pattern, so its ordering and symbolic analysis (0.25 s there) are computed once
/// (`docs/spacetime.md`, "Benchmarks").
pub fn pose_mode_options() -> LinearOptions {
    let eigen = eigen::EigenOptions::default()
        .with_certify(false)
        .with_analysis_cache(std::sync::Arc::new(eigen::AnalysisCache::new()));
    LinearOptions { eigen, ..Default::default() }
}

impl<'a> ShellPoseModes<'a> {
    /// The per-pose modes of `mesh` with `params` and [`pose_mode_options`].
    pub fn new(mesh: &'a TriMesh, params: ShellParams) -> Self {
        ShellPoseModes { mesh, params, options: pose_mode_options() }
    }
}

impl<'a> StvkPoseModes<'a> {
    /// The per-pose modes of `mesh` with `params` and [`pose_mode_options`].
    pub fn new(mesh: &'a TetMesh, params: StvkParams) -> Self {
        StvkPoseModes { mesh, params, options: pose_mode_options() }
    }
}

impl PoseModes for ShellPoseModes<'_> {
    fn modes(
        &self,
        _index: usize,
        pose: &[f64],
        subspace: &Subspace,
        k: usize,
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<f64>>> {
        let build = |p: Vec<Vec3>| -> Result<MeshModel> {
            let mesh = self.mesh.with_positions(p).map_err(dynamics::Error::from)?;
            Ok(MeshModel::shell(&mesh, &self.params, 0.0)?)
        };
        mesh_pose_modes(self.mesh.n_vertices(), pose, build, subspace, k, &self.options, progress)
    }
}

/// [`PoseModes`] of a St. Venant–Kirchhoff solid (see [`ShellPoseModes`]).
#[derive(Debug, Clone)]
pub struct StvkPoseModes<'a> {
    /// The mesh (connectivity; positions replaced by each pose).
    pub mesh: &'a TetMesh,
    /// Material.
    pub params: StvkParams,
    /// Eigensolver options.
    pub options: LinearOptions,
}

impl PoseModes for StvkPoseModes<'_> {
    /// The modes of the solid with the pose as rest state. A pose that inverts a tetrahedron
    /// (its signed volume of the other sign than at rest) is refused: StVK accepts either rest
    /// orientation per element, so the inversion has to be caught against the rest mesh here.
    fn modes(
        &self,
        index: usize,
        pose: &[f64],
        subspace: &Subspace,
        k: usize,
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<f64>>> {
        let build = |p: Vec<Vec3>| -> Result<MeshModel> {
            let mesh = TetMesh::new(p, self.mesh.tets().to_vec()).map_err(dynamics::Error::from)?;
            for e in 0..mesh.n_tets() {
                let (v, v0) = (mesh.signed_volume(e), self.mesh.signed_volume(e));
                if v.signum() != v0.signum() {
                    return Err(dynamics::Error::DegenerateElement {
                        kind: "tetrahedron",
                        element: e,
                        reason: format!(
                            "inverted at keyframe pose {index} (signed volume {v:e}, {v0:e} at rest)"
                        ),
                    }
                    .into());
                }
            }
            Ok(MeshModel::stvk(&mesh, &self.params, 0.0)?)
        };
        mesh_pose_modes(self.mesh.n_vertices(), pose, build, subspace, k, &self.options, progress)
    }
}

/// `A x` of a dense matrix.
fn mat_vec(a: &DMatrix<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows()).map(|i| (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum()).collect()
}

/// The `count` lowest modes of the dense problem `PᵀKP y = λ PᵀMP y` in `subspace`, as full
/// coordinates `φ = P y` (ascending, M-orthonormal, deterministic sign: the dense solver of
/// this module).
fn dense_pose_modes(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    subspace: &Subspace,
    count: usize,
) -> Result<Vec<Vec<f64>>> {
    check_len(|| "constraint subspace".into(), k.nrows(), subspace.n_full)?;
    if count == 0 {
        return Ok(Vec::new());
    }
    let kc = restricted(subspace, |c| mat_vec(k, c))?;
    let mc = restricted(subspace, |c| mat_vec(m, c))?;
    let (_, y, _) = dense_decouple(&kc, &mc)?;
    (0..count.min(y.ncols()))
        .map(|j| {
            let yj: Vec<f64> = y.column(j).iter().copied().collect();
            Ok(subspace.expand(&yj)?)
        })
        .collect()
}

/// [`PoseModes`] of a planar rod (`dynamics::chain`, generalized coordinates, one per point).
///
/// The energy with rest state `x_i` (Algorithm 2's `E(x_i, ·)`) is the rod's bending with its
/// rest angles set to the pose's angles, without gravity — a rod's rest state *is* its rest
/// angles (the root position of a free rod does not enter the bending), so "rest state = pose"
/// is well defined, and gravity is an external potential, not a deformation energy (the mesh
/// implementations drop it too). The modes solve `d²E(x_i, x_i) φ = λ M(x_i) φ` densely in the
/// constraint subspace. Since the bending `½ω Σ (f_j − f̄_j)²` is quadratic in the angles, its
/// Hessian is the same at every pose; the pose enters through the metric
/// `M(x_i) = D(x_i)ᵀND(x_i)`. A free rod has the two translations and the rotation as kernel, so
/// its lowest three modes are rigid.
#[derive(Debug, Clone)]
pub struct RodPoseModes<'a> {
    /// The rod (lengths, masses, bending weight; its rest angles and gravity are replaced).
    pub rod: &'a Rod,
}

impl PoseModes for RodPoseModes<'_> {
    fn modes(
        &self,
        _index: usize,
        pose: &[f64],
        subspace: &Subspace,
        k: usize,
        _progress: &dyn Progress,
    ) -> Result<Vec<Vec<f64>>> {
        check_len(|| "pose".into(), self.rod.dim(), pose.len())?;
        let offset = pose.len() - self.rod.lengths.len();
        let at = Rod { rest_angles: pose[offset..].to_vec(), gravity: 0.0, ..self.rod.clone() };
        at.validate()?;
        dense_pose_modes(&at.hessian(pose)?, &at.mass_matrix(pose)?, subspace, k)
    }
}

/// [`PoseModes`] of the Luxo lamp (`dynamics::luxo`): as [`RodPoseModes`], the energy with rest
/// state `x_i` is the lamp's bending with rest angles `θ̄ = (θ₁ … θ₄)` of the pose and no
/// gravity, and the modes solve `d²E(x_i, x_i) φ = λ M(x_i) φ` densely in the constraint
/// subspace (the Hessian of the bending is pose-independent; the rigid-link metric is not).
/// Without gravity the kernel is the two translations and the rotation.
#[derive(Debug, Clone)]
pub struct LuxoPoseModes<'a> {
    /// The lamp (links, densities, foot angles, bending weight; rest angles and gravity are
    /// replaced).
    pub lamp: &'a Luxo,
}

impl PoseModes for LuxoPoseModes<'_> {
    fn modes(
        &self,
        _index: usize,
        pose: &[f64],
        subspace: &Subspace,
        k: usize,
        _progress: &dyn Progress,
    ) -> Result<Vec<Vec<f64>>> {
        check_len(|| "pose".into(), 6, pose.len())?;
        let rest_angles = [pose[2], pose[3], pose[4], pose[5]];
        let at = Luxo { rest_angles, gravity: 0.0, ..self.lamp.clone() };
        at.validate()?;
        let (_, hessian) = at.derivatives(pose)?;
        dense_pose_modes(&hessian, &at.mass_matrix(pose)?, subspace, k)
    }
}

/// Options of [`preprocess`].
#[derive(Debug, Clone)]
pub struct PreprocessOptions {
    /// Dense limit of the full space (default [`FULL_MAX_DIM`]).
    pub full_max_dim: usize,
    /// The kernel decision (`dynamics::kernel`).
    pub kernel: KernelOptions,
    /// A pose (or the base point) may leave its constraints by at most this times the largest
    /// coordinate magnitude of the model (default `10⁻¹²`: generated poses keep fixed vertices
    /// bit for bit; a larger departure is a modelling error, reported with the vertex).
    pub constraint_tol: f64,
}

impl Default for PreprocessOptions {
    fn default() -> Self {
        PreprocessOptions {
            full_max_dim: FULL_MAX_DIM,
            kernel: KernelOptions::default(),
            constraint_tol: 1e-12,
        }
    }
}

/// What kind of space a [`DecoupledModel`] spans.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SpaceInfo {
    /// All modes of the constrained coordinates.
    Full {
        /// Free coordinates `dim P`.
        free: usize,
    },
    /// Algorithm 2.
    Reduced {
        /// `k`.
        modes_per_keyframe: usize,
        /// Number of poses.
        poses: usize,
        /// Directions collected (`|S|`) before the rank decision.
        collected: usize,
    },
}

/// The decoupled linear model `(Λ, Φ, g)` of a space: the output of the preprocess and the
/// only input of the interaction phase (Algorithm 1). Serialisable ([`DecoupledModel::to_json`]).
///
/// `x = x_b + Φ ω`; `Φ` (n × d, M-orthonormal, in the constraint subspace) has columns
/// [`DecoupledModel::mode`]; `λ_i` = [`DecoupledModel::eigenvalues`], `g_i = φ_iᵀ G(x_b)` =
/// [`DecoupledModel::modal_gradient`], so each mode obeys `ω̈ + (α + βλ)ω̇ + λω + g = 0`
/// (eq. 2.20).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecoupledModel {
    format: u32,
    point_dim: usize,
    n: usize,
    dim: usize,
    #[serde(with = "crate::bits::vec")]
    base: Vec<f64>,
    #[serde(with = "crate::bits::vec")]
    modes: Vec<f64>,
    #[serde(with = "crate::bits::vec")]
    eigenvalues: Vec<f64>,
    #[serde(with = "crate::bits::vec")]
    modal_gradient: Vec<f64>,
    mass: MassMatrix,
    kernel: KernelInfo,
    space: SpaceInfo,
    #[serde(with = "crate::bits::vec")]
    residuals: Vec<f64>,
    #[serde(with = "crate::bits::scalar")]
    seconds: f64,
}

/// The kernel decision of a preprocess (`dynamics::kernel::kernel_dim_complete` on the space's
/// eigenvalues, all of which are computed): the [`KernelInfo::dim`] modes with `|λ| ≤`
/// [`KernelInfo::noise`] are rigid motions, whose curves are cubics when unforced (λ = 0); they
/// are the first ones when `K` is positive semi-definite (a rest state).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KernelInfo {
    /// Number of kernel modes.
    pub dim: usize,
    /// Largest `|λ|` inside the kernel.
    #[serde(with = "crate::bits::scalar")]
    pub noise: f64,
    /// The gap ratio `λ_dim / noise` (`∞` for exact zeros, 0 without kernel).
    #[serde(with = "crate::bits::scalar")]
    pub gap: f64,
}

impl From<KernelDecision> for KernelInfo {
    fn from(d: KernelDecision) -> Self {
        KernelInfo { dim: d.dim, noise: d.noise, gap: d.gap }
    }
}

/// `PᵀAP` (`r × r`, `r = dim P`) of a symmetric `A` given by its action `apply`, symmetrised:
/// entry `(a, b)` is `½(p_aᵀ A p_b + p_bᵀ A p_a)` over the columns `p_a` of `P`.
fn restricted(sub: &Subspace, apply: impl Fn(&[f64]) -> Vec<f64>) -> Result<DMatrix<f64>> {
    let r = sub.dim();
    let cols: Vec<Vec<f64>> = (0..r)
        .map(|c| {
            let mut e = vec![0.0; r];
            e[c] = 1.0;
            sub.expand(&e)
        })
        .collect::<dynamics::Result<_>>()?;
    let acols: Vec<Vec<f64>> = cols.iter().map(|c| apply(c)).collect();
    Ok(DMatrix::from_fn(r, r, |a, b| {
        let x: f64 = cols[a].iter().zip(&acols[b]).map(|(p, q)| p * q).sum();
        let y: f64 = cols[b].iter().zip(&acols[a]).map(|(p, q)| p * q).sum();
        0.5 * (x + y)
    }))
}

/// Largest distance (per point) of `diff` from `range P`: `(point, distance)`.
fn off_constraints(sub: &Subspace, diff: &[f64]) -> Result<(usize, f64)> {
    let back = sub.expand(&sub.restrict(diff)?)?;
    let b = sub.block;
    let mut worst = (0, 0.0f64);
    for (p, (a, c)) in diff.chunks(b).zip(back.chunks(b)).enumerate() {
        let d = a.iter().zip(c).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
        if d > worst.1 {
            worst = (p, d);
        }
    }
    Ok(worst)
}

fn dense(a: &mesh_core::sparse::SparseMatrix) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(a.nrows(), a.ncols());
    for t in mesh_core::sparse::to_triplets(a) {
        d[(t.row, t.col)] += t.val;
    }
    d
}

/// All pairs of the dense `K φ = λ M φ` (`M` SPD), ascending, M-orthonormal, each vector's
/// largest-magnitude entry positive (the lowest index among entries within 10⁻¹² of it), with
/// backward errors `‖Kφ − λMφ‖ / ((‖K‖_F + |λ|‖M‖_F)‖φ‖)`: the Cholesky reduction
/// `C = L⁻¹KL⁻ᵀ` (a row scaling for a lumped `M`) and a symmetric QR eigensolver — faer's on one
/// thread, checked, with nalgebra's as the fallback (`eigen`'s dense path, divide and conquer,
/// was measured at relative residuals up to 5e-7 on the clamped bar of the tests; see
/// `docs/spacetime.md` §2).
fn dense_decouple(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>, Vec<f64>)> {
    let n = k.nrows();
    let diagonal = (0..n).all(|i| (0..n).all(|j| i == j || m[(i, j)] == 0.0));
    // C = L⁻¹ K L⁻ᵀ; for a diagonal M, L = diag(√m) exactly.
    let (c, linv_t) = if diagonal {
        let s: Vec<f64> = (0..n).map(|i| 1.0 / m[(i, i)].sqrt()).collect();
        let c = DMatrix::from_fn(n, n, |i, j| s[i] * k[(i, j)] * s[j]);
        (c, DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s)))
    } else {
        let l = m.clone().cholesky().ok_or(Error::InvalidParameter {
            name: "mass matrix".into(),
            value: 0.0,
            reason: "must be symmetric positive definite (Cholesky failed)",
        })?;
        let linv = l.l().try_inverse().ok_or(Error::InvalidParameter {
            name: "mass matrix".into(),
            value: 0.0,
            reason: "Cholesky factor is singular",
        })?;
        (&linv * k * linv.transpose(), linv.transpose())
    };
    let c = (&c + c.transpose()) * 0.5;
    // faer's blocked tridiagonalisation and QR algorithm (one thread): 2.0 s against
    // nalgebra's 4.4 s at n = 1374, backward errors 3e-15 (its divide and conquer, the default,
    // reached only 3e-11 there and 1e-9 on a stiff bar). Kept when every backward error is at
    // most DENSE_RESIDUAL_TOL; otherwise nalgebra's QR iteration (4e-16 on both) is computed.
    if let Some((values, vectors)) = faer_eigen(&c) {
        let out = finish_decouple(k, m, diagonal, &linv_t, &values, &vectors);
        if out.2.iter().all(|r| *r <= DENSE_RESIDUAL_TOL) {
            return Ok(out);
        }
    }
    let e = c.symmetric_eigen();
    let values: Vec<f64> = e.eigenvalues.iter().copied().collect();
    Ok(finish_decouple(k, m, diagonal, &linv_t, &values, &e.eigenvectors))
}

/// All pairs of the symmetric `c` by faer's solver on one thread (`Par::Seq`: the same bits
/// whatever the thread count); `None` if it fails.
fn faer_eigen(c: &DMatrix<f64>) -> Option<(Vec<f64>, DMatrix<f64>)> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd;
    let n = c.nrows();
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| c[(i, j)]);
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = faer::Mat::<f64>::zeros(n, n);
    let par = faer::Par::Seq;
    // The QR algorithm on the tridiagonal form, never divide and conquer (whose results were
    // measured at backward errors of 3e-11 on the block and 1e-9 on a stiff bar).
    let mut config = <evd::SelfAdjointEvdParams as faer::Auto<f64>>::auto();
    config.recursion_threshold = usize::MAX;
    let params = faer::Spec::<evd::SelfAdjointEvdParams, f64>::new(config);
    let req = evd::self_adjoint_evd_scratch::<f64>(n, evd::ComputeEigenvectors::Yes, par, params);
    let mut buf = MemBuffer::try_new(req).ok()?;
    evd::self_adjoint_evd(
        a.as_ref(),
        s.as_mut(),
        Some(u.as_mut()),
        par,
        MemStack::new(&mut buf),
        params,
    )
    .ok()?;
    let values = (0..n).map(|j| s[j]).collect();
    Some((values, DMatrix::from_fn(n, n, |i, j| u[(i, j)])))
}

/// Backward error that a dense decoupling must reach (both QR iterations reach 1e-16 to 3e-15
/// on the tests' models and the block; rounding of an `O(n³)` solve is `≈ n ε`).
const DENSE_RESIDUAL_TOL: f64 = 1e-12;

/// Sort the pairs of `C v = λ v`, map `φ = L⁻ᵀ v` (a row scaling for a diagonal `M`), fix the
/// signs, and compute every backward error from one product `K X` (and `M X`).
fn finish_decouple(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    diagonal: bool,
    linv_t: &DMatrix<f64>,
    unsorted: &[f64],
    vectors: &DMatrix<f64>,
) -> (Vec<f64>, DMatrix<f64>, Vec<f64>) {
    let n = k.nrows();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| unsorted[a].total_cmp(&unsorted[b]));
    let values: Vec<f64> = order.iter().map(|&j| unsorted[j]).collect();
    let sorted = DMatrix::from_fn(n, n, |i, col| vectors[(i, order[col])]);
    let mut x = if diagonal {
        let mut x = sorted;
        for i in 0..n {
            let s = linv_t[(i, i)];
            x.row_mut(i).iter_mut().for_each(|v| *v *= s);
        }
        x
    } else {
        linv_t * sorted
    };
    for col in 0..n {
        let mut v = x.column_mut(col);
        let big = v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let first = v.iter().position(|b| b.abs() >= big * (1.0 - 1e-12)).unwrap_or(0);
        if v[first] < 0.0 {
            v.neg_mut();
        }
    }
    let kx = k * &x;
    let mx = if diagonal { DMatrix::from_fn(n, n, |i, j| m[(i, i)] * x[(i, j)]) } else { m * &x };
    let (kf, mf) = (k.norm(), m.norm());
    let residuals = (0..n)
        .map(|j| {
            let r = (kx.column(j) - mx.column(j) * values[j]).norm();
            r / ((kf + values[j].abs() * mf) * x.column(j).norm()).max(f64::MIN_POSITIVE)
        })
        .collect();
    (values, x, residuals)
}

/// The preprocess (Algorithm 1, first part; Algorithm 2 for [`Space::Reduced`]): the decoupled
/// model of `model` in `space`, constrained to `subspace` (`dynamics::constraints`; use
/// `Subspace::full` for none). `pose_modes` is required for a reduced space. Progress stages:
/// `"pose modes"` (poses done of all) and the eigensolver's `"eigenpairs"`; `"decouple"` 0/1
/// then 1/1 around the final dense solve. [`preprocess_many`] with one model.
pub fn preprocess(
    model: &LinearisedModel,
    subspace: &Subspace,
    space: &Space,
    pose_modes: Option<&dyn PoseModes>,
    opts: &PreprocessOptions,
    progress: &dyn Progress,
) -> Result<DecoupledModel> {
    preprocess_many(&[model], subspace, space, pose_modes, opts, progress)?
        .pop()
        .ok_or(Error::ReducedSpace { reason: "no model was decoupled" })
}

/// The preprocess of multi-point dynamics (thesis §2.8): one decoupled model per linearisation
/// `models[j]` (`M_j`, `K_j = ∇²V(z_j)`, `G_j = ∇V(z_j)`, all of the same body), all in **one**
/// space: in the full space each is `PᵀK_jP y = λ PᵀM_jP y` with base `z_j`; in a reduced
/// space Algorithm 2 runs once (the metric of `models[0]`, base point `spec.base` or `z_1`) and
/// each model is decoupled in it with base `z_j`: `K_j = VᵀK(z_j)V`, `G_j = Vᵀ∇V(z_j)`,
/// `M_j = VᵀM(z_j)V` (eq. 2.35–2.36 at `z_j`). Every `z_j − x_b` must lie in `span V` (give
/// the linearisation states among `spec.poses`), else [`Error::ReducedSpace`]. `K(z_j)` may be
/// indefinite away from rest: its negative `λ` are kept (the wiggly basis takes `λ < 0`).
///
/// With one model this is [`preprocess`] exactly (base `spec.base` or `x̂`). Each model's
/// [`DecoupledModel::preprocess_seconds`] counts the shared space and its own decoupling.
pub fn preprocess_many(
    models: &[&LinearisedModel],
    subspace: &Subspace,
    space: &Space,
    pose_modes: Option<&dyn PoseModes>,
    opts: &PreprocessOptions,
    progress: &dyn Progress,
) -> Result<Vec<DecoupledModel>> {
    let Some(first) = models.first() else {
        return Ok(Vec::new());
    };
    let n = first.dim();
    check_len(|| "constraint subspace".into(), n, subspace.n_full)?;
    if subspace.block != first.point_dim() {
        return Err(Error::Shape {
            what: "constraint subspace coordinates per point".into(),
            expected: first.point_dim(),
            got: subspace.block,
        });
    }
    for (j, m) in models.iter().enumerate() {
        check_len(|| format!("linearisation {j} coordinates"), n, m.dim())?;
        if m.point_dim() != first.point_dim() {
            return Err(Error::Shape {
                what: format!("linearisation {j} coordinates per point"),
                expected: first.point_dim(),
                got: m.point_dim(),
            });
        }
    }
    let mut out = Vec::with_capacity(models.len());
    match space {
        Space::Full => {
            let r = subspace.dim();
            if r > opts.full_max_dim {
                return Err(Error::FullSpaceTooLarge { dim: r, limit: opts.full_max_dim });
            }
            for model in models {
                let own = Instant::now();
                let parts = full_model(model, subspace, opts, progress)?;
                out.push(finish(model, parts, own.elapsed().as_secs_f64()));
            }
        }
        Space::Reduced(spec) => {
            let shared = Instant::now();
            let xhat = first.linearisation();
            let base = spec.base.clone().unwrap_or_else(|| xhat.to_vec());
            let rs = reduced_basis(first, subspace, spec, &base, pose_modes, opts, progress)?;
            let t_space = shared.elapsed().as_secs_f64();
            for model in models {
                let own = Instant::now();
                let b =
                    if models.len() == 1 { base.clone() } else { model.linearisation().to_vec() };
                if models.len() > 1 {
                    check_in_span(&rs, model, &base)?;
                }
                let parts = reduced_model(model, subspace, &rs, spec, b, opts, progress)?;
                out.push(finish(model, parts, t_space + own.elapsed().as_secs_f64()));
            }
        }
    }
    Ok(out)
}

/// The pieces of a [`DecoupledModel`] before [`finish`].
struct Parts {
    base: Vec<f64>,
    modes: Vec<f64>,
    eigenvalues: Vec<f64>,
    modal_gradient: Vec<f64>,
    kernel: KernelDecision,
    info: SpaceInfo,
    residuals: Vec<f64>,
}

fn finish(model: &LinearisedModel, p: Parts, seconds: f64) -> DecoupledModel {
    DecoupledModel {
        format: FORMAT_VERSION,
        point_dim: model.point_dim(),
        n: model.dim(),
        dim: p.eigenvalues.len(),
        base: p.base,
        modes: p.modes,
        eigenvalues: p.eigenvalues,
        modal_gradient: p.modal_gradient,
        mass: model.mass().clone(),
        kernel: p.kernel.into(),
        space: p.info,
        residuals: p.residuals,
        seconds,
    }
}

/// The full space of one linearisation: the dense `PᵀKP y = λ PᵀMP y`, `Φ = P Y`, base `x̂`.
fn full_model(
    model: &LinearisedModel,
    subspace: &Subspace,
    opts: &PreprocessOptions,
    progress: &dyn Progress,
) -> Result<Parts> {
    let r = subspace.dim();
    let k = model.stiffness();
    progress.report("decouple", 0, 1);
    let kc = dense(&subspace.project(k)?);
    let mc = match model.mass() {
        MassMatrix::Lumped(d) => {
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(subspace.project_diagonal(d)?))
        }
        m @ MassMatrix::Dense { .. } => restricted(subspace, |c| m.apply(c))?,
    };
    let (values, y, residuals) = dense_decouple(&kc, &mc)?;
    progress.report("decouple", 1, 1);
    let scale = (0..r).map(|i| kc[(i, i)].abs() / mc[(i, i)]).fold(0.0, f64::max);
    let kernel = kernel_dim_complete(&values, scale, &opts.kernel)?;
    let n = model.dim();
    let mut modes = Vec::with_capacity(n * r);
    let mut g = Vec::with_capacity(r);
    for j in 0..r {
        let yj: Vec<f64> = y.column(j).iter().copied().collect();
        let phi = subspace.expand(&yj)?;
        g.push(phi.iter().zip(model.gradient()).map(|(a, b)| a * b).sum());
        modes.extend_from_slice(&phi);
    }
    Ok(Parts {
        base: model.linearisation().to_vec(),
        modes,
        eigenvalues: values,
        modal_gradient: g,
        kernel,
        info: SpaceInfo::Full { free: r },
        residuals,
    })
}

/// The metric of Algorithm 2 for `model`: lumped (meshes) or dense (chains, `M = DᵀND`);
/// `store` keeps the dense matrix alive.
fn metric_of<'a>(model: &'a LinearisedModel, store: &'a mut DMatrix<f64>) -> Metric<'a> {
    match model.mass() {
        MassMatrix::Lumped(d) => Metric::Lumped(d),
        MassMatrix::Dense { n, values } => {
            *store = DMatrix::from_row_slice(*n, *n, values);
            Metric::Dense(store)
        }
    }
}

/// Algorithm 2's basis `V` (M-orthonormal, in `range P`) from `spec.poses` around `base`, with
/// the per-pose modes of `pose_modes`; every pose and the base checked against the constraints.
fn reduced_basis(
    model: &LinearisedModel,
    subspace: &Subspace,
    spec: &ReducedSpec,
    base: &[f64],
    pose_modes: Option<&dyn PoseModes>,
    opts: &PreprocessOptions,
    progress: &dyn Progress,
) -> Result<ReducedSpace> {
    let n = model.dim();
    let xhat = model.linearisation();
    let mut store = DMatrix::zeros(0, 0);
    let metric = metric_of(model, &mut store);
    let pm = pose_modes.ok_or(Error::ReducedSpace {
        reason: "the per-pose modes (a PoseModes implementation) are required",
    })?;
    check_len(|| "reduced space base point".into(), n, base.len())?;
    check_finite(|| "reduced space base point".into(), base)?;
    let size = xhat.iter().chain(base).fold(1e-300f64, |a, x| a.max(x.abs()));
    let tol = opts.constraint_tol * size;
    let d0: Vec<f64> = base.iter().zip(xhat).map(|(a, b)| a - b).collect();
    let (vertex, distance) = off_constraints(subspace, &d0)?;
    if distance > tol {
        return Err(Error::PoseOffConstraints { pose: usize::MAX, vertex, distance });
    }
    for (i, x) in spec.poses.iter().enumerate() {
        check_len(|| format!("reduced space pose {i}"), n, x.len())?;
        check_finite(|| format!("reduced space pose {i}"), x)?;
        let d: Vec<f64> = x.iter().zip(base).map(|(a, b)| a - b).collect();
        let (vertex, distance) = off_constraints(subspace, &d)?;
        if distance > tol {
            return Err(Error::PoseOffConstraints { pose: i, vertex, distance });
        }
    }
    let m = spec.poses.len();
    let kk = spec.modes_per_keyframe;
    // The extra directions as poses `x_b + v` without modes, each projected onto range P and
    // scaled to the largest pose difference (the rank decision is relative).
    let spread = spec
        .poses
        .iter()
        .map(|x| x.iter().zip(base).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt())
        .fold(0.0f64, f64::max);
    let mut all = spec.poses.clone();
    for (i, v) in spec.directions.iter().enumerate() {
        check_len(|| format!("reduced space direction {i}"), n, v.len())?;
        check_finite(|| format!("reduced space direction {i}"), v)?;
        let v = subspace.expand(&subspace.restrict(v)?)?;
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 0.0 && spread > 0.0 {
            all.push(base.iter().zip(&v).map(|(b, a)| b + a * (spread / norm)).collect());
        }
    }
    progress.report("pose modes", 0, m as u64);
    let mut failure: Option<Error> = None;
    let rs = reduced_space_with_metric(
        &all,
        base,
        metric,
        |i, x| match if i < m { pm.modes(i, x, subspace, kk, progress) } else { Ok(Vec::new()) } {
            Ok(v) => {
                if i < m {
                    progress.report("pose modes", i as u64 + 1, m as u64);
                }
                Ok(v)
            }
            Err(e) => {
                failure = Some(e);
                Err(dynamics::Error::InvalidParameter {
                    name: "pose modes",
                    reason: format!("pose {i}"),
                })
            }
        },
        &ReductionOptions { rank_tol: spec.rank_tol },
    );
    if let Some(e) = failure {
        return Err(e);
    }
    let rs = rs?;
    // Rounding of the SVD can leave ~1e-17 entries on constrained coordinates: project
    // every column back onto range P (exact zeros for fixed coordinates).
    let basis: Vec<Vec<f64>> = rs
        .basis
        .iter()
        .map(|v| subspace.expand(&subspace.restrict(v)?))
        .collect::<dynamics::Result<_>>()?;
    Ok(ReducedSpace { basis, ..rs })
}

/// `z − x_b ∈ span V` for the linearisation state `z` of `model` (to `10⁻⁸` of its size, the
/// default rank tolerance of Algorithm 2): else its model could not share the space.
fn check_in_span(rs: &ReducedSpace, model: &LinearisedModel, base: &[f64]) -> Result<()> {
    let z = model.linearisation();
    let d: Vec<f64> = z.iter().zip(base).map(|(a, b)| a - b).collect();
    let md = model.mass().apply(&d);
    let mut rest = d.clone();
    for v in &rs.basis {
        let c: f64 = v.iter().zip(&md).map(|(a, b)| a * b).sum();
        rest.iter_mut().zip(v).for_each(|(r, x)| *r -= c * x);
    }
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let size = norm(&d).max(norm(z)).max(1e-300);
    if norm(&rest) > 1e-8 * size {
        return Err(Error::ReducedSpace {
            reason: "a linearisation state is not in the reduced space (add it to the poses)",
        });
    }
    Ok(())
}

/// One linearisation decoupled in the reduced space `rs` with base `base` (§2.7.1,
/// eq. 2.35–2.36): `M_r = VᵀMV`, `K_r = VᵀKV`, `G_r = Vᵀ(G + K(x_b − x̂))` (the linear force at
/// the base point; `VᵀG` when `x_b = x̂`), `K_r C = M_r C Λ`, `Φ = V C`, with the Ritz residuals
/// of the modes and the kernel decision.
fn reduced_model(
    model: &LinearisedModel,
    subspace: &Subspace,
    rs: &ReducedSpace,
    spec: &ReducedSpec,
    base: Vec<f64>,
    opts: &PreprocessOptions,
    progress: &dyn Progress,
) -> Result<Parts> {
    let n = model.dim();
    let k = model.stiffness();
    let xhat = model.linearisation();
    let mut store = DMatrix::zeros(0, 0);
    let metric = metric_of(model, &mut store);
    let d0: Vec<f64> = base.iter().zip(xhat).map(|(a, b)| a - b).collect();
    // G_r = Vᵀ(G + K(x_b − x̂)): the linear force at the base point.
    let mut gb = model.gradient().to_vec();
    if d0.iter().any(|v| *v != 0.0) {
        let dm = Mat::<f64>::from_fn(n, 1, |i, _| d0[i]);
        let mut kd = Mat::<f64>::zeros(n, 1);
        eigen::sparse_apply(k, dm.as_ref(), kd.as_mut());
        gb.iter_mut().enumerate().for_each(|(i, g)| *g += kd[(i, 0)]);
    }
    progress.report("decouple", 0, 1);
    let red = rs.project_with_metric(k, metric, &gb)?;
    let d = rs.dim();
    // Re-decouple M_r, K_r with the accurate dense solver of this module.
    let kr = DMatrix::from_row_slice(d, d, &red.stiffness);
    let mr = DMatrix::from_row_slice(d, d, &red.mass);
    let (values, c, _) = dense_decouple(&kr, &mr)?;
    let g_r: Vec<f64> = (0..d).map(|j| (0..d).map(|a| c[(a, j)] * red.gradient[a]).sum()).collect();
    progress.report("decouple", 1, 1);
    let mut modes = vec![0.0; n * d];
    for j in 0..d {
        let col = &mut modes[j * n..(j + 1) * n];
        for (a, v) in rs.basis.iter().enumerate() {
            col.iter_mut().zip(v).for_each(|(x, y)| *x += c[(a, j)] * y);
        }
    }
    // Ritz residuals ‖Kφ − λMφ‖ / (‖Kφ‖ + |λ| ‖Mφ‖): how far each reduced mode is from
    // a mode of the full constrained model (0 when the space contains it).
    let um = Mat::<f64>::from_fn(n, d, |i, j| modes[j * n + i]);
    let mut ku = Mat::<f64>::zeros(n, d);
    eigen::sparse_apply(k, um.as_ref(), ku.as_mut());
    let residuals = (0..d)
        .map(|j| {
            let l = values[j];
            let kuj: Vec<f64> = (0..n).map(|i| ku[(i, j)]).collect();
            let uj: Vec<f64> = (0..n).map(|i| um[(i, j)]).collect();
            let muj = model.mass().apply(&uj);
            // Restricted to range P (the reactions at fixed vertices are not residual).
            let (kr, mr) = (subspace.restrict(&kuj)?, subspace.restrict(&muj)?);
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let r: Vec<f64> = kr.iter().zip(&mr).map(|(a, b)| a - l * b).collect();
            Ok(norm(&r) / (norm(&kr) + l.abs() * norm(&mr)).max(f64::MIN_POSITIVE))
        })
        .collect::<dynamics::Result<Vec<f64>>>()?;
    let scale = match metric {
        Metric::Lumped(mass) => spectral_scale(k, &Mass::Diagonal(mass)),
        Metric::Dense(m) => {
            let kd = eigen::diagonal_of(k);
            (0..n).map(|i| kd[i].abs() / m[(i, i)]).fold(0.0, f64::max)
        }
    };
    let kernel = kernel_dim_complete(&values, scale, &opts.kernel)?;
    let info = SpaceInfo::Reduced {
        modes_per_keyframe: spec.modes_per_keyframe,
        poses: spec.poses.len(),
        collected: rs.collected,
    };
    Ok(Parts { base, modes, eigenvalues: values, modal_gradient: g_r, kernel, info, residuals })
}

impl DecoupledModel {
    /// Number of full coordinates `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Coordinates per point.
    pub fn point_dim(&self) -> usize {
        self.point_dim
    }

    /// Dimension `d` of the space (number of modes).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The base point `x_b`.
    pub fn base(&self) -> &[f64] {
        &self.base
    }

    /// Mode `φ_j` (full coordinates), `j < d`.
    pub fn mode(&self, j: usize) -> Option<&[f64]> {
        (j < self.dim).then(|| &self.modes[j * self.n..(j + 1) * self.n])
    }

    /// All modes, column-major `n × d` (column `j` is `φ_j`): the morph targets of an exporter.
    pub fn modes(&self) -> &[f64] {
        &self.modes
    }

    /// `λ_i`, ascending (eq. 2.11 in the space).
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// `g_i = φ_iᵀ G(x_b)`.
    pub fn modal_gradient(&self) -> &[f64] {
        &self.modal_gradient
    }

    /// The metric `M`.
    pub fn mass(&self) -> &MassMatrix {
        &self.mass
    }

    /// The kernel decision (rigid motions; `dynamics::kernel`).
    pub fn kernel(&self) -> &KernelInfo {
        &self.kernel
    }

    /// Which space this is.
    pub fn space(&self) -> &SpaceInfo {
        &self.space
    }

    /// Per mode: the dense solver's backward errors (full space) or the Ritz residuals
    /// `‖Kφ − λMφ‖ / (‖Kφ‖ + |λ|‖Mφ‖)` against the full model (reduced space).
    pub fn residuals(&self) -> &[f64] {
        &self.residuals
    }

    /// Wall time of the preprocess (seconds).
    pub fn preprocess_seconds(&self) -> f64 {
        self.seconds
    }

    /// Mode coordinates of a pose: `ω = Φᵀ M (x − x_b)` (the M-orthogonal projection, §2.4.2).
    pub fn coordinates(&self, x: &[f64]) -> Result<Vec<f64>> {
        check_len(|| "pose".into(), self.n, x.len())?;
        let d: Vec<f64> = x.iter().zip(&self.base).map(|(a, b)| a - b).collect();
        Ok(self.project(&self.mass.apply(&d)))
    }

    /// Mode coordinates of several poses at once (one product `Φᵀ [M(x₁ − x_b) …]`, so `Φ`
    /// is read once however many poses there are: the interaction phase of a large mesh is
    /// bound by that read). Column `j` equals [`DecoupledModel::coordinates`] of pose `j` to
    /// rounding.
    pub fn coordinates_many(&self, poses: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
        let n = self.n;
        let mut my = vec![0.0; n * poses.len()];
        for (j, x) in poses.iter().enumerate() {
            check_len(|| format!("pose {j}"), n, x.len())?;
            let col = &mut my[j * n..(j + 1) * n];
            match self.mass.lumped() {
                Some(m) => {
                    for (((c, a), b), w) in col.iter_mut().zip(x.iter()).zip(&self.base).zip(m) {
                        *c = w * (a - b);
                    }
                }
                None => {
                    let d: Vec<f64> = x.iter().zip(&self.base).map(|(a, b)| a - b).collect();
                    col.copy_from_slice(&self.mass.apply(&d));
                }
            }
        }
        let out = self.project_columns(&my, poses.len());
        Ok(out.chunks_exact(self.dim.max(1)).take(poses.len()).map(<[f64]>::to_vec).collect())
    }

    /// The change of basis from `from`'s mode coordinates to this model's (coupling, §2.8.2):
    /// `T = Φᵀ M Φ_from` (`d × d_from`, row-major) and `b = Φᵀ M (x_b,from − x_b)`, so that
    /// `x_b,from + Φ_from ω = x_b + Φ (T ω + b)` whenever both spaces are the same (one product
    /// `Φᵀ (M Φ_from)`).
    pub fn change_of_basis(&self, from: &DecoupledModel) -> Result<(Vec<f64>, Vec<f64>)> {
        check_len(|| "model coordinates".into(), self.n, from.n)?;
        let n = self.n;
        let mut mphi = vec![0.0; n * from.dim];
        for (c, col) in from.modes.chunks_exact(n).enumerate() {
            mphi[c * n..(c + 1) * n].copy_from_slice(&self.mass.apply(col));
        }
        // Column-major d × d_from = row-major d_from × d: transposed when read below.
        let t = if self.dim > 0 && from.dim > 0 {
            self.project_columns(&mphi, from.dim)
        } else {
            vec![0.0; self.dim * from.dim]
        };
        let matrix = (0..self.dim)
            .flat_map(|i| (0..from.dim).map(move |k| (i, k)))
            .map(|(i, k)| t[k * self.dim + i])
            .collect();
        Ok((matrix, self.coordinates(&from.base)?))
    }

    /// Mode coordinates of a velocity field: `ψ = Φᵀ M v` (§2.5.3).
    pub fn velocity_coordinates(&self, v: &[f64]) -> Result<Vec<f64>> {
        check_len(|| "velocity".into(), self.n, v.len())?;
        Ok(self.project(&self.mass.apply(v)))
    }

    /// `Φᵀ y` for `y = M(…)`: one sequential faer product (vectorised; the same bits whatever
    /// the thread count).
    pub(crate) fn project(&self, my: &[f64]) -> Vec<f64> {
        self.project_columns(my, 1)
    }

    /// `Φᵀ Y` for `k` columns `Y` (column-major `n × k`), column-major `d × k`: one sequential
    /// faer product.
    fn project_columns(&self, y: &[f64], k: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.dim * k];
        let phi = faer::MatRef::from_column_major_slice(&self.modes, self.n, self.dim);
        let y = faer::MatRef::from_column_major_slice(y, self.n, k);
        let dst = faer::MatMut::from_column_major_slice_mut(&mut out, self.dim, k);
        faer::linalg::matmul::matmul(
            dst,
            faer::Accum::Replace,
            phi.transpose(),
            y,
            1.0,
            faer::Par::Seq,
        );
        out
    }

    /// `x = x_b + Φ ω`.
    pub fn state(&self, omega: &[f64]) -> Result<Vec<f64>> {
        check_len(|| "mode coordinates".into(), self.dim, omega.len())?;
        let mut x = self.base.clone();
        for (w, c) in omega.iter().zip(self.modes.chunks_exact(self.n)) {
            x.iter_mut().zip(c).for_each(|(a, b)| *a += w * b);
        }
        Ok(x)
    }

    /// Serialise to JSON: the metadata (format version, sizes, space, kernel) as plain fields,
    /// every float as the hex digits of its bit pattern (`docs/spacetime.md`, "Saving"), so
    /// [`DecoupledModel::from_json`] restores every number exactly and frames of the reloaded
    /// model are bit-identical.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string(self).map_err(|e| Error::Format { reason: e.to_string() })
    }

    /// [`DecoupledModel::to_json`] into a writer.
    pub fn write_json<W: std::io::Write>(&self, w: W) -> Result<()> {
        serde_json::to_writer(w, self).map_err(|e| Error::Format { reason: e.to_string() })
    }

    /// Load a model saved by [`DecoupledModel::to_json`] (validated: format version, shapes,
    /// finite values).
    pub fn from_json(s: &str) -> Result<Self> {
        let m: DecoupledModel =
            serde_json::from_str(s).map_err(|e| Error::Format { reason: e.to_string() })?;
        m.validate()?;
        Ok(m)
    }

    /// [`DecoupledModel::from_json`] from a reader.
    pub fn read_json<R: std::io::Read>(r: R) -> Result<Self> {
        let m: DecoupledModel =
            serde_json::from_reader(r).map_err(|e| Error::Format { reason: e.to_string() })?;
        m.validate()?;
        Ok(m)
    }

    fn validate(&self) -> Result<()> {
        let bad = |reason: String| Err(Error::Format { reason });
        if self.format != FORMAT_VERSION {
            return bad(format!(
                "format version {} (this build reads {FORMAT_VERSION})",
                self.format
            ));
        }
        if self.point_dim == 0 || !self.n.is_multiple_of(self.point_dim) {
            return bad(format!(
                "{} coordinates per point for {} coordinates",
                self.point_dim, self.n
            ));
        }
        for (what, len, want) in [
            ("base", self.base.len(), self.n),
            ("modes", self.modes.len(), self.n * self.dim),
            ("eigenvalues", self.eigenvalues.len(), self.dim),
            ("modal_gradient", self.modal_gradient.len(), self.dim),
            ("mass", self.mass.dim(), self.n),
        ] {
            if len != want {
                return bad(format!("{what} has {len} values, expected {want}"));
            }
        }
        for (what, v) in [
            ("base", &self.base),
            ("modes", &self.modes),
            ("eigenvalues", &self.eigenvalues),
            ("modal_gradient", &self.modal_gradient),
        ] {
            check_finite(|| format!("preprocess file {what}"), v)?;
        }
        self.mass.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A badly scaled SPD pencil like a stiff model's: `K = Q diag(10^(8 t)) Qᵀ`, lumped `M`.
    fn pencil(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut rng = eigen::rng::SplitMix64::new(7);
        let a = DMatrix::from_fn(n, n, |_, _| rng.next_f64() - 0.5);
        let q = a.qr().q();
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(n, |i, _| {
            10f64.powf(8.0 * i as f64 / (n - 1) as f64)
        }));
        let k = &q * d * q.transpose();
        let k = (&k + k.transpose()) * 0.5;
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(n, |i, _| 1.0 + (i % 3) as f64));
        (k, m)
    }

    #[test]
    fn faer_and_nalgebra_decouplings_agree() {
        let (k, m) = pencil(40);
        let (values, _, res) = dense_decouple(&k, &m).unwrap();
        // The fallback path on the same pencil.
        let s: Vec<f64> = (0..40).map(|i| 1.0 / m[(i, i)].sqrt()).collect();
        let c = DMatrix::from_fn(40, 40, |i, j| s[i] * k[(i, j)] * s[j]);
        let e = c.clone().symmetric_eigen();
        let lt = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s));
        let unsorted: Vec<f64> = e.eigenvalues.iter().copied().collect();
        let (v2, _, r2) = finish_decouple(&k, &m, true, &lt, &unsorted, &e.eigenvectors);
        assert!(faer_eigen(&c).is_some());
        for (a, b) in values.iter().zip(&v2) {
            // Both backward stable: |Δλ| ≤ n ε ‖C‖ with ‖C‖ ≤ 1e8.
            assert!((a - b).abs() <= 1e-6, "{a} vs {b}");
        }
        // Every backward error at rounding level (DENSE_RESIDUAL_TOL), on both paths.
        assert!(res.iter().chain(&r2).all(|r| *r <= DENSE_RESIDUAL_TOL), "{res:?}");
    }
}

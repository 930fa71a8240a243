//! Coupled multi-point wiggly splines (thesis §2.8.2, re-derived; docs/wiggly.md §12 has the
//! derivation, the well-posedness argument and the tests).
//!
//! A piece has keyframes `t_0 < … < t_{n−1}` (`n ≥ 2`) and one linear model per keyframe, model
//! `j` linearised at keyframe `j` with `d` decoupled modes of its own `(λ, δ, g)`. Model `j` is
//! active on `I_j = [s_{j−1}, s_j]` between the *switch times* `s_j ∈ (t_j, t_{j+1})` (default:
//! the midpoints; `s_{−1} = t_0`, `s_{n−1} = t_{n−1}`), so the piece has `2(n − 1)` segments per
//! mode: `[t_0, s_0]` for model 0, `[s_{j−1}, t_j]` and `[t_j, s_j]` for an inner model,
//! `[s_{n−2}, t_{n−1}]` for the last. The curve `ω_j(t) ∈ R^d` of model `j` must
//!
//! * interpolate its keyframe, `ω_j(t_j) = κ_j`;
//! * be C² at an inner keyframe (C¹ only where a velocity `ω̇_j(t_j)` is prescribed);
//! * change basis at each switch, `ω_{j+1} = T_j ω_j + b_j`, `ω̇_{j+1} = T_j ω̇_j`,
//!   `ω̈_{j+1} = T_j ω̈_j` (the only place where modes couple);
//! * meet one [`EndCondition`] per mode at `t_0` (model 0) and at `t_{n−1}` (model `n − 1`);
//! * solve its mode's Euler–Lagrange equation (Lemma 2, eq. 2.22) on every segment;
//!
//! and, among all such curves (`d` degrees of freedom are left per switch), minimise the total
//! energy `Σ_j Σ_i ∫_{I_j} (ω̈ + 2δω̇ + λω + g)² dt` (eq. 2.31 without regularisation). The
//! printed system (eq. 2.40–2.41: one segment per model, no end conditions, smooth through each
//! keyframe) cannot reproduce the one-point spline even when all models agree; this one does
//! (with `T_j = I`, `b_j = 0` and equal parameters it is exactly
//! [`crate::WigglyProblem::solve_bc`] with velocity ends on the keyframes — see below for
//! acceleration ends).
//!
//! **Unknowns and system.** Every segment is parametrised by its Hermite data (docs/wiggly.md
//! §2): the slope `v_j` at each keyframe, the value `y_j` and slope `w_j` on the left of each
//! switch; the right side of a switch is `(T_j y_j + b_j, T_j w_j)`, so value and slope coupling
//! hold by construction. The energy is quadratic in `x = (v, y, w)` (segment forms
//! `energy::energy_form`), the remaining conditions (C² or prescribed velocity at each keyframe,
//! end conditions, acceleration coupling at each switch) are linear, `C x = c`, with one
//! Lagrange multiplier each. The KKT system `[A Cᵀ; C 0] (x, μ) = (−p, c)` (`E = xᵀAx + 2pᵀx +
//! const`) is not solved in that form: each keyframe slope is eliminated with its own
//! condition, mode by mode (static condensation, `crate::coupled_kkt`), leaving the switch data
//! and the acceleration multipliers in blocks `(y_j, w_j, ν_j)` of `3d`, a block-tridiagonal
//! system of size `3d(n − 1)`; it is solved by the banded LU with partial pivoting in
//! `O(n d³)` time and `O(n d²)` memory, never as a dense matrix, followed by one step of
//! iterative refinement. It is non-singular when every mode has a velocity condition at `t_0`
//! (a null direction would be a free vibration with zero value and slope there, hence zero, and
//! zero again after every switch), or every mode at `t_{n−1}` and all `T_j` are invertible (the
//! same argument backwards); with acceleration conditions at both ends an undamped mode can
//! resonate (reported as [`Error::Singular`]).
//!
//! **Acceleration ends.** The one-point spline with a prescribed end acceleration is not the
//! minimiser of `E_f2` in the coupled family even when all models agree: the extra knots at the
//! switches allow a lower energy (the natural condition `f(t_0) = 0` of a free end slope pulls
//! the curve), so the coupled curve differs from it (tested: its energy is lower). With velocity
//! ends (or prescribed keyframe velocities) the one-point spline is the minimiser of `E_f2` over
//! all C² interpolants and is reproduced.

use crate::batch::SplineBatch;
use crate::coupled_kkt::{Condensed, Unknowns};
use crate::error::{Error, Result, check_finite, check_knots, check_len};
use crate::params::ModeParams;
use crate::solve_bc::EndCondition;
use crate::solve_energy::validate_end;
use serde::{Deserialize, Serialize};

/// Largest relative residual of the coupled KKT system that [`CoupledProblem::solve`] accepts
/// (componentwise backward error `max_i |r_i| / (|A||x| + |b|)_i`, Oettli–Prager, with the
/// normwise row measure `‖A_i‖₁ ‖x‖_∞ + |b_i|` in rows whose componentwise denominator is at
/// rounding level, as Arioli, Demmel and Duff 1989 do for sparse systems). LU with
/// partial pivoting followed by one step of iterative refinement reaches `O(ε)` unless the
/// system is numerically singular (Skeel 1980); `1e-8` leaves seven orders of magnitude of
/// margin for rounding and still rejects a singular system that slipped past the pivot test.
pub const KKT_TOLERANCE: f64 = 1e-8;

/// The change of basis at a switch (thesis §2.8.2): mode coordinates of the next model are
/// `ω_{j+1} = T ω_j + b`, velocities and accelerations `T ω̇_j`, `T ω̈_j`. For
/// `x = z_j + Φ_j ω_j = z_{j+1} + Φ_{j+1} ω_{j+1}` with mass-orthonormal `Φ`, `T = Φ_{j+1}ᵀ M Φ_j`
/// and `b = Φ_{j+1}ᵀ M (z_j − z_{j+1})`. `T` need not be orthogonal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// `T`, `d × d`, row-major (`matrix[i·d + k]` multiplies mode `k` of the model before the
    /// switch into mode `i` of the model after it).
    pub matrix: Vec<f64>,
    /// `b`, length `d`.
    pub offset: Vec<f64>,
}

impl Transition {
    /// `T = I`, `b = 0` (both models use the same coordinates).
    pub fn identity(d: usize) -> Transition {
        let mut matrix = vec![0.0; d * d];
        for i in 0..d {
            matrix[i * d + i] = 1.0;
        }
        Transition { matrix, offset: vec![0.0; d] }
    }

    fn validate(&self, d: usize) -> Result<()> {
        check_len("transition matrix", d * d, self.matrix.len())?;
        check_len("transition offset", d, self.offset.len())?;
        check_finite("transition matrix", &self.matrix)?;
        check_finite("transition offset", &self.offset)
    }

    /// `T x (+ b)` into `out`.
    pub(crate) fn map_into(&self, x: &[f64], with_offset: bool, out: &mut [f64]) {
        let d = out.len();
        for (i, o) in out.iter_mut().enumerate() {
            let row = &self.matrix[i * d..(i + 1) * d];
            let mut acc = if with_offset { self.offset[i] } else { 0.0 };
            for (t, xk) in row.iter().zip(x) {
                acc += t * xk;
            }
            *o = acc;
        }
    }
}

/// A coupled multi-point problem (thesis §2.8.2, re-derived in docs/wiggly.md §12): keyframe
/// times, switch times, `n` linear models of `d` modes each, keyframe values per model, the
/// transitions at the switches, end conditions and optional prescribed keyframe velocities.
///
/// Model `j` (linearised at keyframe `t_j`) is active on `[s_{j−1}, s_j]`; its mode curves
/// interpolate `κ_j` at `t_j`, are C² there (C¹ where a velocity is prescribed), solve their
/// Euler–Lagrange equations (eq. 2.22) on each segment and change basis at each switch,
/// `ω_{j+1} = T_j ω_j + b_j`, `ω̇_{j+1} = T_j ω̇_j`, `ω̈_{j+1} = T_j ω̈_j`; the `d` degrees of
/// freedom left per switch minimise `Σ_j Σ_i ∫_{I_j} f² dt` (eq. 2.31). With `T_j = I`, `b_j = 0`,
/// equal parameters and velocity ends this is the one-point spline of
/// [`crate::WigglyProblem::solve_bc`].
///
/// ```
/// use wiggly::{CoupledProblem, EndCondition, ModeParams, Transition};
/// // Three keyframes, two modes; the middle model is stiffer, the last one unstable (λ < 0).
/// let p = |l: f64| ModeParams::new(l, 0.2, 0.5).unwrap();
/// let params = vec![vec![p(9.0), p(25.0)], vec![p(16.0), p(36.0)], vec![p(-4.0), p(30.0)]];
/// let values = vec![vec![0.0, 1.0], vec![0.5, -0.2], vec![0.0, 0.3]];
/// // The second model's modes are the first's rotated by 30°, shifted by b.
/// let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
/// let rot = Transition { matrix: vec![c, -s, s, c], offset: vec![0.1, 0.0] };
/// let transitions = vec![rot, Transition::identity(2)];
/// let ends = vec![EndCondition::Velocity(0.0); 2];
/// let knots = [0.0, 1.0, 2.5];
/// let prob =
///     CoupledProblem::new(&knots, params, values, transitions, ends.clone(), ends).unwrap();
/// let sol = prob.solve().unwrap();
/// // Model 1 lives on [s_0, t_1, s_1] = [0.5, 1.0, 1.75] and interpolates its keyframe.
/// let m1 = sol.model(1).unwrap();
/// assert_eq!(m1.knots(), &[0.5, 1.0, 1.75]);
/// let plan = m1.plan(&[1.0]).unwrap();
/// let mut at_t1 = [0.0; 2];
/// m1.values_into(&plan, &mut at_t1, wiggly::Parallelism::Sequential).unwrap();
/// assert!((at_t1[0] - 0.5).abs() < 1e-12 && (at_t1[1] + 0.2).abs() < 1e-12);
/// assert_eq!(sol.active_model(1.2), 1);
/// assert!(sol.residual() <= wiggly::KKT_TOLERANCE);
/// assert!(sol.switch_jumps().iter().all(|j| j.iter().all(|x| x.abs() < 1e-10)));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledProblem {
    knots: Vec<f64>,
    switches: Vec<f64>,
    params: Vec<Vec<ModeParams>>,
    values: Vec<Vec<f64>>,
    transitions: Vec<Transition>,
    start: Vec<EndCondition>,
    end: Vec<EndCondition>,
    velocities: Vec<Option<Vec<f64>>>,
}

impl CoupledProblem {
    /// Validates and stores a problem with switches at the midpoints between keyframes.
    ///
    /// * `knots`: keyframe times `t_0 < … < t_{n−1}`, `n ≥ 2`;
    /// * `params[j][i]`: parameters of mode `i` of model `j` (`n × d`, `d ≥ 1`; `λ < 0` allowed);
    /// * `values[j][i]`: keyframe value `κ_j` of mode `i` in model `j` (`n × d`);
    /// * `transitions[j]`: the change of basis at switch `j`, from model `j` to `j + 1` (`n − 1`);
    /// * `start[i]`, `end[i]`: the condition of mode `i` at `t_0` (model 0) and `t_{n−1}`
    ///   (model `n − 1`).
    ///
    /// Errors: [`Error::TooFewKnots`], [`Error::KnotsNotIncreasing`], [`Error::NonFinite`],
    /// [`Error::LengthMismatch`] (counts of models, transitions, end conditions), `d = 0`
    /// ([`Error::OutOfRange`]), per-model problems wrapped in [`Error::InModel`], per-transition
    /// problems in [`Error::InTransition`], and [`Error::SwitchOutOfRange`] if a midpoint rounds
    /// onto a keyframe.
    pub fn new(
        knots: &[f64],
        params: Vec<Vec<ModeParams>>,
        values: Vec<Vec<f64>>,
        transitions: Vec<Transition>,
        start: Vec<EndCondition>,
        end: Vec<EndCondition>,
    ) -> Result<CoupledProblem> {
        check_knots(knots)?;
        let n = knots.len();
        check_len("params (models)", n, params.len())?;
        check_len("values (models)", n, values.len())?;
        check_len("transitions", n - 1, transitions.len())?;
        let d = params[0].len();
        if d == 0 {
            return Err(Error::OutOfRange {
                what: "modes per model",
                value: 0.0,
                reason: "need at least one mode",
            });
        }
        for (j, (p, v)) in params.iter().zip(&values).enumerate() {
            let check = || -> Result<()> {
                check_len("params", d, p.len())?;
                for (i, pi) in p.iter().enumerate() {
                    pi.validate().map_err(|e| e.in_spline(i))?;
                }
                check_len("values", d, v.len())?;
                check_finite("values", v)
            };
            check().map_err(|e| e.in_model(j))?;
        }
        for (j, t) in transitions.iter().enumerate() {
            t.validate(d).map_err(|e| e.in_transition(j))?;
        }
        check_len("start conditions", d, start.len())?;
        check_len("end conditions", d, end.len())?;
        for c in &start {
            validate_end(Some(*c), "start condition")?;
        }
        for c in &end {
            validate_end(Some(*c), "end condition")?;
        }
        let mids: Vec<f64> = knots.windows(2).map(|w| w[0] + 0.5 * (w[1] - w[0])).collect();
        CoupledProblem {
            knots: knots.to_vec(),
            switches: Vec::new(),
            params,
            values,
            transitions,
            start,
            end,
            velocities: vec![None; n],
        }
        .with_switches(&mids)
    }

    /// Replaces the switch times: `switches[j] ∈ (t_j, t_{j+1})` strictly, `n − 1` of them.
    /// Errors: [`Error::LengthMismatch`], [`Error::NonFinite`], [`Error::SwitchOutOfRange`].
    pub fn with_switches(mut self, switches: &[f64]) -> Result<CoupledProblem> {
        check_len("switches", self.knots.len() - 1, switches.len())?;
        check_finite("switches", switches)?;
        for (j, &s) in switches.iter().enumerate() {
            let (a, b) = (self.knots[j], self.knots[j + 1]);
            if s <= a || s >= b {
                return Err(Error::SwitchOutOfRange { index: j, time: s, start: a, end: b });
            }
        }
        self.switches = switches.to_vec();
        Ok(self)
    }

    /// Prescribes velocities at inner keyframes (`velocities[j] = Some(ω̇_j(t_j))`, `d` values,
    /// in model `j`'s coordinates); there the curve is only C¹, as in the one-point solver's runs
    /// between prescribed velocities. Length `n`; entries `0` and `n − 1` must be `None` (the
    /// ends have their [`EndCondition`]s). Errors: [`Error::LengthMismatch`], and wrapped in
    /// [`Error::InModel`]: a wrong length, a non-finite value, or [`Error::OutOfRange`] for an
    /// end keyframe.
    pub fn with_velocities(mut self, velocities: Vec<Option<Vec<f64>>>) -> Result<CoupledProblem> {
        let n = self.knots.len();
        let d = self.dim();
        check_len("velocities (keyframes)", n, velocities.len())?;
        for (j, v) in velocities.iter().enumerate() {
            let Some(v) = v else { continue };
            let check = || -> Result<()> {
                if j == 0 || j == n - 1 {
                    return Err(Error::OutOfRange {
                        what: "prescribed velocity at keyframe",
                        value: j as f64,
                        reason: "the first and last keyframes take the start/end EndCondition",
                    });
                }
                check_len("velocities", d, v.len())?;
                check_finite("velocities", v)
            };
            check().map_err(|e| e.in_model(j))?;
        }
        self.velocities = velocities;
        Ok(self)
    }

    /// Number of modes per model, `d`.
    pub fn dim(&self) -> usize {
        self.params[0].len()
    }

    /// The keyframe times `t_0 < … < t_{n−1}`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The switch times `s_0 < … < s_{n−2}`.
    pub fn switches(&self) -> &[f64] {
        &self.switches
    }

    /// The mode parameters, `params()[j][i]` for mode `i` of model `j`.
    pub fn params(&self) -> &[Vec<ModeParams>] {
        &self.params
    }

    /// The keyframe values, `values()[j][i] = κ_{j,i}`.
    pub fn values(&self) -> &[Vec<f64>] {
        &self.values
    }

    /// The transitions at the switches.
    pub fn transitions(&self) -> &[Transition] {
        &self.transitions
    }

    /// The start conditions (one per mode of model 0).
    pub fn start(&self) -> &[EndCondition] {
        &self.start
    }

    /// The end conditions (one per mode of model `n − 1`).
    pub fn end(&self) -> &[EndCondition] {
        &self.end
    }

    /// The prescribed keyframe velocities (`None` where the curve is C²).
    pub fn velocities(&self) -> &[Option<Vec<f64>>] {
        &self.velocities
    }

    /// Solves the coupled problem (docs/wiggly.md §12): eliminates the keyframe slopes,
    /// assembles the condensed banded KKT system, factors it by banded LU with partial pivoting, refines once, checks the relative residual against
    /// [`KKT_TOLERANCE`] and builds one [`SplineBatch`] per model. `O(n d³)` time, `O(n d²)`
    /// memory.
    ///
    /// Errors: [`Error::Singular`] (context `"coupled KKT"`: e.g. an undamped mode with
    /// acceleration conditions at both ends at a resonance, or a keyframe slope whose own
    /// condition does not fix it — `row` is then its index `j·d + i`), [`Error::ResidualTooLarge`],
    /// [`Error::NonFiniteResult`] wrapped in [`Error::InModel`] and [`Error::Batch`] for a
    /// segment whose evaluator overflows.
    pub fn solve(&self) -> Result<CoupledSolution> {
        CoupledSolver::new(self)?.solve(self)
    }

    /// Whether `other` has the same system matrix (everything but keyframe values, transition
    /// offsets, end-condition values and prescribed-velocity values); `Err` names what differs.
    fn same_matrix(&self, other: &CoupledProblem) -> Result<()> {
        let kind = |c: &EndCondition| matches!(c, EndCondition::Velocity(_));
        let differs = |what| Err(Error::StructureMismatch { what });
        if self.knots != other.knots {
            return differs("knots");
        }
        if self.switches != other.switches {
            return differs("switches");
        }
        if self.params != other.params {
            return differs("params");
        }
        if self.transitions.iter().zip(&other.transitions).any(|(a, b)| a.matrix != b.matrix) {
            return differs("transition matrices");
        }
        if !self.start.iter().map(kind).eq(other.start.iter().map(kind)) {
            return differs("start condition kinds");
        }
        if !self.end.iter().map(kind).eq(other.end.iter().map(kind)) {
            return differs("end condition kinds");
        }
        if !self
            .velocities
            .iter()
            .map(Option::is_some)
            .eq(other.velocities.iter().map(Option::is_some))
        {
            return differs("keyframes with prescribed velocities");
        }
        Ok(())
    }

    /// Builds the per-model spline batches from the solved unknowns.
    fn finish(&self, u: &Unknowns) -> Result<CoupledSolution> {
        let n = self.knots.len();
        let d = self.dim();
        let mut models = Vec::with_capacity(n);
        let (mut ya, mut va) = (vec![0.0; d], vec![0.0; d]);
        for j in 0..n {
            let mut knots = Vec::with_capacity(3);
            if j > 0 {
                knots.push(self.switches[j - 1]);
                let tr = &self.transitions[j - 1];
                tr.map_into(&u.y[(j - 1) * d..j * d], true, &mut ya);
                tr.map_into(&u.w[(j - 1) * d..j * d], false, &mut va);
            }
            knots.push(self.knots[j]);
            if j + 1 < n {
                knots.push(self.switches[j]);
            }
            let m = knots.len();
            let (mut values, mut slopes) = (Vec::with_capacity(d * m), Vec::with_capacity(d * m));
            for i in 0..d {
                if j > 0 {
                    values.push(ya[i]);
                    slopes.push(va[i]);
                }
                values.push(self.values[j][i]);
                slopes.push(u.v[j * d + i]);
                if j + 1 < n {
                    values.push(u.y[j * d + i]);
                    slopes.push(u.w[j * d + i]);
                }
            }
            let batch = SplineBatch::from_hermite(&knots, &self.params[j], &values, &slopes)
                .map_err(|e| e.in_model(j))?;
            models.push(batch);
        }
        let switch_jumps = (0..n - 1)
            .map(|j| {
                let (a, b) = (&models[j], &models[j + 1]);
                let last = a.knots().len() - 1;
                let tr = &self.transitions[j];
                let mut jumps = [0.0f64; 3];
                let (mut before, mut mapped) = (vec![0.0; d], vec![0.0; d]);
                for (order, jump) in jumps.iter_mut().enumerate() {
                    let get = |s, i| knot_data(s, i, order);
                    for (k, bk) in before.iter_mut().enumerate() {
                        *bk = get(a, k)[last];
                    }
                    tr.map_into(&before, order == 0, &mut mapped);
                    for i in 0..d {
                        *jump = jump.max((get(b, i)[0] - mapped[i]).abs());
                    }
                }
                jumps
            })
            .collect();
        Ok(CoupledSolution {
            knots: self.knots.clone(),
            switches: self.switches.clone(),
            models,
            residual: u.residual,
            switch_jumps,
        })
    }
}

/// A factored coupled system (thesis §2.8.2, docs/wiggly.md §12): the banded LU of the KKT
/// matrix of one [`CoupledProblem`], reusable for every problem that differs from it only in
/// right-hand-side data — keyframe values, transition offsets `b_j`, end-condition values and
/// prescribed-velocity values. A new solve then costs `O(n d²)` (two banded triangular solves,
/// one refinement step and the residual) instead of the `O(n d³)` factorisation.
#[derive(Debug, Clone)]
pub struct CoupledSolver {
    problem: CoupledProblem,
    system: Condensed,
}

impl CoupledSolver {
    /// Eliminates the keyframe slopes and factors the condensed KKT system of `problem`
    /// (banded LU with partial pivoting; docs/wiggly.md §12).
    /// Errors: [`Error::Singular`] (context `"coupled KKT"`), [`Error::NonFiniteResult`] (wrapped
    /// in [`Error::InModel`] and [`Error::Batch`]) for a segment that overflows.
    pub fn new(problem: &CoupledProblem) -> Result<CoupledSolver> {
        Ok(CoupledSolver { problem: problem.clone(), system: Condensed::new(problem)? })
    }

    /// The problem the matrix was built from.
    pub fn problem(&self) -> &CoupledProblem {
        &self.problem
    }

    /// Solves `problem`, which must have the same matrix as the factored one (same knots,
    /// switches, parameters, transition matrices, kinds of end conditions and keyframes with
    /// prescribed velocities; [`Error::StructureMismatch`] otherwise): one banded solve, one step
    /// of iterative refinement, the residual check against [`KKT_TOLERANCE`]
    /// ([`Error::ResidualTooLarge`]), and one [`SplineBatch`] per model.
    pub fn solve(&self, problem: &CoupledProblem) -> Result<CoupledSolution> {
        self.problem.same_matrix(problem)?;
        let u = self.system.solve(problem);
        if u.residual.is_nan() || u.residual > KKT_TOLERANCE {
            return Err(Error::ResidualTooLarge {
                context: "coupled KKT",
                residual: u.residual,
                tolerance: KKT_TOLERANCE,
            });
        }
        problem.finish(&u)
    }
}

/// A solved coupled problem: one [`SplineBatch`] per model `j`, on the knots `[s_{j−1}, t_j,
/// s_j]` (model 0: `[t_0, s_0]`, model `n − 1`: `[s_{n−2}, t_{n−1}]`), holding that model's `d`
/// mode curves on its interval `I_j`; evaluate it with the batch API
/// ([`SplineBatch::plan`], [`SplineBatch::values_into`], [`SplineBatch::samples_into`],
/// [`SplineBatch::spline`]).
#[derive(Debug, Clone)]
pub struct CoupledSolution {
    knots: Vec<f64>,
    switches: Vec<f64>,
    models: Vec<SplineBatch>,
    residual: f64,
    switch_jumps: Vec<[f64; 3]>,
}

impl CoupledSolution {
    /// The per-model spline batches, in keyframe order.
    pub fn models(&self) -> &[SplineBatch] {
        &self.models
    }

    /// The spline batch of model `j` (`None` if out of range).
    pub fn model(&self, j: usize) -> Option<&SplineBatch> {
        self.models.get(j)
    }

    /// The per-model spline batches, by value.
    pub fn into_models(self) -> Vec<SplineBatch> {
        self.models
    }

    /// The keyframe times.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The switch times.
    pub fn switches(&self) -> &[f64] {
        &self.switches
    }

    /// The model active at time `t`: `j` with `s_{j−1} ≤ t < s_j` (a switch time belongs to the
    /// model after it; times outside `[t_0, t_{n−1}]` give the first or last model).
    pub fn active_model(&self, t: f64) -> usize {
        self.switches.partition_point(|&s| s <= t)
    }

    /// The relative residual (backward error, [`KKT_TOLERANCE`] says which) of the solved KKT system, at most
    /// [`KKT_TOLERANCE`].
    pub fn residual(&self) -> f64 {
        self.residual
    }

    /// Per switch `j`, the largest (over modes) absolute jump
    /// `|ω_{j+1}^{(k)}(s_j) − T_j ω_j^{(k)}(s_j) − b_j [k = 0]|` for `k = 0, 1, 2`, each model
    /// evaluated by its own segment evaluator: zero to rounding (a self-check of the solve).
    pub fn switch_jumps(&self) -> &[[f64; 3]] {
        &self.switch_jumps
    }

    /// The total energy `Σ_j Σ_i ∫_{I_j} f² dt` that the solve minimises (exact segment
    /// integrals, [`crate::Spline::energy`]).
    pub fn energy_f2(&self) -> f64 {
        self.models
            .iter()
            .map(|b| (0..b.len()).filter_map(|i| b.spline(i)).map(|s| s.energy().f2).sum::<f64>())
            .sum()
    }
}

/// Value (`order` 0), slope (1) or acceleration (2) of spline `i` at the knots.
fn knot_data(s: &SplineBatch, i: usize, order: usize) -> &[f64] {
    match order {
        0 => s.knot_values(i),
        1 => s.knot_velocities(i),
        _ => s.knot_accelerations(i),
    }
    .unwrap_or(&[])
}

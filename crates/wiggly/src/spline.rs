//! The single-spline API: a [`WigglyProblem`] (parameters, knots, keyframes) is solved into a
//! [`Spline`], which evaluates, samples and reports its energies.

use crate::basis::Regime;
use crate::energy::energies;
use crate::error::{Error, Result, check_finite, check_knots, check_len};
use crate::gram::gram;
use crate::params::{Case, ModeParams};
use crate::periodic::solve_periodic;
use crate::segment::{SegEval, Setup};
use crate::solve_bc::{EndCondition, Workspace, finish, solve_velocities};
use crate::solve_energy::{
    EnergySpec, locate, solve_energy_velocities, validate_end, validate_soft,
};
use serde::{Deserialize, Serialize};

/// One wiggly-spline problem: mode parameters, knots `t1 < … < tm` and keyframe values
/// `ω(t_k) = κ_k` (thesis Problem 2, eq. 2.21).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WigglyProblem {
    params: ModeParams,
    knots: Vec<f64>,
    values: Vec<f64>,
}

impl WigglyProblem {
    /// Validates and stores the problem. Errors: fewer than 2 knots, non-increasing or
    /// duplicate knots (with the index), NaN/inf anywhere, `values.len() != knots.len()`, and
    /// parameters out of range (see [`ModeParams::new`]).
    pub fn new(params: ModeParams, knots: &[f64], values: &[f64]) -> Result<Self> {
        params.validate()?;
        check_knots(knots)?;
        check_len("values", knots.len(), values.len())?;
        check_finite("values", values)?;
        Ok(WigglyProblem { params, knots: knots.to_vec(), values: values.to_vec() })
    }

    /// The mode parameters.
    pub fn params(&self) -> &ModeParams {
        &self.params
    }

    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The keyframe values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Interpolation with end conditions (thesis eq. 2.33, §2.5.3; velocity or acceleration at
    /// each end). `O(m)`.
    pub fn solve_bc(&self, start: EndCondition, end: EndCondition) -> Result<Spline> {
        validate_end(Some(start), "start condition")?;
        validate_end(Some(end), "end condition")?;
        let mut ws = Workspace::new();
        ws.prepare(&self.params, &self.knots)?;
        let mut vel = vec![0.0; self.knots.len()];
        solve_velocities(&mut ws, &self.values, start, end, &mut vel)?;
        self.finish(&ws, vel)
    }

    /// The periodic (looping) interpolating spline: C² closure between `t_m` and `t_1`.
    /// Requires `values[0] == values[m−1]`.
    pub fn solve_periodic(&self) -> Result<Spline> {
        let m = self.values.len();
        let (first, last) = (self.values[0], self.values[m - 1]);
        if first != last {
            return Err(Error::PeriodicMismatch { first, last });
        }
        let mut ws = Workspace::new();
        ws.prepare(&self.params, &self.knots)?;
        let mut vel = vec![0.0; m];
        solve_periodic(&mut ws, &self.values, &mut vel)?;
        self.finish(&ws, vel)
    }

    /// The energy-minimising spline (thesis eq. 2.31–2.32): minimises
    /// `E_f2 + α E_L2 + β E_v + γ E_a + Σ soft` with hard interpolation and C² continuity.
    pub fn solve_energy(&self, spec: &EnergySpec) -> Result<Spline> {
        spec.regularization.validate()?;
        validate_soft(&spec.soft, &self.knots)?;
        validate_end(spec.start, "start condition")?;
        validate_end(spec.end, "end condition")?;
        let mut ws = Workspace::new();
        ws.prepare(&self.params, &self.knots)?;
        let mut vel = vec![0.0; self.knots.len()];
        solve_energy_velocities(
            &mut ws,
            &self.params,
            &self.knots,
            &self.values,
            &spec.regularization,
            &spec.soft,
            |i| spec.soft[i].target,
            spec.start,
            spec.end,
            &mut vel,
        )?;
        self.finish(&ws, vel)
    }

    fn finish(&self, ws: &Workspace, vel: Vec<f64>) -> Result<Spline> {
        let m = self.knots.len();
        let mut segs = vec![SegEval::default(); m - 1];
        let mut acc = vec![0.0; m];
        finish(&ws.setups, &self.values, &vel, &mut segs, &mut acc)?;
        Ok(Spline {
            params: self.params,
            knots: self.knots.clone(),
            values: self.values.clone(),
            velocities: vel,
            accelerations: acc,
            segs,
        })
    }
}

/// One evaluation of a spline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time.
    pub t: f64,
    /// `ω(t)`.
    pub value: f64,
    /// `ω'(t)`.
    pub velocity: f64,
    /// `ω''(t)`.
    pub acceleration: f64,
    /// The artificial force `f(t) = ω'' + 2δω' + λω + g` (eq. 2.20).
    pub force: f64,
}

/// The energies of a spline (exact segment integrals, thesis §2.5.2).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Energies {
    /// `E_f2 = ∫ f² dt`, `f = ω'' + 2δω' + λω + g`.
    pub f2: f64,
    /// `E_L2 = ∫ ω² dt`.
    pub l2: f64,
    /// `E_v = ∫ ω'² dt`.
    pub velocity: f64,
    /// `E_a = ∫ ω''² dt`.
    pub acceleration: f64,
}

/// A solved wiggly spline: C² on `[t1, tm]`, in every segment a solution of
/// `ω'''' + 2(λ − 2δ²) ω'' + λ² ω + λ g = 0` (Lemma 2, eq. 2.22).
#[derive(Debug, Clone)]
pub struct Spline {
    params: ModeParams,
    knots: Vec<f64>,
    values: Vec<f64>,
    velocities: Vec<f64>,
    accelerations: Vec<f64>,
    segs: Vec<SegEval>,
}

impl Spline {
    pub(crate) fn from_parts(
        params: ModeParams,
        knots: Vec<f64>,
        values: Vec<f64>,
        velocities: Vec<f64>,
        accelerations: Vec<f64>,
        segs: Vec<SegEval>,
    ) -> Spline {
        Spline { params, knots, values, velocities, accelerations, segs }
    }

    /// The mode parameters.
    pub fn params(&self) -> &ModeParams {
        &self.params
    }

    /// The knots `t1 < … < tm`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The keyframe values `ω(t_k)`.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The velocities `ω'(t_k)` at the knots.
    pub fn knot_velocities(&self) -> &[f64] {
        &self.velocities
    }

    /// The accelerations `ω''(t_k)` at the knots (continuous there, C²).
    pub fn knot_accelerations(&self) -> &[f64] {
        &self.accelerations
    }

    fn check_time(&self, t: f64) -> Result<()> {
        let (a, b) = (self.knots[0], self.knots[self.knots.len() - 1]);
        if t >= a && t <= b {
            Ok(())
        } else {
            Err(Error::TimeOutOfRange { time: t, start: a, end: b })
        }
    }

    /// Value, velocity, acceleration and artificial force at `t ∈ [t1, tm]`.
    pub fn eval(&self, t: f64) -> Result<Sample> {
        self.check_time(t)?;
        Ok(self.eval_unchecked(t))
    }

    fn eval_unchecked(&self, t: f64) -> Sample {
        let (j, s) = locate(&self.knots, t);
        let [v, d1, d2] = self.segs[j].eval3(s);
        let p = &self.params;
        Sample {
            t,
            value: v,
            velocity: d1,
            acceleration: d2,
            force: d2 + 2.0 * p.delta * d1 + p.lambda * v + p.g,
        }
    }

    /// `ω(t)`.
    pub fn value(&self, t: f64) -> Result<f64> {
        self.check_time(t)?;
        let (j, s) = locate(&self.knots, t);
        Ok(self.segs[j].value(s))
    }

    /// The derivative `ω^{(order)}(t)` for `order ≤ 4` (inside a segment; at a knot, the
    /// right segment's value — orders 3 and 4 jump at knots). Orders above 4 are an error.
    pub fn derivative(&self, t: f64, order: usize) -> Result<f64> {
        self.check_time(t)?;
        if order > 4 {
            return Err(Error::OutOfRange {
                what: "derivative order",
                value: order as f64,
                reason: "must be <= 4",
            });
        }
        let (j, s) = locate(&self.knots, t);
        Ok(self.segs[j].derivative(s, order))
    }

    /// `n` samples on the uniform grid `t1 + i (tm − t1)/(n − 1)` (both ends included; `n = 1`
    /// gives `t1`, `n = 0` nothing).
    pub fn sample(&self, n: usize) -> Vec<Sample> {
        let (a, b) = (self.knots[0], self.knots[self.knots.len() - 1]);
        (0..n)
            .map(|i| {
                let t = if n <= 1 {
                    a
                } else if i == n - 1 {
                    b
                } else {
                    a + (b - a) * (i as f64) / ((n - 1) as f64)
                };
                self.eval_unchecked(t)
            })
            .collect()
    }

    /// Samples at the given times (each must lie in `[t1, tm]`).
    pub fn sample_at(&self, times: &[f64]) -> Result<Vec<Sample>> {
        times.iter().map(|&t| self.eval(t)).collect()
    }

    /// Self-check of continuity: for each interior knot `t_k` (`k = 2..m−1`), the jumps
    /// `[ω, ω', ω'']` between the right end of segment `k−1` and the left end of segment `k`
    /// (each segment evaluated by its own closed form). All three vanish to rounding for a C²
    /// spline; the jump of `ω'''` (the impulse at a keyframe) is `jumps3`.
    pub fn jumps(&self) -> Vec<[f64; 3]> {
        self.segs
            .windows(2)
            .zip(self.knots.windows(3))
            .map(|(s, t)| {
                let l = s[0].eval3(0.5 * (t[1] - t[0]));
                let r = s[1].eval3(-0.5 * (t[2] - t[1]));
                [r[0] - l[0], r[1] - l[1], r[2] - l[2]]
            })
            .collect()
    }

    /// The jump of `ω'''` at each interior knot (generally non-zero: the keyframe impulse).
    pub fn jumps3(&self) -> Vec<f64> {
        self.segs
            .windows(2)
            .zip(self.knots.windows(3))
            .map(|(s, t)| {
                s[1].derivative(-0.5 * (t[2] - t[1]), 3) - s[0].derivative(0.5 * (t[1] - t[0]), 3)
            })
            .collect()
    }

    /// `[ω, ω', ω'']` at `t1` (first segment) minus the same at `tm` (last segment): zero to
    /// rounding for a periodic spline (C² closure).
    pub fn wrap_jump(&self) -> [f64; 3] {
        let m = self.knots.len();
        let a = self.segs[0].eval3(-0.5 * (self.knots[1] - self.knots[0]));
        let b = self.segs[m - 2].eval3(0.5 * (self.knots[m - 1] - self.knots[m - 2]));
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }

    /// The energies `E_f2`, `E_L2`, `E_v`, `E_a` (exact segment integrals).
    pub fn energy(&self) -> Energies {
        let p = &self.params;
        let mut e = Energies::default();
        for j in 0..self.segs.len() {
            let Some(s) = Setup::new(p.lambda, p.delta, p.g, self.knots[j + 1] - self.knots[j])
            else {
                continue;
            };
            let xi =
                [self.values[j], self.velocities[j], self.values[j + 1], self.velocities[j + 1]];
            let c = s.coeffs(&xi);
            let g = gram(&s.basis);
            let se = energies(&s.basis, &g, &c, s.beta, p.delta, p.lambda, p.g);
            e.f2 += se.f2;
            e.l2 += se.l2;
            e.velocity += se.v;
            e.acceleration += se.a;
        }
        e
    }

    /// The energy-form objective of this spline under `spec` (thesis eq. 2.31 plus the soft
    /// terms `E_{k,soft}`):
    ///
    /// ```text
    /// E_f2 + α E_L2 + β E_v + γ E_a + Σ_j w_j (ω^{(o_j)}(t̄_j) − target_j)²
    /// ```
    ///
    /// with the weights of `spec.regularization` and `spec.soft`, the energies of
    /// [`Spline::energy`] and the soft terms evaluated pointwise with [`Spline::derivative`].
    /// This is the quantity [`WigglyProblem::solve_energy`] minimises, computed from the spline
    /// itself rather than from the solver's assembly, so it can be evaluated for any spline on
    /// the same knots (e.g. to compare the minimiser with other interpolants). The hard end
    /// conditions `spec.start` and `spec.end` are constraints, not terms, and do not enter.
    ///
    /// Errors: [`Error::TimeOutOfRange`] when a soft constraint's time lies outside
    /// `[t1, tm]`. Weights are taken as given (not validated): a negative weight gives a
    /// negative term.
    pub fn objective(&self, spec: &EnergySpec) -> Result<f64> {
        let e = self.energy();
        let r = &spec.regularization;
        let mut total =
            e.f2 + r.l2 * e.l2 + r.velocity * e.velocity + r.acceleration * e.acceleration;
        for c in &spec.soft {
            total += c.weight * (self.derivative(c.time, c.order.index())? - c.target).powi(2);
        }
        Ok(total)
    }

    /// The thesis case (§2.5.1) of each segment. All segments share `(λ, δ)`, so the entries are
    /// equal; the per-segment form matches [`Spline::segment_regimes`].
    pub fn segment_cases(&self) -> Vec<Case> {
        vec![self.params.case(); self.segs.len()]
    }

    /// The numerical regime (basis) used on each segment (depends on the segment length).
    pub fn segment_regimes(&self) -> Vec<Regime> {
        let p = &self.params;
        self.knots
            .windows(2)
            .map(|w| crate::basis::Basis::new(p.lambda, p.delta, w[1] - w[0]).regime())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve_energy::{Order, Regularization, SoftConstraint};

    fn bc_spline() -> Spline {
        let p = ModeParams::new(25.0, 0.5, 1.0).unwrap();
        let prob = WigglyProblem::new(p, &[0.0, 0.7, 1.5, 2.0], &[0.0, 1.0, -0.5, 0.2]).unwrap();
        prob.solve_bc(EndCondition::Velocity(0.3), EndCondition::Acceleration(-1.0)).unwrap()
    }

    #[test]
    fn objective_weights_the_energies() {
        let s = bc_spline();
        let e = s.energy();
        let spec = EnergySpec {
            regularization: Regularization { l2: 2.0, velocity: 0.5, acceleration: 0.25 },
            ..Default::default()
        };
        let want = e.f2 + 2.0 * e.l2 + 0.5 * e.velocity + 0.25 * e.acceleration;
        // The same sum in the same order: equal to the last bit.
        assert_eq!(s.objective(&spec).unwrap(), want);
        assert_eq!(s.objective(&EnergySpec::default()).unwrap(), e.f2);
    }

    #[test]
    fn soft_terms_use_the_constraint_order() {
        let s = bc_spline();
        let base = s.objective(&EnergySpec::default()).unwrap();
        let t = 1.1;
        for (order, n) in [(Order::Position, 0), (Order::Velocity, 1), (Order::Acceleration, 2)] {
            let exact = s.derivative(t, n).unwrap();
            let soft = |target: f64| EnergySpec {
                soft: vec![SoftConstraint { time: t, target, weight: 3.0, order }],
                // Hard end conditions are constraints, not terms: they must not change the value.
                start: Some(EndCondition::Velocity(100.0)),
                ..Default::default()
            };
            // A target met exactly adds nothing (a wrong derivative order would add a lot:
            // the three derivatives at t differ by O(1)).
            assert_eq!(s.objective(&soft(exact)).unwrap(), base, "{order:?}");
            // Missing it by 0.5 adds 3 · 0.25; the only error is the rounding of one sum of
            // O(base) terms (≤ a few ulps of base, allowed 1e-12 relative).
            let d = s.objective(&soft(exact + 0.5)).unwrap() - base;
            assert!((d - 0.75).abs() <= 1e-12 * base.max(1.0), "{order:?}: {d}");
        }
    }

    #[test]
    fn soft_time_outside_the_knots_is_an_error() {
        let s = bc_spline();
        let spec = EnergySpec {
            soft: vec![SoftConstraint {
                time: 2.5,
                target: 0.0,
                weight: 1.0,
                order: Order::Position,
            }],
            ..Default::default()
        };
        assert!(
            matches!(s.objective(&spec), Err(Error::TimeOutOfRange { time, .. }) if time == 2.5)
        );
    }
}

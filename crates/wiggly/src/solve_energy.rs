//! The energy-minimising spline (thesis §2.5.2, eq. 2.31–2.32).
//!
//! Minimise `E_reg = E_f2 + α E_L2 + β E_v + γ E_a` (eq. 2.31, here
//! [`Regularization`]`{ l2: α, velocity: β, acceleration: γ }`) plus weighted soft constraints
//! `Σ_j w_j (ω^{(o_j)}(t̄_j) − target_j)²` on position, velocity or acceleration at any times in
//! `[t1, tm]`, over the piecewise wiggly functions (each segment in the four-dimensional space of
//! eq. 2.23), subject to hard interpolation `ω(t_k) = κ_k`, C¹ and C² continuity (eq. 2.32) and,
//! optionally, hard end conditions.
//!
//! With the Hermite parametrisation (`segment.rs`) interpolation and C¹ hold by construction and
//! the unknowns are the knot velocities; the energy is `vᵀHv + 2gᵀv + const` with `H`
//! tridiagonal (segment energy forms and soft terms). The thesis' Lagrangian system of size
//! `8m − 10` is replaced by a null-space method: the C² rows at the interior knots are the
//! positive definite system of the velocity-end problem, so the feasible velocities are
//! `v = v_p + v_1 z_a + v_m z_b` (one tridiagonal factorisation, three right-hand sides), and the
//! minimisation over `(v_1, v_m)` — with up to two hard end rows — is a KKT system of size ≤ 4.
//! `O(m)` overall. Without regularisation and soft terms the minimiser of `E_f2` can be
//! non-unique (a free vibration through all keyframes): the reduced Hessian is then singular
//! and [`crate::Error::Singular`] is returned.

use crate::banded::{dense_solve, tridiag_solve_multi};
use crate::basis::{Kind, Series};
use crate::energy::{Form, Map, energy_form, maps, point_functional};
use crate::error::{Error, Result, check_weight};
use crate::gram::gram_with;
use crate::params::ModeParams;
use crate::solve_bc::{EndCondition, Workspace, c2_row, end_row};
use serde::{Deserialize, Serialize};

/// Regularisation weights of eq. 2.31 (all `≥ 0`): `l2` = α (on `E_L2 = ∫ ω²`), `velocity` = β
/// (on `E_v = ∫ ω'²`), `acceleration` = γ (on `E_a = ∫ ω''²`). Not to be confused with the
/// Rayleigh coefficients of [`ModeParams::from_rayleigh`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Regularization {
    /// Weight α of `∫ ω² dt`.
    pub l2: f64,
    /// Weight β of `∫ ω'² dt`.
    pub velocity: f64,
    /// Weight γ of `∫ ω''² dt`.
    pub acceleration: f64,
}

impl Regularization {
    pub(crate) fn validate(&self) -> Result<()> {
        check_weight("regularization l2", self.l2)?;
        check_weight("regularization velocity", self.velocity)?;
        check_weight("regularization acceleration", self.acceleration)
    }
}

/// Which derivative a soft constraint acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Order {
    /// `ω(t̄)`.
    Position,
    /// `ω'(t̄)`.
    Velocity,
    /// `ω''(t̄)`.
    Acceleration,
}

impl Order {
    pub(crate) fn index(self) -> usize {
        match self {
            Order::Position => 0,
            Order::Velocity => 1,
            Order::Acceleration => 2,
        }
    }
}

/// A soft constraint `weight · (ω^{(order)}(time) − target)²` (thesis `E_{k,soft}`, weights
/// `η_j`), with `time ∈ [t1, tm]` and `weight ≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SoftConstraint {
    /// Time `t̄` of the constraint.
    pub time: f64,
    /// Target value of the derivative.
    pub target: f64,
    /// Least-squares weight.
    pub weight: f64,
    /// Which derivative.
    pub order: Order,
}

/// The energy form's specification (everything besides parameters, knots and keyframes).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergySpec {
    /// Regularisation weights α, β, γ.
    pub regularization: Regularization,
    /// Soft constraints.
    pub soft: Vec<SoftConstraint>,
    /// Optional hard condition at `t1` (default: natural, from the minimisation).
    pub start: Option<EndCondition>,
    /// Optional hard condition at `tm`.
    pub end: Option<EndCondition>,
}

/// Validates soft constraints (times, targets, weights) against `[t1, tm]`.
pub(crate) fn validate_soft(soft: &[SoftConstraint], knots: &[f64]) -> Result<()> {
    let (t1, tm) = (knots[0], knots[knots.len() - 1]);
    for (i, c) in soft.iter().enumerate() {
        for (what, v) in
            [("soft time", c.time), ("soft target", c.target), ("soft weight", c.weight)]
        {
            if !v.is_finite() {
                return Err(Error::NonFinite { what, index: i, value: v });
            }
        }
        check_weight("soft weight", c.weight)?;
        if c.time < t1 || c.time > tm {
            return Err(Error::SoftConstraintOutOfRange {
                index: i,
                time: c.time,
                start: t1,
                end: tm,
            });
        }
    }
    Ok(())
}

/// Validates hard end conditions.
pub(crate) fn validate_end(c: Option<EndCondition>, what: &'static str) -> Result<()> {
    if let Some(c) = c {
        let v = c.value();
        if !v.is_finite() {
            return Err(Error::NonFinite { what, index: 0, value: v });
        }
    }
    Ok(())
}

/// Segment index containing `t` (segments are `[t_j, t_{j+1}]`; a knot belongs to the segment on
/// its right, the last knot to the last segment) and the local time in it.
#[inline]
pub(crate) fn locate(knots: &[f64], t: f64) -> (usize, f64) {
    let m = knots.len();
    let j = knots.partition_point(|&k| k <= t).clamp(1, m - 1) - 1;
    (j, t - 0.5 * (knots[j] + knots[j + 1]))
}

/// Solves for the knot velocities of the energy-minimising spline (prepared workspace).
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_energy_velocities(
    ws: &mut Workspace,
    p: &ModeParams,
    knots: &[f64],
    y: &[f64],
    reg: &Regularization,
    soft: &[SoftConstraint],
    target: impl Fn(usize) -> f64,
    start: Option<EndCondition>,
    end: Option<EndCondition>,
    vel: &mut [f64],
) -> Result<()> {
    let m = y.len();
    // E = vᵀ H v + 2 gᵀ v + const over the knot velocities, H symmetric tridiagonal
    // (hd: diagonal, ho[k]: entry (k, k+1)).
    for buf in ws.ework.iter_mut() {
        buf.clear();
        buf.resize(m, 0.0);
    }
    let [hd, ho, gl, vp, za, zb] = &mut ws.ework;
    // The energy form depends only on (λ, δ, g, h): reuse it across segments of equal length.
    let mut cache: Option<(f64, [Map; 3], Option<Series>, Form)> = None;
    for j in 0..m - 1 {
        let s = &ws.setups[j];
        let h = knots[j + 1] - knots[j];
        if cache.as_ref().is_none_or(|c| c.0 != h) {
            let mp = maps(s);
            let series = match s.basis.kind {
                Kind::Slow { ahat, bhat, .. } => Some(Series::new(ahat, bhat)),
                Kind::Closed(_) => None,
            };
            let g = gram_with(&s.basis, series.as_ref());
            let q = energy_form(
                &s.basis,
                &g,
                &mp,
                p.delta,
                p.lambda,
                p.g,
                reg.l2,
                reg.velocity,
                reg.acceleration,
            );
            cache = Some((h, mp, series, q));
        }
        let Some((_, mp, series, q0)) = &cache else { continue };
        let mut q = *q0;
        for (i, c) in soft.iter().enumerate() {
            if c.weight == 0.0 {
                continue;
            }
            let (js, at) = locate(knots, c.time);
            if js != j {
                continue;
            }
            let phi = point_functional(s, series.as_ref(), mp, at, c.order.index());
            let (w, tau) = (c.weight, target(i));
            for a in 0..5 {
                for b in 0..5 {
                    q[a][b] += w * phi[a] * phi[b];
                }
                q[a][4] -= w * tau * phi[a];
                q[4][a] -= w * tau * phi[a];
            }
        }
        hd[j] += q[1][1];
        hd[j + 1] += q[3][3];
        ho[j] += q[1][3];
        gl[j] += q[1][0] * y[j] + q[1][2] * y[j + 1] + q[1][4];
        gl[j + 1] += q[3][0] * y[j] + q[3][2] * y[j + 1] + q[3][4];
    }
    // C²-feasible velocities: v = v_p + θ₁ z_a + θ₂ z_b, θ = (v_1, v_m), from the interior C²
    // rows (the positive definite system of the velocity-end problem, three right-hand sides).
    vp[0] = 0.0;
    za[0] = 1.0;
    zb[m - 1] = 1.0;
    if m > 2 {
        let ni = m - 2;
        for buf in ws.tri.iter_mut() {
            buf.clear();
            buf.resize(ni, 0.0);
        }
        let [dl, d, du, du2] = &mut ws.tri;
        for i in 1..m - 1 {
            let r = c2_row(&ws.setups, y, i);
            let k = i - 1;
            d[k] = r.coef[1];
            if i >= 2 {
                dl[k - 1] = r.coef[0];
            }
            if i + 2 < m {
                du[k] = r.coef[2];
            }
            vp[i] = r.rhs;
            za[i] = if i == 1 { -r.coef[0] } else { 0.0 };
            zb[i] = if i == m - 2 { -r.coef[2] } else { 0.0 };
        }
        let mut rhs = [&mut vp[1..m - 1], &mut za[1..m - 1], &mut zb[1..m - 1]];
        tridiag_solve_multi(dl, d, du, du2, &mut rhs, "energy")?;
    }
    // Reduced problem: Ĥ = Zᵀ H Z, ĝ = Zᵀ (H v_p + g), plus hard end rows C θ = c.
    let hmul = |x: &[f64], k: usize| {
        let mut v = hd[k] * x[k];
        if k > 0 {
            v += ho[k - 1] * x[k - 1];
        }
        if k + 1 < m {
            v += ho[k] * x[k + 1];
        }
        v
    };
    let (mut haa, mut hab, mut hbb, mut ga, mut gb) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..m {
        let (hza, hzb, hvp) = (hmul(za, k), hmul(zb, k), hmul(vp, k) + gl[k]);
        haa += za[k] * hza;
        hab += za[k] * hzb;
        hbb += zb[k] * hzb;
        ga += za[k] * hvp;
        gb += zb[k] * hvp;
    }
    let mut a = [[0.0; 5]; 4];
    a[0][..2].copy_from_slice(&[haa, hab]);
    a[1][..2].copy_from_slice(&[hab, hbb]);
    a[0][4] = -ga;
    a[1][4] = -gb;
    let mut nrow = 2;
    for (cond, at_end) in [(start, false), (end, true)] {
        let Some(c) = cond else { continue };
        let r = end_row(&ws.setups, y, c, at_end);
        let (mut ca, mut cb, mut rhs) = (0.0, 0.0, r.rhs);
        for k in 0..r.len {
            let col = r.cols[k];
            ca += r.coef[k] * za[col];
            cb += r.coef[k] * zb[col];
            rhs -= r.coef[k] * vp[col];
        }
        a[nrow][..2].copy_from_slice(&[ca, cb]);
        a[0][nrow] = ca;
        a[1][nrow] = cb;
        a[nrow][4] = rhs;
        nrow += 1;
    }
    let theta = dense_solve(&mut a, nrow, "energy")?;
    for k in 0..m {
        vel[k] = vp[k] + theta[0] * za[k] + theta[1] * zb[k];
    }
    Ok(())
}

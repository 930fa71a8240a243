//! Interpolation with end conditions (thesis §2.5.3, eq. 2.33): the spline through the keyframes
//! `ω(t_k) = κ_k`, C² at the interior knots, and one condition at each end — a prescribed
//! velocity (eq. 2.33) or a prescribed acceleration ("as an alternative … start and end
//! acceleration").
//!
//! In the Hermite parametrisation (see `segment.rs`) the unknowns are the knot velocities
//! `v_1..v_m`. The C² condition at an interior knot couples `v_{k−1}, v_k, v_{k+1}`, so the
//! thesis' banded system of size `4(m−1)` condenses to an `m×m` tridiagonal system, solved by
//! a tridiagonal LU with partial pivoting (`dgtsv`) in `O(m)`. For velocity end conditions this system is
//! (half) the Hessian of `E_f2` with respect to the interior velocities — the C² equation at a
//! knot is `∂E_f2/∂v_k = 2 (f(t_k⁻) − f(t_k⁺)) = 0` — hence symmetric positive definite. With
//! acceleration end conditions it is symmetric but indefinite, and singular at resonances (e.g.
//! `δ = 0`, `λ = (π/h)²`, one segment: `sin(πs/h)` has zero values and accelerations at both
//! ends), which is reported as [`crate::Error::Singular`].

use crate::banded::Banded;
use crate::error::{Error, Result};
use crate::params::ModeParams;
use crate::segment::{SegEval, Setup};
use serde::{Deserialize, Serialize};

/// A condition at one end of the spline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndCondition {
    /// Prescribed velocity `ω'(t) = v` (thesis eq. 2.33, `Ψ_start`, `Ψ_end`).
    Velocity(f64),
    /// Prescribed acceleration `ω''(t) = a`.
    Acceleration(f64),
}

impl EndCondition {
    pub(crate) fn value(&self) -> f64 {
        match *self {
            EndCondition::Velocity(v) | EndCondition::Acceleration(v) => v,
        }
    }
}

/// Reusable buffers for one spline at a time (one per thread in a batch).
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    pub setups: Vec<Setup>,
    pub band: Banded,
    pub rhs: Vec<f64>,
    pub rhs2: Vec<f64>,
    /// Tridiagonal storage (sub-, main, super-diagonal, fill-in).
    pub tri: [Vec<f64>; 4],
    /// Energy form: `H` diagonal and off-diagonal, gradient, `v_p`, `z_a`, `z_b`.
    pub ework: [Vec<f64>; 6],
}

impl Workspace {
    pub fn new() -> Workspace {
        Workspace {
            setups: Vec::new(),
            band: Banded::new(),
            rhs: Vec::new(),
            rhs2: Vec::new(),
            tri: Default::default(),
            ework: Default::default(),
        }
    }

    /// Builds the per-segment setups for `params` on `knots` (validated by the caller).
    pub fn prepare(&mut self, p: &ModeParams, knots: &[f64]) -> Result<()> {
        self.setups.resize(knots.len() - 1, Setup::default());
        // A setup depends only on (λ, δ, g, h): segments of equal length (uniform keyframe
        // spacing is common) share it, bit for bit.
        let mut prev_h = f64::NAN;
        for j in 0..knots.len() - 1 {
            let h = knots[j + 1] - knots[j];
            if h == prev_h {
                self.setups[j] = self.setups[j - 1];
            } else if !self.setups[j].init(p.lambda, p.delta, p.g, h) {
                return Err(Error::NonFiniteResult { segment: j });
            }
            prev_h = h;
        }
        Ok(())
    }
}

/// One linear row `Σ coef_i v_{col_i} = rhs` over knot velocities.
pub(crate) struct Row {
    pub cols: [usize; 3],
    pub coef: [f64; 3],
    pub len: usize,
    pub rhs: f64,
}

/// The C² row at interior knot `i` (`1 ≤ i ≤ m−2`): `ω''_{i−1}(t_i) − ω''_i(t_i) = 0`.
pub(crate) fn c2_row(setups: &[Setup], y: &[f64], i: usize) -> Row {
    let l = &setups[i - 1];
    let r = &setups[i];
    Row {
        cols: [i - 1, i, i + 1],
        coef: [l.rp[1], l.rp[3] - r.rm[1], -r.rm[3]],
        len: 3,
        rhs: -(l.rp[0] * y[i - 1] + l.rp[2] * y[i] + l.pp
            - r.rm[0] * y[i]
            - r.rm[2] * y[i + 1]
            - r.pm),
    }
}

/// The row of an end condition (`at_end` selects `t_m`).
pub(crate) fn end_row(setups: &[Setup], y: &[f64], cond: EndCondition, at_end: bool) -> Row {
    let m = y.len();
    match (cond, at_end) {
        (EndCondition::Velocity(v), false) => {
            Row { cols: [0, 0, 0], coef: [1.0, 0.0, 0.0], len: 1, rhs: v }
        }
        (EndCondition::Velocity(v), true) => {
            Row { cols: [m - 1, 0, 0], coef: [1.0, 0.0, 0.0], len: 1, rhs: v }
        }
        (EndCondition::Acceleration(a), false) => {
            let s = &setups[0];
            Row {
                cols: [0, 1, 0],
                coef: [s.rm[1], s.rm[3], 0.0],
                len: 2,
                rhs: a - s.pm - s.rm[0] * y[0] - s.rm[2] * y[1],
            }
        }
        (EndCondition::Acceleration(a), true) => {
            let s = &setups[m - 2];
            Row {
                cols: [m - 2, m - 1, 0],
                coef: [s.rp[1], s.rp[3], 0.0],
                len: 2,
                rhs: a - s.pp - s.rp[0] * y[m - 2] - s.rp[2] * y[m - 1],
            }
        }
    }
}

/// Solves for the knot velocities (prepared workspace).
pub(crate) fn solve_velocities(
    ws: &mut Workspace,
    y: &[f64],
    start: EndCondition,
    end: EndCondition,
    vel: &mut [f64],
) -> Result<()> {
    let m = y.len();
    for buf in ws.tri.iter_mut() {
        buf.clear();
        buf.resize(m, 0.0);
    }
    let [dl, d, du, du2] = &mut ws.tri;
    // Row i has entries at columns i−1 (dl[i−1]), i (d[i]) and i+1 (du[i]).
    let mut put = |i: usize, r: Row| {
        for k in 0..r.len {
            let c = r.cols[k];
            if c == i {
                d[i] += r.coef[k];
            } else if c + 1 == i {
                dl[c] += r.coef[k];
            } else {
                du[i] += r.coef[k];
            }
        }
        vel[i] = r.rhs;
    };
    put(0, end_row(&ws.setups, y, start, false));
    for i in 1..m - 1 {
        put(i, c2_row(&ws.setups, y, i));
    }
    put(m - 1, end_row(&ws.setups, y, end, true));
    crate::banded::tridiag_solve_multi(dl, d, du, du2, &mut [vel], "boundary conditions")
}

/// From knot values and velocities: the segment evaluators and the knot accelerations.
pub(crate) fn finish(
    setups: &[Setup],
    y: &[f64],
    vel: &[f64],
    segs: &mut [SegEval],
    acc: &mut [f64],
) -> Result<()> {
    let m = y.len();
    for j in 0..m - 1 {
        let xi = [y[j], vel[j], y[j + 1], vel[j + 1]];
        let s = &setups[j];
        s.eval_into(&xi, &mut segs[j]);
        acc[j] = s.rm[0] * xi[0] + s.rm[1] * xi[1] + s.rm[2] * xi[2] + s.rm[3] * xi[3] + s.pm;
        if j == m - 2 {
            acc[m - 1] =
                s.rp[0] * xi[0] + s.rp[1] * xi[1] + s.rp[2] * xi[2] + s.rp[3] * xi[3] + s.pp;
        }
        if !(acc[j].is_finite() && vel[j].is_finite()) {
            return Err(Error::NonFiniteResult { segment: j });
        }
    }
    if !(acc[m - 1].is_finite() && vel[m - 1].is_finite()) {
        return Err(Error::NonFiniteResult { segment: m - 2 });
    }
    Ok(())
}

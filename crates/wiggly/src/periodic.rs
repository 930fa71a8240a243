//! Periodic (looping) interpolating splines: `ω(t_m) = ω(t_1)` (the keyframes must agree),
//! `ω'(t_m) = ω'(t_1)` and `ω''(t_m) = ω''(t_1)`, i.e. C² closure between `t_m` and `t_1`.
//!
//! Unknowns are the velocities `v_1..v_{m−1}` (`v_m = v_1`); the C² equations at all knots, with
//! knot 1 ≡ knot m, form a cyclic tridiagonal system. It is solved in `O(m)` by bordering: the
//! block of knots `2..m−1` is the tridiagonal system of the velocity-end problem (positive
//! definite, see `solve_bc.rs`), solved for two right-hand sides; `v_1` then follows from the
//! first row. A vanishing border pivot means a free periodic vibration through all keyframes
//! (e.g. undamped, loop length a multiple of the period) and is reported as singular.

use crate::banded::PIVOT_TOL;
use crate::error::{Error, Result};
use crate::solve_bc::Workspace;

/// Solves for `v_1..v_m` (`vel[m−1] = vel[0]`) of the periodic spline (prepared workspace).
pub(crate) fn solve_periodic(ws: &mut Workspace, y: &[f64], vel: &mut [f64]) -> Result<()> {
    let m = y.len();
    let n = m - 1;
    // Row i (knot i, 0 ≤ i < n): left segment L = (i + n − 1) % n, right segment i.
    let row = |i: usize| -> ([usize; 3], [f64; 3], f64) {
        let l = &ws.setups[(i + n - 1) % n];
        let r = &ws.setups[i];
        let yl = (i + n - 1) % n; // first knot of the left segment
        let rhs = -(l.rp[0] * y[yl] + l.rp[2] * y[yl + 1] + l.pp
            - r.rm[0] * y[i]
            - r.rm[2] * y[i + 1]
            - r.pm);
        ([(i + n - 1) % n, i, (i + 1) % n], [l.rp[1], l.rp[3] - r.rm[1], -r.rm[3]], rhs)
    };
    if n == 1 {
        let (_, c, b) = row(0);
        let a = c[0] + c[1] + c[2];
        let scale = c[0].abs() + c[1].abs() + c[2].abs();
        if a.is_nan() || a.abs() <= PIVOT_TOL * scale {
            return Err(Error::Singular { context: "periodic", row: 0, pivot: a / scale });
        }
        vel[0] = b / a;
        vel[1] = vel[0];
        return Ok(());
    }
    // Border: unknown 0. Block: unknowns 1..n (size n − 1), tridiagonal.
    let nb = n - 1;
    ws.band.reset(nb, 1, 1);
    ws.rhs.clear();
    ws.rhs.resize(nb, 0.0);
    ws.rhs2.clear();
    ws.rhs2.resize(nb, 0.0);
    for i in 1..n {
        let (cols, coef, b) = row(i);
        for k in 0..3 {
            if cols[k] == 0 {
                ws.rhs2[i - 1] += coef[k];
            } else {
                ws.band.add(i - 1, cols[k] - 1, coef[k]);
            }
        }
        ws.rhs[i - 1] = b;
    }
    ws.band.factor("periodic")?;
    ws.band.solve(&mut ws.rhs);
    ws.band.solve(&mut ws.rhs2);
    let (cols, coef, b0) = row(0);
    let (mut a00, mut num, mut den_w) = (0.0, b0, 0.0);
    let mut scale = 0.0;
    for k in 0..3 {
        scale += coef[k].abs();
        if cols[k] == 0 {
            a00 += coef[k];
        } else {
            num -= coef[k] * ws.rhs[cols[k] - 1];
            den_w += coef[k] * ws.rhs2[cols[k] - 1];
            scale += (coef[k] * ws.rhs2[cols[k] - 1]).abs();
        }
    }
    let den = a00 - den_w;
    if den.is_nan() || den.abs() <= PIVOT_TOL * scale {
        return Err(Error::Singular { context: "periodic", row: 0, pivot: den / scale });
    }
    let v0 = num / den;
    vel[0] = v0;
    for i in 1..n {
        vel[i] = ws.rhs[i - 1] - v0 * ws.rhs2[i - 1];
    }
    vel[m - 1] = v0;
    Ok(())
}

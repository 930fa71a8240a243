//! The condensed KKT system of a coupled multi-point problem (thesis §2.8.2, docs/wiggly.md §12).
//!
//! Unknowns of the full problem are the slope `v_j` at each keyframe, the value `y_j` and slope
//! `w_j` on the left of each switch `s_j`, and one multiplier per linear condition. The slope at
//! a keyframe only enters its own mode's two segments and one condition there (C², a prescribed
//! velocity, or the end condition), so it is eliminated first, mode by mode (static
//! condensation): `v_{j,i} = c · z + c₀` with `z = (a_y, a_v, y_{j,i}, w_{j,i})` the Hermite data
//! at the model's two switches, `(a_y, a_v) = ((T_{j−1} y_{j−1} + b_{j−1})_i, (T_{j−1} w_{j−1})_i)`.
//! Every mode's energy is then a quadratic in its `z`, and what remains is the energy in the
//! switch data `u_j = (y_j, w_j)` with the acceleration coupling `ω̈_{j+1}(s_j) = T_j ω̈_j(s_j)`
//! (multipliers `ν_j`): blocks `(y_j, w_j, ν_j)` of `3d` per switch, each meeting only its two
//! neighbours, a block-tridiagonal KKT system of size `3d(n − 1)` instead of `d(5n − 3)`. It is
//! factored by the banded LU with partial pivoting (row-equilibrated) with half bandwidth below
//! `6d`: for three keyframes and `d = 18` a 108 × 108 system instead of 216 × 216 with
//! bandwidth 90, about six times fewer operations.

use crate::banded::Banded;
use crate::coupled::CoupledProblem;
use crate::energy::{Form, energy_form, maps};
use crate::error::{Error, Result};
use crate::gram::gram;
use crate::segment::Setup;
use crate::solve_bc::EndCondition;

/// Relative size below which the coefficient of a keyframe slope in its own condition counts as
/// zero: the condition then cannot fix the slope ([`Error::Singular`]); `1e-14` is the pivot
/// test of the banded LU ([`crate::banded`]). For C² the coefficient cannot vanish: both
/// segments at `t_j` belong to model `j`, and integrating `δE_f2 = 2∫ f L δω` by parts on them
/// (with `L* f = 0` on each, value and slope continuous at `t_j`) leaves
/// `∂E_f2/∂v = 2(f(t_j⁻) − f(t_j⁺)) = −2 (ω̈(t_j⁺) − ω̈(t_j⁻))`, so the coefficient is
/// `−½ ∂²E_f2/∂v² < 0` (strictly: a slope change with the other Hermite data fixed has
/// `L δω ≠ 0`, else `δω` would vanish from the segments' outer ends); it is `−4/h_l − 4/h_r` for
/// cubics. For an acceleration end condition it is one segment's `∂ω̈/∂v` at that end (`−4/h`
/// for a cubic), non-zero in every regime of the tests.
const SLOPE_TOL: f64 = 1e-14;

/// A prepared segment and its `E_f2` form in `(y_a, v_a, y_b, v_b, 1)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Seg {
    pub setup: Setup,
    pub form: Form,
}

/// What the elimination of one keyframe slope needs: `v = c · z + c₀`, where `c` depends only on
/// the system matrix and `c₀` on the right-hand-side data.
#[derive(Debug, Clone, Copy)]
enum SlopeRule {
    /// A prescribed velocity (end condition or keyframe velocity): `c = 0`.
    Fixed,
    /// C² at an inner keyframe or an acceleration end condition: `v = c · z + (r − q)/den`,
    /// where `q` is the constant part of the condition's left side and `r` its target.
    Solved { c: [f64; 4], den: f64 },
}

/// The matrix part of a condensed system, reusable for every right-hand side.
#[derive(Debug, Clone)]
pub(crate) struct Condensed {
    n: usize,
    d: usize,
    left: Vec<Seg>,
    right: Vec<Seg>,
    rules: Vec<SlopeRule>,
    trip: Vec<(usize, usize, f64)>,
    band: Banded,
}

/// The solved unknowns: keyframe slopes `v[j·d + i]` and switch data `y`, `w` (`(n − 1) × d`).
pub(crate) struct Unknowns {
    pub v: Vec<f64>,
    pub y: Vec<f64>,
    pub w: Vec<f64>,
    pub residual: f64,
}

/// `ω''` at the start (`rm`, `pm`) or end (`rp`, `pp`) of a segment as an affine function of
/// its Hermite data.
fn acc(s: &Setup, start: bool) -> ([f64; 4], f64) {
    if start { (s.rm, s.pm) } else { (s.rp, s.pp) }
}

/// Local Hermite data of model `j`, mode `i`, as affine maps of `(z, 1)`.
struct Local {
    /// Left segment `(a_y, a_v, κ, v)` (if `j > 0`) and right segment `(κ, v, y, w)` (if
    /// `j < n − 1`), each a 4 × 5 matrix over `(z, 1)`.
    left: Option<[[f64; 5]; 4]>,
    right: Option<[[f64; 5]; 4]>,
}

impl Condensed {
    /// Prepares the segments, eliminates the slopes and factors the condensed KKT matrix.
    pub fn new(p: &CoupledProblem) -> Result<Condensed> {
        let n = p.knots().len();
        let d = p.dim();
        let mut left = Vec::with_capacity((n - 1) * d);
        let mut right = Vec::with_capacity((n - 1) * d);
        for j in 0..n {
            for (i, q) in p.params()[j].iter().enumerate() {
                let prep = |h: f64, local: usize| -> Result<Seg> {
                    let setup = Setup::new(q.lambda, q.delta, q.g, h).ok_or_else(|| {
                        Error::NonFiniteResult { segment: local }.in_spline(i).in_model(j)
                    })?;
                    let mp = maps(&setup);
                    let g = gram(&setup.basis);
                    let form =
                        energy_form(&setup.basis, &g, &mp, q.delta, q.lambda, q.g, 0.0, 0.0, 0.0);
                    Ok(Seg { setup, form })
                };
                if j > 0 {
                    left.push(prep(p.knots()[j] - p.switches()[j - 1], 0)?);
                }
                if j + 1 < n {
                    right.push(prep(p.switches()[j] - p.knots()[j], usize::from(j > 0))?);
                }
            }
        }
        let mut out = Condensed {
            n,
            d,
            left,
            right,
            rules: Vec::with_capacity(n * d),
            trip: Vec::new(),
            band: Banded::new(),
        };
        for j in 0..n {
            for i in 0..d {
                let rule = out.rule(p, j, i)?;
                out.rules.push(rule);
            }
        }
        let size = 3 * d * (n - 1);
        let mut rhs = vec![0.0; size];
        let mut trip = Vec::new();
        out.assemble(p, Some(&mut trip), &mut rhs);
        let (mut kl, mut ku) = (0, 0);
        for &(i, j, _) in &trip {
            kl = kl.max(i.saturating_sub(j));
            ku = ku.max(j.saturating_sub(i));
        }
        out.band.reset(size, kl, ku);
        for &(i, j, a) in &trip {
            out.band.add(i, j, a);
        }
        out.band.factor("coupled KKT")?;
        out.trip = trip;
        Ok(out)
    }

    fn left_seg(&self, j: usize, i: usize) -> &Seg {
        &self.left[(j - 1) * self.d + i]
    }

    fn right_seg(&self, j: usize, i: usize) -> &Seg {
        &self.right[j * self.d + i]
    }

    /// The condition that fixes keyframe slope `v_{j,i}`: its kind and, if it involves other
    /// data, the coefficients of `z` after dividing by the slope's own coefficient.
    fn rule(&self, p: &CoupledProblem, j: usize, i: usize) -> Result<SlopeRule> {
        let n = self.n;
        let cond = if j == 0 {
            Some(p.start()[i])
        } else if j == n - 1 {
            Some(p.end()[i])
        } else {
            p.velocities()[j].as_ref().map(|v| EndCondition::Velocity(v[i]))
        };
        // Condition `a · (a_y, a_v, κ, v, y, w) = target`, as coefficients over
        // `(a_y, a_v, y, w)` and the slope's own coefficient.
        let (cz, cv) = match cond {
            Some(EndCondition::Velocity(_)) => return Ok(SlopeRule::Fixed),
            Some(EndCondition::Acceleration(_)) if j == 0 => {
                let (r, _) = acc(&self.right_seg(j, i).setup, true);
                ([0.0, 0.0, r[2], r[3]], r[1])
            }
            Some(EndCondition::Acceleration(_)) => {
                let (l, _) = acc(&self.left_seg(j, i).setup, false);
                ([l[0], l[1], 0.0, 0.0], l[3])
            }
            // C²: ω̈ after minus ω̈ before.
            None => {
                let (r, _) = acc(&self.right_seg(j, i).setup, true);
                let (l, _) = acc(&self.left_seg(j, i).setup, false);
                ([-l[0], -l[1], r[2], r[3]], r[1] - l[3])
            }
        };
        let scale = cz.iter().fold(cv.abs(), |m, x| m.max(x.abs()));
        if !cv.is_finite() || !scale.is_finite() || cv.abs() <= SLOPE_TOL * scale {
            // `row`: the slope's index j·d + i (it has no row of its own after condensation).
            return Err(Error::Singular { context: "coupled KKT", row: j * self.d + i, pivot: cv });
        }
        Ok(SlopeRule::Solved { c: cz.map(|x| -x / cv), den: cv })
    }

    /// `v_{j,i} = c · z + c₀`: `(c, c₀)` from the rule and the right-hand-side data.
    fn slope(&self, p: &CoupledProblem, j: usize, i: usize) -> ([f64; 4], f64) {
        let n = self.n;
        let kappa = p.values()[j][i];
        match self.rules[j * self.d + i] {
            SlopeRule::Fixed => {
                let v = if j == 0 {
                    p.start()[i].value()
                } else if j == n - 1 {
                    p.end()[i].value()
                } else {
                    p.velocities()[j].as_ref().map_or(0.0, |v| v[i])
                };
                ([0.0; 4], v)
            }
            SlopeRule::Solved { c, den } => {
                // Constant part of the condition (κ terms and particular solutions) and target.
                let (q, target) = if j == 0 {
                    let (r, pm) = acc(&self.right_seg(j, i).setup, true);
                    (r[0] * kappa + pm, p.start()[i].value())
                } else if j == n - 1 {
                    let (l, pp) = acc(&self.left_seg(j, i).setup, false);
                    (l[2] * kappa + pp, p.end()[i].value())
                } else {
                    let (r, pm) = acc(&self.right_seg(j, i).setup, true);
                    let (l, pp) = acc(&self.left_seg(j, i).setup, false);
                    (r[0] * kappa + pm - l[2] * kappa - pp, 0.0)
                };
                (c, (target - q) / den)
            }
        }
    }

    /// The Hermite data of model `j`'s mode `i` segments as affine maps of `(z, 1)`.
    fn local(&self, p: &CoupledProblem, j: usize, i: usize) -> Local {
        let kappa = p.values()[j][i];
        let (c, c0) = self.slope(p, j, i);
        let vrow = [c[0], c[1], c[2], c[3], c0];
        let krow = [0.0, 0.0, 0.0, 0.0, kappa];
        let e = |k: usize| {
            let mut r = [0.0; 5];
            r[k] = 1.0;
            r
        };
        Local {
            left: (j > 0).then_some([e(0), e(1), krow, vrow]),
            right: (j + 1 < self.n).then_some([krow, vrow, e(2), e(3)]),
        }
    }

    /// Adds the condensed KKT system of `p` (matrix entries only if `trip` is given) with blocks
    /// `(y_j, w_j, ν_j)` of `d` at `3dj`.
    fn assemble(
        &self,
        p: &CoupledProblem,
        mut trip: Option<&mut Vec<(usize, usize, f64)>>,
        rhs: &mut [f64],
    ) {
        let (n, d) = (self.n, self.d);
        let y = |j: usize, k: usize| 3 * d * j + k;
        let w = |j: usize, k: usize| 3 * d * j + d + k;
        let nu = |j: usize, k: usize| 3 * d * j + 2 * d + k;
        // Global index of z-group `a` (0: y_{j−1}, 1: w_{j−1}, 2: y_j, 3: w_j), entry `k`.
        let gidx = |j: usize, a: usize, k: usize| match a {
            0 => y(j - 1, k),
            1 => w(j - 1, k),
            2 => y(j, k),
            _ => w(j, k),
        };
        // The z-groups model `j` has: the previous switch's (0, 1) unless it is the first, its
        // own switch's (2, 3) unless it is the last.
        let groups = |j: usize| -> &'static [usize] {
            match (j > 0, j + 1 < n) {
                (true, true) => &[0, 1, 2, 3],
                (true, false) => &[0, 1],
                (false, true) => &[2, 3],
                (false, false) => &[],
            }
        };
        let mut local_acc: Vec<([f64; 5], [f64; 5])> = vec![([0.0; 5], [0.0; 5]); n * d];
        // Energy, model by model: a dense matrix over its groups.
        let mut blk = vec![0.0; 16 * d * d];
        for j in 0..n {
            let gs = groups(j);
            let tr = (j > 0).then(|| &p.transitions()[j - 1]);
            let record = trip.is_some();
            if record {
                blk.iter_mut().for_each(|x| *x = 0.0);
            }
            let bi = |a: usize, k: usize, b: usize, l: usize| (a * d + k) * 4 * d + b * d + l;
            for i in 0..d {
                let loc = self.local(p, j, i);
                // Q_z = Σ_seg Hᵀ Q H over (z, 1), symmetric 5 × 5.
                let mut qz = [[0.0f64; 5]; 5];
                let segs = [
                    loc.left.map(|h| (h, self.left_seg(j, i))),
                    loc.right.map(|h| (h, self.right_seg(j, i))),
                ];
                for (h, seg) in segs.into_iter().flatten() {
                    // Extended H: rows 0..4 from h, row 4 = e_4.
                    let hx = |r: usize, c: usize| if r < 4 { h[r][c] } else { f64::from(c == 4) };
                    let mut qh = [[0.0f64; 5]; 5];
                    for r in 0..5 {
                        for c in 0..5 {
                            let mut s = 0.0;
                            for k in 0..5 {
                                s += seg.form[r][k] * hx(k, c);
                            }
                            qh[r][c] = s;
                        }
                    }
                    for r in 0..5 {
                        for c in 0..5 {
                            let mut s = 0.0;
                            for k in 0..5 {
                                s += hx(k, r) * qh[k][c];
                            }
                            qz[r][c] += s;
                        }
                    }
                }
                // ω̈ at the model's switches, affine in (z, 1) (for the switch rows).
                let mut at = ([0.0; 5], [0.0; 5]);
                if let Some(h) = loc.left {
                    let (r, c) = acc(&self.left_seg(j, i).setup, true);
                    for col in 0..5 {
                        at.0[col] = (0..4).map(|k| r[k] * h[k][col]).sum::<f64>();
                    }
                    at.0[4] += c;
                }
                if let Some(h) = loc.right {
                    let (r, c) = acc(&self.right_seg(j, i).setup, false);
                    for col in 0..5 {
                        at.1[col] = (0..4).map(|k| r[k] * h[k][col]).sum::<f64>();
                    }
                    at.1[4] += c;
                }
                local_acc[j * d + i] = at;
                // z = P u + p with p = (b_i, 0, 0, 0): rows of P are T_i on y_{j−1}, T_i on
                // w_{j−1}, e_i on y_j, e_i on w_j.
                let trow = tr.map(|t| &t.matrix[i * d..(i + 1) * d]);
                let b = tr.map_or(0.0, |t| t.offset[i]);
                for &a in gs {
                    let s = qz[a][0] * b + qz[a][4];
                    match (a, trow) {
                        (0 | 1, Some(t)) => {
                            for (k, tk) in t.iter().enumerate() {
                                rhs[gidx(j, a, k)] -= tk * s;
                            }
                        }
                        _ => rhs[gidx(j, a, i)] -= s,
                    }
                }
                if !record {
                    continue;
                }
                for &a in gs {
                    for &bb in gs {
                        let q = qz[a][bb];
                        if q == 0.0 {
                            continue;
                        }
                        match (a < 2, bb < 2, trow) {
                            (true, true, Some(t)) => {
                                for (k, tk) in t.iter().enumerate() {
                                    let qt = q * tk;
                                    let row = &mut blk[bi(a, k, bb, 0)..bi(a, k, bb, 0) + d];
                                    for (x, tl) in row.iter_mut().zip(t) {
                                        *x += qt * tl;
                                    }
                                }
                            }
                            (true, false, Some(t)) => {
                                for (k, tk) in t.iter().enumerate() {
                                    blk[bi(a, k, bb, i)] += q * tk;
                                }
                            }
                            (false, true, Some(t)) => {
                                for (l, tl) in t.iter().enumerate() {
                                    blk[bi(a, i, bb, l)] += q * tl;
                                }
                            }
                            _ => blk[bi(a, i, bb, i)] += q,
                        }
                    }
                }
            }
            if let Some(trip) = trip.as_deref_mut() {
                for &a in gs {
                    for k in 0..d {
                        for &bb in gs {
                            for l in 0..d {
                                let v = blk[bi(a, k, bb, l)];
                                if v != 0.0 {
                                    trip.push((gidx(j, a, k), gidx(j, bb, l), v));
                                }
                            }
                        }
                    }
                }
            }
        }
        // Switch rows: ω̈_{j+1}(s_j) − T_j ω̈_j(s_j) = 0.
        let mut row = vec![0.0; 4 * d + 2];
        for j in 0..n - 1 {
            let t = &p.transitions()[j];
            let before = (j > 0).then(|| &p.transitions()[j - 1]);
            for i in 0..d {
                row.iter_mut().for_each(|x| *x = 0.0);
                // Layout of `row`: y_{j−1} (d), w_{j−1} (d), y_j (d), w_j (d), y_{j+1,i}, w_{j+1,i}.
                let ti = &t.matrix[i * d..(i + 1) * d];
                // After: model j+1, mode i, at the start of its left segment; its z is
                // (T_j y_j + b_j)_i, (T_j w_j)_i, y_{j+1,i}, w_{j+1,i}.
                let (al, _) = local_acc[(j + 1) * d + i];
                let mut konst = al[4] + al[0] * t.offset[i];
                for (k, tk) in ti.iter().enumerate() {
                    row[2 * d + k] += al[0] * tk;
                    row[3 * d + k] += al[1] * tk;
                }
                row[4 * d] = al[2];
                row[4 * d + 1] = al[3];
                // Before: −Σ_k T_j[i,k] ω̈_{j,k}(s_j), model j's z = (T_{j−1} y_{j−1} + b)_k, …
                for (k, &tik) in ti.iter().enumerate() {
                    if tik == 0.0 {
                        continue;
                    }
                    let (_, be) = local_acc[j * d + k];
                    konst -= tik * be[4];
                    row[2 * d + k] -= tik * be[2];
                    row[3 * d + k] -= tik * be[3];
                    if let Some(tb) = before {
                        konst -= tik * be[0] * tb.offset[k];
                        if trip.is_some() {
                            let tk = &tb.matrix[k * d..(k + 1) * d];
                            for (l, tkl) in tk.iter().enumerate() {
                                row[l] -= tik * be[0] * tkl;
                                row[d + l] -= tik * be[1] * tkl;
                            }
                        }
                    }
                }
                let q = nu(j, i);
                rhs[q] -= konst;
                if let Some(trip) = trip.as_deref_mut() {
                    for (c, &a) in row.iter().enumerate() {
                        if a == 0.0 {
                            continue;
                        }
                        let col = match c {
                            c if c < d => y(j - 1, c),
                            c if c < 2 * d => w(j - 1, c - d),
                            c if c < 3 * d => y(j, c - 2 * d),
                            c if c < 4 * d => w(j, c - 3 * d),
                            c if c == 4 * d => y(j + 1, i),
                            _ => w(j + 1, i),
                        };
                        trip.push((q, col, a));
                        trip.push((col, q, a));
                    }
                }
            }
        }
    }

    /// Solves for `p`, which must have this matrix ([`CoupledProblem`] checks): one banded
    /// solve, one step of iterative refinement, the backward error, and the eliminated slopes.
    pub fn solve(&self, p: &CoupledProblem) -> Unknowns {
        let (n, d) = (self.n, self.d);
        let mut rhs = vec![0.0; 3 * d * (n - 1)];
        self.assemble(p, None, &mut rhs);
        let mut x = rhs.clone();
        self.band.solve(&mut x);
        let mut r = residual_vec(&self.trip, &rhs, &x);
        self.band.solve(&mut r);
        for (xi, ri) in x.iter_mut().zip(&r) {
            *xi += ri;
        }
        let residual = backward_error(&self.trip, &rhs, &x);
        let (mut y, mut w) = (vec![0.0; (n - 1) * d], vec![0.0; (n - 1) * d]);
        for j in 0..n - 1 {
            y[j * d..(j + 1) * d].copy_from_slice(&x[3 * d * j..3 * d * j + d]);
            w[j * d..(j + 1) * d].copy_from_slice(&x[3 * d * j + d..3 * d * j + 2 * d]);
        }
        let mut v = vec![0.0; n * d];
        let mut mapped = (vec![0.0; d], vec![0.0; d]);
        for j in 0..n {
            if j > 0 {
                let t = &p.transitions()[j - 1];
                t.map_into(&y[(j - 1) * d..j * d], true, &mut mapped.0);
                t.map_into(&w[(j - 1) * d..j * d], false, &mut mapped.1);
            }
            for i in 0..d {
                let (c, c0) = self.slope(p, j, i);
                let mut z = [0.0; 4];
                if j > 0 {
                    z[0] = mapped.0[i];
                    z[1] = mapped.1[i];
                }
                if j + 1 < n {
                    z[2] = y[j * d + i];
                    z[3] = w[j * d + i];
                }
                v[j * d + i] = c0 + (0..4).map(|k| c[k] * z[k]).sum::<f64>();
            }
        }
        Unknowns { v, y, w, residual }
    }
}

/// `b − A x` for the matrix `trip` (duplicates add up).
fn residual_vec(trip: &[(usize, usize, f64)], rhs: &[f64], x: &[f64]) -> Vec<f64> {
    let mut r = rhs.to_vec();
    for &(i, j, a) in trip {
        r[i] -= a * x[j];
    }
    r
}

/// Backward error of `x` (Arioli, Demmel and Duff 1989): componentwise,
/// `|b − Ax|_i / (|A||x| + |b|)_i`, in every row whose denominator is not negligible, and
/// normwise, `|b − Ax|_i / (‖A_i‖₁ ‖x‖_∞ + |b_i|)`, in the rows where it is (below
/// `1000 · size · ε` times the normwise one). A row whose whole content is rounding noise (as
/// the C² rows of heavily overdamped modes with zero keyframe values were before the
/// condensation, near `1e-50`) has a componentwise ratio of `O(1)` although the system is
/// solved to full accuracy; the normwise measure of such a row still rejects a wrong solution.
fn backward_error(trip: &[(usize, usize, f64)], rhs: &[f64], x: &[f64]) -> f64 {
    let r = residual_vec(trip, rhs, x);
    let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut den: Vec<f64> = rhs.iter().map(|b| b.abs()).collect();
    let mut row_norm = vec![0.0f64; rhs.len()];
    for &(i, j, a) in trip {
        den[i] += (a * x[j]).abs();
        row_norm[i] += a.abs();
    }
    let floor = 1000.0 * rhs.len() as f64 * f64::EPSILON;
    for ((di, ni), bi) in den.iter_mut().zip(&row_norm).zip(rhs) {
        let normwise = ni * xmax + bi.abs();
        if *di <= floor * normwise {
            *di = normwise;
        }
    }
    r.iter().zip(&den).fold(0.0f64, |m, (ri, di)| {
        if *di > 0.0 {
            m.max(ri.abs() / di)
        } else if *ri != 0.0 {
            f64::INFINITY
        } else {
            m
        }
    })
}

//! One segment: the Hermite parametrisation used by every solver, and the compact evaluator of a
//! solved segment.
//!
//! A wiggly spline restricted to `[t_k, t_{k+1}]` is `ω = Σ c_j b_j + β Q`, with `β = −λ g`
//! (so that `L*L ω = −λ g`, eq. 2.22; `Q` is the regime's particular solution of `L*L Q = 1`).
//! We parametrise it by its *Hermite data* `ξ = (ω(t_k), ω'(t_k), ω(t_{k+1}), ω'(t_{k+1}))`:
//! `c = M⁻¹ (ξ − β q)`, where `M` holds the values and slopes of the basis at both ends and `q`
//! those of `Q`. This two-point problem is uniquely solvable for every real `(λ, δ)` and every
//! `h > 0`: a homogeneous solution `u` with zero Hermite data has
//! `∫(Lu)² = [f u' − f' u + 2δ f u] = 0` (`f = Lu`), so `Lu = 0` and then `u = 0` from
//! `u(t_k) = u'(t_k) = 0`. The spline is therefore a basis-independent object: changing the
//! regime (basis) only changes rounding. With knot values and slopes as unknowns the spline is
//! C¹ and interpolating by construction; C² becomes one equation per interior knot (a
//! tridiagonal system), which is the static condensation of the thesis' banded `4(m−1)` system.

use crate::basis::{Basis, Closed, Kind, NT, RA, RB, dot4, mat4t_vec};

/// A segment prepared for solving: basis, the Hermite solve split by parity, and the
/// second-derivative rows `ω''(t_k) = rm · ξ + pm`, `ω''(t_{k+1}) = rp · ξ + pp`.
///
/// Every regime basis is closed under the reflection `s ↦ −s` (`Basis::reflection`), so it
/// splits into two even and two odd functions `E_i = we_i · b`, `O_i = wo_i · b`. The Hermite
/// conditions split accordingly: `e = Ke (ye, ve)`, `o = Ko (yo, vo)` with
/// `ye = (y₁ + y₀)/2`, `ve = (v₁ − v₀)/2`, `yo = (y₁ − y₀)/2`, `vo = (v₁ + v₀)/2`, where `Ke`, `Ko`
/// invert the 2×2 matrices of values and slopes at `s = κ`. (Two 2×2 solves instead of a 4×4 LU.)
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Setup {
    pub basis: Basis,
    pub beta: f64,
    /// Hermite data of `Q`: `(Q(−κ), Q'(−κ), Q(κ), Q'(κ))`.
    pub qd: [f64; 4],
    pub rm: [f64; 4],
    pub rp: [f64; 4],
    pub pm: f64,
    pub pp: f64,
    we: [[f64; 4]; 2],
    wo: [[f64; 4]; 2],
    ke: [[f64; 2]; 2],
    ko: [[f64; 2]; 2],
}

/// Inverse of a 2×2 matrix; `None` if singular or not finite.
#[inline]
fn inv2(a: [[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let scale = (a[0][0] * a[1][1]).abs() + (a[0][1] * a[1][0]).abs();
    if !(det.abs() > 1e-300 && det.abs() > 1e-15 * scale && det.is_finite()) {
        return None;
    }
    let id = 1.0 / det;
    Some([[a[1][1] * id, -a[0][1] * id], [-a[1][0] * id, a[0][0] * id]])
}

impl Setup {
    /// Prepares a segment of length `h` for `(λ, δ, g)`. `None` only if the Hermite matrix is
    /// not invertible in floating point (overflowed input).
    pub fn new(lambda: f64, delta: f64, g: f64, h: f64) -> Option<Setup> {
        let mut s = Setup::default();
        s.init(lambda, delta, g, h).then_some(s)
    }

    /// [`Setup::new`] in place (no copy of the struct); `false` on failure.
    pub fn init(&mut self, lambda: f64, delta: f64, g: f64, h: f64) -> bool {
        self.basis = Basis::new(lambda, delta, h);
        let basis = &self.basis;
        let (jp, qp) = basis.jet_from::<3>(basis.values_end());
        let (perm, sign) = basis.reflection();
        let (mut we, mut wo) = ([[0.0; 4]; 2], [[0.0; 4]; 2]);
        let (mut ne, mut no) = (0, 0);
        for j in 0..4 {
            let k = perm[j];
            if k == j {
                if sign[j] > 0.0 {
                    we[ne][j] = 1.0;
                    ne += 1;
                } else {
                    wo[no][j] = 1.0;
                    no += 1;
                }
            } else if j < k {
                we[ne][j] = 1.0;
                we[ne][k] = 1.0;
                wo[no][j] = 1.0;
                wo[no][k] = -1.0;
                ne += 1;
                no += 1;
            }
        }
        debug_assert!(ne == 2 && no == 2);
        let at = |w: &[f64; 4], k: usize| dot4(w, &jp[k]);
        let (Some(ke), Some(ko)) = (
            inv2([[at(&we[0], 0), at(&we[1], 0)], [at(&we[0], 1), at(&we[1], 1)]]),
            inv2([[at(&wo[0], 0), at(&wo[1], 0)], [at(&wo[0], 1), at(&wo[1], 1)]]),
        ) else {
            return false;
        };
        // (α, γ) = (F1'', F2'') · K : ω_e''(κ) = αe ye + γe ve, ω_o''(κ) = αo yo + γo vo.
        let row = |w: &[[f64; 4]; 2], k: &[[f64; 2]; 2]| {
            let (f1, f2) = (at(&w[0], 2), at(&w[1], 2));
            (f1 * k[0][0] + f2 * k[1][0], f1 * k[0][1] + f2 * k[1][1])
        };
        let (ae, ge) = row(&we, &ke);
        let (ao, go) = row(&wo, &ko);
        let rp = [0.5 * (ae - ao), 0.5 * (go - ge), 0.5 * (ae + ao), 0.5 * (ge + go)];
        let rm = [0.5 * (ae + ao), -0.5 * (ge + go), 0.5 * (ae - ao), 0.5 * (ge - go)];
        let beta = -lambda * g;
        let qd = [qp[0], -qp[1], qp[0], qp[1]];
        let pm = beta * (qp[2] - dot4(&rm, &qd));
        let pp = beta * (qp[2] - dot4(&rp, &qd));
        self.beta = beta;
        self.qd = qd;
        self.rm = rm;
        self.rp = rp;
        self.pm = pm;
        self.pp = pp;
        self.we = we;
        self.wo = wo;
        self.ke = ke;
        self.ko = ko;
        rm.iter().chain(&rp).chain(&qd).all(|x| x.is_finite()) && pm.is_finite() && pp.is_finite()
    }

    /// Basis coefficients of the homogeneous solution with Hermite data `xi`.
    #[inline]
    pub fn coeffs_hom(&self, xi: &[f64; 4]) -> [f64; 4] {
        let (ye, ve) = (0.5 * (xi[2] + xi[0]), 0.5 * (xi[3] - xi[1]));
        let (yo, vo) = (0.5 * (xi[2] - xi[0]), 0.5 * (xi[3] + xi[1]));
        let e = [self.ke[0][0] * ye + self.ke[0][1] * ve, self.ke[1][0] * ye + self.ke[1][1] * ve];
        let o = [self.ko[0][0] * yo + self.ko[0][1] * vo, self.ko[1][0] * yo + self.ko[1][1] * vo];
        let mut c = [0.0; 4];
        for j in 0..4 {
            c[j] = e[0] * self.we[0][j]
                + e[1] * self.we[1][j]
                + o[0] * self.wo[0][j]
                + o[1] * self.wo[1][j];
        }
        c
    }

    /// Basis coefficients from Hermite data (`ω = c · b + β Q`).
    #[inline]
    pub fn coeffs(&self, xi: &[f64; 4]) -> [f64; 4] {
        let b = self.beta;
        self.coeffs_hom(&[
            xi[0] - b * self.qd[0],
            xi[1] - b * self.qd[1],
            xi[2] - b * self.qd[2],
            xi[3] - b * self.qd[3],
        ])
    }

    /// Writes the compact evaluator of this segment with Hermite data `xi` into `out`.
    #[inline]
    pub fn eval_into(&self, xi: &[f64; 4], out: &mut SegEval) {
        let c = self.coeffs(xi);
        out.set(&self.basis, c, self.beta);
    }
}

/// Samples per recurrence chunk in run evaluation (each chunk is re-anchored directly).
pub(crate) const RUN: usize = 32;

/// A solved segment, ready for evaluation at local time `s ∈ [−κ, κ]`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum SegEval {
    /// Taylor regime: `ω(s) = Σ_{n<len} t[n] (s/κ)^n` (the solution's own power series).
    Taylor { kappa: f64, len: u8, t: [f64; NT] },
    /// Closed form: `ω^{(n)}(s) = c[n]·b(s) (+ β Q(s) for n = 0)`, `c[n+1] = Dᵀ c[n] (+ β dq)`.
    Closed { kappa: f64, basis: Closed, c: [[f64; 4]; 3], beta: f64 },
}

impl Default for SegEval {
    fn default() -> Self {
        SegEval::Taylor { kappa: 1.0, len: 1, t: [0.0; NT] }
    }
}

impl SegEval {
    /// Sets the evaluator from basis coefficients (in place).
    #[inline]
    pub fn set(&mut self, basis: &Basis, c: [f64; 4], beta: f64) {
        match &basis.kind {
            Kind::Slow { ahat, bhat, len } => {
                // c is the scaled state (ω, κω', κ²ω'', κ³ω''') at the centre; the series
                // t_n = κⁿ ω⁽ⁿ⁾(0)/n! follows from the ODE (with βκ⁴ from the particular part),
                // truncated where the terms fall below 1e-19 of the state (`taylor_len`).
                if !matches!(self, SegEval::Taylor { .. }) {
                    *self = SegEval::default();
                }
                let SegEval::Taylor { kappa, len: l, t } = self else { return };
                *kappa = basis.kappa;
                *l = *len as u8;
                // Two parity chains x_{k+2} = −(â RA x_{k+1} + b̂ RB x_k), kept in registers.
                let (mut e0, mut e1) = (c[0], 0.5 * c[2]);
                let (mut o0, mut o1) = (c[1], c[3] / 6.0);
                t[0] = e0;
                t[1] = o0;
                t[2] = e1;
                t[3] = o1;
                let q4 = beta * basis.kappa.powi(4) / 24.0;
                let mut n = 0;
                while n + 4 < *len {
                    let e2 =
                        -(ahat * RA[n] * e1 + bhat * RB[n] * e0) + if n == 0 { q4 } else { 0.0 };
                    let o2 = -(ahat * RA[n + 1] * o1 + bhat * RB[n + 1] * o0);
                    t[n + 4] = e2;
                    if n + 5 < NT {
                        t[n + 5] = o2;
                    }
                    (e0, e1, o0, o1) = (e1, e2, o1, o2);
                    n += 2;
                }
                for x in t[(*len).min(NT)..].iter_mut() {
                    *x = 0.0;
                }
            }
            Kind::Closed(cl) => {
                let c1 = mat4t_vec(&basis.dmat, &c);
                let c1 = [
                    c1[0] + beta * basis.dq[0],
                    c1[1] + beta * basis.dq[1],
                    c1[2] + beta * basis.dq[2],
                    c1[3] + beta * basis.dq[3],
                ];
                let c2 = mat4t_vec(&basis.dmat, &c1);
                *self = SegEval::Closed { kappa: basis.kappa, basis: *cl, c: [c, c1, c2], beta };
            }
        }
    }

    /// `(ω, ω', ω'')` at local time `s`.
    #[inline]
    pub fn eval3(&self, s: f64) -> [f64; 3] {
        match self {
            SegEval::Taylor { kappa, len, t } => {
                let u = s / kappa;
                let (mut v, mut d1, mut d2) = (0.0, 0.0, 0.0);
                for n in (0..*len as usize).rev() {
                    let nf = n as f64;
                    v = v * u + t[n];
                    if n >= 1 {
                        d1 = d1 * u + nf * t[n];
                    }
                    if n >= 2 {
                        d2 = d2 * u + nf * (nf - 1.0) * t[n];
                    }
                }
                // d1 = Σ n t_n u^{n−1}, d2 = Σ n(n−1) t_n u^{n−2}
                [v, d1 / kappa, d2 / (kappa * kappa)]
            }
            SegEval::Closed { kappa, basis, c, beta } => {
                let b = basis.values(*kappa, s);
                let bb = [b[0], b[1], b[2], b[3]];
                [dot4(&c[0], &bb) + beta * b[4], dot4(&c[1], &bb), dot4(&c[2], &bb)]
            }
        }
    }

    /// `ω` at `s0 + j·ds`, `j < out.len()` (`ds > 0`): closed forms by exact recurrences in
    /// chunks of [`RUN`] samples (see `Closed::fill_run`), Taylor segments by Horner's rule.
    pub fn values_run(&self, s0: f64, ds: f64, out: &mut [f64]) {
        match self {
            SegEval::Taylor { .. } => {
                for (j, o) in out.iter_mut().enumerate() {
                    *o = self.value(s0 + j as f64 * ds);
                }
            }
            SegEval::Closed { kappa, basis, c, beta } => {
                let mut buf = [[0.0; 5]; RUN];
                for (k, chunk) in out.chunks_mut(RUN).enumerate() {
                    let b = &mut buf[..chunk.len()];
                    basis.fill_run(*kappa, s0 + (k * RUN) as f64 * ds, ds, b);
                    for (o, bj) in chunk.iter_mut().zip(b.iter()) {
                        *o = c[0][0] * bj[0]
                            + c[0][1] * bj[1]
                            + c[0][2] * bj[2]
                            + c[0][3] * bj[3]
                            + beta * bj[4];
                    }
                }
            }
        }
    }

    /// `(ω, ω', ω'')` at `s0 + j·ds` (see [`SegEval::values_run`]).
    pub fn eval3_run(&self, s0: f64, ds: f64, out: &mut [[f64; 3]]) {
        match self {
            SegEval::Taylor { .. } => {
                for (j, o) in out.iter_mut().enumerate() {
                    *o = self.eval3(s0 + j as f64 * ds);
                }
            }
            SegEval::Closed { kappa, basis, c, beta } => {
                let mut buf = [[0.0; 5]; RUN];
                for (k, chunk) in out.chunks_mut(RUN).enumerate() {
                    let b = &mut buf[..chunk.len()];
                    basis.fill_run(*kappa, s0 + (k * RUN) as f64 * ds, ds, b);
                    for (o, bj) in chunk.iter_mut().zip(b.iter()) {
                        let bb = [bj[0], bj[1], bj[2], bj[3]];
                        *o = [dot4(&c[0], &bb) + beta * bj[4], dot4(&c[1], &bb), dot4(&c[2], &bb)];
                    }
                }
            }
        }
    }

    /// `ω(s)` only.
    #[inline]
    pub fn value(&self, s: f64) -> f64 {
        match self {
            SegEval::Taylor { kappa, len, t } => {
                let u = s / kappa;
                let mut v = 0.0;
                for &tn in t[..*len as usize].iter().rev() {
                    v = v * u + tn;
                }
                v
            }
            SegEval::Closed { kappa, basis, c, beta } => {
                let b = basis.values(*kappa, s);
                dot4(&c[0], &[b[0], b[1], b[2], b[3]]) + beta * b[4]
            }
        }
    }

    /// The derivative of order `n ≤ 4` at `s` (orders 3 and 4 for tests of the Euler–Lagrange
    /// equation).
    pub fn derivative(&self, s: f64, n: usize) -> f64 {
        match self {
            SegEval::Taylor { kappa, len, t } => {
                let u = s / kappa;
                let mut acc = 0.0;
                for m in (n..(*len as usize).max(n)).rev() {
                    let mut f = 1.0;
                    for k in 0..n {
                        f *= (m - k) as f64;
                    }
                    acc = acc * u + f * t[m];
                }
                acc / kappa.powi(n as i32)
            }
            SegEval::Closed { kappa, basis, c, beta } => {
                let b = basis.values(*kappa, s);
                let bb = [b[0], b[1], b[2], b[3]];
                if n <= 2 {
                    let v = dot4(&c[n], &bb);
                    return if n == 0 { v + beta * b[4] } else { v };
                }
                let full = Basis::closed(*kappa, *basis);
                let mut cn = c[2];
                for _ in 2..n {
                    cn = mat4t_vec(&full.dmat, &cn);
                }
                dot4(&cn, &bb)
            }
        }
    }
}

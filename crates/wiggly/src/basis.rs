//! Bases of the solution space of the Euler–Lagrange equation on one segment (thesis §2.5.1).
//!
//! On a segment `[t_k, t_{k+1}]` of length `h = 2κ` we use the *local, centred* time
//! `s = t − (t_k + t_{k+1})/2 ∈ [−κ, κ]` (docs/errata.md §5: global time overflows). The space
//! `V = ker(L*L)`, `L = D² + 2δD + λ`, `L* = D² − 2δD + λ`, is spanned by `e^{r s}` for the
//! roots `r ∈ {±δ ± √(δ² − λ)}` (eq. 2.24). Its real description changes at the case
//! boundaries `δ = 0`, `δ² = λ`, `λ = 0` of §2.5.1, where roots coincide.
//!
//! Instead of the six cases we use five *regimes*, chosen by the dimensionless rates `|r| κ`
//! (never by an exact equality). Every regime basis is made of entire functions of the
//! parameters (`sinh(x)/x`, `sin(x)/x`, power series), so each regime is valid on both sides of
//! every case boundary it contains; between regimes the basis changes but the *space* does not,
//! and the spline is defined through basis-independent conditions (values and slopes at the
//! segment ends, see `segment.rs`), so the spline is continuous in `(λ, δ, g)` to rounding.
//!
//! With `d = |δ|`, `μ = d² − λ`, `T = 1`:
//!
//! | regime | when | basis `b1..b4` | particular `Q` (`L*L Q = 1`) |
//! |---|---|---|---|
//! | Taylor | all `|r| κ ≤ T·√2` | canonical `ψ_j(u)`, `ψ_j^{(i)}(0) = δ_ij`, `u = s/κ` (power series) | `κ⁴ ψ_Q(u)`, zero state at 0 |
//! | symmetric oscillatory | `μ < 0`, `dκ ≤ T < ηκ` | `{cosh ds, sinh(ds)/d} × {cos ηs, sin ηs}` | `1/λ²` |
//! | split | `μ < 0, dκ > T` or `μ ≥ 0, ρ₁κ > T, ρ₂ ≥ ρ₁/3` | `e^{−a x}{C(νx), S(νx)}` and mirror | `1/λ²` |
//! | fast–slow | `μ ≥ 0, ρ₁κ > T, ρ₂ < ρ₁/3, ρ₂κ ≤ T` | `e^{−ρ₁x}, e^{−ρ₁(h−x)}, cosh ρ₂s, sinh(ρ₂s)/ρ₂` | `−(cosh ρ₂s − 1)/(ρ₁ρ₂)²` |
//! | exponential | `μ ≥ 0, ρ₁κ > T, ρ₂ < ρ₁/3, ρ₂κ > T` | `e^{−ρ_i x}, e^{−ρ_i (h−x)}` | `1/λ²` |
//!
//! Here `x = s + κ ∈ [0, h]`, `η = √(−μ)`, `ρ₁ = d + √μ`, `ρ₂ = |λ|/ρ₁ = |d − √μ|` (computed
//! without cancellation), and in the split regime `(a, ν, C, S) = (d, η, cos, sin(νx)/ν)` for
//! `μ < 0` and `(max(d, √μ), min(d, √μ), cosh, sinh(νx)/ν)` for `μ ≥ 0`. The split and
//! exponential functions decay away from the end they are anchored at, so every basis function
//! is bounded by 1 (up to the factor `s` of `S`) for any segment length and damping: no
//! overflow for `t` up to 10³ and `δ` up to 50 (or far beyond).

use crate::special::{c2_hyp, cosh_sinh, inv_fact, sc};
use serde::{Deserialize, Serialize};

/// Regime threshold `T` on the dimensionless rates `|r| κ`.
pub(crate) const T: f64 = 1.0;
/// Number of coefficients (in `u²`) of each Taylor-regime series: powers up to `u^{2·NC+1}`.
/// With `|r| κ ≤ √2` the first omitted term is below `√2^26/26! ≈ 2e-23` (and its 4th
/// derivative below 1e-17).
pub(crate) const NC: usize = 12;
/// Length of the full power-series arrays (powers `0..NT`).
pub(crate) const NT: usize = 2 * NC + 2;

/// The numerical basis a segment uses (see the module docs). Reported by
/// [`crate::Spline::segment_regimes`]; unlike [`crate::Case`] it depends on the segment length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Regime {
    /// All rates small: canonical power-series basis (contains the cubic case).
    Taylor,
    /// Weak damping, fast oscillation: `{cosh δs, sinh(δs)/δ} × {cos ηs, sin ηs}`.
    SymmetricOscillatory,
    /// Strong damping, oscillating or critically damped: left/right anchored `e^{−δx}{cos, sin}`.
    SplitOscillatory,
    /// Real roots of similar size: left/right anchored `e^{−ax}{cosh νx, sinh(νx)/ν}`.
    SplitHyperbolic,
    /// One fast and one slow pair of real roots (contains `λ = 0`, `δ ≠ 0`).
    FastSlow,
    /// Two fast, well separated pairs of real roots.
    Exponential,
}

impl Regime {
    /// The kebab-case name, as in serde.
    pub fn name(self) -> &'static str {
        match self {
            Regime::Taylor => "taylor",
            Regime::SymmetricOscillatory => "symmetric-oscillatory",
            Regime::SplitOscillatory => "split-oscillatory",
            Regime::SplitHyperbolic => "split-hyperbolic",
            Regime::FastSlow => "fast-slow",
            Regime::Exponential => "exponential",
        }
    }
}

impl std::fmt::Display for Regime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `1/n` (`INV_N[0]` unused).
const INV_N: [f64; NT] = {
    let mut t = [0.0; NT];
    let mut n = 1;
    while n < NT {
        t[n] = 1.0 / n as f64;
        n += 1;
    }
    t
};

/// `1/((n+3)(n+4))`.
pub(crate) const RA: [f64; NT] = {
    let mut t = [0.0; NT];
    let mut n = 0;
    while n < NT {
        t[n] = 1.0 / (((n + 3) * (n + 4)) as f64);
        n += 1;
    }
    t
};
/// `1/((n+1)(n+2)(n+3)(n+4))`.
pub(crate) const RB: [f64; NT] = {
    let mut t = [0.0; NT];
    let mut n = 0;
    while n < NT {
        t[n] = 1.0 / (((n + 1) * (n + 2) * (n + 3) * (n + 4)) as f64);
        n += 1;
    }
    t
};

/// The number of powers `u^n` worth keeping in a Taylor-regime series: all roots satisfy
/// `|rκ|² ≤ |â| + √|b̂| =: R²`, so the terms of every solution are bounded by
/// `(state) · Rⁿ/n!`; we keep them until `Rⁿ/n! < 1e-19` plus 4 powers of margin (for the
/// derivatives up to order 4 and the parity interleaving). `R ≤ √2` in the regime, so at most
/// [`NT`].
pub(crate) fn taylor_len(ahat: f64, bhat: f64) -> usize {
    let r = (ahat.abs() + bhat.abs().sqrt()).sqrt();
    let mut term = 1.0;
    for n in 1..NT {
        term *= r * INV_N[n];
        if n >= 4 && term < 1e-19 {
            return (n + 4).min(NT);
        }
    }
    NT
}

/// Taylor-regime data: the series of `ψ_0..ψ_3, ψ_Q` (for `â = a κ²`, `b̂ = λ² κ⁴`,
/// `a = 2(λ − 2δ²)`) split by parity: `ψ_j(u) = u^{j mod 2} Σ_k coef[j][k] u^{2k}`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Series {
    pub coef: [[f64; NC]; 5],
}

impl Series {
    pub fn new(ahat: f64, bhat: f64) -> Series {
        let mut coef = [[0.0; NC]; 5];
        for (f, cf) in coef.iter_mut().enumerate() {
            let t = Self::powers(ahat, bhat, f);
            let p = if f < 4 { f % 2 } else { 0 };
            for (k, c) in cf.iter_mut().enumerate() {
                *c = t[p + 2 * k];
            }
        }
        Series { coef }
    }

    /// Taylor coefficients `t_n = ψ^{(n)}(0)/n!` of function `f` (0..3: `ψ_f`, 4: `ψ_Q`), from
    /// `ψ'''' = −â ψ'' − b̂ ψ (+1 for ψ_Q)`:
    /// `t_{n+4} = −(â t_{n+2}/((n+3)(n+4)) + b̂ t_n/((n+1)(n+2)(n+3)(n+4)))`.
    /// Only the powers of the function's parity are non-zero.
    pub fn powers(ahat: f64, bhat: f64, f: usize) -> [f64; NT] {
        let mut t = [0.0; NT];
        let start = if f < 4 {
            t[f] = inv_fact(f);
            f % 2
        } else {
            t[4] = 1.0 / 24.0;
            2
        };
        let mut n = start;
        while n < NT - 4 {
            t[n + 4] = -(ahat * t[n + 2] * RA[n] + bhat * t[n] * RB[n]);
            n += 2;
        }
        t
    }

    /// `(ψ_0, ψ_1, ψ_2, ψ_3, ψ_Q)(1)`: the sums of the series, without storing them.
    pub fn at_one(ahat: f64, bhat: f64, len: usize) -> [f64; 5] {
        // Function f has non-zero coefficients x_k = t_{b+2k} (base index b = parity, and 2 for
        // ψ_Q whose series starts at t_4), obeying x_{k+2} = −(â RA[b+2k] x_{k+1} + b̂ RB[b+2k] x_k)
        // — the recurrence of `powers`; the five run in lockstep without storing the series.
        let base = [0usize, 1, 0, 1, 2];
        let mut x0 = [1.0, 1.0, 0.0, 0.0, 0.0];
        let mut x1 = [0.0, 0.0, 0.5, 1.0 / 6.0, 1.0 / 24.0];
        let mut sum = [0.0; 5];
        for f in 0..5 {
            sum[f] = x0[f] + x1[f];
        }
        // Powers up to `len − 1` (terms beyond are negligible, see `taylor_len`).
        for k in 0..(len.saturating_sub(5) / 2).min(NC - 1) {
            for f in 0..5 {
                let n = base[f] + 2 * k;
                let x2 = -(ahat * RA[n] * x1[f] + bhat * RB[n] * x0[f]);
                sum[f] += x2;
                x0[f] = x1[f];
                x1[f] = x2;
            }
        }
        sum
    }

    #[inline]
    pub fn eval(&self, u: f64) -> [f64; 5] {
        let z = u * u;
        let mut out = [0.0; 5];
        for (f, o) in out.iter_mut().enumerate() {
            let mut acc = 0.0;
            for &c in self.coef[f].iter().rev() {
                acc = acc * z + c;
            }
            *o = if f == 1 || f == 3 { acc * u } else { acc };
        }
        out
    }
}

/// The closed-form (non-Taylor) regimes, with their constants.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Closed {
    /// `b = (C cos ηs, C sin ηs, S cos ηs, S sin ηs)`, `C = cosh ds`, `S = sinh(ds)/d`.
    OscSym { d: f64, eta: f64, lambda: f64 },
    /// `b = (ℓ1(x), ℓ2(x), ℓ1(h−x), ℓ2(h−x))`, `ℓ1 = e^{−ax} C(νx)`, `ℓ2 = e^{−ax} S(νx)`,
    /// `σ = −1` trigonometric (`C = cos`, `S = sin(νx)/ν`), `σ = +1` hyperbolic.
    Split { sigma: f64, a: f64, nu: f64, rho1: f64, rho2: f64, lambda: f64 },
    /// `b = (e^{−ρ₁x}, e^{−ρ₁(h−x)}, cosh ρ₂s, sinh(ρ₂s)/ρ₂)`, `Q = −(cosh ρ₂s − 1)/(ρ₁ρ₂)²`.
    FastSlow { rho1: f64, rho2: f64 },
    /// `b = (e^{−ρ₁x}, e^{−ρ₁(h−x)}, e^{−ρ₂x}, e^{−ρ₂(h−x)})`.
    Exp4 { rho1: f64, rho2: f64, lambda: f64 },
}

impl Default for Kind {
    fn default() -> Self {
        Kind::Slow { ahat: 0.0, bhat: 0.0, len: 8 }
    }
}

/// Which basis, with its data.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Kind {
    /// Taylor regime: `â = a κ²`, `b̂ = λ² κ⁴` (series coefficients from [`Series::new`]),
    /// and the number `len` of significant powers (see [`taylor_len`]).
    Slow {
        ahat: f64,
        bhat: f64,
        len: usize,
    },
    Closed(Closed),
}

/// A basis of `V` on one segment, with the derivative matrix: `b_i' = Σ_j dmat[i][j] b_j`
/// (derivatives with respect to `s`), and `Q' = Σ_j dq[j] b_j` (the derivative of the
/// particular solution is homogeneous).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Basis {
    pub kappa: f64,
    pub kind: Kind,
    pub dmat: [[f64; 4]; 4],
    pub dq: [f64; 4],
    /// The constant function in this basis: `1 = lam2 · Q + one · b` (`lam2 = λ²`, since
    /// `L*L 1 = λ²`, and `1 − λ²Q ∈ V`). Used to drop the redundant constant from quadratic
    /// forms, whose null vectors would otherwise cancel catastrophically.
    pub one: [f64; 4],
    pub lam2: f64,
}

impl Basis {
    /// Chooses the regime for `(λ, δ)` on a segment of length `h` (see the module docs).
    pub fn new(lambda: f64, delta: f64, h: f64) -> Basis {
        let kappa = 0.5 * h;
        let d = delta.abs();
        let mu = d * d - lambda;
        let closed = if mu < 0.0 {
            let eta = (-mu).sqrt();
            if d * kappa > T {
                Some(Closed::Split { sigma: -1.0, a: d, nu: eta, rho1: 0.0, rho2: 0.0, lambda })
            } else if eta * kappa > T {
                Some(Closed::OscSym { d, eta, lambda })
            } else {
                None
            }
        } else {
            let et = mu.sqrt();
            let rho1 = d + et;
            let rho2 = if rho1 > 0.0 { lambda.abs() / rho1 } else { 0.0 };
            if rho1 * kappa <= T {
                None
            } else if 3.0 * rho2 >= rho1 {
                Some(Closed::Split { sigma: 1.0, a: d.max(et), nu: d.min(et), rho1, rho2, lambda })
            } else if rho2 * kappa <= T {
                Some(Closed::FastSlow { rho1, rho2 })
            } else {
                Some(Closed::Exp4 { rho1, rho2, lambda })
            }
        };
        match closed {
            Some(c) => {
                let mut b = Self::closed(kappa, c);
                b.lam2 = lambda * lambda;
                if let Closed::FastSlow { .. } = c {
                    b.one = [0.0, 0.0, 1.0, 0.0];
                }
                b
            }
            None => {
                let a = 2.0 * (lambda - 2.0 * d * d);
                let ahat = a * kappa * kappa;
                let bhat = (lambda * kappa * kappa).powi(2);
                let ik = 1.0 / kappa;
                Basis {
                    kappa,
                    kind: Kind::Slow { ahat, bhat, len: taylor_len(ahat, bhat) },
                    dmat: [
                        [0.0, 0.0, 0.0, -bhat * ik],
                        [ik, 0.0, 0.0, 0.0],
                        [0.0, ik, 0.0, -ahat * ik],
                        [0.0, 0.0, ik, 0.0],
                    ],
                    dq: [0.0, 0.0, 0.0, kappa.powi(3)],
                    one: [1.0, 0.0, 0.0, 0.0],
                    lam2: lambda * lambda,
                }
            }
        }
    }

    /// A closed-form basis with its derivative matrix.
    pub fn closed(kappa: f64, c: Closed) -> Basis {
        let (dmat, dq) = c.derivatives();
        Basis { kappa, kind: Kind::Closed(c), dmat, dq, one: [0.0; 4], lam2: 0.0 }
    }

    /// The regime's name.
    pub fn regime(&self) -> Regime {
        match self.kind {
            Kind::Slow { .. } => Regime::Taylor,
            Kind::Closed(c) => c.regime(),
        }
    }

    /// `(b1(s), b2(s), b3(s), b4(s), Q(s))`.
    #[inline]
    pub fn values(&self, s: f64) -> [f64; 5] {
        match &self.kind {
            Kind::Slow { ahat, bhat, .. } => self.values_series(&Series::new(*ahat, *bhat), s),
            Kind::Closed(c) => c.values(self.kappa, s),
        }
    }

    /// `values(κ)` (the right end), with a fast path for the Taylor regime.
    #[inline]
    pub fn values_end(&self) -> [f64; 5] {
        match &self.kind {
            Kind::Slow { ahat, bhat, len } => {
                let mut v = Series::at_one(*ahat, *bhat, *len);
                v[4] *= self.kappa.powi(4);
                v
            }
            Kind::Closed(c) => c.values(self.kappa, self.kappa),
        }
    }

    /// Taylor-regime values from precomputed series (for repeated evaluation).
    #[inline]
    pub fn values_series(&self, ser: &Series, s: f64) -> [f64; 5] {
        let mut v = ser.eval(s / self.kappa);
        v[4] *= self.kappa.powi(4);
        v
    }

    /// `D b` applied to a vector of basis values: the derivatives of the basis at that point.
    #[inline]
    pub fn deriv(&self, b: &[f64; 4]) -> [f64; 4] {
        mat4_vec(&self.dmat, b)
    }

    /// The basis values and derivatives of orders 0..=n at `s`: `out[k][j] = b_j^{(k)}(s)` and
    /// `q[k] = Q^{(k)}(s)` (`Q^{(k)} = dq · b^{(k−1)}`).
    #[cfg(test)]
    pub fn jet<const N: usize>(&self, s: f64) -> ([[f64; 4]; N], [f64; N]) {
        self.jet_from(self.values(s))
    }

    /// The jet from basis values `v = (b, Q)` at some point.
    #[inline]
    pub fn jet_from<const N: usize>(&self, v: [f64; 5]) -> ([[f64; 4]; N], [f64; N]) {
        let mut out = [[0.0; 4]; N];
        let mut q = [0.0; N];
        if N == 0 {
            return (out, q);
        }
        out[0] = [v[0], v[1], v[2], v[3]];
        q[0] = v[4];
        for k in 1..N {
            out[k] = self.deriv(&out[k - 1]);
            q[k] = dot4(&self.dq, &out[k - 1]);
        }
        (out, q)
    }

    /// The reflection `s ↦ −s` of the basis: `b_j(−s) = sign[j] · b_{perm[j]}(s)`; `Q` is even.
    /// (Symmetric regimes: parities; split and exponential regimes: left ↔ right mirror.)
    pub fn reflection(&self) -> ([usize; 4], [f64; 4]) {
        match &self.kind {
            Kind::Slow { .. } => ([0, 1, 2, 3], [1.0, -1.0, 1.0, -1.0]),
            Kind::Closed(Closed::OscSym { .. }) => ([0, 1, 2, 3], [1.0, -1.0, -1.0, 1.0]),
            Kind::Closed(Closed::Split { .. }) => ([2, 3, 0, 1], [1.0; 4]),
            Kind::Closed(Closed::Exp4 { .. }) => ([1, 0, 3, 2], [1.0; 4]),
            Kind::Closed(Closed::FastSlow { .. }) => ([1, 0, 2, 3], [1.0, 1.0, 1.0, -1.0]),
        }
    }
}

impl Closed {
    pub fn regime(&self) -> Regime {
        match self {
            Closed::OscSym { .. } => Regime::SymmetricOscillatory,
            Closed::Split { sigma, .. } => {
                if *sigma < 0.0 {
                    Regime::SplitOscillatory
                } else {
                    Regime::SplitHyperbolic
                }
            }
            Closed::FastSlow { .. } => Regime::FastSlow,
            Closed::Exp4 { .. } => Regime::Exponential,
        }
    }

    /// Derivative matrix and `Q'` coefficients.
    fn derivatives(&self) -> ([[f64; 4]; 4], [f64; 4]) {
        match *self {
            Closed::OscSym { d, eta, .. } => {
                let d2 = d * d;
                (
                    [
                        [0.0, -eta, d2, 0.0],
                        [eta, 0.0, 0.0, d2],
                        [1.0, 0.0, 0.0, -eta],
                        [0.0, 1.0, eta, 0.0],
                    ],
                    [0.0; 4],
                )
            }
            Closed::Split { sigma, a, nu, .. } => {
                let sn2 = sigma * nu * nu;
                (
                    [
                        [-a, sn2, 0.0, 0.0],
                        [1.0, -a, 0.0, 0.0],
                        [0.0, 0.0, a, -sn2],
                        [0.0, 0.0, -1.0, a],
                    ],
                    [0.0; 4],
                )
            }
            Closed::FastSlow { rho1, rho2 } => (
                [
                    [-rho1, 0.0, 0.0, 0.0],
                    [0.0, rho1, 0.0, 0.0],
                    [0.0, 0.0, 0.0, rho2 * rho2],
                    [0.0, 0.0, 1.0, 0.0],
                ],
                [0.0, 0.0, 0.0, -1.0 / (rho1 * rho1)],
            ),
            Closed::Exp4 { rho1, rho2, .. } => (
                [
                    [-rho1, 0.0, 0.0, 0.0],
                    [0.0, rho1, 0.0, 0.0],
                    [0.0, 0.0, -rho2, 0.0],
                    [0.0, 0.0, 0.0, rho2],
                ],
                [0.0; 4],
            ),
        }
    }

    /// `(ℓ1(x), ℓ2(x))` of the split regime at `x ∈ [0, h]` (overflow-free).
    #[inline]
    pub fn split_left(sigma: f64, a: f64, nu: f64, rho1: f64, rho2: f64, x: f64) -> (f64, f64) {
        let nx = nu * x;
        if sigma < 0.0 {
            let e = (-a * x).exp();
            let (sn, cs) = nx.sin_cos();
            let s = if nx < 0.5 { x * sc(-1.0, nx) } else { sn / nu };
            (e * cs, e * s)
        } else if nx >= 0.5 {
            let e2 = (-rho2 * x).exp();
            let e1 = (-rho1 * x).exp();
            (0.5 * (e2 + e1), 0.5 * (e2 - e1) / nu)
        } else {
            let e = (-a * x).exp();
            (e * nx.cosh(), e * x * sc(1.0, nx))
        }
    }

    /// `(cosh ds, sinh(ds)/d)`, accurate for all `d ≥ 0`.
    #[inline]
    fn cosh_sinhc(d: f64, s: f64) -> (f64, f64) {
        let ds = d * s;
        if ds.abs() < 0.5 {
            (ds.cosh(), s * sc(1.0, ds))
        } else {
            let (c, sh) = cosh_sinh(ds);
            (c, sh / d)
        }
    }

    /// Fills `b[j] = (b1, b2, b3, b4, Q)(s0 + j·ds)` for `j < b.len() ≤ 64`, `ds > 0`, by exact
    /// one-step recurrences (the addition theorems of exp, cos/sin, cosh/sinh), anchored by a
    /// direct evaluation at the first sample and — for functions decaying from the right end —
    /// at the last one, so every recurrence runs in the decaying or bounded direction. Error
    /// growth is linear in the number of steps: ≤ 64 ε relative to the anchors.
    pub fn fill_run(&self, kappa: f64, s0: f64, ds: f64, b: &mut [[f64; 5]]) {
        let n = b.len();
        if n == 0 {
            return;
        }
        let s_last = s0 + (n - 1) as f64 * ds;
        match *self {
            Closed::OscSym { d, eta, lambda } => {
                let q = 1.0 / (lambda * lambda);
                let (mut c, mut sh) = Self::cosh_sinhc(d, s0);
                let (mut sn, mut cs) = (eta * s0).sin_cos();
                let (cd, sd) = Self::cosh_sinhc(d, ds);
                let (se, ce) = (eta * ds).sin_cos();
                let d2 = d * d;
                for bj in b.iter_mut() {
                    *bj = [c * cs, c * sn, sh * cs, sh * sn, q];
                    (c, sh) = (c * cd + d2 * sh * sd, sh * cd + c * sd);
                    (cs, sn) = (cs * ce - sn * se, sn * ce + cs * se);
                }
            }
            Closed::Split { sigma, a, nu, rho1, rho2, lambda } => {
                let q = 1.0 / (lambda * lambda);
                let sn2 = sigma * nu * nu;
                let (p, qs) = Self::split_left(sigma, a, nu, rho1, rho2, ds);
                let (mut l1, mut l2) = Self::split_left(sigma, a, nu, rho1, rho2, s0 + kappa);
                for bj in b.iter_mut() {
                    bj[0] = l1;
                    bj[1] = l2;
                    bj[4] = q;
                    (l1, l2) = (p * l1 + sn2 * qs * l2, qs * l1 + p * l2);
                }
                let (mut r1, mut r2) = Self::split_left(sigma, a, nu, rho1, rho2, kappa - s_last);
                for bj in b.iter_mut().rev() {
                    bj[2] = r1;
                    bj[3] = r2;
                    (r1, r2) = (p * r1 + sn2 * qs * r2, qs * r1 + p * r2);
                }
            }
            Closed::Exp4 { rho1, rho2, lambda } => {
                let q = 1.0 / (lambda * lambda);
                let (e1, e2) = ((-rho1 * ds).exp(), (-rho2 * ds).exp());
                let (mut f1, mut f2) = ((-rho1 * (s0 + kappa)).exp(), (-rho2 * (s0 + kappa)).exp());
                for bj in b.iter_mut() {
                    bj[0] = f1;
                    bj[2] = f2;
                    bj[4] = q;
                    f1 *= e1;
                    f2 *= e2;
                }
                let (mut g1, mut g2) =
                    ((-rho1 * (kappa - s_last)).exp(), (-rho2 * (kappa - s_last)).exp());
                for bj in b.iter_mut().rev() {
                    bj[1] = g1;
                    bj[3] = g2;
                    g1 *= e1;
                    g2 *= e2;
                }
            }
            Closed::FastSlow { rho1, rho2 } => {
                let e1 = (-rho1 * ds).exp();
                let mut f1 = (-rho1 * (s0 + kappa)).exp();
                let r2 = rho2 * rho2;
                let ir1 = 1.0 / (rho1 * rho1);
                // (U, S₂) with U = (cosh ρ₂s − 1)/ρ₂², S₂ = U', C₂ = 1 + ρ₂² U.
                let mut u = s0 * s0 * c2_hyp(rho2 * s0);
                let mut s2 = s0 * sc(1.0, rho2 * s0);
                let cd = (rho2 * ds).cosh();
                let sd = ds * sc(1.0, rho2 * ds);
                let ud = ds * ds * c2_hyp(rho2 * ds);
                for bj in b.iter_mut() {
                    let c2 = 1.0 + r2 * u;
                    *bj = [f1, 0.0, c2, s2, -u * ir1];
                    f1 *= e1;
                    (u, s2) = (u * cd + s2 * sd + ud, s2 * cd + c2 * sd);
                }
                let mut g1 = (-rho1 * (kappa - s_last)).exp();
                for bj in b.iter_mut().rev() {
                    bj[1] = g1;
                    g1 *= e1;
                }
            }
        }
    }

    /// `(b1, b2, b3, b4, Q)` at local time `s`.
    #[inline]
    pub fn values(&self, kappa: f64, s: f64) -> [f64; 5] {
        let x = s + kappa;
        let xr = kappa - s;
        match *self {
            Closed::OscSym { d, eta, lambda } => {
                let (c, sh) = Self::cosh_sinhc(d, s);
                let (sn, cs) = (eta * s).sin_cos();
                [c * cs, c * sn, sh * cs, sh * sn, 1.0 / (lambda * lambda)]
            }
            Closed::Split { sigma, a, nu, rho1, rho2, lambda } => {
                let (l1, l2) = Self::split_left(sigma, a, nu, rho1, rho2, x);
                let (r1, r2) = Self::split_left(sigma, a, nu, rho1, rho2, xr);
                [l1, l2, r1, r2, 1.0 / (lambda * lambda)]
            }
            Closed::FastSlow { rho1, rho2 } => {
                let rs = rho2 * s;
                [
                    (-rho1 * x).exp(),
                    (-rho1 * xr).exp(),
                    rs.cosh(),
                    s * sc(1.0, rs),
                    -s * s * c2_hyp(rs) / (rho1 * rho1),
                ]
            }
            Closed::Exp4 { rho1, rho2, lambda } => [
                (-rho1 * x).exp(),
                (-rho1 * xr).exp(),
                (-rho2 * x).exp(),
                (-rho2 * xr).exp(),
                1.0 / (lambda * lambda),
            ],
        }
    }
}

/// `M v` for a 4×4 matrix.
#[inline]
pub(crate) fn mat4_vec(m: &[[f64; 4]; 4], v: &[f64; 4]) -> [f64; 4] {
    [dot4(&m[0], v), dot4(&m[1], v), dot4(&m[2], v), dot4(&m[3], v)]
}

/// `Mᵀ v` for a 4×4 matrix.
#[inline]
pub(crate) fn mat4t_vec(m: &[[f64; 4]; 4], v: &[f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (i, row) in m.iter().enumerate() {
        for j in 0..4 {
            out[j] += row[j] * v[i];
        }
    }
    out
}

/// Dot product of 4-vectors.
#[inline]
pub(crate) fn dot4(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parameter sets that land in every regime for h = 1 (κ = 0.5).
    pub(crate) fn regime_samples() -> Vec<(f64, f64, Regime)> {
        vec![
            (0.0, 0.0, Regime::Taylor),
            (1.0, 0.3, Regime::Taylor),
            (100.0, 0.5, Regime::SymmetricOscillatory),
            (100.0, 5.0, Regime::SplitOscillatory),
            (9.0, 3.0, Regime::SplitHyperbolic),
            (-20.0, 0.0, Regime::SplitHyperbolic),
            (0.0, 5.0, Regime::FastSlow),
            (1.0, 10.0, Regime::FastSlow),
            (200.0, 20.0, Regime::Exponential),
        ]
    }

    #[test]
    fn regimes_are_selected() {
        for (l, d, r) in regime_samples() {
            assert_eq!(Basis::new(l, d, 1.0).regime(), r, "λ={l} δ={d}");
        }
    }

    #[test]
    fn series_sum_at_one() {
        for (a, b) in [(0.0, 0.0), (-1.3, 0.2), (0.7, 1.9), (-4.0, 4.0)] {
            let s = Series::new(a, b).eval(1.0);
            let t = Series::at_one(a, b, taylor_len(a, b));
            for f in 0..5 {
                assert!((s[f] - t[f]).abs() < 1e-15, "{f}: {} {}", s[f], t[f]);
            }
        }
    }

    /// Run evaluation by recurrences agrees with direct evaluation (error ≤ 64 steps × ε).
    #[test]
    fn runs_match_direct_values() {
        for (l, d, _) in regime_samples() {
            for h in [0.3, 1.0, 7.0] {
                let b = Basis::new(l, d, h);
                let Kind::Closed(c) = b.kind else { continue };
                let k = b.kappa;
                let n = 40;
                let ds = 2.0 * k / (n - 1) as f64;
                let mut buf = [[0.0; 5]; 40];
                c.fill_run(k, -k, ds, &mut buf);
                for (j, bj) in buf.iter().enumerate() {
                    let v = c.values(k, -k + j as f64 * ds);
                    for i in 0..5 {
                        assert!(
                            (bj[i] - v[i]).abs() <= 1e-13 * (1.0 + v[i].abs()),
                            "{:?} h={h} j={j} i={i}: {} vs {}",
                            b.regime(),
                            bj[i],
                            v[i]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn reflection_is_the_mirror() {
        for (l, d, _) in regime_samples() {
            let b = Basis::new(l, d, 1.0);
            let (perm, sign) = b.reflection();
            for &s in &[0.1, 0.37, 0.5] {
                let (vp, vm) = (b.values(s), b.values(-s));
                for j in 0..4 {
                    assert!(
                        (vm[j] - sign[j] * vp[perm[j]]).abs() < 1e-15 * (1.0 + vm[j].abs()),
                        "{:?} j={j}",
                        b.regime()
                    );
                }
                assert!((vm[4] - vp[4]).abs() <= 1e-15 * vp[4].abs());
            }
        }
    }

    /// The derivative matrix agrees with central finite differences of the basis values, and
    /// every basis function solves ψ'''' + aψ'' + λ²ψ = 0, Q'''' + aQ'' + λ²Q = 1.
    #[test]
    fn derivative_matrix_and_ode() {
        for (l, d, _) in regime_samples() {
            let b = Basis::new(l, d, 1.0);
            let a = 2.0 * (l - 2.0 * d * d);
            for &s in &[-0.4, -0.1, 0.0, 0.23, 0.45] {
                let (jet, q) = b.jet::<5>(s);
                let hh = 1e-5;
                let vp = b.values(s + hh);
                let vm = b.values(s - hh);
                for j in 0..4 {
                    let fd = (vp[j] - vm[j]) / (2.0 * hh);
                    // central differences: error ~ h² f''' ≈ 1e-10 · (rate³ ≤ 1e3) → 1e-7
                    let scale = 1.0 + jet[1][j].abs() + jet[0][j].abs();
                    assert!(
                        (fd - jet[1][j]).abs() < 1e-6 * scale,
                        "λ={l} δ={d} s={s} j={j}: {fd} vs {}",
                        jet[1][j]
                    );
                    let r = jet[4][j] + a * jet[2][j] + l * l * jet[0][j];
                    let sc =
                        jet[4][j].abs() + (a * jet[2][j]).abs() + (l * l * jet[0][j]).abs() + 1.0;
                    assert!(r.abs() < 1e-12 * sc, "ODE λ={l} δ={d} j={j}: {r}");
                }
                let fdq = (vp[4] - vm[4]) / (2.0 * hh);
                assert!(
                    (fdq - q[1]).abs() < 1e-6 * (1.0 + q[1].abs() + q[0].abs()),
                    "Q' λ={l} δ={d}"
                );
                let r = q[4] + a * q[2] + l * l * q[0] - 1.0;
                assert!(
                    r.abs() < 1e-12 * (1.0 + (a * q[2]).abs() + (l * l * q[0]).abs()),
                    "Q ODE λ={l} δ={d}: {r}"
                );
            }
        }
    }
}

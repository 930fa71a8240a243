//! Shared builders and independent reference implementations for the integration tests.
#![allow(dead_code, clippy::needless_range_loop)]

use proptest::prelude::*;
use wiggly::{EndCondition, ModeParams, Spline, WigglyProblem};

/// An independent clamped cubic spline (standard tridiagonal moment equations, dense Gaussian
/// elimination): `S'' = M_k` at the knots, `S'(t1) = v0`, `S'(tm) = vn`.
pub struct Cubic {
    t: Vec<f64>,
    y: Vec<f64>,
    mom: Vec<f64>,
}

impl Cubic {
    pub fn clamped(t: &[f64], y: &[f64], v0: f64, vn: f64) -> Cubic {
        let n = t.len();
        let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let mut a = vec![vec![0.0; n + 1]; n];
        a[0][0] = 2.0 * h[0];
        a[0][1] = h[0];
        a[0][n] = 6.0 * ((y[1] - y[0]) / h[0] - v0);
        for k in 1..n - 1 {
            a[k][k - 1] = h[k - 1];
            a[k][k] = 2.0 * (h[k - 1] + h[k]);
            a[k][k + 1] = h[k];
            a[k][n] = 6.0 * ((y[k + 1] - y[k]) / h[k] - (y[k] - y[k - 1]) / h[k - 1]);
        }
        a[n - 1][n - 2] = h[n - 2];
        a[n - 1][n - 1] = 2.0 * h[n - 2];
        a[n - 1][n] = 6.0 * (vn - (y[n - 1] - y[n - 2]) / h[n - 2]);
        // Gaussian elimination with partial pivoting.
        for c in 0..n {
            let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs())).unwrap();
            a.swap(c, p);
            for r in c + 1..n {
                let f = a[r][c] / a[c][c];
                for k in c..=n {
                    a[r][k] -= f * a[c][k];
                }
            }
        }
        let mut mom = vec![0.0; n];
        for r in (0..n).rev() {
            let mut s = a[r][n];
            for k in r + 1..n {
                s -= a[r][k] * mom[k];
            }
            mom[r] = s / a[r][r];
        }
        Cubic { t: t.to_vec(), y: y.to_vec(), mom }
    }

    pub fn eval(&self, x: f64) -> f64 {
        let n = self.t.len();
        let k = self.t.partition_point(|&k| k <= x).clamp(1, n - 1) - 1;
        let (a, b) = (self.t[k], self.t[k + 1]);
        let h = b - a;
        let (m0, m1) = (self.mom[k], self.mom[k + 1]);
        m0 * (b - x).powi(3) / (6.0 * h)
            + m1 * (x - a).powi(3) / (6.0 * h)
            + (self.y[k] / h - m0 * h / 6.0) * (b - x)
            + (self.y[k + 1] / h - m1 * h / 6.0) * (x - a)
    }
}

/// A free damped vibration `ω(t) = e^{−δt}(c1 cos ηt + c2 sin ηt) − g/λ` (`δ² < λ`) or
/// `c1 e^{(−δ+η)t} + c2 e^{(−δ−η)t} − g/λ` (`δ² > λ`), with its derivative.
pub struct Vibration {
    pub p: ModeParams,
    pub c1: f64,
    pub c2: f64,
}

impl Vibration {
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let (l, d, g) = (self.p.lambda, self.p.delta, self.p.g);
        let mu = d * d - l;
        let rest = -g / l;
        if mu < 0.0 {
            let eta = (-mu).sqrt();
            let e = (-d * t).exp();
            let (s, c) = (eta * t).sin_cos();
            let v = e * (self.c1 * c + self.c2 * s) + rest;
            let dv = e * (-d * (self.c1 * c + self.c2 * s) + eta * (-self.c1 * s + self.c2 * c));
            (v, dv)
        } else {
            let eta = mu.sqrt();
            let (r1, r2) = (-d + eta, -d - eta);
            let (e1, e2) = ((r1 * t).exp(), (r2 * t).exp());
            (self.c1 * e1 + self.c2 * e2 + rest, self.c1 * r1 * e1 + self.c2 * r2 * e2)
        }
    }
}

/// Composite Gauss–Legendre (8 points per panel) of `f` on `[a, b]`.
pub fn integrate(a: f64, b: f64, panels: usize, f: impl Fn(f64) -> f64) -> f64 {
    const X: [f64; 4] =
        [0.1834346424956498, 0.525532409916329, 0.7966664774136267, 0.9602898564975363];
    const W: [f64; 4] =
        [0.362683783378362, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763];
    let h = (b - a) / panels as f64;
    let mut s = 0.0;
    for p in 0..panels {
        let c = a + (p as f64 + 0.5) * h;
        for k in 0..4 {
            s += W[k] * (f(c - 0.5 * h * X[k]) + f(c + 0.5 * h * X[k]));
        }
    }
    0.5 * h * s
}

/// Solves the velocity-end problem.
pub fn bc(p: ModeParams, t: &[f64], y: &[f64], v0: f64, v1: f64) -> Spline {
    WigglyProblem::new(p, t, y)
        .unwrap()
        .solve_bc(EndCondition::Velocity(v0), EndCondition::Velocity(v1))
        .unwrap()
}

/// Knots from a start and positive gaps.
pub fn knots_from(t0: f64, gaps: &[f64]) -> Vec<f64> {
    let mut t = vec![t0];
    for g in gaps {
        let last = *t.last().unwrap();
        t.push(last + g);
    }
    t
}

/// Random problems: parameters over all regimes (`λ ∈ [−40, 400]`, `δ ∈ [−4, 12]`,
/// `g ∈ [−5, 5]`), 2..=7 knots with gaps in `[0.05, 3]`, values and end velocities in `[−2, 2]`.
pub fn problem() -> impl Strategy<Value = (ModeParams, Vec<f64>, Vec<f64>, f64, f64)> {
    (
        -40.0f64..400.0,
        -4.0f64..12.0,
        -5.0f64..5.0,
        prop::collection::vec(0.05f64..3.0, 1..7),
        -3.0f64..3.0,
        -2.0f64..2.0,
        -2.0f64..2.0,
    )
        .prop_flat_map(|(l, d, g, gaps, t0, v0, v1)| {
            let n = gaps.len() + 1;
            (
                Just(ModeParams::new(l, d, g).unwrap()),
                Just(knots_from(t0, &gaps)),
                prop::collection::vec(-2.0f64..2.0, n),
                Just(v0),
                Just(v1),
            )
        })
}

/// Max of |x| over samples of the spline (a scale for tolerances).
pub fn scale_of(s: &Spline) -> f64 {
    s.sample(200)
        .iter()
        .map(|x| x.value.abs())
        .fold(0.0, f64::max)
        .max(s.values().iter().fold(0.0, |a: f64, b| a.max(b.abs())))
}

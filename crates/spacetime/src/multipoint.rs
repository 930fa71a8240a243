//! Multi-point dynamics (thesis §2.8): a piece animated with several linear models, one per
//! knot, each linearised at its own state `z_j` (`x(t) = Σ_j h_j(t) (z_j + Φ_j ω_j(t))`,
//! eq. 2.37), combined by **blending** (§2.8.1) or **coupling** (§2.8.2).
//!
//! The printed influence intervals are garbled (`docs/spacetime.md` §8, `docs/errata.md` §11: the
//! "times" `(t_j − t_{j−1})/4` and `3(t_j − t_{j−1})/4` are lengths). The windows used here:
//!
//! * **Blending.** Between consecutive knots `τ_k < τ_{k+1}` (gap `h`), model `k` has weight 1
//!   on `[τ_k, τ_k + h/4]`, model `k + 1` weight 1 on `[τ_k + 3h/4, τ_{k+1}]`, and across the
//!   middle half the weight moves from one to the other by the quintic smoothstep
//!   `S(u) = 6u⁵ − 15u⁴ + 10u³`, `u = (t − τ_k − h/4)/(h/2)`: `h_{k+1} = S(u)`,
//!   `h_k = 1 − S(u)`. The weights sum to one, are C² (`S' = S'' = 0` at `u = 0, 1`; the
//!   cubic `3u² − 2u³` is only C¹), and at most two are non-zero. Each model's curve is the
//!   one-point solution through all the piece's keyframes with the same end conditions, so
//!   `x(τ_k) = z_k(τ_k)` interpolates and `x` is C² wherever every `z_j` is.
//! * **Coupling.** Model `j` alone on `[s_{j−1}, s_j]`, the switches `s_j = (τ_j + τ_{j+1})/2`
//!   at the midpoints; the curves are coupled by C² conditions through the change of basis at
//!   each switch (`wiggly::coupled`).
//! * **Cross-faded joints** between pieces ([`crate::Joint::CrossFade`]): over
//!   [`join_window`], the first quarter of the later piece's first gap, the earlier piece runs
//!   on under its last force ([`free_continuation`]) with weight `1 − S`, the later one has `S`
//!   ([`join_weight`]).

use crate::error::{Error, Result};
use serde::Serialize;

/// How a piece's linear models are combined (scene field `"method"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// One linear model (§2.6).
    #[default]
    OnePoint,
    /// Blending of independent one-point solutions (§2.8.1).
    Blend,
    /// Coupling with hard switches at the midpoints (§2.8.2).
    Couple,
}

impl Method {
    /// The scene file's name of the method.
    pub fn name(self) -> &'static str {
        match self {
            Method::OnePoint => "one-point",
            Method::Blend => "blend",
            Method::Couple => "couple",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Method> {
        match s {
            "one-point" => Ok(Method::OnePoint),
            "blend" => Ok(Method::Blend),
            "couple" => Ok(Method::Couple),
            _ => Err(Error::InvalidParameter {
                name: format!("method {s:?}"),
                value: 0.0,
                reason: "must be \"one-point\", \"blend\" or \"couple\"",
            }),
        }
    }
}

/// Which one-sided limit to evaluate at a time where the motion's formula changes (a fade
/// boundary, a switch, a piece joint): `Left` is the limit from earlier times.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// From earlier times.
    Left,
    /// From later times.
    Right,
}

/// Position, velocity and acceleration of every coordinate at one time ([`crate::Motion::jet`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Jet {
    /// `x(t)`.
    pub x: Vec<f64>,
    /// `ẋ(t)`.
    pub v: Vec<f64>,
    /// `ẍ(t)`.
    pub a: Vec<f64>,
}

/// The quintic smoothstep `S(u) = 6u⁵ − 15u⁴ + 10u³` and its first two derivatives.
pub fn smoothstep5(u: f64) -> [f64; 3] {
    let u2 = u * u;
    [
        u2 * u * (10.0 + u * (-15.0 + 6.0 * u)),
        30.0 * u2 * (1.0 - u) * (1.0 - u),
        60.0 * u * (1.0 - u) * (1.0 - 2.0 * u),
    ]
}

/// The blending weights at `t` (module docs): up to two `(model, [h, ḣ, ḧ])`, for knots
/// `knots` (ascending, model `k` belongs to knot `k`). `side` picks the branch at a window
/// boundary (the constant or the smoothstep part), so one-sided limits can be compared.
/// `t` outside `[knots[0], knots[last]]` is clamped.
pub fn blend_weights(knots: &[f64], t: f64, side: Side) -> Vec<(usize, [f64; 3])> {
    let m = knots.len();
    if m < 2 {
        return vec![(0, [1.0, 0.0, 0.0])];
    }
    // The gap [τ_k, τ_{k+1}] holding t (from the chosen side).
    let k = match side {
        Side::Left => knots[1..].iter().position(|&b| t <= b).unwrap_or(m - 2),
        Side::Right => knots[1..m - 1].iter().position(|&b| t < b).unwrap_or(m - 2),
    };
    let (a, b) = (knots[k], knots[k + 1]);
    let h = b - a;
    let (lo, hi) = (a + 0.25 * h, a + 0.75 * h);
    let in_fade = match side {
        Side::Left => t > lo && t <= hi,
        Side::Right => t >= lo && t < hi,
    };
    if !in_fade {
        let near = if t < lo || (side == Side::Left && t <= lo) { k } else { k + 1 };
        return vec![(near, [1.0, 0.0, 0.0])];
    }
    let u = ((t - lo) / (0.5 * h)).clamp(0.0, 1.0);
    let [s, ds, dds] = smoothstep5(u);
    let (c1, c2) = (2.0 / h, 4.0 / (h * h));
    vec![(k, [1.0 - s, -ds * c1, -dds * c2]), (k + 1, [s, ds * c1, dds * c2])]
}

/// The window of a cross-faded joint (`crate::Joint::CrossFade`) at `t_joint`, whose next
/// piece's first gap is `[t_joint, t_next]`: its first quarter, `[t_joint, t_joint + (t_next −
/// t_joint)/4]` — where blending gives the joint's own model full weight and coupling has the
/// joint's model alone, so the window meets no other fade and no switch.
pub fn join_window(t_joint: f64, t_next: f64) -> (f64, f64) {
    (t_joint, t_joint + 0.25 * (t_next - t_joint))
}

/// The weight `[H, Ḣ, Ḧ]` of the later piece inside a cross-fade window `(lo, hi)`
/// ([`join_window`]): `H = S((t − lo)/(hi − lo))` with the quintic smoothstep `S`; the earlier
/// piece (continued past its end, [`free_continuation`]) has `1 − H`. `None` outside the window:
/// `(lo, hi]` from the left, `[lo, hi)` from the right (at `lo` from the right `H = 0`: the
/// earlier piece alone, continued).
pub fn join_weight((lo, hi): (f64, f64), t: f64, side: Side) -> Option<[f64; 3]> {
    let inside = match side {
        Side::Left => t > lo && t <= hi,
        Side::Right => t >= lo && t < hi,
    };
    if !inside {
        return None;
    }
    let w = hi - lo;
    let [s, ds, dds] = smoothstep5((t - lo) / w);
    Some([s, ds / w, dds / (w * w)])
}

/// A mode running on past the end of its piece under the force it ends with: the exact solution
/// of `ω̈ + 2δω̇ + λω + g = f_J` (eq. 2.20 with the artificial force frozen at its last value)
/// from `start = [ω, ω̇, ω̈]` at the joint, `τ ≥ 0` later; returns `[ω, ω̇, ω̈]`. At `τ = 0` it is
/// `start` itself (the piece's own value, velocity and acceleration), and for `τ > 0`
/// `ω̈ = f_J − g − 2δω̇ − λω`, which tends to `start[2]` (equal to it up to the rounding of
/// `f`), so the continuation joins the piece C². For a stable mode it stays bounded (a damped
/// vibration about the shifted rest `(f_J − g)/λ`), where a Taylor polynomial grows like
/// `½ ω̈ τ²` (a stiff mode's large acceleration) and the segment's own closed form like
/// `e^{2δτ}`; a mode with `λ < 0` grows like `e^{√−λ τ}`, as its physics does (non-finite once
/// that passes `f64`: the caller checks). Computed as `exp(Aτ)` of the 3 × 3 system
/// `(ω, ω̇/k, 1)' = A (ω, ω̇/k, 1)`, balanced by `k = max(√|λ|, 1)` so that its dynamic 2 × 2 block
/// has norm `≈ (√|λ| + 2δ)τ`, by scaling and squaring a degree-16 Taylor polynomial (`expm3`):
/// every regime — under-, over-, critically damped, `λ ≤ 0` — without case analysis.
pub fn free_continuation(
    lambda: f64,
    delta: f64,
    g: f64,
    start: [f64; 3],
    force: f64,
    tau: f64,
) -> [f64; 3] {
    if tau == 0.0 {
        return start;
    }
    let c = force - g;
    let k = lambda.abs().sqrt().max(1.0);
    let a = [
        [0.0, k * tau, 0.0],
        [-lambda * tau / k, -2.0 * delta * tau, c * tau / k],
        [0.0, 0.0, 0.0],
    ];
    let e = expm3(a);
    let x = [start[0], start[1] / k, 1.0];
    let value = e[0][0] * x[0] + e[0][1] * x[1] + e[0][2];
    let velocity = k * (e[1][0] * x[0] + e[1][1] * x[1] + e[1][2]);
    [value, velocity, c - 2.0 * delta * velocity - lambda * value]
}

/// Most squarings [`expm3`] does: `2^60 ≈ 1e18` times the norm ½ of the scaled matrix, far past
/// any window (the dynamic norm `(√|λ| + 2δ)τ` of a mode is below `1e5` for `λ ≤ 1e9`,
/// `δ ≤ 1e4`, `τ ≤ 1`); a larger or non-finite norm gives NaN, which the caller reports.
const MAX_SQUARINGS: i32 = 60;

/// `exp(A)` of a 3 × 3 matrix whose last row is zero (an affine 2 × 2 system): scaling by `2^{−s}`
/// until the dynamic 2 × 2 block has infinity norm ≤ ½ (the affine column does not affect the
/// convergence: the powers of `[[B, u], [0, 0]]` are `[[Bᵏ, Bᵏ⁻¹u], [0, 0]]`), a degree-16
/// Taylor polynomial (Horner; truncation `≤ 2⁻¹⁷/17! ≈ 2e-20` relative), `s` squarings (each
/// roughly doubles the rounding: `2^s ε` relative at worst).
fn expm3(a: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let norm = (0..2).map(|i| a[i][0].abs() + a[i][1].abs()).fold(0.0, f64::max);
    if !norm.is_finite() {
        return [[f64::NAN; 3]; 3];
    }
    let squarings = if norm > 0.5 { (norm / 0.5).log2().ceil() as i32 } else { 0 };
    if squarings > MAX_SQUARINGS {
        return [[f64::NAN; 3]; 3];
    }
    let scale = 0.5f64.powi(squarings);
    let b = a.map(|r| r.map(|x| x * scale));
    let mul = |p: &[[f64; 3]; 3], q: &[[f64; 3]; 3]| {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = (0..3).map(|k| p[i][k] * q[k][j]).sum();
            }
        }
        r
    };
    // I + B(I + B/2(I + B/3(…))).
    let mut e = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for k in (1..=16).rev() {
        let mut t = mul(&b, &e);
        for (i, row) in t.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = *x / k as f64 + f64::from(i == j);
            }
        }
        e = t;
    }
    for _ in 0..squarings {
        e = mul(&e, &e);
    }
    e
}

/// The switch times of coupling: the midpoints `(τ_j + τ_{j+1})/2` of consecutive knots.
pub fn switch_times(knots: &[f64]) -> Vec<f64> {
    knots.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}

/// The fade boundaries of blending, `τ_k + h/4` and `τ_k + 3h/4` of every gap, ascending.
pub fn fade_boundaries(knots: &[f64]) -> Vec<f64> {
    knots
        .windows(2)
        .flat_map(|w| {
            let h = w[1] - w[0];
            [w[0] + 0.25 * h, w[0] + 0.75 * h]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_and_are_c2_at_the_boundaries() {
        let knots = [0.0, 1.0, 2.5, 3.0];
        for i in 0..=300 {
            let t = 3.0 * i as f64 / 300.0;
            for side in [Side::Left, Side::Right] {
                let w = blend_weights(&knots, t, side);
                let sum: [f64; 3] =
                    w.iter().fold([0.0; 3], |a, (_, h)| [a[0] + h[0], a[1] + h[1], a[2] + h[2]]);
                // Exact up to the rounding of 1 − S + S.
                assert!((sum[0] - 1.0).abs() < 1e-15 && sum[1].abs() < 1e-12, "{t} {sum:?}");
                assert!(sum[2].abs() < 1e-10, "{t} {sum:?}");
            }
        }
        // Both branches agree at every boundary in value, slope and curvature: S(0) = S'(0) =
        // S''(0) = 0 and S(1) = 1, S'(1) = S''(1) = 0 exactly.
        for &b in &fade_boundaries(&knots) {
            let weight_of = |side, j: usize| {
                blend_weights(&knots, b, side)
                    .iter()
                    .find(|(k, _)| *k == j)
                    .map_or([0.0; 3], |(_, h)| *h)
            };
            for j in 0..knots.len() {
                let (l, r) = (weight_of(Side::Left, j), weight_of(Side::Right, j));
                for q in 0..3 {
                    assert!((l[q] - r[q]).abs() < 1e-12, "boundary {b} model {j} order {q}");
                }
            }
        }
        // Full weight at every knot.
        for (k, &t) in knots.iter().enumerate() {
            assert_eq!(blend_weights(&knots, t, Side::Left), vec![(k, [1.0, 0.0, 0.0])]);
        }
    }

    #[test]
    fn smoothstep_derivatives_match_finite_differences() {
        for &u in &[0.1, 0.37, 0.5, 0.81] {
            let e = 1e-5;
            let [_, d, dd] = smoothstep5(u);
            let fd = (smoothstep5(u + e)[0] - smoothstep5(u - e)[0]) / (2.0 * e);
            let fdd = (smoothstep5(u + e)[1] - smoothstep5(u - e)[1]) / (2.0 * e);
            // Central differences: O(e²) error with derivatives of size ≤ 60.
            assert!((d - fd).abs() < 1e-8 && (dd - fdd).abs() < 1e-7, "{u}");
        }
    }

    #[test]
    fn free_continuation_is_the_damped_oscillator() {
        // Underdamped: ω̈ + 2δω̇ + λω = c with λ = 25, δ = 0.5, c = f − g = 3 − 1: the rest
        // shifts to c/λ and ω − c/λ = e^{−δτ}(A cos ω_d τ + B sin ω_d τ).
        let (l, d, g, f) = (25.0f64, 0.5f64, 1.0, 3.0);
        let (y0, v0) = (0.3, -1.2);
        let wd = (l - d * d).sqrt();
        let rest = (f - g) / l;
        let (a, b) = (y0 - rest, (v0 + d * (y0 - rest)) / wd);
        for tau in [0.0, 0.01, 0.37, 1.5, 4.0] {
            let e = (-d * tau).exp();
            let (c, s) = ((wd * tau).cos(), (wd * tau).sin());
            let want = rest + e * (a * c + b * s);
            let wv = e * ((b * wd - d * a) * c - (a * wd + d * b) * s);
            let got = free_continuation(l, d, g, [y0, v0, f - g - 2.0 * d * v0 - l * y0], f, tau);
            // Truncation ≤ 1e-19 after scaling, rounding of ≤ 4 squarings: observed 1e-16.
            assert!((got[0] - want).abs() < 1e-13 && (got[1] - wv).abs() < 1e-12, "{tau}: {got:?}");
            assert!((got[2] - (f - g - 2.0 * d * got[1] - l * got[0])).abs() < 1e-12);
        }
        // At τ = 0 the start itself.
        let at0 = free_continuation(l, d, g, [y0, v0, 0.7], f, 0.0);
        assert_eq!(at0, [y0, v0, 0.7]);
        // A stiff overdamped mode (λ = 5e6, δ = 2500) stays bounded near its shifted rest
        // where the Taylor polynomial would reach ½ ω̈ τ² ≈ 1e4.
        let stiff = free_continuation(5e6, 2500.0, 0.0, [1e-3, 0.0, -5e3], 0.0, 0.15);
        assert!(stiff[0].abs() < 1e-3 && stiff[0].is_finite(), "{stiff:?}");
        // λ = 0, δ = 0: a constant acceleration c, exactly polynomial.
        let free = free_continuation(0.0, 0.0, 0.0, [1.0, 2.0, 4.0], 4.0, 0.5);
        assert!((free[0] - (1.0 + 1.0 + 0.5)).abs() < 1e-14 && (free[1] - 4.0).abs() < 1e-14);
        // Very stiff (λ = 1e8, Rayleigh δ = 5e4) over a whole second: balanced, 18 squarings,
        // finite and at its shifted rest c/λ to rounding.
        let hard = free_continuation(1e8, 5e4, 0.0, [0.3, 10.0, 0.0], 2e8, 1.0);
        assert!((hard[0] - 2.0).abs() < 1e-9 && hard[1].abs() < 1e-6, "{hard:?}");
        // Unstable past f64 (λ = −1e6 over 1 s: e^1000): not finite, for the caller to report.
        let wild = free_continuation(-1e6, 0.0, 0.0, [1.0, 0.0, 1e6], 0.0, 1.0);
        assert!(!wild[0].is_finite(), "{wild:?}");
    }

    #[test]
    fn method_names_round_trip() {
        for m in [Method::OnePoint, Method::Blend, Method::Couple] {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
        }
        assert!("blending".parse::<Method>().is_err());
    }
}

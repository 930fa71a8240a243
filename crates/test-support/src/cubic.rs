//! The clamped cubic spline, written independently of `wiggly`: the reference that the
//! `λ = δ = g = 0` limit of a wiggly spline (docs/oracles.md §6) and the zero-stiffness limit of
//! a spacetime animation (docs/spacetime.md §6) are compared with.
//!
//! Knot slopes come from the standard C² tridiagonal system (strictly diagonally dominant, solved
//! by the Thomas algorithm without pivoting); each segment is then the Hermite cubic of its end
//! values and slopes.

/// The clamped cubic spline through `(x_i, y_i)` (`x` strictly increasing, at least two knots,
/// `y.len() == x.len()`) with end slopes `v0` at `x[0]` and `v1` at the last knot, evaluated at
/// `ts`: `[s(t), s'(t), s''(t)]` per time. Times outside `[x[0], x[m−1]]` use the first or last
/// segment's cubic (extrapolation).
///
/// The interior slopes `s_i` solve, for `i = 1 … m−2` with `h_i = x_{i+1} − x_i` and
/// `Δ_i = (y_{i+1} − y_i)/h_i`,
/// `h_i s_{i−1} + 2(h_{i−1} + h_i) s_i + h_{i−1} s_{i+1} = 3(h_i Δ_{i−1} + h_{i−1} Δ_i)`
/// (continuity of `s''` at knot `i`), with `s_0 = v0`, `s_{m−1} = v1`.
///
/// ```
/// use test_support::cubic::clamped_cubic;
/// // A cubic polynomial with its own end slopes is its own clamped cubic spline.
/// let p = |t: f64| 1.0 + t - 2.0 * t * t + 0.5 * t * t * t;
/// let dp = |t: f64| 1.0 - 4.0 * t + 1.5 * t * t;
/// let x = [0.0, 0.3, 1.0, 1.4, 2.0];
/// let y: Vec<f64> = x.iter().map(|&t| p(t)).collect();
/// let s = clamped_cubic(&x, &y, dp(0.0), dp(2.0), &[0.7, 1.9]);
/// assert!((s[0][0] - p(0.7)).abs() < 1e-14 && (s[1][1] - dp(1.9)).abs() < 1e-13);
/// ```
///
/// # Panics
///
/// When fewer than two knots are given or `y` has another length than `x`.
pub fn clamped_cubic(x: &[f64], y: &[f64], v0: f64, v1: f64, ts: &[f64]) -> Vec<[f64; 3]> {
    let m = x.len();
    assert!(m >= 2 && y.len() == m, "clamped_cubic: {m} knots, {} values", y.len());
    let s = knot_slopes(x, y, v0, v1);
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    ts.iter()
        .map(|&t| {
            let j = x.partition_point(|&k| k <= t).clamp(1, m - 1) - 1;
            let (hj, u) = (h[j], (t - x[j]) / h[j]);
            let (y0, y1, s0, s1) = (y[j], y[j + 1], s[j] * hj, s[j + 1] * hj);
            // Hermite basis in u ∈ [0, 1] and its first two derivatives.
            let val = (2.0 * u * u * u - 3.0 * u * u + 1.0) * y0
                + (u * u * u - 2.0 * u * u + u) * s0
                + (-2.0 * u * u * u + 3.0 * u * u) * y1
                + (u * u * u - u * u) * s1;
            let d1 = (6.0 * u * u - 6.0 * u) * y0
                + (3.0 * u * u - 4.0 * u + 1.0) * s0
                + (-6.0 * u * u + 6.0 * u) * y1
                + (3.0 * u * u - 2.0 * u) * s1;
            let d2 = (12.0 * u - 6.0) * y0
                + (6.0 * u - 4.0) * s0
                + (-12.0 * u + 6.0) * y1
                + (6.0 * u - 2.0) * s1;
            [val, d1 / hj, d2 / (hj * hj)]
        })
        .collect()
}

/// The knot slopes `s_0 … s_{m−1}` of [`clamped_cubic`] (Thomas algorithm on the C² rows).
fn knot_slopes(x: &[f64], y: &[f64], v0: f64, v1: f64) -> Vec<f64> {
    let m = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let mut s = vec![0.0; m];
    s[0] = v0;
    s[m - 1] = v1;
    if m > 2 {
        let n = m - 2;
        let (mut a, mut b, mut c, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in 0..n {
            let i = k + 1;
            let d0 = (y[i] - y[i - 1]) / h[i - 1];
            let d1 = (y[i + 1] - y[i]) / h[i];
            a[k] = h[i];
            b[k] = 2.0 * (h[i - 1] + h[i]);
            c[k] = h[i - 1];
            r[k] = 3.0 * (h[i] * d0 + h[i - 1] * d1);
        }
        r[0] -= a[0] * v0;
        r[n - 1] -= c[n - 1] * v1;
        for k in 1..n {
            let w = a[k] / b[k - 1];
            b[k] -= w * c[k - 1];
            r[k] -= w * r[k - 1];
        }
        s[n] = r[n - 1] / b[n - 1];
        for k in (0..n - 1).rev() {
            s[k + 1] = (r[k] - c[k] * s[k + 2]) / b[k];
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_interpolates_is_c2_and_keeps_its_end_slopes() {
        let x = [0.0, 0.4, 1.1, 1.5, 2.3];
        let y = [0.0, 1.0, -0.4, 0.7, 0.1];
        let (v0, v1) = (0.8, -1.3);
        let at = |t: f64| clamped_cubic(&x, &y, v0, v1, &[t])[0];
        // Rounding of O(1) data through a diagonally dominant solve: 1e-13.
        for (xi, yi) in x.iter().zip(&y) {
            assert!((at(*xi)[0] - yi).abs() < 1e-13);
        }
        assert!((at(0.0)[1] - v0).abs() < 1e-13 && (at(2.3)[1] - v1).abs() < 1e-13);
        // s'' continuous at the interior knots: both sides of each knot, evaluated with the
        // neighbouring segments' cubics (a knot belongs to the segment on its right).
        for &k in &x[1..4] {
            let right = at(k)[2];
            let j = x.iter().position(|&v| v == k).unwrap() - 1;
            let left = clamped_cubic(&x[j..=j + 1], &y[j..=j + 1], at(x[j])[1], at(k)[1], &[k]);
            assert!((left[0][2] - right).abs() < 1e-11, "{} vs {right}", left[0][2]);
        }
    }
}

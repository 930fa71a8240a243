//! Entire special functions with removable singularities, evaluated without cancellation.
//!
//! Each function is an entire function of its argument (a power series with infinite radius of
//! convergence). Near the removable singularity the power series is summed; away from it the
//! closed form is used. The switch points are chosen so that both branches are accurate to a few
//! ulps there, so the functions are continuous to rounding (no case switch on exact equality).
//!
//! `σ = +1` selects the hyperbolic family (`cosh`, `sinh`), `σ = −1` the trigonometric one.

/// Sums `Σ_k coef(k) z^k` for `k = 0..n` by Horner's rule.
#[inline]
fn horner(z: f64, n: usize, coef: impl Fn(usize) -> f64) -> f64 {
    let mut acc = 0.0;
    for k in (0..n).rev() {
        acc = acc * z + coef(k);
    }
    acc
}

/// `1/(n!)` for `n ≤ 40`, as a table (exact to rounding).
const INV_FACT: [f64; 41] = {
    let mut t = [1.0f64; 41];
    let mut i = 1;
    while i < 41 {
        t[i] = t[i - 1] / (i as f64);
        i += 1;
    }
    t
};

/// `1/n!` for `n ≤ 40`.
#[inline]
pub(crate) fn inv_fact(n: usize) -> f64 {
    INV_FACT[n]
}

/// `sinh(x)/x` (hyperbolic, `σ = +1`) or `sin(x)/x` (trigonometric, `σ = −1`); 1 at 0.
///
/// Series `Σ (σx²)^k/(2k+1)!` for `|x| < 0.5` (8 terms: the 9th is below 1e-19), closed form
/// otherwise. The hyperbolic branch overflows for `|x| > 710`; callers weight it first.
#[inline]
pub(crate) fn sc(sigma: f64, x: f64) -> f64 {
    if x.abs() < 0.5 {
        let z = sigma * x * x;
        horner(z, 8, |k| INV_FACT[2 * k + 1])
    } else if sigma > 0.0 {
        x.sinh() / x
    } else {
        x.sin() / x
    }
}

/// `cosh(x)` (`σ = +1`) or `cos(x)` (`σ = −1`).
#[inline]
pub(crate) fn cc(sigma: f64, x: f64) -> f64 {
    if sigma > 0.0 { x.cosh() } else { x.cos() }
}

/// `(sinh(x)/x − 1)/x²` (hyperbolic) = `1/6 + x²/120 + …`; used for `∫ (sinh(ds)/d)² ds`.
///
/// Series for `|x| < 2` (14 terms: the 15th is below 1e-20 of the sum), closed form otherwise.
#[inline]
pub(crate) fn sigma3_hyp(x: f64) -> f64 {
    if x.abs() < 2.0 {
        let z = x * x;
        horner(z, 14, |k| INV_FACT[2 * k + 3])
    } else {
        (x.sinh() / x - 1.0) / (x * x)
    }
}

/// `(cosh(x) − 1)/x²` = `1/2 + x²/24 + …`.
///
/// Series for `|x| < 2` (14 terms), closed form otherwise (no cancellation for `|x| ≥ 2`).
#[inline]
pub(crate) fn c2_hyp(x: f64) -> f64 {
    if x.abs() < 2.0 {
        let z = x * x;
        horner(z, 14, |k| INV_FACT[2 * k + 2])
    } else {
        (x.cosh() - 1.0) / (x * x)
    }
}

/// `σ (C(x) − S(x))/x²` with `C = cosh|cos`, `S = sinh(x)/x | sin(x)/x`:
/// `Σ_{k≥1} σ^{k−1} 2k x^{2k−2}/(2k+1)! = 1/3 + σ x²/30 + …`.
///
/// Series for `|x| < 1` (12 terms), closed form otherwise. Used for `∫_0^h S(νx) S(ν(h−x)) dx`.
#[inline]
pub(crate) fn w_fn(sigma: f64, x: f64) -> f64 {
    if x.abs() < 1.0 {
        let z = sigma * x * x;
        horner(z, 12, |k| 2.0 * (k as f64 + 1.0) * INV_FACT[2 * k + 3])
    } else {
        sigma * (cc(sigma, x) - sc(sigma, x)) / (x * x)
    }
}

/// `φ1(w) = (e^w − 1)/w`, 1 at 0 (via `expm1`, accurate for all `w`; overflows for `w > 709`).
#[inline]
pub(crate) fn phi1(w: f64) -> f64 {
    if w == 0.0 { 1.0 } else { w.exp_m1() / w }
}

/// `∫_0^h e^{z x} dx = h φ1(z h)`. Callers keep `z h` below ~700.
#[inline]
pub(crate) fn psi(z: f64, h: f64) -> f64 {
    h * phi1(z * h)
}

/// `(e^{−p h} − e^{−q h})/(q − p)` for `p, q ≥ 0`: the integral `∫_0^h e^{−p x} e^{q (x − h)} dx`
/// when `p ≠ q`, and `h e^{−p h}` in the limit. Never overflows.
#[inline]
pub(crate) fn exp_divdiff(p: f64, q: f64, h: f64) -> f64 {
    let d = q - p;
    let m = p.min(q);
    // e^{−m h} (1 − e^{−|d| h})/|d| = e^{−m h} h φ1(−|d| h)
    (-m * h).exp() * h * phi1(-d.abs() * h)
}

/// `(cosh(x), sinh(x))` from one `expm1` call, accurate for small `x` (no cancellation in sinh).
#[inline]
pub(crate) fn cosh_sinh(x: f64) -> (f64, f64) {
    if x.abs() < 700.0 {
        let em1 = x.exp_m1();
        let e = em1 + 1.0;
        let sinh = 0.5 * em1 * (em1 + 2.0) / e;
        let cosh = 0.5 * (e + 1.0 / e);
        (cosh, sinh)
    } else {
        (x.cosh(), x.sinh())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference by direct summation of the series in f64 (accurate for |x| ≤ 4, where the terms
    /// decay fast and do not cancel for σ = +1).
    fn series(sigma: f64, x: f64, coef: impl Fn(usize) -> f64) -> f64 {
        let z = sigma * x * x;
        let mut s = 0.0;
        let mut p = 1.0;
        for k in 0..18 {
            s += coef(k) * p;
            p *= z;
        }
        s
    }

    #[test]
    fn branches_agree_at_switch_points() {
        // Both branches at the switch point must agree to a few ulps (1e-15 relative):
        // this is what makes the functions continuous.
        for &sigma in &[1.0, -1.0] {
            for &x in &[0.5f64, 0.4999999, 0.5000001] {
                let a = sc(sigma, x);
                let b = if sigma > 0.0 { x.sinh() / x } else { x.sin() / x };
                assert!((a - b).abs() < 2e-16 * b.abs().max(1.0), "sc {sigma} {x}: {a} {b}");
            }
            for &x in &[0.999999f64, 1.0, 1.000001] {
                let a = w_fn(sigma, x);
                let b = series(sigma, x, |k| 2.0 * (k as f64 + 1.0) * INV_FACT[2 * k + 3]);
                assert!((a - b).abs() < 1e-14 * b.abs(), "w {sigma} {x}: {a} {b}");
            }
        }
        for &x in &[1.999999f64, 2.0, 2.000001, 0.3, 3.0] {
            let a = sigma3_hyp(x);
            let b = series(1.0, x, |k| INV_FACT[2 * k + 3]);
            assert!((a - b).abs() < 1e-14 * b.abs(), "sigma3 {x}: {a} {b}");
            let a = c2_hyp(x);
            let b = series(1.0, x, |k| INV_FACT[2 * k + 2]);
            assert!((a - b).abs() < 1e-14 * b.abs(), "c2 {x}: {a} {b}");
        }
    }

    #[test]
    fn cosh_sinh_small_and_large() {
        for &x in &[1e-300, 1e-12, 1e-5, 0.3, 2.0, -3.0, 50.0] {
            let (c, s) = cosh_sinh(x);
            assert!((c - x.cosh()).abs() <= 4e-16 * x.cosh());
            assert!((s - x.sinh()).abs() <= 4e-16 * x.sinh().abs(), "{x} {s} {}", x.sinh());
        }
    }

    #[test]
    fn exp_divdiff_limits() {
        let h = 2.0;
        let exact = |p: f64, q: f64| ((-p * h).exp() - (-q * h).exp()) / (q - p);
        assert!((exp_divdiff(1.0, 3.0, h) - exact(1.0, 3.0)).abs() < 1e-16);
        assert!((exp_divdiff(3.0, 1.0, h) - exact(3.0, 1.0)).abs() < 1e-16);
        assert!((exp_divdiff(1.0, 1.0, h) - h * (-h).exp()).abs() < 1e-16);
        assert!(exp_divdiff(500.0, 600.0, 10.0) == 0.0);
    }
}

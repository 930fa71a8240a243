//! Exact segment integrals: the Gram matrix `G_ij = ∫_{−κ}^{κ} F_i F_j ds` of the six functions
//! `F = (b1, b2, b3, b4, Q, 1)` of a segment basis (thesis eq. 2.25, the matrices `B^{0,0}`;
//! the other `B^{α1,α2}` follow from the derivative matrix, see `energy.rs`).
//!
//! Closed forms, regime by regime (no cancellation: every denominator is bounded below by the
//! regime conditions):
//!
//! * Products of an exponential `e^{z x}` and a function `G` with `G'' = p G + q` integrate by
//!   the identity `(z² − p) ∫_0^h e^{zx} G dx = q Ψ(z) − [e^{zx}(G' − z G)]_0^h`,
//!   `Ψ(z) = ∫_0^h e^{zx} dx`, obtained by integrating `w'' − 2z w' + (z² − p) w = q e^{zx}`
//!   for `w = e^{zx} G`. In the split regime `z = −2a`, `z² − p = 4(a² − σν²) = 4|λ|`; in the
//!   symmetric oscillatory regime `z = 2iη`, `z² − p = −4λ`.
//! * Left–right products in the split regime are convolutions
//!   `e^{−ah} ∫_0^h A_i(x) A_j(h − x) dx` with closed forms in `sinc`/`sinhc`.
//! * Where all functions are slow (Taylor regime, and the slow pair of the fast–slow regime) we
//!   use 12-point Gauss–Legendre quadrature on `[−κ, κ]`, which is exact to rounding there: the
//!   integrands are entire with rates `≤ 2√2/κ`, and the quadrature error bound
//!   `2^{25}(12!)^4/(25 (24!)^3) · c^{24} e^{c}` is below 1e-18 for `c = 2√2`.

use crate::basis::{Basis, Closed, Kind};
use crate::special::{exp_divdiff, psi, sc, sigma3_hyp, w_fn};
use std::sync::OnceLock;

/// Symmetric 6×6 Gram matrix over `(b1, b2, b3, b4, Q, 1)`.
pub(crate) type Gram = [[f64; 6]; 6];

/// Positive nodes and weights of the 12-point Gauss–Legendre rule on `[−1, 1]` (Newton on the
/// Legendre recurrence; computed once).
pub(crate) fn gauss_legendre_12() -> &'static ([f64; 6], [f64; 6]) {
    static GL: OnceLock<([f64; 6], [f64; 6])> = OnceLock::new();
    GL.get_or_init(|| gauss_legendre::<6>(12))
}

/// The `n/2` positive nodes and weights of the `n`-point rule (`n` even).
pub(crate) fn gauss_legendre<const H: usize>(n: usize) -> ([f64; H], [f64; H]) {
    let mut x = [0.0; H];
    let mut w = [0.0; H];
    for i in 0..H {
        // Initial guess (Tricomi), for the i-th largest root.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-17 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// Parities of the six functions in the symmetric regimes (+1 even, −1 odd).
const PAR_TAYLOR: [f64; 6] = [1.0, -1.0, 1.0, -1.0, 1.0, 1.0];

/// Adds the Gauss–Legendre integrals of the products of the functions with indices `idx`
/// (values from `f`, parities `par`) into `g`.
fn gl_block(g: &mut Gram, kappa: f64, idx: &[usize], par: &[f64; 6], f: impl Fn(f64) -> [f64; 6]) {
    let (x, w) = gauss_legendre_12();
    for k in 0..6 {
        let v = f(kappa * x[k]);
        let wk = kappa * w[k];
        for (a, &i) in idx.iter().enumerate() {
            for &j in &idx[a..] {
                let p = 1.0 + par[i] * par[j];
                if p != 0.0 {
                    g[i][j] += wk * p * v[i] * v[j];
                }
            }
        }
    }
}

fn symmetrize(g: &mut Gram) {
    for i in 0..6 {
        for j in 0..i {
            g[i][j] = g[j][i];
        }
    }
}

/// The Gram matrix of a segment basis.
pub(crate) fn gram(b: &Basis) -> Gram {
    match &b.kind {
        Kind::Slow { ahat, bhat, .. } => {
            gram_with(b, Some(&crate::basis::Series::new(*ahat, *bhat)))
        }
        Kind::Closed(_) => gram_with(b, None),
    }
}

/// [`gram`] with the Taylor-regime series given (computed once by the caller).
pub(crate) fn gram_with(b: &Basis, series: Option<&crate::basis::Series>) -> Gram {
    let kappa = b.kappa;
    let h = 2.0 * kappa;
    let mut g = [[0.0; 6]; 6];
    match &b.kind {
        Kind::Slow { ahat, bhat, .. } => {
            let own;
            let ser = match series {
                Some(s) => s,
                None => {
                    own = crate::basis::Series::new(*ahat, *bhat);
                    &own
                }
            };
            gl_block(&mut g, kappa, &[0, 1, 2, 3, 4, 5], &PAR_TAYLOR, |s| {
                let v = b.values_series(ser, s);
                [v[0], v[1], v[2], v[3], v[4], 1.0]
            });
        }
        Kind::Closed(c) => match *c {
            Closed::OscSym { d, eta, lambda } => osc_sym(&mut g, kappa, d, eta, lambda),
            Closed::Split { sigma, a, nu, rho1, rho2, lambda } => {
                split(&mut g, h, sigma, a, nu, rho1, rho2, lambda)
            }
            Closed::FastSlow { rho1, rho2 } => fast_slow(&mut g, b, kappa, rho1, rho2),
            Closed::Exp4 { rho1, rho2, lambda } => {
                g[0][0] = psi(-2.0 * rho1, h);
                g[1][1] = g[0][0];
                g[2][2] = psi(-2.0 * rho2, h);
                g[3][3] = g[2][2];
                g[0][1] = h * (-rho1 * h).exp();
                g[2][3] = h * (-rho2 * h).exp();
                g[0][2] = psi(-(rho1 + rho2), h);
                g[1][3] = g[0][2];
                g[0][3] = exp_divdiff(rho1, rho2, h);
                g[1][2] = g[0][3];
                g[0][5] = psi(-rho1, h);
                g[1][5] = g[0][5];
                g[2][5] = psi(-rho2, h);
                g[3][5] = g[2][5];
                g[5][5] = h;
                fill_const_q(&mut g, 1.0 / (lambda * lambda));
            }
        },
    }
    symmetrize(&mut g);
    g
}

/// `Q = q0 · 1`: fills the Q row and column from the constant's (upper triangle).
fn fill_const_q(g: &mut Gram, q0: f64) {
    for i in 0..4 {
        g[i][4] = q0 * g[i][5];
    }
    g[4][5] = q0 * g[5][5];
    g[4][4] = q0 * q0 * g[5][5];
}

/// Symmetric oscillatory regime: `b = (C cos, C sin, S cos, S sin)`, `C = cosh ds`,
/// `S = sinh(ds)/d`.
fn osc_sym(g: &mut Gram, kappa: f64, d: f64, eta: f64, lambda: f64) {
    let dk = d * kappa;
    let ck = dk.cosh();
    let sk = kappa * sc(1.0, dk);
    let d2 = d * d;
    let om = 2.0 * eta;
    let (sw, cw) = (om * kappa).sin_cos();
    let (se, ce) = (eta * kappa).sin_cos();
    // ∫ C² = κ(1 + sinhc 2dκ), ∫ S² = 4κ³ σ3(2dκ)
    let a_cc = kappa * (1.0 + sc(1.0, 2.0 * dk));
    let a_ss = 4.0 * kappa.powi(3) * sigma3_hyp(2.0 * dk);
    // ∫ F cos ωs for even F with F'' = 4d² F + q:
    // (2F'(κ) cos ωκ + 2ωF(κ) sin ωκ − 2q sin(ωκ)/ω) / (4λ)
    let k_even = |f: f64, fp: f64, q: f64| {
        (2.0 * fp * cw + 2.0 * om * f * sw - 2.0 * q * sw / om) / (4.0 * lambda)
    };
    let k_cc = k_even(ck * ck, 2.0 * ck * d2 * sk, -2.0 * d2);
    let k_ss = k_even(sk * sk, 2.0 * sk * ck, 2.0);
    // ∫ C S sin ωs (odd F = CS, q = 0): (2F' sin ωκ − 2ωF cos ωκ)/(4λ)
    let l_cs = (2.0 * (d2 * sk * sk + ck * ck) * sw - 2.0 * om * ck * sk * cw) / (4.0 * lambda);
    g[0][0] = 0.5 * (a_cc + k_cc);
    g[1][1] = 0.5 * (a_cc - k_cc);
    g[2][2] = 0.5 * (a_ss + k_ss);
    g[3][3] = 0.5 * (a_ss - k_ss);
    g[0][3] = 0.5 * l_cs;
    g[1][2] = 0.5 * l_cs;
    // ∫ C cos ηs = (2d² S cos ηκ + 2η C sin ηκ)/λ ; ∫ S sin ηs = (2C sin ηκ − 2η S cos ηκ)/λ
    g[0][5] = (2.0 * d2 * sk * ce + 2.0 * eta * ck * se) / lambda;
    g[3][5] = (2.0 * ck * se - 2.0 * eta * sk * ce) / lambda;
    g[5][5] = 2.0 * kappa;
    fill_const_q(g, 1.0 / (lambda * lambda));
}

/// Split regime: `b = (ℓ1(x), ℓ2(x), ℓ1(h−x), ℓ2(h−x))`.
#[allow(clippy::too_many_arguments)]
fn split(g: &mut Gram, h: f64, sigma: f64, a: f64, nu: f64, rho1: f64, rho2: f64, lambda: f64) {
    let sn2 = sigma * nu * nu;
    let lam = lambda.abs(); // = a² − σν² (osc: d² + η² = λ; hyp: ρ₁ρ₂ = |λ|)
    let (p, qv) = Closed::split_left(sigma, a, nu, rho1, rho2, h);
    let l0 = [1.0, 0.0];
    let d0 = [-a, 1.0];
    let lh = [p, qv];
    let dh = [-a * p + sn2 * qv, p - a * qv];
    let big_psi = psi(-2.0 * a, h);
    let qs = [[-2.0 * sn2, 0.0], [0.0, 2.0]];
    for i in 0..2 {
        for j in i..2 {
            let w0 = l0[i] * l0[j];
            let wp0 = d0[i] * l0[j] + l0[i] * d0[j];
            let wh = lh[i] * lh[j];
            let wph = dh[i] * lh[j] + lh[i] * dh[j];
            let bracket = (wph + 4.0 * a * wh) - (wp0 + 4.0 * a * w0);
            let v = (qs[i][j] * big_psi - bracket) / (4.0 * lam);
            g[i][j] = v;
            g[i + 2][j + 2] = v;
        }
    }
    // Left–right convolutions.
    let nh = nu * h;
    let eah = (-a * h).exp();
    let lr11 = 0.5 * (h * p + qv);
    let lr12 = 0.5 * h * qv;
    let ew = if nh < 1.0 { eah * w_fn(sigma, nh) } else { sigma * (p - qv / h) / (nh * nh) };
    let lr22 = 0.5 * h.powi(3) * ew;
    g[0][2] = lr11;
    g[0][3] = lr12;
    g[1][2] = lr12;
    g[1][3] = lr22;
    // ∫ ℓ_i = ((ℓ_i' + 2aℓ_i)(0) − (ℓ_i' + 2aℓ_i)(h)) / (a² − σν²)
    let i1 = (a - (dh[0] + 2.0 * a * p)) / lam;
    let i2 = (1.0 - (dh[1] + 2.0 * a * qv)) / lam;
    g[0][5] = i1;
    g[1][5] = i2;
    g[2][5] = i1;
    g[3][5] = i2;
    g[5][5] = h;
    fill_const_q(g, 1.0 / (lambda * lambda));
}

/// Fast–slow regime: `b = (e^{−ρ₁x}, e^{−ρ₁(h−x)}, C₂ = cosh ρ₂s, S₂ = sinh(ρ₂s)/ρ₂)`,
/// `Q = −U/ρ₁²`, `U = (cosh ρ₂s − 1)/ρ₂²`.
fn fast_slow(g: &mut Gram, b: &Basis, kappa: f64, rho1: f64, rho2: f64) {
    let h = 2.0 * kappa;
    let e1h = (-rho1 * h).exp();
    g[0][0] = psi(-2.0 * rho1, h);
    g[1][1] = g[0][0];
    g[0][1] = h * e1h;
    let psi1 = psi(-rho1, h);
    let den = (rho1 - rho2) * (rho1 + rho2);
    let rk = rho2 * kappa;
    let ck = rk.cosh();
    let s2k = kappa * sc(1.0, rk);
    let uk = kappa * kappa * crate::special::c2_hyp(rk);
    // J(G) = (qΨ − [e^{−ρ₁x}(G' + ρ₁G)]_0^h)/(ρ₁² − ρ₂²); G at s = ±κ.
    let j = |gm: f64, gpm: f64, gp: f64, gpp: f64, q: f64| {
        (q * psi1 - (e1h * (gpp + rho1 * gp) - (gpm + rho1 * gm))) / den
    };
    let r2 = rho2 * rho2;
    let j_c = j(ck, -r2 * s2k, ck, r2 * s2k, 0.0);
    let j_s = j(-s2k, ck, s2k, ck, 0.0);
    let j_u = j(uk, -s2k, uk, s2k, 1.0);
    let j_q = -j_u / (rho1 * rho1);
    // Index 2: C₂ (even), 3: S₂ (odd), 4: Q (even), 5: 1 (even).
    g[0][2] = j_c;
    g[1][2] = j_c;
    g[0][3] = j_s;
    g[1][3] = -j_s;
    g[0][4] = j_q;
    g[1][4] = j_q;
    g[0][5] = psi1;
    g[1][5] = psi1;
    gl_block(g, kappa, &[2, 3, 4, 5], &PAR_TAYLOR, |s| {
        let v = b.values(s);
        [0.0, 0.0, v[2], v[3], v[4], 1.0]
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_nodes() {
        let (x, w) = gauss_legendre_12();
        let sw: f64 = w.iter().sum();
        assert!((sw - 1.0).abs() < 1e-15);
        // Exact for u^22: ∫_{-1}^{1} u^22 = 2/23.
        let s: f64 = x.iter().zip(w).map(|(x, w)| 2.0 * w * x.powi(22)).sum();
        assert!((s - 2.0 / 23.0).abs() < 1e-15);
    }

    /// Reference Gram by composite Gauss–Legendre with many panels (converged to ~1e-15).
    pub(crate) fn reference_gram(b: &Basis, panels: usize) -> Gram {
        let (x, w) = gauss_legendre::<10>(20);
        let kappa = b.kappa;
        let hp = 2.0 * kappa / panels as f64;
        let mut g = [[0.0; 6]; 6];
        for p in 0..panels {
            let c = -kappa + (p as f64 + 0.5) * hp;
            for k in 0..10 {
                for sgn in [-1.0, 1.0] {
                    let s = c + sgn * 0.5 * hp * x[k];
                    let v = b.values(s);
                    let f = [v[0], v[1], v[2], v[3], v[4], 1.0];
                    for i in 0..6 {
                        for j in 0..6 {
                            g[i][j] += 0.5 * hp * w[k] * f[i] * f[j];
                        }
                    }
                }
            }
        }
        g
    }

    #[test]
    fn closed_forms_match_quadrature() {
        // Every regime, several segment lengths; the reference is converged composite quadrature.
        let cases = [
            (0.0, 0.0),
            (1.0, 0.3),
            (100.0, 0.5),
            (100.0, 0.0),
            (100.0, 5.0),
            (25.0, 5.0),
            (25.0 * (1.0 + 1e-9), 5.0),
            (9.0, 3.0),
            (-20.0, 0.0),
            (-20.0, 1.0),
            (0.0, 5.0),
            (1e-9, 5.0),
            (1.0, 10.0),
            (20.0, 10.0),
            (400.0, 0.3),
        ];
        for &(l, d) in &cases {
            for &h in &[0.3, 1.0, 2.7] {
                let b = Basis::new(l, d, h);
                let g = gram(&b);
                let r = reference_gram(&b, 200);
                for i in 0..6 {
                    for j in 0..6 {
                        let scale = (r[i][i] * r[j][j]).sqrt().max(1e-300);
                        // 1e-12 relative to the diagonal scale: the closed forms lose at most a
                        // few digits to cancellation (bounded by the regime conditions).
                        assert!(
                            (g[i][j] - r[i][j]).abs() <= 1e-12 * scale,
                            "{:?} λ={l} δ={d} h={h} ({i},{j}): {} vs {}",
                            b.regime(),
                            g[i][j],
                            r[i][j]
                        );
                    }
                }
            }
        }
    }
}

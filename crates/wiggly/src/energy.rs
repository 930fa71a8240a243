//! Segment energies as quadratic forms (thesis eq. 2.30–2.31, re-derived).
//!
//! On a segment, `ω = ĉ · F` with `F = (b1, b2, b3, b4, Q, 1)` and `ĉ = (c, β, 0)`. The
//! derivative of `F` stays in the span of `b` (`F' = D̂ F`, `D̂` = the basis' derivative matrix
//! with the row `dq` for `Q`), so `ω^{(n)} = ((D̂ᵀ)^n ĉ) · F` and, with the Gram matrix
//! `G = ∫ F Fᵀ ds` (`gram.rs`),
//!
//! * `E_L2 = ∫ ω² = ĉᵀ G ĉ` — including the constant part `c_i² (t_{k+1} − t_k)` of the
//!   thesis' form (docs/errata.md §7), since `ω` contains the particular solution,
//! * `E_v = ∫ ω'² = ĉ₁ᵀ G ĉ₁`, `E_a = ∫ ω''² = ĉ₂ᵀ G ĉ₂`,
//! * `E_f2 = ∫ (ω'' + 2δω' + λω + g)² = ĉ_fᵀ G ĉ_f`, `ĉ_f = ĉ₂ + 2δ ĉ₁ + λ ĉ + g e₆`.
//!
//! In terms of the segment's Hermite data `ξ̂ = (y_k, v_k, y_{k+1}, v_{k+1}, 1)` each energy is
//! `ξ̂ᵀ Q ξ̂` with `Q = Tᵀ G T` and `T = ∂ĉ/∂ξ̂` (6×5).

use crate::basis::Basis;
use crate::gram::Gram;
use crate::segment::Setup;

/// A 6×5 coefficient map from Hermite data `ξ̂` to function coefficients over `F`.
pub(crate) type Map = [[f64; 5]; 6];
/// A 5×5 quadratic form in `ξ̂`.
pub(crate) type Form = [[f64; 5]; 5];

/// `x ↦ D̂ᵀ x` for a coefficient vector over `F` (result has zero `Q` and `1` parts).
#[inline]
pub(crate) fn dhat_t(b: &Basis, x: &[f64; 6]) -> [f64; 6] {
    let mut out = [0.0; 6];
    for j in 0..4 {
        let mut acc = b.dq[j] * x[4];
        for i in 0..4 {
            acc += b.dmat[i][j] * x[i];
        }
        out[j] = acc;
    }
    out
}

/// Rewrites the constant-function coefficient `x[5]` through `1 = λ² Q + Σ one_j b_j`, so that
/// quadratic forms see only linearly independent functions `(b1..b4, Q)`.
#[inline]
pub(crate) fn fold(b: &Basis, x: &mut [f64; 6]) {
    let k = x[5];
    if k != 0.0 {
        x[4] += b.lam2 * k;
        for j in 0..4 {
            x[j] += b.one[j] * k;
        }
        x[5] = 0.0;
    }
}

/// `xᵀ G y`.
#[inline]
pub(crate) fn bilinear(g: &Gram, x: &[f64; 6], y: &[f64; 6]) -> f64 {
    let mut acc = 0.0;
    for i in 0..6 {
        if x[i] == 0.0 {
            continue;
        }
        let mut r = 0.0;
        for j in 0..6 {
            r += g[i][j] * y[j];
        }
        acc += x[i] * r;
    }
    acc
}

/// The energies of one segment.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SegEnergies {
    pub f2: f64,
    pub l2: f64,
    pub v: f64,
    pub a: f64,
}

/// Energies of the segment function `ĉ = (c, β, 0)`.
pub(crate) fn energies(
    b: &Basis,
    g: &Gram,
    c: &[f64; 4],
    beta: f64,
    delta: f64,
    lambda: f64,
    gconst: f64,
) -> SegEnergies {
    let c0 = [c[0], c[1], c[2], c[3], beta, 0.0];
    let c1 = dhat_t(b, &c0);
    let c2 = dhat_t(b, &c1);
    let mut cf = [0.0; 6];
    for i in 0..6 {
        cf[i] = c2[i] + 2.0 * delta * c1[i] + lambda * c0[i];
    }
    cf[5] += gconst;
    fold(b, &mut cf);
    SegEnergies {
        f2: bilinear(g, &cf, &cf).max(0.0),
        l2: bilinear(g, &c0, &c0).max(0.0),
        v: bilinear(g, &c1, &c1).max(0.0),
        a: bilinear(g, &c2, &c2).max(0.0),
    }
}

/// The map `T̂ = ∂ĉ/∂ξ̂` of a prepared segment.
pub(crate) fn coef_map(s: &Setup) -> Map {
    let mut t = [[0.0; 5]; 6];
    for j in 0..4 {
        let mut e = [0.0; 4];
        e[j] = 1.0;
        let col = s.coeffs_hom(&e);
        for i in 0..4 {
            t[i][j] = col[i];
        }
    }
    let cq = s.coeffs_hom(&s.qd);
    for i in 0..4 {
        t[i][4] = -s.beta * cq[i];
    }
    t[4][4] = s.beta;
    t
}

/// `D̂ᵀ T` column by column.
pub(crate) fn dhat_t_map(b: &Basis, t: &Map) -> Map {
    let mut out = [[0.0; 5]; 6];
    for col in 0..5 {
        let x = [t[0][col], t[1][col], t[2][col], t[3][col], t[4][col], t[5][col]];
        let y = dhat_t(b, &x);
        for i in 0..6 {
            out[i][col] = y[i];
        }
    }
    out
}

/// [`fold`] applied to every column of a map.
pub(crate) fn fold_map(b: &Basis, t: &mut Map) {
    for col in 0..5 {
        let mut x = [t[0][col], t[1][col], t[2][col], t[3][col], t[4][col], t[5][col]];
        fold(b, &mut x);
        for i in 0..6 {
            t[i][col] = x[i];
        }
    }
}

/// `Q += w Tᵀ G T` for a folded map `T` (its constant-function row 5 is zero).
pub(crate) fn add_form(q: &mut Form, g: &Gram, t: &Map, w: f64) {
    if w == 0.0 {
        return;
    }
    debug_assert!(t[5].iter().all(|&x| x == 0.0));
    // gt = G T (rows 0..5)
    let mut gt = [[0.0; 5]; 5];
    for i in 0..5 {
        for k in 0..5 {
            let gik = g[i][k];
            if gik == 0.0 {
                continue;
            }
            for j in 0..5 {
                gt[i][j] += gik * t[k][j];
            }
        }
    }
    for a in 0..5 {
        for b in a..5 {
            let mut acc = 0.0;
            for i in 0..5 {
                acc += t[i][a] * gt[i][b];
            }
            q[a][b] += w * acc;
            if a != b {
                q[b][a] += w * acc;
            }
        }
    }
}

/// The maps `(T̂, T̂₁, T̂₂)` for value, velocity and acceleration coefficients.
pub(crate) fn maps(s: &Setup) -> [Map; 3] {
    let t0 = coef_map(s);
    let t1 = dhat_t_map(&s.basis, &t0);
    let t2 = dhat_t_map(&s.basis, &t1);
    [t0, t1, t2]
}

/// The regularised energy form `E_f2 + l2 E_L2 + wv E_v + wa E_a` of a segment in `ξ̂`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn energy_form(
    b: &Basis,
    g: &Gram,
    m: &[Map; 3],
    delta: f64,
    lambda: f64,
    gconst: f64,
    l2: f64,
    wv: f64,
    wa: f64,
) -> Form {
    let mut tf = [[0.0; 5]; 6];
    for i in 0..6 {
        for j in 0..5 {
            tf[i][j] = m[2][i][j] + 2.0 * delta * m[1][i][j] + lambda * m[0][i][j];
        }
    }
    tf[5][4] += gconst;
    fold_map(b, &mut tf);
    let mut q = [[0.0; 5]; 5];
    add_form(&mut q, g, &tf, 1.0);
    // T̂ has no constant-function row (ω has no free constant), T̂₁, T̂₂ neither.
    add_form(&mut q, g, &m[0], l2);
    add_form(&mut q, g, &m[1], wv);
    add_form(&mut q, g, &m[2], wa);
    q
}

/// The functional `ξ̂ ↦ ω^{(order)}(s)` of a prepared segment (`order ≤ 2`).
pub(crate) fn point_functional(
    s: &Setup,
    series: Option<&crate::basis::Series>,
    m: &[Map; 3],
    at: f64,
    order: usize,
) -> [f64; 5] {
    let v = match series {
        Some(ser) => s.basis.values_series(ser, at),
        None => s.basis.values(at),
    };
    let f = [v[0], v[1], v[2], v[3], v[4], 1.0];
    let t = &m[order];
    let mut phi = [0.0; 5];
    for (j, p) in phi.iter_mut().enumerate() {
        for i in 0..6 {
            *p += t[i][j] * f[i];
        }
    }
    phi
}

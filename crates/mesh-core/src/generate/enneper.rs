//! The (generalised) Enneper surface on a Weierstrass disk.

use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_positive,
    gauss_map_normal, invalid,
};
use crate::error::Result;
use crate::trimesh::Vec3;
use nalgebra::Complex;
use std::f64::consts::TAU;

/// Parameters of [`enneper`].
#[derive(Debug, Clone, PartialEq)]
pub struct EnneperParams {
    /// Radius of the Weierstrass disk `|w| < r`, `r > 0` with `r^(2 n_power + 1) ≤ 10¹⁰⁰`
    /// (default 1.0).
    pub r: f64,
    /// Exponent `n` of the Gauss map `g = wⁿ`, `1..=32` (default 1, the classical surface).
    pub n_power: u32,
    /// Number of rings (radial segments), `1..=4096` (default 16).
    pub nr: usize,
    /// Vertices on the outer ring, from `max(3, 2 nr)` to 4096 (default 64).
    pub ntheta: usize,
}

impl Default for EnneperParams {
    fn default() -> Self {
        EnneperParams { r: 1.0, n_power: 1, nr: 16, ntheta: 64 }
    }
}

/// The generalised Enneper surface on the disk `|w| ≤ r`: the Weierstrass representation with
/// `f = 2`, `g = wⁿ`, i.e. `X(w) = Re ∫₀^w (1 − g², i (1 + g²), 2g) dw`, in closed form
///
/// `X(w) = Re( w − w^(2n+1)/(2n+1),  i (w + w^(2n+1)/(2n+1)),  2 w^(n+1)/(n+1) )`.
///
/// For `n = 1` this is `Re(w − w³/3, i (w + w³/3), w²)`, the normalisation of docs/oracles.md §4
/// (Dirichlet index 0 for `r ≤ 1`, 1 for `r > 1`); for general `n` the index steps at
/// `r_m = ((n + m)/(n − m))^(1/(2n))`.
///
/// - Normals: exact, the inverse stereographic image of `g`:
///   `N = (2 Re g, 2 Im g, |g|² − 1) / (|g|² + 1)`; for `n = 1`, `(2u, 2v, |w|² − 1)/(|w|² + 1)`.
///   `N ∝ X_u × X_v` for `w = u + iv`, and the triangles are counter-clockwise in the `w`-plane.
/// - Domain mesh: vertex 0 is the centre `w = 0`; ring `k = 1..=nr` has radius `k r / nr` and
///   `m_k = max(3, round(ntheta · k / nr))` vertices at the angles `(l + s_k) 2π / m_k`,
///   `s_k = ½` on even rings and 0 on odd rings (staggered rings give better triangles),
///   numbered consecutively ring after ring (so the outer ring has `ntheta` vertices). Ring 1 is
///   joined to the centre by a fan; consecutive rings are joined by merging their vertices in
///   angular order (exact integer comparison of the angles, ties advance the outer ring).
/// - Vertices: `1 + Σ m_k`; triangles: `Σ_k (m_{k−1} + m_k) = 2 Σ m_k − ntheta` (`m_0 = 0`).
///   Boundary: the outer ring. Euler characteristic 1.
pub fn enneper(p: &EnneperParams) -> Result<Generated> {
    check_positive("r", p.r)?;
    if !(1..=32).contains(&p.n_power) {
        return Err(invalid("n_power", format!("{} is outside 1..=32", p.n_power)));
    }
    if (2 * p.n_power + 1) as f64 * p.r.log10() > 100.0 {
        return Err(invalid("r", format!("{}: r^(2 n_power + 1) must stay below 1e100", p.r)));
    }
    check_count("nr", p.nr, 1, MAX_RESOLUTION)?;
    check_count("ntheta", p.ntheta, (2 * p.nr).max(3), MAX_RESOLUTION)?;
    let counts = ring_counts(p.nr, p.ntheta);
    let total: u128 = counts.iter().map(|&m| m as u128).sum();
    check_elements("ntheta", 2 * total)?;

    let n = p.n_power as i32;
    let e = 2 * n + 1;
    let mut positions = Vec::with_capacity(total as usize + 1);
    let mut normals = Vec::with_capacity(total as usize + 1);
    let mut boundary = Vec::with_capacity(total as usize + 1);
    let mut push = |w: Complex<f64>, on_boundary: bool| {
        let we = w.powi(e) / e as f64;
        let x1 = (w - we).re;
        let x2 = (Complex::<f64>::i() * (w + we)).re;
        let x3 = (w.powi(n + 1) * (2.0 / (n + 1) as f64)).re;
        positions.push(Vec3::new(x1, x2, x3));
        let g = w.powi(n);
        normals.push(gauss_map_normal(g.re, g.im));
        boundary.push(on_boundary);
    };
    push(Complex::new(0.0, 0.0), false);
    for (k, &m) in counts.iter().enumerate() {
        let rho = if k + 1 == p.nr { p.r } else { (k + 1) as f64 * p.r / p.nr as f64 };
        // Even rings (k = 2, 4, …) are staggered by half a step.
        let shift = if (k + 1) % 2 == 0 { 0.5 } else { 0.0 };
        for l in 0..m {
            let t = (l as f64 + shift) * TAU / m as f64;
            push(Complex::from_polar(rho, t), k + 1 == p.nr);
        }
    }
    let tris = disk_triangles(&counts);
    Ok(Generated { mesh: build_mesh("r", positions, tris)?, boundary, normals: Some(normals) })
}

/// Vertex counts `m_k = max(3, round(ntheta · k / nr))`, `k = 1..=nr`.
fn ring_counts(nr: usize, ntheta: usize) -> Vec<usize> {
    (1..=nr).map(|k| ((ntheta * k + nr / 2) / nr).max(3)).collect()
}

/// Triangles of the polar disk mesh: centre 0, then the rings with `counts[k]` vertices each,
/// ring `k + 1` (1-based) at the angles `(l + s_k) 2π / counts[k]` with `s_k = ½` for even rings.
pub(super) fn disk_triangles(counts: &[usize]) -> Vec<[usize; 3]> {
    let mut tris = Vec::new();
    let m1 = counts[0];
    for l in 0..m1 {
        tris.push([0, 1 + l, 1 + (l + 1) % m1]);
    }
    let mut start_in = 1;
    for (k, w) in counts.windows(2).enumerate() {
        let (ma, mb) = (w[0], w[1]);
        // Twice the angular offsets (in steps) of the inner (1-based ring k + 1) and outer ring.
        let (sa, sb) = if k % 2 == 0 { (0, 1) } else { (1, 0) };
        let start_out = start_in + ma;
        let a = |i: usize| start_in + i % ma;
        let b = |j: usize| start_out + j % mb;
        let (mut i, mut j) = (0, 0);
        while i < ma || j < mb {
            // Advance the inner ring when its next angle (i + 1 + sa/2)/ma is strictly smaller
            // than the outer ring's next angle (j + 1 + sb/2)/mb (exact integer comparison).
            let advance_inner =
                j == mb || (i < ma && (2 * (i + 1) + sa) * mb < (2 * (j + 1) + sb) * ma);
            if advance_inner {
                tris.push([a(i), b(j), a(i + 1)]);
                i += 1;
            } else {
                tris.push([b(j), b(j + 1), a(i)]);
                j += 1;
            }
        }
        start_in = start_out;
    }
    tris
}

//! The Jorge–Meeks trinoid, truncated by three geodesic caps of its Riemann sphere.

use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, gauss_map_normal, invalid,
};
use crate::error::Result;
use crate::trimesh::Vec3;
use nalgebra::Complex;
use std::f64::consts::{FRAC_PI_3, TAU};

/// Parameters of [`trinoid`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrinoidParams {
    /// Geodesic radius `ρ` of the three caps removed from the Riemann sphere around the
    /// punctures, in `(0, π/3)` (the caps overlap at `π/3`) (default 0.42).
    pub rho: f64,
    /// Resolution level `s`, `0..=9` (default 5): each cap circle carries `M = 2^(s + 2)`
    /// vertices, which gives edges comparable to those of an icosphere of level `s`.
    pub subdivisions: usize,
}

impl Default for TrinoidParams {
    fn default() -> Self {
        TrinoidParams { rho: 0.42, subdivisions: 5 }
    }
}

/// The Jorge–Meeks trinoid (docs/oracles.md §5) on the Riemann sphere minus three geodesic caps of
/// radius `ρ`, with the boundary exactly on the cap circles.
///
/// **Surface.** Weierstrass data `g = z²`, `f dz = dz / (z³ − 1)²`, in closed form
/// - `x1 = Re[z(z−1) / (6(z³−1))] + (1/9) ln(|z²+z+1| / |z−1|²)`
/// - `x2 = Re[−i z(z+1) / (6(z³−1))] + (√3/9) ln(|2z+1−i√3| / |2z+1+i√3|)`
/// - `x3 = Re[−1 / (3(z³−1))]`
///
/// For `|z| > 1` the same expressions are evaluated in `w = 1/z` (for example
/// `z(z−1)/(z³−1) = w(1−w)/(1−w³)`), so `z = ∞`, a regular point of the trinoid with
/// `X(∞) = 0`, is evaluated without any limit. Normals: exact,
/// `N = (2 Re g, 2 Im g, |g|² − 1) / (|g|² + 1)` (`N(∞) = (0, 0, 1)`), `N ∝ X_u × X_v` for
/// `z = u + iv`.
///
/// **Domain.** `z` is the stereographic image `z = (p₁ + i p₂) / (1 − p₃)` of the unit sphere
/// point `p`; the punctures `ω_j = e^{2πij/3}` are the equator points `c_j` at longitude
/// `λ_j = 2πj/3`, and the cap of radius `ρ` around `c_j` is the disk `|z − ω_j / cos ρ| < tan ρ`.
/// The sphere is cut by the meridians at `λ_j ± 60°` into three lunes, lune `j` containing cap
/// `j`. Each lune is meshed by a structured conformal polar grid around `c_j`: in geodesic
/// polar coordinates `(σ, β)` about `c_j` (`β` measured from east towards north), with
/// `ψ(σ) = ln tan(σ/2)`, grid vertex `(k, i)`, `k = 0..=K`, `i = 0..M`, sits at `β_i = 2π i / M`
/// and `ψ = ψ(ρ) + (k / K)(ψ(σ_max(β_i)) − ψ(ρ))`, where `σ_max(β) = atan2(√3, |cos β|)` is the
/// distance to the lune boundary. So ring `k = 0` is exactly the cap circle, ring `K` is the
/// lune boundary, and cells are nearly square (`ψ` and `β` are conformal coordinates).
/// `K = max(1, round(mean_i(ψ(σ_max(β_i)) − ψ(ρ)) / (2π / M)))`. Neighbouring lunes share
/// their boundary vertices (welded by index, mirror-symmetric), the poles are single vertices.
/// Each grid quad is split along its shorter diagonal (measured on the trinoid, in lune 0; the
/// same choice is used in the other lunes).
///
/// - Vertices: `3 K M + 3 (M/2 − 1) + 2`. Vertex `(j, k, i)` with `k < K` is `j K M + k M + i`;
///   then the `M/2 − 1` vertices of each of the three shared meridians (meridian `j` at
///   longitude `λ_j + 60°`, in order of increasing `β` of lune `j`), then the north pole
///   (`z = ∞`) and the south pole (`z = 0`).
/// - Triangles: `6 K M`, counter-clockwise in the `z`-plane. Boundary: the `3 M` vertices with
///   `k = 0` (three loops, Euler characteristic −1). The mesh has the trinoid's 3-fold
///   rotational symmetry.
pub fn trinoid(p: &TrinoidParams) -> Result<Generated> {
    let rho = p.rho;
    if !(rho.is_finite() && rho > 0.0 && rho < FRAC_PI_3) {
        return Err(invalid(
            "rho",
            format!("{rho} must lie in (0, π/3); at π/3 the three caps touch"),
        ));
    }
    check_count("subdivisions", p.subdivisions, 0, 9)?;
    let m = 1usize << (p.subdivisions + 2);
    let dbeta = TAU / m as f64;
    let psi = |sigma: f64| (0.5 * sigma).tan().ln();
    let psi_rho = psi(rho);
    let beta = |i: usize| i as f64 * dbeta;
    let sigma_max = |b: f64| 3f64.sqrt().atan2(b.cos().abs());
    let mean_span = (0..m).map(|i| psi(sigma_max(beta(i))) - psi_rho).sum::<f64>() / m as f64;
    let k_rings = (mean_span / dbeta).round().max(1.0);
    if k_rings.is_nan() || k_rings > MAX_RESOLUTION as f64 {
        return Err(invalid("rho", format!("{rho} needs {k_rings} rings, more than 4096")));
    }
    let kk = k_rings as usize;
    check_elements("subdivisions", 6 * kk as u128 * m as u128)?;

    let q = m / 4;
    let n_grid = 3 * kk * m;
    let n_meridian = m / 2 - 1;
    let north = n_grid + 3 * n_meridian;
    let south = north + 1;
    let n_vertices = south + 1;
    // Signed azimuth index in (−M/2, M/2].
    let signed = |i: usize| -> isize {
        let i = i % m;
        if i > m / 2 { i as isize - m as isize } else { i as isize }
    };
    let vid = |j: usize, k: usize, i: usize| -> usize {
        let i = i % m;
        if k < kk {
            return j * kk * m + k * m + i;
        }
        if i == q {
            return north;
        }
        if i == 3 * q {
            return south;
        }
        let s = signed(i);
        if s.unsigned_abs() < q {
            n_grid + j * n_meridian + (s + q as isize - 1) as usize
        } else {
            // The left meridian of lune j is the right meridian of lune j − 1, seen mirrored:
            // azimuth β ↦ π − β.
            let mirrored = signed(m / 2 + m - i);
            n_grid + ((j + 2) % 3) * n_meridian + (mirrored + q as isize - 1) as usize
        }
    };

    // Domain points on the unit sphere.
    let mut sphere = vec![Vec3::zeros(); n_vertices];
    let mut boundary = vec![false; n_vertices];
    for j in 0..3 {
        let lambda = j as f64 * TAU / 3.0;
        let c = Vec3::new(lambda.cos(), lambda.sin(), 0.0);
        let east = Vec3::new(-lambda.sin(), lambda.cos(), 0.0);
        for i in 0..m {
            let b = beta(i);
            let dir = east * b.cos() + Vec3::z() * b.sin();
            let psi_max = psi(sigma_max(b));
            for k in 0..=kk {
                let v = vid(j, k, i);
                if k == kk && (v == north || v == south || signed(i).unsigned_abs() >= q) {
                    continue; // poles and left meridian: set elsewhere
                }
                let sigma = if k == 0 {
                    rho
                } else if k == kk {
                    sigma_max(b)
                } else {
                    let t = k as f64 / kk as f64;
                    2.0 * (psi_rho + t * (psi_max - psi_rho)).exp().atan()
                };
                sphere[v] = c * sigma.cos() + dir * sigma.sin();
                boundary[v] = k == 0;
            }
        }
    }
    sphere[north] = Vec3::z();
    sphere[south] = -Vec3::z();

    let mut positions = Vec::with_capacity(n_vertices);
    let mut normals = Vec::with_capacity(n_vertices);
    for s in &sphere {
        let (x, n) = trinoid_point(s);
        positions.push(x);
        normals.push(n);
    }

    // Diagonal choice per cell, made on lune 0 and reused on the other lunes so that the mesh
    // is exactly 3-fold symmetric (rounding cannot break a near-tie differently per lune).
    let mut use_ac = Vec::with_capacity(kk * m);
    for k in 0..kk {
        for i in 0..m {
            let ac = positions[vid(0, k, i)] - positions[vid(0, k + 1, i + 1)];
            let bd = positions[vid(0, k + 1, i)] - positions[vid(0, k, i + 1)];
            use_ac.push(ac.norm_squared() <= bd.norm_squared());
        }
    }
    let mut tris = Vec::with_capacity(6 * kk * m);
    for j in 0..3 {
        for k in 0..kk {
            for i in 0..m {
                // (k, i) → (k + 1, i) → (k + 1, i + 1) → (k, i + 1) is counter-clockwise on
                // the sphere seen from outside, i.e. clockwise in the z-plane: reverse it.
                let a = vid(j, k, i);
                let b = vid(j, k + 1, i);
                let c = vid(j, k + 1, i + 1);
                let d = vid(j, k, i + 1);
                if use_ac[k * m + i] {
                    tris.extend([[a, c, b], [a, d, c]]);
                } else {
                    tris.extend([[a, d, b], [b, d, c]]);
                }
            }
        }
    }
    Ok(Generated { mesh: build_mesh("rho", positions, tris)?, boundary, normals: Some(normals) })
}

/// The trinoid point and unit normal at the stereographic preimage of the unit vector `s`.
fn trinoid_point(s: &Vec3) -> (Vec3, Vec3) {
    let sqrt3 = 3f64.sqrt();
    let one = Complex::new(1.0, 0.0);
    let i = Complex::<f64>::i();
    if s.z <= 0.0 {
        // |z| ≤ 1: the closed form in z.
        let z = Complex::new(s.x, s.y) / (1.0 - s.z);
        let z3m1 = z * z * z - one;
        let x1 = (z * (z - one) / (z3m1 * 6.0)).re
            + ((z * z + z + one).norm() / (z - one).norm_sqr()).ln() / 9.0;
        let x2 = (-i * z * (z + one) / (z3m1 * 6.0)).re
            + sqrt3 / 9.0
                * ((z * 2.0 + Complex::new(1.0, -sqrt3)).norm()
                    / (z * 2.0 + Complex::new(1.0, sqrt3)).norm())
                .ln();
        let x3 = (-one / (z3m1 * 3.0)).re;
        let g = z * z;
        (Vec3::new(x1, x2, x3), gauss_map_normal(g.re, g.im))
    } else {
        // |z| > 1: the same expressions in w = 1/z = (p₁ − i p₂) / (1 + p₃).
        let w = Complex::new(s.x, -s.y) / (1.0 + s.z);
        let one_m_w3 = one - w * w * w;
        let x1 = (w * (one - w) / (one_m_w3 * 6.0)).re
            + ((one + w + w * w).norm() / (one - w).norm_sqr()).ln() / 9.0;
        let x2 = (-i * w * (one + w) / (one_m_w3 * 6.0)).re
            + sqrt3 / 9.0
                * ((w * Complex::new(1.0, -sqrt3) + 2.0).norm()
                    / (w * Complex::new(1.0, sqrt3) + 2.0).norm())
                .ln();
        let x3 = (-w * w * w / (one_m_w3 * 3.0)).re;
        // g = 1/h with h = w²: N = (2 Re h, −2 Im h, 1 − |h|²) / (1 + |h|²).
        let h = w * w;
        let h2 = h.norm_sqr();
        let n = Vec3::new(2.0 * h.re, -2.0 * h.im, 1.0 - h2) / (1.0 + h2);
        (Vec3::new(x1, x2, x3), n)
    }
}

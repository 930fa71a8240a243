//! The Polthier–Rossman exactly discrete-minimal catenoid.

use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_positive, invalid,
    quad,
};
use crate::error::Result;
use crate::trimesh::Vec3;
use std::f64::consts::TAU;

/// Parameters of [`discrete_catenoid`].
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteCatenoidParams {
    /// Vertices per ring (the symmetry order), `3..=4096` (default 16).
    pub k: usize,
    /// Number of rings, `2..=4096` (default 9).
    pub rings: usize,
    /// Waist parameter `r` (default 1.0).
    pub r: f64,
    /// Height step `δ` between consecutive rings (default 0.25).
    pub delta: f64,
}

impl Default for DiscreteCatenoidParams {
    fn default() -> Self {
        DiscreteCatenoidParams { k: 16, rings: 9, r: 1.0, delta: 0.25 }
    }
}

/// The exactly discrete-minimal catenoid of Polthier and Rossman ("Discrete constant mean
/// curvature surfaces and their index", 2002; docs/oracles.md §3).
///
/// Ring `i = 0..rings` lies at height `z_i = z₀ + i δ` with `z₀ = −(rings − 1) δ / 2` (symmetric
/// about `z = 0`), radius `R_i = r cosh(α z_i / r)` with
/// `α = (r / δ) arccosh(1 + δ² / (r² (1 + cos(2π / k))))`, and carries `k` vertices at the angles
/// `2π j / k`, the same on every ring. Every quad between two rings is a planar isosceles
/// trapezoid, hence cyclic, so its diagonal carries cotan weight 0 and the cotan Laplacian does
/// not depend on which diagonal is used: the cotan area gradient `½ Σ_j (cot α_ij + cot β_ij)
/// (x_i − x_j)` vanishes at every interior vertex (to rounding).
///
/// - Vertices: `rings · k`, vertex `(i, j)` is `i k + j`. Triangles: `2 (rings − 1) k`, split
///   along `(i, j)–(i + 1, j + 1)`, counter-clockwise seen from outside.
/// - Boundary: the first and the last ring. Normals: `None` (a discrete surface; the vertices lie
///   on the surface of revolution `ρ = r cosh(α z / r)`, which is not minimal for `α ≠ 1`).
/// - As `δ → 0`, `α → 1` and the mesh converges to the smooth catenoid of waist `r`.
pub fn discrete_catenoid(p: &DiscreteCatenoidParams) -> Result<Generated> {
    check_count("k", p.k, 3, MAX_RESOLUTION)?;
    check_count("rings", p.rings, 2, MAX_RESOLUTION)?;
    check_positive("r", p.r)?;
    check_positive("delta", p.delta)?;
    let (k, rings) = (p.k, p.rings);
    check_elements("rings", 2 * k as u128 * (rings as u128 - 1))?;
    let (r, delta) = (p.r, p.delta);
    let theta = TAU / k as f64;
    let alpha = (r / delta) * (1.0 + delta * delta / (r * r * (1.0 + theta.cos()))).acosh();
    let z0 = -0.5 * (rings - 1) as f64 * delta;
    if !(alpha.is_finite() && alpha * z0.abs() / r <= 50.0) {
        return Err(invalid(
            "rings",
            format!("the radius r cosh(α z / r) overflows (α = {alpha}, |z| up to {})", z0.abs()),
        ));
    }
    let mut positions = Vec::with_capacity(rings * k);
    let mut boundary = Vec::with_capacity(rings * k);
    for i in 0..rings {
        let z = z0 + i as f64 * delta;
        let radius = r * (alpha * z / r).cosh();
        for j in 0..k {
            let (s, c) = (j as f64 * theta).sin_cos();
            positions.push(Vec3::new(radius * c, radius * s, z));
            boundary.push(i == 0 || i + 1 == rings);
        }
    }
    let id = |i: usize, j: usize| i * k + j % k;
    let mut tris = Vec::with_capacity(2 * (rings - 1) * k);
    for i in 0..rings - 1 {
        for j in 0..k {
            tris.extend(quad(id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)));
        }
    }
    Ok(Generated { mesh: build_mesh("rings", positions, tris)?, boundary, normals: None })
}

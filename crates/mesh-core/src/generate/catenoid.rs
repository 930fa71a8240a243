//! A piece of the catenoid, the minimal surface of revolution.

use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_finite, invalid, quad,
};
use crate::error::Result;
use crate::trimesh::Vec3;
use std::f64::consts::TAU;

/// Parameters of [`catenoid`].
#[derive(Debug, Clone, PartialEq)]
pub struct CatenoidParams {
    /// Lower end of the `u` (height) range, `|u_min| ≤ 50` (default −1.0).
    pub u_min: f64,
    /// Upper end of the `u` range, `u_min < u_max ≤ 50` (default 1.0).
    pub u_max: f64,
    /// Segments along `u` (`nu + 1` rings), `1..=4096` (default 32).
    pub nu: usize,
    /// Segments around the axis, `3..=4096` (default 64).
    pub nv: usize,
}

impl Default for CatenoidParams {
    fn default() -> Self {
        CatenoidParams { u_min: -1.0, u_max: 1.0, nu: 32, nv: 64 }
    }
}

impl CatenoidParams {
    /// The symmetric piece `|u| < a` (`u_min = −a`, `u_max = a`) with the default resolution.
    pub fn symmetric(a: f64) -> Self {
        CatenoidParams { u_min: -a, u_max: a, ..CatenoidParams::default() }
    }
}

/// The catenoid `x(u, v) = (cosh u cos v, cosh u sin v, u)` on `u_min ≤ u ≤ u_max`, sampled at
/// `u_i = u_min + i (u_max − u_min) / nu` (`i = 0..=nu`) and `v_j = 2π j / nv`.
///
/// - Vertices: `(nu + 1) nv`, vertex `(i, j)` is `i nv + j`. Triangles: `2 nu nv`, two per quad
///   split along `(i, j)–(i + 1, j + 1)`, counter-clockwise seen from outside (away from the
///   axis).
/// - Boundary: the two rings `i = 0` and `i = nu` (two boundary loops; Euler characteristic 0).
/// - Normals: exact, `N = (cos v, sin v, −sinh u) / cosh u ∝ x_v × x_u` (outward).
/// - The area of the piece is `π [(u_max − u_min) + (sinh 2u_max − sinh 2u_min) / 2]`
///   (`dA = cosh² u du dv`), `π (2a + sinh 2a)` for `|u| < a`. The Dirichlet Jacobi index of
///   `|u| < a` is 0 below `a = t₀ ≈ 1.19968` and 1 above (docs/oracles.md §3).
pub fn catenoid(p: &CatenoidParams) -> Result<Generated> {
    check_finite("u_min", p.u_min)?;
    check_finite("u_max", p.u_max)?;
    if p.u_min.abs() > 50.0 {
        return Err(invalid("u_min", format!("|{}| must be at most 50", p.u_min)));
    }
    if p.u_max.abs() > 50.0 {
        return Err(invalid("u_max", format!("|{}| must be at most 50", p.u_max)));
    }
    if p.u_min >= p.u_max {
        return Err(invalid(
            "u_max",
            format!("{} must be greater than u_min = {}", p.u_max, p.u_min),
        ));
    }
    check_count("nu", p.nu, 1, MAX_RESOLUTION)?;
    check_count("nv", p.nv, 3, MAX_RESOLUTION)?;
    let (nu, nv) = (p.nu, p.nv);
    check_elements("nu", 2 * nu as u128 * nv as u128)?;
    let n = (nu + 1) * nv;
    let mut positions = Vec::with_capacity(n);
    let mut normals = Vec::with_capacity(n);
    let mut boundary = Vec::with_capacity(n);
    for i in 0..=nu {
        let u =
            if i == nu { p.u_max } else { p.u_min + i as f64 * (p.u_max - p.u_min) / nu as f64 };
        let (ch, sh) = (u.cosh(), u.sinh());
        for j in 0..nv {
            let (sv, cv) = (j as f64 * TAU / nv as f64).sin_cos();
            positions.push(Vec3::new(ch * cv, ch * sv, u));
            normals.push(Vec3::new(cv, sv, -sh) / ch);
            boundary.push(i == 0 || i == nu);
        }
    }
    let id = |i: usize, j: usize| i * nv + j % nv;
    let mut tris = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            tris.extend(quad(id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)));
        }
    }
    Ok(Generated {
        mesh: build_mesh(
            if p.u_min.abs() > p.u_max.abs() { "u_min" } else { "u_max" },
            positions,
            tris,
        )?,
        boundary,
        normals: Some(normals),
    })
}

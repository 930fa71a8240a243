//! The ring torus.

use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_positive, invalid,
    quad,
};
use crate::error::Result;
use crate::trimesh::Vec3;
use std::f64::consts::TAU;

/// Parameters of [`torus`].
#[derive(Debug, Clone, PartialEq)]
pub struct TorusParams {
    /// Distance `R` from the axis to the centre of the tube (default 1.0).
    pub major_radius: f64,
    /// Tube radius `r`, `0 < r < R` (default 0.4).
    pub minor_radius: f64,
    /// Segments around the big circle (the `u` direction), `3..=4096` (default 48).
    pub nu: usize,
    /// Segments around the tube (the `v` direction), `3..=4096` (default 24).
    pub nv: usize,
}

impl Default for TorusParams {
    fn default() -> Self {
        TorusParams { major_radius: 1.0, minor_radius: 0.4, nu: 48, nv: 24 }
    }
}

/// The ring torus `x(u, v) = ((R + r cos v) cos u, (R + r cos v) sin u, r sin v)` sampled at
/// `u_i = 2π i / nu`, `v_j = 2π j / nv`.
///
/// - Vertices: `nu · nv`, vertex `(i, j)` is `i nv + j`. Triangles: `2 nu nv`, two per quad
///   split along `(i, j)–(i + 1, j + 1)`, counter-clockwise seen from outside.
/// - Closed, genus 1 (Euler characteristic 0). Normals: exact,
///   `(cos v cos u, cos v sin u, sin v)` (outward, `∝ x_u × x_v`).
pub fn torus(p: &TorusParams) -> Result<Generated> {
    check_positive("major_radius", p.major_radius)?;
    check_positive("minor_radius", p.minor_radius)?;
    if p.minor_radius >= p.major_radius {
        return Err(invalid(
            "minor_radius",
            format!(
                "{} must be smaller than major_radius = {} (a ring torus)",
                p.minor_radius, p.major_radius
            ),
        ));
    }
    check_count("nu", p.nu, 3, MAX_RESOLUTION)?;
    check_count("nv", p.nv, 3, MAX_RESOLUTION)?;
    let (nu, nv) = (p.nu, p.nv);
    check_elements("nu", 2 * nu as u128 * nv as u128)?;
    let (big, small) = (p.major_radius, p.minor_radius);
    let mut positions = Vec::with_capacity(nu * nv);
    let mut normals = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let (su, cu) = (i as f64 * TAU / nu as f64).sin_cos();
        for j in 0..nv {
            let (sv, cv) = (j as f64 * TAU / nv as f64).sin_cos();
            let rho = big + small * cv;
            positions.push(Vec3::new(rho * cu, rho * su, small * sv));
            normals.push(Vec3::new(cv * cu, cv * su, sv));
        }
    }
    let id = |i: usize, j: usize| (i % nu) * nv + j % nv;
    let mut tris = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            tris.extend(quad(id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)));
        }
    }
    let boundary = vec![false; nu * nv];
    Ok(Generated {
        mesh: build_mesh("minor_radius", positions, tris)?,
        boundary,
        normals: Some(normals),
    })
}

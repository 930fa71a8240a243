//! A geodesic cap of the round sphere (the hemisphere and the caps of docs/oracles.md §2).

use super::enneper::disk_triangles;
use super::{Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, invalid};
use crate::error::Result;
use crate::trimesh::Vec3;
use std::f64::consts::{PI, TAU};

/// Parameters of [`spherical_cap`].
#[derive(Debug, Clone, PartialEq)]
pub struct SphericalCapParams {
    /// Polar (geodesic) radius θ₀ of the cap in radians, `0 < θ₀ < π` (default π/2, the
    /// hemisphere).
    pub theta: f64,
    /// Number of rings from the pole to the boundary circle, `1..=4096` (default 16).
    pub nr: usize,
    /// Sphere radius R (default 1.0).
    pub radius: f64,
}

impl Default for SphericalCapParams {
    fn default() -> Self {
        SphericalCapParams { theta: PI / 2.0, nr: 16, radius: 1.0 }
    }
}

/// The cap `{θ ≤ θ₀}` of the sphere of radius R around the north pole,
/// `x(θ, φ) = R (sin θ cos φ, sin θ sin φ, cos θ)`, meshed by a polar grid.
///
/// - Vertex 0 is the pole. Ring `k = 1..=nr` lies at `θ_k = k θ₀ / nr` (ring `nr` exactly on
///   the boundary circle) and has `m_k = max(3, round(2π sin θ_k / Δθ))` vertices, `Δθ = θ₀/nr`,
///   so the cells are close to equilateral at every latitude (also past the equator, where the
///   rings shrink again). Ring `k` holds the angles `φ = (l + s_k) 2π / m_k` with `s_k = ½` on
///   even rings; consecutive rings are joined by merging their vertices in angular order, as in
///   [`super::enneper`].
/// - Vertices `1 + Σ m_k`, triangles `2 Σ m_k − m_nr`. Boundary: ring `nr`. Euler characteristic
///   1. Triangles are counter-clockwise seen from outside; normals exact, `x / R`.
/// - Oracles §2: the Jacobi operator `−Δ − 2/R²` with Dirichlet conditions has index 0 for the
///   hemisphere (with a one-dimensional kernel, `N·e₃`) and index 1 for every larger cap.
pub fn spherical_cap(p: &SphericalCapParams) -> Result<Generated> {
    if !(p.theta.is_finite() && p.theta > 0.0 && p.theta < PI) {
        return Err(invalid("theta", format!("{} must lie in (0, π)", p.theta)));
    }
    if !(p.radius.is_finite() && p.radius > 0.0) {
        return Err(invalid("radius", format!("{} must be finite and > 0", p.radius)));
    }
    check_count("nr", p.nr, 1, MAX_RESOLUTION)?;
    let dt = p.theta / p.nr as f64;
    let counts: Vec<usize> =
        (1..=p.nr).map(|k| ((TAU * (k as f64 * dt).sin() / dt).round() as usize).max(3)).collect();
    let total: u128 = counts.iter().map(|&m| m as u128).sum();
    check_elements("nr", 2 * total)?;

    let mut positions = Vec::with_capacity(total as usize + 1);
    let mut normals = Vec::with_capacity(total as usize + 1);
    let mut boundary = Vec::with_capacity(total as usize + 1);
    normals.push(Vec3::new(0.0, 0.0, 1.0));
    positions.push(Vec3::new(0.0, 0.0, p.radius));
    boundary.push(false);
    for (k, &m) in counts.iter().enumerate() {
        let theta = if k + 1 == p.nr { p.theta } else { (k + 1) as f64 * dt };
        let shift = if (k + 1) % 2 == 0 { 0.5 } else { 0.0 };
        let (st, ct) = theta.sin_cos();
        for l in 0..m {
            let (sp, cp) = ((l as f64 + shift) * TAU / m as f64).sin_cos();
            let n = Vec3::new(st * cp, st * sp, ct);
            normals.push(n);
            positions.push(n * p.radius);
            boundary.push(k + 1 == p.nr);
        }
    }
    let tris = disk_triangles(&counts);
    Ok(Generated { mesh: build_mesh("theta", positions, tris)?, boundary, normals: Some(normals) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Topology;

    #[test]
    fn hemisphere_is_a_disk_with_the_right_area() {
        let g = spherical_cap(&SphericalCapParams { nr: 24, ..Default::default() }).unwrap();
        let topo = Topology::new(&g.mesh);
        assert_eq!(topo.euler_characteristic(), 1);
        assert_eq!(topo.boundary_loops().len(), 1);
        // Exact area 2π R² (1 − cos θ₀) = 2π; the inscribed polyhedron converges as O(h²):
        // at Δθ = π/48 the relative defect is ≈ Δθ²/6 ≈ 7e-4, so 3e-3 is a loose bound.
        let area = crate::geometry::total_area(&g.mesh);
        assert!((area / TAU - 1.0).abs() < 3e-3, "area {area}");
        assert!(
            g.normals.unwrap().iter().zip(g.mesh.positions()).all(|(n, x)| (n - x).norm() < 1e-15)
        );
    }

    #[test]
    fn caps_larger_than_a_hemisphere_are_valid() {
        for theta in [2.0 * PI / 3.0, 5.0 * PI / 6.0, 3.0] {
            let g = spherical_cap(&SphericalCapParams { theta, nr: 12, radius: 2.0 }).unwrap();
            assert_eq!(Topology::new(&g.mesh).euler_characteristic(), 1);
            let faces = crate::geometry::face_normals(&g.mesh);
            // Every triangle faces outward (counter-clockwise seen from outside).
            for (f, t) in faces.iter().zip(g.mesh.triangles()) {
                assert!(f.dot(&g.mesh.positions()[t[0]]) > 0.0);
            }
        }
    }

    #[test]
    fn bad_parameters_are_rejected() {
        for theta in [0.0, PI, -1.0, f64::NAN] {
            assert!(spherical_cap(&SphericalCapParams { theta, ..Default::default() }).is_err());
        }
        assert!(spherical_cap(&SphericalCapParams { nr: 0, ..Default::default() }).is_err());
    }
}

//! Mass matrices: lumped and consistent masses of triangle meshes, volumes and lumped masses of
//! tetrahedral meshes.

use crate::error::{Error, Result};
use crate::geometry::triangle_areas;
use crate::parallel::map_range;
use crate::sparse::{SparseMatrix, symmetric_from_pairs};
use crate::tetmesh::{TetMesh, signed_volume_of};
use crate::trimesh::TriMesh;

/// Lumped (barycentric) vertex masses: a third of the area of every incident triangle,
/// `m_i = Σ_{t ∋ i} |t| / 3`. Sums to the total area. Unreferenced vertices get mass 0.
pub fn lumped_mass(mesh: &TriMesh) -> Vec<f64> {
    let areas = triangle_areas(mesh);
    let mut m = vec![0.0; mesh.n_vertices()];
    for (t, tri) in mesh.triangles().iter().enumerate() {
        for &v in tri {
            m[v] += areas[t] / 3.0;
        }
    }
    m
}

/// The consistent (Galerkin, piecewise-linear) mass matrix: per triangle `|t|/12 · (1 + δ_ij)`.
/// Symmetric positive definite on referenced vertices; its row sums equal [`lumped_mass`].
pub fn consistent_mass(mesh: &TriMesh) -> Result<SparseMatrix> {
    let areas = triangle_areas(mesh);
    let mut pairs = Vec::with_capacity(3 * mesh.n_triangles());
    let mut diag = vec![0.0; mesh.n_vertices()];
    for (t, &[a, b, c]) in mesh.triangles().iter().enumerate() {
        for (i, j) in [(a, b), (b, c), (c, a)] {
            pairs.push((i, j, areas[t] / 12.0));
        }
        for v in [a, b, c] {
            diag[v] += areas[t] / 6.0;
        }
    }
    symmetric_from_pairs(mesh.n_vertices(), &pairs, &diag)
}

/// Unsigned volume of every tetrahedron, `|(b−a)·((c−a)×(d−a))| / 6`.
pub fn tet_volumes(mesh: &TetMesh) -> Vec<f64> {
    map_range(mesh.n_tets(), |e| signed_volume_of(mesh.positions(), &mesh.tets()[e]).abs())
}

/// Lumped tetrahedral masses: a quarter of `density × volume` of every incident tetrahedron.
/// `density` must be positive and finite.
pub fn lumped_tet_mass(mesh: &TetMesh, density: f64) -> Result<Vec<f64>> {
    if !(density.is_finite() && density > 0.0) {
        return Err(Error::InvalidParameter {
            name: "density",
            reason: format!("must be positive and finite, got {density}"),
        });
    }
    let vols = tet_volumes(mesh);
    let mut m = vec![0.0; mesh.n_vertices()];
    for (e, tet) in mesh.tets().iter().enumerate() {
        for &v in tet {
            m[v] += density * vols[e] / 4.0;
        }
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sparse::{mul_vec, symmetry_error};
    use crate::trimesh::Vec3;

    #[test]
    fn lumped_equals_consistent_row_sums() {
        let p = vec![
            Vec3::new(0., 0., 0.),
            Vec3::new(2., 0., 0.),
            Vec3::new(0., 1., 0.),
            Vec3::new(2., 1., 1.),
        ];
        let m = TriMesh::new(p, vec![[0, 1, 2], [1, 3, 2]]).unwrap();
        let l = lumped_mass(&m);
        let c = consistent_mass(&m).unwrap();
        assert_eq!(symmetry_error(&c), 0.0);
        let r = mul_vec(&c, &[1.0; 4]).unwrap();
        for i in 0..4 {
            assert!((r[i] - l[i]).abs() < 1e-15);
        }
        let total: f64 = l.iter().sum();
        assert!((total - crate::geometry::total_area(&m)).abs() < 1e-14);
    }

    #[test]
    fn tet_masses() {
        let p = vec![
            Vec3::new(0., 0., 0.),
            Vec3::new(1., 0., 0.),
            Vec3::new(0., 1., 0.),
            Vec3::new(0., 0., 1.),
        ];
        let t = TetMesh::new(p, vec![[0, 2, 1, 3]]).unwrap(); // negatively oriented on purpose
        assert!((tet_volumes(&t)[0] - 1.0 / 6.0).abs() < 1e-15);
        let m = lumped_tet_mass(&t, 2.0).unwrap();
        assert!(m.iter().all(|&x| (x - 1.0 / 12.0).abs() < 1e-15));
        assert!(lumped_tet_mass(&t, -1.0).is_err());
    }
}

//! The cotan stiffness matrix S of a triangle mesh (thesis §3.1, the discrete Dirichlet energy
//! `E_Δ(f) = ½ fᵀ S f`).
//!
//! `s_ij = −½ (cot α_ij + cot β_ij)` for an edge `ij` with opposite angles `α_ij`, `β_ij` (one
//! angle on the boundary, the sum over all incident triangles at a non-manifold edge), and
//! `s_ii = −Σ_j s_ij`. S is symmetric positive semi-definite, its rows sum to zero, and it
//! annihilates functions that are linear on a planar mesh (interior rows). Off-diagonal entries
//! are positive across obtuse angle pairs; that is allowed.

use crate::error::Result;
use crate::geometry::cot_at;
use crate::parallel::map_range;
use crate::sparse::{SparseMatrix, symmetric_from_pairs};
use crate::trimesh::TriMesh;

/// Per-triangle element stiffness: for corner `k` with opposite edge `(i, j)`, the weight
/// `½ cot θ_k` (returned as `[(i, j, w); 3]`).
pub fn element_cotan_weights(mesh: &TriMesh, t: usize) -> [(usize, usize, f64); 3] {
    let tri = mesh.triangles()[t];
    let p = mesh.corners(t);
    let mut out = [(0, 0, 0.0); 3];
    for (k, o) in out.iter_mut().enumerate() {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        *o = (tri[a], tri[b], 0.5 * cot_at(&p[a], &p[b], &p[k]));
    }
    out
}

/// The cotan stiffness S (positive semi-definite sign convention), `n × n` for `n` vertices.
/// Assembly is parallel over triangles and bit-identical for any thread count.
pub fn cotan_stiffness(mesh: &TriMesh) -> Result<SparseMatrix> {
    let local = map_range(mesh.n_triangles(), |t| element_cotan_weights(mesh, t));
    let mut pairs = Vec::with_capacity(3 * local.len());
    let mut diag = vec![0.0; mesh.n_vertices()];
    for elem in &local {
        for &(i, j, w) in elem {
            pairs.push((i, j, -w));
            diag[i] += w;
            diag[j] += w;
        }
    }
    symmetric_from_pairs(mesh.n_vertices(), &pairs, &diag)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sparse::{mul_vec, symmetry_error};
    use crate::trimesh::Vec3;

    #[test]
    fn rows_sum_to_zero_and_symmetric() {
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.1),
            Vec3::new(0.3, 1.2, 0.0),
            Vec3::new(1.1, 1.0, 0.4),
        ];
        let m = TriMesh::new(p, vec![[0, 1, 2], [1, 3, 2]]).unwrap();
        let s = cotan_stiffness(&m).unwrap();
        assert_eq!(symmetry_error(&s), 0.0);
        let y = mul_vec(&s, &[1.0; 4]).unwrap();
        assert!(y.iter().all(|v| v.abs() < 1e-15));
    }

    #[test]
    fn annihilates_linear_functions_at_interior_vertex() {
        // A fan of 5 irregular triangles around vertex 0 in the plane.
        let mut p = vec![Vec3::new(0.1, -0.05, 0.0)];
        for k in 0..5 {
            let a = k as f64 * 1.2566 + 0.1 * (k as f64).sin();
            p.push(Vec3::new((1.0 + 0.2 * k as f64) * a.cos(), a.sin(), 0.0));
        }
        let tris = (0..5).map(|k| [0, 1 + k, 1 + (k + 1) % 5]).collect();
        let m = TriMesh::new(p.clone(), tris).unwrap();
        let s = cotan_stiffness(&m).unwrap();
        let f: Vec<f64> = p.iter().map(|q| 2.0 * q.x - 3.0 * q.y + 1.0).collect();
        let y = mul_vec(&s, &f).unwrap();
        assert!(y[0].abs() < 1e-14, "{}", y[0]);
    }
}

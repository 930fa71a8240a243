//! Per-element discrete geometry of triangle meshes: areas, face normals, interior angles and
//! cotan weights. Vertex normals, dihedral angles and curvatures, which combine these, are in
//! [`crate::curvature`].
//!
//! All functions are pure and run in parallel (feature `parallel`) with results independent of
//! the thread count: every output entry is computed from its own element, no floating-point
//! reduction crosses threads except where noted (sums are taken sequentially in index order).

use crate::parallel::map_range;
use crate::topology::Topology;
use crate::trimesh::{TriMesh, Vec3};

/// Area of every triangle, `½ |(b − a) × (c − a)|`.
pub fn triangle_areas(mesh: &TriMesh) -> Vec<f64> {
    map_range(mesh.n_triangles(), |t| {
        let [a, b, c] = mesh.corners(t);
        0.5 * (b - a).cross(&(c - a)).norm()
    })
}

/// Total surface area, summed sequentially in triangle order (deterministic).
pub fn total_area(mesh: &TriMesh) -> f64 {
    triangle_areas(mesh).iter().sum()
}

/// Unit normal of every triangle, `(b − a) × (c − a)` normalised (counter-clockwise orientation).
pub fn face_normals(mesh: &TriMesh) -> Vec<Vec3> {
    map_range(mesh.n_triangles(), |t| {
        let [a, b, c] = mesh.corners(t);
        (b - a).cross(&(c - a)).normalize()
    })
}

/// Interior angle (radians) at each corner of every triangle: entry `k` is the angle at
/// corner `k`, computed with `atan2(|u × v|, u · v)` (accurate for small and obtuse angles).
pub fn interior_angles(mesh: &TriMesh) -> Vec<[f64; 3]> {
    map_range(mesh.n_triangles(), |t| {
        let p = mesh.corners(t);
        let mut out = [0.0; 3];
        for (k, o) in out.iter_mut().enumerate() {
            let u = p[(k + 1) % 3] - p[k];
            let v = p[(k + 2) % 3] - p[k];
            *o = u.cross(&v).norm().atan2(u.dot(&v));
        }
        out
    })
}

/// Smallest interior angle of the mesh, in radians.
pub fn min_angle(mesh: &TriMesh) -> f64 {
    interior_angles(mesh).iter().flatten().copied().fold(f64::INFINITY, f64::min)
}

/// Cotangent of the angle at `c` in the triangle `(a, b, c)`: `(a − c)·(b − c) / |(a − c) × (b − c)|`.
pub fn cot_at(a: &Vec3, b: &Vec3, c: &Vec3) -> f64 {
    let u = a - c;
    let v = b - c;
    u.dot(&v) / u.cross(&v).norm()
}

/// Cotan weight of every edge, `w_ij = ½ Σ cot θ` over the angles opposite the edge in its
/// incident triangles (two for an interior edge, one on the boundary, all of them at a
/// non-manifold edge). The cotan stiffness has `s_ij = −w_ij` (see [`crate::stiffness`]).
/// Weights are negative across obtuse angles summing to more than π; that is allowed.
pub fn cotan_weights(mesh: &TriMesh, topo: &Topology) -> Vec<f64> {
    let p = mesh.positions();
    let tris = mesh.triangles();
    map_range(topo.n_edges(), |e| {
        let [i, j] = topo.edges()[e];
        topo.edge_faces(e)
            .iter()
            .map(|&f| {
                let t = tris[f];
                let o = t.iter().copied().find(|&v| v != i && v != j).unwrap_or(t[0]);
                0.5 * cot_at(&p[i], &p[j], &p[o])
            })
            .sum()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn mesh(p: &[[f64; 3]], t: &[[usize; 3]]) -> TriMesh {
        TriMesh::new(p.iter().map(|q| Vec3::new(q[0], q[1], q[2])).collect(), t.to_vec()).unwrap()
    }

    fn tetra() -> TriMesh {
        mesh(
            &[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    #[test]
    fn angles_sum_to_pi_and_areas() {
        let m = tetra();
        for a in interior_angles(&m) {
            assert!((a.iter().sum::<f64>() - PI).abs() < 1e-14);
        }
        let total = total_area(&m);
        assert!((total - (1.5 + 3f64.sqrt() / 2.0)).abs() < 1e-14);
        assert!((min_angle(&m) - PI / 4.0).abs() < 1e-14);
    }

    #[test]
    fn cotan_weights_of_right_isoceles_pair() {
        let sq = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            &[[0, 1, 2], [0, 2, 3]],
        );
        let t = Topology::new(&sq);
        let w = cotan_weights(&sq, &t);
        // Diagonal edge: opposite angles are both π/2, weight 0; axis edges: ½ cot(π/4) = ½.
        assert!(w[t.find_edge(0, 2).unwrap()].abs() < 1e-15);
        assert!((w[t.find_edge(0, 1).unwrap()] - 0.5).abs() < 1e-15);
    }
}

//! Per-element discrete geometry of triangle meshes: areas, face and vertex normals, interior
//! angles, signed dihedral angles and cotan weights.
//!
//! All functions are pure and run in parallel (feature `parallel`) with results independent of
//! the thread count: every output entry is computed from its own element, no floating-point
//! reduction crosses threads except where noted (sums are taken sequentially in index order).

use crate::topology::Topology;
use crate::trimesh::{TriMesh, Vec3};

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Map `f` over `0..n`, in parallel when the `parallel` feature is on; order is preserved.
pub(crate) fn map_range<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    #[cfg(feature = "parallel")]
    {
        (0..n).into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..n).map(f).collect()
    }
}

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

/// How incident face normals are weighted in [`vertex_normals`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalWeighting {
    /// Unweighted average of the unit normals of the incident triangles, as in the thesis
    /// (§3.3, the normals `N_i` of the modified Dirichlet energy).
    #[default]
    Uniform,
    /// Area-weighted average (the sum of the incident triangles' area vectors).
    Area,
}

/// Unit vertex normals: the normalised (weighted) sum of incident triangle normals.
/// A vertex with no incident triangle, or whose normals cancel, gets the zero vector.
pub fn vertex_normals(mesh: &TriMesh, weighting: NormalWeighting) -> Vec<Vec3> {
    let fnorm = face_normals(mesh);
    let areas = triangle_areas(mesh);
    let mut acc = vec![Vec3::zeros(); mesh.n_vertices()];
    for (t, tri) in mesh.triangles().iter().enumerate() {
        let w = match weighting {
            NormalWeighting::Uniform => 1.0,
            NormalWeighting::Area => areas[t],
        };
        for &v in tri {
            acc[v] += w * fnorm[t];
        }
    }
    acc.into_iter()
        .map(|n| {
            let l = n.norm();
            if l > 0.0 { n / l } else { Vec3::zeros() }
        })
        .collect()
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

/// Signed dihedral angle (radians, in `(−π, π]`) at every edge: the angle between the normals of
/// the two incident triangles, positive where the surface bends away from its normal (convex,
/// as on the outside of a sphere with outward normals), negative where it bends toward it.
/// Boundary and non-manifold edges get 0; edges whose two triangles are inconsistently oriented
/// use the first triangle's orientation for the second as well.
pub fn dihedral_angles(mesh: &TriMesh, topo: &Topology) -> Vec<f64> {
    let fnorm = face_normals(mesh);
    let p = mesh.positions();
    let tris = mesh.triangles();
    map_range(topo.n_edges(), |e| {
        let f = topo.edge_faces(e);
        if f.len() != 2 {
            return 0.0;
        }
        let [i, j] = topo.edges()[e];
        // Direction of the edge as traversed by the first face.
        let t0 = tris[f[0]];
        let forward = (0..3).any(|k| t0[k] == i && t0[(k + 1) % 3] == j);
        let dir = if forward { p[j] - p[i] } else { p[i] - p[j] }.normalize();
        let n0 = fnorm[f[0]];
        let t1 = tris[f[1]];
        let consistent = (0..3).any(|k| {
            t1[k] == if forward { j } else { i } && t1[(k + 1) % 3] == if forward { i } else { j }
        });
        let n1 = if consistent { fnorm[f[1]] } else { -fnorm[f[1]] };
        n0.cross(&n1).dot(&dir).atan2(n0.dot(&n1))
    })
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
    fn convex_dihedral_angles_are_positive() {
        let m = tetra();
        let t = Topology::new(&m);
        let d = dihedral_angles(&m, &t);
        // Edge between faces z=0 and y=0 is a right-angle fold: exterior dihedral π/2.
        let e = t.find_edge(0, 1).unwrap();
        assert!((d[e] - PI / 2.0).abs() < 1e-14, "{}", d[e]);
        assert!(d.iter().all(|&x| x > 0.0));
    }

    #[test]
    fn flat_dihedral_is_zero_and_reflex_is_negative() {
        let flat = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            &[[0, 1, 2], [0, 2, 3]],
        );
        let t = Topology::new(&flat);
        assert!(dihedral_angles(&flat, &t)[t.find_edge(0, 2).unwrap()].abs() < 1e-15);
        // Lift vertex 3 below the plane containing normal +z: a valley (concave w.r.t. +z).
        let valley = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 1.]],
            &[[0, 1, 2], [0, 2, 3]],
        );
        let t = Topology::new(&valley);
        let d = dihedral_angles(&valley, &t)[t.find_edge(0, 2).unwrap()];
        assert!(d < 0.0, "{d}");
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

    #[test]
    fn vertex_normal_weightings_differ_only_by_weights() {
        let m = tetra();
        let u = vertex_normals(&m, NormalWeighting::Uniform);
        let a = vertex_normals(&m, NormalWeighting::Area);
        // Vertex 0 touches three unit right triangles of equal area: both weightings agree.
        assert!((u[0] - a[0]).norm() < 1e-15);
        let expect = -Vec3::new(1.0, 1.0, 1.0).normalize();
        assert!((u[0] - expect).norm() < 1e-15);
        // Vertex 1 touches two small faces and the big one: the weightings differ.
        assert!((u[1] - a[1]).norm() > 1e-3);
    }
}

//! Unit vertex normals: the normalised weighted sum of the incident triangles' unit normals.

use crate::geometry::{face_normals, interior_angles, triangle_areas};
use crate::trimesh::{TriMesh, Vec3};

/// How incident face normals are weighted in [`vertex_normals`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalWeighting {
    /// Unweighted average of the unit normals of the incident triangles, as in the thesis
    /// (§3.3, the normals `N_i` of the modified Dirichlet energy; `cmc`'s averaged normals).
    #[default]
    Uniform,
    /// Area-weighted average (the sum of the incident triangles' area vectors).
    Area,
    /// Weighted by the interior angle of each incident triangle at the vertex (Thürmer–Wüthrich):
    /// the normal `N(p)` of the Hildebrandt–Polthier shape operator (thesis §4.3.1,
    /// [`super::vertex_shape_operators`]).
    Angle,
}

/// Unit vertex normals `N(p) = Σ_{f ∋ p} w_f n_f / ‖Σ_{f ∋ p} w_f n_f‖`, with `n_f` the unit
/// triangle normals and `w_f` given by `weighting` (1, the area of `f`, or the angle of `f` at
/// `p`), summed in triangle order. A vertex with no incident triangle, or whose normals cancel,
/// gets the zero vector.
pub fn vertex_normals(mesh: &TriMesh, weighting: NormalWeighting) -> Vec<Vec3> {
    let fnorm = face_normals(mesh);
    let mut acc = vec![Vec3::zeros(); mesh.n_vertices()];
    match weighting {
        NormalWeighting::Uniform => {
            for (t, tri) in mesh.triangles().iter().enumerate() {
                for &v in tri {
                    acc[v] += fnorm[t];
                }
            }
        }
        NormalWeighting::Area => {
            let areas = triangle_areas(mesh);
            for (t, tri) in mesh.triangles().iter().enumerate() {
                for &v in tri {
                    acc[v] += areas[t] * fnorm[t];
                }
            }
        }
        NormalWeighting::Angle => {
            let angles = interior_angles(mesh);
            for (t, tri) in mesh.triangles().iter().enumerate() {
                for (k, &v) in tri.iter().enumerate() {
                    acc[v] += angles[t][k] * fnorm[t];
                }
            }
        }
    }
    acc.into_iter()
        .map(|n| {
            let l = n.norm();
            if l > 0.0 { n / l } else { Vec3::zeros() }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> TriMesh {
        let p = [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]];
        TriMesh::new(
            p.iter().map(|q| Vec3::new(q[0], q[1], q[2])).collect(),
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
        .unwrap()
    }

    #[test]
    fn vertex_normal_weightings_differ_only_by_weights() {
        let m = tetra();
        let u = vertex_normals(&m, NormalWeighting::Uniform);
        let a = vertex_normals(&m, NormalWeighting::Area);
        let g = vertex_normals(&m, NormalWeighting::Angle);
        // Vertex 0 touches three unit right triangles of equal area, each with a right angle
        // there: all three weightings agree (to rounding of unit vectors, 1e-15).
        assert!((u[0] - a[0]).norm() < 1e-15);
        assert!((u[0] - g[0]).norm() < 1e-15);
        let expect = -Vec3::new(1.0, 1.0, 1.0).normalize();
        assert!((u[0] - expect).norm() < 1e-15);
        // Vertex 1 touches two small faces and the big one: the weightings differ.
        assert!((u[1] - a[1]).norm() > 1e-3);
        assert!((u[1] - g[1]).norm() > 1e-3);
        assert!((a[1] - g[1]).norm() > 1e-3);
    }

    #[test]
    fn angle_weighting_sums_angle_times_face_normal() {
        // Vertex 1 of the tetrahedron: angles π/4 in the faces z = 0 and y = 0, π/3 in the
        // slanted face (equilateral), so N ∝ π/4 (−z) + π/4 (−y) + π/3 (1, 1, 1)/√3.
        use std::f64::consts::PI;
        let m = tetra();
        let n = vertex_normals(&m, NormalWeighting::Angle)[1];
        let want = (PI / 4.0 * Vec3::new(0.0, -1.0, -1.0)
            + PI / 3.0 * Vec3::new(1.0, 1.0, 1.0).normalize())
        .normalize();
        // Rounding of the atan2 angles and the normalisations: 1e-15.
        assert!((n - want).norm() < 1e-15, "{n:?} vs {want:?}");
    }

    #[test]
    fn an_unreferenced_vertex_gets_the_zero_normal() {
        let mut p: Vec<Vec3> = tetra().positions().to_vec();
        p.push(Vec3::new(5.0, 5.0, 5.0));
        let m = TriMesh::new(p, tetra().triangles().to_vec()).unwrap();
        for w in [NormalWeighting::Uniform, NormalWeighting::Area, NormalWeighting::Angle] {
            let n = vertex_normals(&m, w);
            assert_eq!(n[4], Vec3::zeros());
            assert!((n[0].norm() - 1.0).abs() < 1e-15);
        }
    }
}

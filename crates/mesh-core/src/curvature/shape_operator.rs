//! Principal curvatures and directions from the Hildebrandt–Polthier discrete shape operator
//! (Hildebrandt & Polthier 2004; thesis §4.3.1, the curvature step of the patch layout).
//!
//! For an interior edge `e = (a → b)` with `f1` the triangle traversing `a → b` and `f2` the other
//! one, unit normals `n1, n2`, edge normal `N(e) = (n1 + n2)/‖n1 + n2‖` and unit edge vector `ê`:
//! - signed exterior dihedral angle `φ(e)` ([`dihedral_angle`](super::dihedral_angle) of the hinge,
//!   `atan2(ê·(n1 × n2), n1·n2)`), positive on convex edges of outward-oriented surfaces;
//! - edge mean curvature `H(e) = 2‖e‖ sin(φ/2)`;
//! - edge shape operator `S(e) = H(e) w wᵀ` with `w = ê × N(e)` (the direction across the edge);
//! - integrated vertex operator `S(p) = ½ Σ_{e ∋ p} ⟨N(p), N(e)⟩ S(e)`, `N(p)` the angle-weighted
//!   vertex normal ([`NormalWeighting::Angle`]); pointwise operator `S(p)/A(p)` with the
//!   barycentric area `A(p) = ⅓ Σ_{f ∋ p} area(f)`;
//! - per triangle (Nieser et al.): `S_f = ⅓ Σ_{p ∈ f} S(p)/A(p)` (matrix average).
//!
//! Principal values are the eigenvalues of `S` restricted to the tangent plane (of `N(p)`, or of
//! the face normal), ordered by magnitude: `|κmax| ≥ |κmin|`. Signs: positive where the surface
//! bends away from its normal (a sphere with outward normals has `κ = +1/R`). The trace is
//! consistent with the cotan mean-curvature vector: `tr S(p) = ⟨N(p), ∇_p Area⟩`
//! (see [`super::vertex_mean_curvature`]). Boundary edges contribute nothing.

use super::dihedral::{check_topology, dihedral_angle_of};
use super::normals::{NormalWeighting, vertex_normals};
use crate::error::{Error, Result};
use crate::geometry::{face_normals, triangle_areas};
use crate::topology::Topology;
use crate::trimesh::{TriMesh, Vec3};
use nalgebra::Matrix3;

/// Principal curvatures and directions at one vertex or triangle (thesis §4.3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Principal {
    /// The principal curvature of larger magnitude (signed).
    pub kmax: f64,
    /// The principal curvature of smaller magnitude (signed).
    pub kmin: f64,
    /// Unit tangent direction of `kmax` (a line field: the sign is fixed only by convention,
    /// largest-magnitude component positive).
    pub dir_max: Vec3,
    /// Unit tangent direction of `kmin` (runs along fillets and creases).
    pub dir_min: Vec3,
}

impl Principal {
    /// Gaussian curvature `K = κmax κmin`.
    pub fn gaussian(&self) -> f64 {
        self.kmax * self.kmin
    }
}

/// The pointwise Hildebrandt–Polthier operators `S(p)/A(p)` (Hildebrandt & Polthier 2004,
/// thesis §4.3.1; 3×3, symmetric; formulas in the module docs) and the angle-weighted vertex
/// normals `N(p)`. A vertex without triangles gets the zero operator
/// and the zero normal.
///
/// Errors: [`Error::NonManifoldEdge`], [`Error::InconsistentOrientation`], and
/// [`Error::LengthMismatch`] if `topo` is not the topology of `mesh`.
pub fn vertex_shape_operators(
    mesh: &TriMesh,
    topo: &Topology,
) -> Result<(Vec<Matrix3<f64>>, Vec<Vec3>)> {
    check_topology(mesh, topo)?;
    let p = mesh.positions();
    let tris = mesh.triangles();
    let fnorm = face_normals(mesh);
    let areas = triangle_areas(mesh);
    let nv = mesh.n_vertices();
    let normal = vertex_normals(mesh, NormalWeighting::Angle);
    let mut area = vec![0.0; nv];
    for (f, t) in tris.iter().enumerate() {
        for &v in t {
            area[v] += areas[f] / 3.0;
        }
    }
    let mut s = vec![Matrix3::zeros(); nv];
    for (e, &[a, b]) in topo.edges().iter().enumerate() {
        let faces = topo.edge_faces(e);
        match faces.len() {
            1 => continue,
            2 => {}
            k => return Err(Error::NonManifoldEdge { edge: e, a, b, faces: k }),
        }
        let forward = |f: usize| (0..3).any(|k| tris[f][k] == a && tris[f][(k + 1) % 3] == b);
        let (f1, f2) = if forward(faces[0]) { (faces[0], faces[1]) } else { (faces[1], faces[0]) };
        if !forward(f1) || forward(f2) {
            return Err(Error::InconsistentOrientation {
                edge: e,
                a,
                b,
                f1: faces[0],
                f2: faces[1],
            });
        }
        let (n1, n2) = (fnorm[f1], fnorm[f2]);
        let sum = n1 + n2;
        let len = sum.norm();
        if len <= 1e-12 {
            // A fully folded edge (φ = ±π) has no edge normal; it carries no tangent curvature.
            continue;
        }
        let ne = sum / len;
        let d = p[b] - p[a];
        let el = d.norm();
        let eh = d / el;
        let third = |f: usize| tris[f].into_iter().find(|&v| v != a && v != b).unwrap_or(a);
        let phi = dihedral_angle_of([&p[a], &p[b], &p[third(f1)], &p[third(f2)]]);
        let h = 2.0 * el * (0.5 * phi).sin();
        let w = eh.cross(&ne);
        let se = h * w * w.transpose();
        for v in [a, b] {
            s[v] += 0.5 * normal[v].dot(&ne) * se;
        }
    }
    for (sv, &av) in s.iter_mut().zip(&area) {
        if av > 0.0 {
            *sv /= av;
        }
    }
    Ok((s, normal))
}

/// Principal curvatures of a (symmetric) shape operator `s` in the tangent plane of unit normal
/// `n` (thesis §4.3.1): eigen-decomposition of `[tᵢᵀ S tⱼ]` (symmetrised) in the orthonormal
/// tangent basis of [`tangent_basis`], ordered by `|κ|`.
pub fn principal(s: &Matrix3<f64>, n: &Vec3) -> Principal {
    let (t1, t2) = tangent_basis(n);
    let a = t1.dot(&(s * t1));
    let c = t2.dot(&(s * t2));
    let b = 0.5 * (t1.dot(&(s * t2)) + t2.dot(&(s * t1)));
    let mean = 0.5 * (a + c);
    let rad = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    let theta = 0.5 * (2.0 * b).atan2(a - c);
    let u1 = theta.cos() * t1 + theta.sin() * t2; // eigenvector of mean + rad
    let u2 = -theta.sin() * t1 + theta.cos() * t2; // eigenvector of mean − rad
    let (l1, l2) = (mean + rad, mean - rad);
    let (kmax, dmax, kmin, dmin) =
        if l1.abs() >= l2.abs() { (l1, u1, l2, u2) } else { (l2, u2, l1, u1) };
    Principal { kmax, kmin, dir_max: canonical_sign(dmax), dir_min: canonical_sign(dmin) }
}

/// Per-vertex principal curvatures from the Hildebrandt–Polthier `S(p)/A(p)` in the tangent
/// plane of the angle-weighted normal `N(p)` (thesis §4.3.1).
///
/// Errors: those of [`vertex_shape_operators`].
pub fn vertex_curvature(mesh: &TriMesh, topo: &Topology) -> Result<Vec<Principal>> {
    let (s, n) = vertex_shape_operators(mesh, topo)?;
    Ok(s.iter().zip(&n).map(|(s, n)| principal(s, n)).collect())
}

/// Per-triangle principal curvatures from the Nieser average `S_f = ⅓ Σ_{p∈f} S(p)/A(p)` of the
/// Hildebrandt–Polthier operators in the tangent plane of the face normal (thesis §4.3.1; the
/// curvature Algorithm 3 of the patch layout uses).
///
/// Errors: those of [`vertex_shape_operators`].
pub fn face_curvature(mesh: &TriMesh, topo: &Topology) -> Result<Vec<Principal>> {
    let (s, _) = vertex_shape_operators(mesh, topo)?;
    let fnorm = face_normals(mesh);
    Ok(mesh
        .triangles()
        .iter()
        .zip(&fnorm)
        .map(|(t, n)| principal(&((s[t[0]] + s[t[1]] + s[t[2]]) / 3.0), n))
        .collect())
}

/// An orthonormal basis `(t1, t2)` of the plane orthogonal to the unit vector `n`, with
/// `t1 × t2 = n` (for the zero vector, the xy plane): `t1 = n × a / ‖n × a‖` with `a` the
/// coordinate axis least aligned with `n`, `t2 = n × t1`.
pub fn tangent_basis(n: &Vec3) -> (Vec3, Vec3) {
    if n.norm_squared() == 0.0 {
        return (Vec3::x(), Vec3::y());
    }
    // The axis least aligned with n gives a well-conditioned cross product.
    let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vec3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vec3::y()
    } else {
        Vec3::z()
    };
    let t1 = n.cross(&a).normalize();
    (t1, n.cross(&t1))
}

/// The line-field representative with its largest-magnitude component positive (first such
/// component on ties), so that directions are deterministic.
fn canonical_sign(d: Vec3) -> Vec3 {
    let mut k = 0;
    for i in 1..3 {
        if d[i].abs() > d[k].abs() + 1e-12 {
            k = i;
        }
    }
    if d[k] < 0.0 { -d } else { d }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(p: &[[f64; 3]], t: &[[usize; 3]]) -> TriMesh {
        TriMesh::new(p.iter().map(|q| Vec3::new(q[0], q[1], q[2])).collect(), t.to_vec()).unwrap()
    }

    #[test]
    fn principal_of_a_diagonal_operator() {
        // S = diag(2, −3, 7) seen from the normal z: κmax = −3 along y, κmin = 2 along x.
        let s = Matrix3::from_diagonal(&Vec3::new(2.0, -3.0, 7.0));
        let k = principal(&s, &Vec3::z());
        // Exact up to the rounding of the rotation by θ = π/2 (cos θ ≈ 6e-17): 1e-15.
        assert!((k.kmax + 3.0).abs() < 1e-15 && (k.kmin - 2.0).abs() < 1e-15, "{k:?}");
        assert!((k.dir_max - Vec3::y()).norm() < 1e-15, "{k:?}");
        assert!((k.dir_min - Vec3::x()).norm() < 1e-15, "{k:?}");
        assert_eq!(k.gaussian(), k.kmax * k.kmin);
    }

    #[test]
    fn tangent_basis_is_orthonormal_and_right_handed() {
        for n in [Vec3::x(), Vec3::new(0.3, -0.4, 0.5).normalize(), -Vec3::z()] {
            let (t1, t2) = tangent_basis(&n);
            // Products of unit vectors: rounding 1e-15.
            assert!(t1.dot(&n).abs() < 1e-15 && t2.dot(&n).abs() < 1e-15);
            assert!(t1.dot(&t2).abs() < 1e-15 && (t1.norm() - 1.0).abs() < 1e-15);
            assert!((t1.cross(&t2) - n).norm() < 1e-15);
        }
        assert_eq!(tangent_basis(&Vec3::zeros()), (Vec3::x(), Vec3::y()));
    }

    #[test]
    fn a_flat_sheet_has_zero_curvature_and_an_isolated_vertex_is_zero() {
        // Unit square in z = 0 plus an unreferenced vertex 4.
        let m = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.], [3., 3., 3.]],
            &[[0, 1, 2], [0, 2, 3]],
        );
        let topo = Topology::new(&m);
        let (s, n) = vertex_shape_operators(&m, &topo).unwrap();
        assert_eq!(s[4], Matrix3::zeros());
        assert_eq!(n[4], Vec3::zeros());
        // The diagonal's dihedral angle is 0 to rounding (the positions are exact): 1e-15.
        for c in vertex_curvature(&m, &topo).unwrap().iter().take(4) {
            assert!(c.kmax.abs() < 1e-15 && c.kmin.abs() < 1e-15, "{c:?}");
        }
        assert_eq!(face_curvature(&m, &topo).unwrap().len(), 2);
    }

    #[test]
    fn bad_topology_is_a_typed_error() {
        // Three triangles on the edge 0–1.
        let p = [[0., 0., 0.], [1., 0., 0.], [0.5, 1., 0.], [0.5, -1., 0.], [0.5, 0., 1.]];
        let m = mesh(&p, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
        let e = vertex_curvature(&m, &Topology::new(&m)).unwrap_err();
        assert!(matches!(e, Error::NonManifoldEdge { a: 0, b: 1, faces: 3, .. }), "{e}");
        // Two triangles traversing 0 → 1 in the same direction.
        let m = mesh(&p[..4], &[[0, 1, 2], [0, 1, 3]]);
        let e = face_curvature(&m, &Topology::new(&m)).unwrap_err();
        assert!(matches!(e, Error::InconsistentOrientation { a: 0, b: 1, .. }), "{e}");
        // The topology of another mesh.
        let other = mesh(&p[..3], &[[0, 1, 2]]);
        let e = vertex_shape_operators(&m, &Topology::new(&other)).unwrap_err();
        assert!(matches!(e, Error::LengthMismatch { expected: 4, got: 3, .. }), "{e}");
    }
}

//! Principal curvatures and directions from the Hildebrandt–Polthier discrete shape operator
//! (thesis §4.3.1).
//!
//! Curvature lives here rather than in mesh-core because only the patch layout uses it.
//!
//! For an interior edge `e = (a → b)` with `f1` the triangle traversing `a → b` and `f2` the other
//! one, unit normals `n1, n2`, edge normal `N(e) = (n1 + n2)/‖n1 + n2‖` and unit edge vector `ê`:
//! - signed exterior dihedral angle `φ(e) = atan2(ê·(n1 × n2), n1·n2)`, positive on convex edges
//!   of outward-oriented surfaces;
//! - edge mean curvature `H(e) = 2‖e‖ sin(φ/2)`;
//! - edge shape operator `S(e) = H(e) w wᵀ` with `w = ê × N(e)` (the direction across the edge);
//! - integrated vertex operator `S(p) = ½ Σ_{e ∋ p} ⟨N(p), N(e)⟩ S(e)`, `N(p)` the angle-weighted
//!   vertex normal; pointwise operator `S(p)/A(p)` with the barycentric area
//!   `A(p) = ⅓ Σ_{f ∋ p} area(f)`;
//! - per triangle (Nieser et al.): `S_f = ⅓ Σ_{p ∈ f} S(p)/A(p)` (matrix average).
//!
//! Principal values are the eigenvalues of `S` restricted to the tangent plane (of `N(p)`, or of
//! the face normal), ordered by magnitude: `|κmax| ≥ |κmin|`. Signs: positive where the surface
//! bends away from its normal (a sphere with outward normals has `κ = +1/R`). The trace is
//! consistent with the cotan mean-curvature vector: `tr S(p) = ⟨N(p), ∇_p Area⟩`.
//! Boundary edges contribute nothing.

use crate::error::{Error, Result};
use mesh_core::geometry::{face_normals, interior_angles, triangle_areas};
use mesh_core::{Topology, TriMesh, Vec3};
use nalgebra::Matrix3;

/// Principal curvatures and directions at one vertex or triangle.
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

/// The pointwise Hildebrandt–Polthier operators `S(p)/A(p)` (3×3, symmetric, tangent to the
/// vertex normal up to the edge-normal weights) and the angle-weighted vertex normals `N(p)`.
///
/// Errors: [`Error::NonManifoldEdge`], [`Error::InconsistentOrientation`].
pub fn vertex_shape_operators(
    mesh: &TriMesh,
    topo: &Topology,
) -> Result<(Vec<Matrix3<f64>>, Vec<Vec3>)> {
    let p = mesh.positions();
    let tris = mesh.triangles();
    let fnorm = face_normals(mesh);
    let areas = triangle_areas(mesh);
    let angles = interior_angles(mesh);
    let nv = mesh.n_vertices();
    let mut normal = vec![Vec3::zeros(); nv];
    let mut area = vec![0.0; nv];
    for (f, t) in tris.iter().enumerate() {
        for k in 0..3 {
            normal[t[k]] += angles[f][k] * fnorm[f];
            area[t[k]] += areas[f] / 3.0;
        }
    }
    for n in &mut normal {
        let l = n.norm();
        if l > 0.0 {
            *n /= l;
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
        let phi = eh.dot(&n1.cross(&n2)).atan2(n1.dot(&n2));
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
/// `n`: eigen-decomposition of `[tᵢᵀ S tⱼ]` (symmetrised) in an orthonormal tangent basis,
/// ordered by `|κ|`.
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

/// Per-vertex principal curvatures from `S(p)/A(p)` in the tangent plane of `N(p)`.
pub fn vertex_curvature(mesh: &TriMesh, topo: &Topology) -> Result<Vec<Principal>> {
    let (s, n) = vertex_shape_operators(mesh, topo)?;
    Ok(s.iter().zip(&n).map(|(s, n)| principal(s, n)).collect())
}

/// Per-triangle principal curvatures from the Nieser average `S_f = ⅓ Σ_{p∈f} S(p)/A(p)` in the
/// tangent plane of the face normal.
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
/// `t1 × t2 = n` (for the zero vector, the xy plane).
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

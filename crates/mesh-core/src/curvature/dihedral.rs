//! The signed dihedral angle of a hinge (two triangles sharing an edge), once for all crates:
//! generic over [`num_dual::DualNum`] so that the discrete-shell energies of `dynamics` take
//! exact derivatives of it, and evaluated per edge of a mesh by [`dihedral_angles`].

use crate::error::{Error, Result};
use crate::topology::Topology;
use crate::trimesh::TriMesh;
use num_dual::DualNum;

/// A point or vector of three (possibly dual) numbers, as cell energies see their coordinates.
pub type P3<D> = [D; 3];

/// `a − b` on [`P3`] (the arithmetic of [`dihedral_angle`], shared with the cell energies of
/// `dynamics` so both differentiate the same expressions).
pub fn sub<D: DualNum<Primitive = f64> + Copy>(a: P3<D>, b: P3<D>) -> P3<D> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// The cross product `a × b` on [`P3`].
pub fn cross<D: DualNum<Primitive = f64> + Copy>(a: P3<D>, b: P3<D>) -> P3<D> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
/// The dot product `a · b` on [`P3`].
pub fn dot<D: DualNum<Primitive = f64> + Copy>(a: P3<D>, b: P3<D>) -> D {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Signed dihedral angle at the edge `p0 p1` between the triangles `(p0, p1, p2)` and
/// `(p1, p0, p3)` (the hinge of a discrete shell, Grinspun et al. 2003, thesis §2.3.2; the
/// `φ(e)` of the Hildebrandt–Polthier shape operator, thesis §4.3.1):
/// `θ = atan2((n₁ × n₂)·ê, n₁·n₂)` with the (unnormalised) normals
/// `n₁ = (p1 − p0) × (p2 − p0)`, `n₂ = (p0 − p1) × (p3 − p1)` and `ê = (p1 − p0)/‖p1 − p0‖`.
/// The result lies in `(−π, π]`: 0 for a flat hinge, positive where the surface bends away from
/// its normal (a convex edge of an outward-oriented surface), negative where it bends toward it.
///
/// Generic over dual numbers (`f64` is one): the shell energies differentiate it exactly.
pub fn dihedral_angle<D: DualNum<Primitive = f64> + Copy>(p: [P3<D>; 4]) -> D {
    let e = sub(p[1], p[0]);
    let n1 = cross(e, sub(p[2], p[0]));
    let n2 = cross(sub(p[0], p[1]), sub(p[3], p[1]));
    let s = dot(cross(n1, n2), e) / dot(e, e).sqrt();
    let c = dot(n1, n2);
    // num-dual's `atan2` differentiates `atan(s/c)`, whose derivatives are NaN at `c = 0`
    // exactly: a right-angle hinge, e.g. every edge of a box. Where `|s| > |c|` the
    // complementary form `atan2(s, c) = ±π/2 − atan(c/s)` has the same derivatives and no pole;
    // its derivative part is shifted onto f64's `atan2(s, c)` exactly (`r − r.re` has real part
    // 0), so the value is the same in both branches and for `f64` nothing changes.
    if s.re().abs() > c.re().abs() {
        let r = -(c / s).atan();
        let r0 = r.re();
        r - r0 + s.re().atan2(c.re())
    } else {
        s.atan2(c)
    }
}

/// [`dihedral_angle`] of mesh positions.
pub(crate) fn dihedral_angle_of(p: [&crate::Vec3; 4]) -> f64 {
    dihedral_angle(p.map(|q| [q.x, q.y, q.z]))
}

/// Check that `topo` was built from `mesh` (same vertex and triangle counts), so that the face
/// and vertex indices it holds index the mesh.
pub(crate) fn check_topology(mesh: &TriMesh, topo: &Topology) -> Result<()> {
    for (what, expected, got) in [
        ("topology vertices (Topology::new of this mesh)", mesh.n_vertices(), topo.n_vertices()),
        ("topology triangles (Topology::new of this mesh)", mesh.n_triangles(), topo.n_faces()),
    ] {
        if expected != got {
            return Err(Error::LengthMismatch { what, expected, got });
        }
    }
    Ok(())
}

/// Signed dihedral angle (radians, in `(−π, π]`; thesis §2.3.2, §4.3.1) at every edge of
/// `mesh`: [`dihedral_angle`] of
/// the hinge `(a, b, c, d)` with `a → b` the edge as traversed by its first triangle `(a, b, c)`
/// and `d` the third vertex of the second. Boundary and non-manifold edges get 0; where the two
/// triangles are oriented inconsistently the second one is taken with the first one's
/// orientation (the hinge formula does this by construction).
///
/// Errors: [`Error::LengthMismatch`] if `topo` is not the topology of `mesh`.
pub fn dihedral_angles(mesh: &TriMesh, topo: &Topology) -> Result<Vec<f64>> {
    check_topology(mesh, topo)?;
    let p = mesh.positions();
    let tris = mesh.triangles();
    Ok(crate::parallel::map_range(topo.n_edges(), |e| {
        let f = topo.edge_faces(e);
        if f.len() != 2 {
            return 0.0;
        }
        let [i, j] = topo.edges()[e];
        let (t0, t1) = (tris[f[0]], tris[f[1]]);
        let forward = (0..3).any(|k| t0[k] == i && t0[(k + 1) % 3] == j);
        let (a, b) = if forward { (i, j) } else { (j, i) };
        let third = |t: [usize; 3]| t.into_iter().find(|&v| v != a && v != b).unwrap_or(t[0]);
        dihedral_angle_of([&p[a], &p[b], &p[third(t0)], &p[third(t1)]])
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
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
    fn convex_dihedral_angles_are_positive() {
        let m = tetra();
        let t = Topology::new(&m);
        let d = dihedral_angles(&m, &t).unwrap();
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
        assert!(dihedral_angles(&flat, &t).unwrap()[t.find_edge(0, 2).unwrap()].abs() < 1e-15);
        // Lift vertex 3 below the plane containing normal +z: a valley (concave w.r.t. +z).
        let valley = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 1.]],
            &[[0, 1, 2], [0, 2, 3]],
        );
        let t = Topology::new(&valley);
        let d = dihedral_angles(&valley, &t).unwrap()[t.find_edge(0, 2).unwrap()];
        assert!(d < 0.0, "{d}");
    }

    #[test]
    fn an_inconsistent_pair_takes_the_first_orientation() {
        // The valley of the test above with its second triangle flipped: same angle.
        let p = [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 1.]];
        let good = mesh(&p, &[[0, 1, 2], [0, 2, 3]]);
        let flipped = mesh(&p, &[[0, 1, 2], [0, 3, 2]]);
        let (tg, tf) = (Topology::new(&good), Topology::new(&flipped));
        let e = tg.find_edge(0, 2).unwrap();
        assert_eq!(
            dihedral_angles(&good, &tg).unwrap()[e],
            dihedral_angles(&flipped, &tf).unwrap()[e]
        );
    }

    #[test]
    fn hinge_angle_of_a_known_fold() {
        // Triangle (p0, p1, p2) in z = 0 (normal +z) and (p1, p0, p3) rotated by α about the
        // edge toward that normal: the surface bends toward its normal, θ = −α.
        for alpha in [0.3, 1.0, 2.0, 3.0] {
            let p = [
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.5, 1.0, 0.0],
                [0.5, -f64::cos(alpha), f64::sin(alpha)],
            ];
            let theta = dihedral_angle(p);
            // sin α, cos α and the products of O(1) values round to a few ulps; atan2 returns α
            // to about as many (≤ 1e-15 for α ≤ 3).
            assert!((theta + alpha).abs() < 1e-14, "alpha {alpha}: {theta}");
        }
    }

    #[test]
    fn derivatives_are_finite_and_exact_at_a_right_angle() {
        // p3 = (0.5, −t, 1): the fold angle α = atan2(1, t), θ = −α = atan(t) − π/2, so
        // θ' = 1/(1 + t²) and θ'' = −2t/(1 + t²)². At t = 0 the normals are exactly
        // orthogonal (n₁·n₂ = 0: the pole of atan(s/c)). Closed forms of O(1) values: 1e-14.
        for t in [0.0, 1e-9, 0.3, -2.0, 40.0] {
            let (v, d1, d2) = num_dual::second_derivative(
                |t| {
                    let z = num_dual::Dual2::from_re(0.0);
                    let c = |x: f64| num_dual::Dual2::from_re(x);
                    dihedral_angle([
                        [z, z, z],
                        [c(1.0), z, z],
                        [c(0.5), c(1.0), z],
                        [c(0.5), -t, c(1.0)],
                    ])
                },
                t,
            );
            let q = 1.0 + t * t;
            assert!((v - (t.atan() - PI / 2.0)).abs() < 1e-14, "t = {t}: θ = {v}");
            assert!((d1 - 1.0 / q).abs() < 1e-14, "t = {t}: θ' = {d1}");
            assert!((d2 + 2.0 * t / (q * q)).abs() < 1e-14, "t = {t}: θ'' = {d2}");
        }
    }

    #[test]
    fn a_foreign_topology_is_a_typed_error() {
        let m = tetra();
        let other = mesh(&[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]], &[[0, 1, 2]]);
        let e = dihedral_angles(&m, &Topology::new(&other)).unwrap_err();
        assert!(matches!(e, Error::LengthMismatch { expected: 4, got: 3, .. }), "{e}");
    }

    #[test]
    fn derivatives_are_finite_and_exact_at_right_angle_and_flat_hinges() {
        use num_dual::{Dual2_64, Dual64};
        // Opposite vertex p3 where n1·n2 = 0 (a right angle, either sign), the hinge flat, or
        // folded far back (not across the ±π cut): the dual derivatives match central differences.
        for &(y, z) in &[(0.0, 1.0), (0.0, -1.0), (-1.0, 0.0), (0.6, -0.8), (-0.6, 0.8)] {
            let base = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, 1.0, 0.0], [0.4, y, z]];
            for k in 0..3 {
                let at = |h: f64| {
                    let mut q = base;
                    q[3][k] += h;
                    dihedral_angle(q)
                };
                let q: [[Dual64; 3]; 4] = std::array::from_fn(|i| {
                    std::array::from_fn(|c| {
                        Dual64::new(base[i][c], if i == 3 && c == k { 1.0 } else { 0.0 })
                    })
                });
                let d = dihedral_angle(q);
                assert_eq!(d.re, at(0.0), "the value is the f64 path's, bit for bit");
                let h = 1e-6;
                let fd = (at(h) - at(-h)) / (2.0 * h);
                // Central difference: truncation O(h^2) ~ 1e-12, rounding eps/h ~ 1e-10.
                assert!((d.eps - fd).abs() < 1e-8, "({y}, {z}) axis {k}: {} vs {fd}", d.eps);
                let q2: [[Dual2_64; 3]; 4] = std::array::from_fn(|i| {
                    std::array::from_fn(|c| {
                        let v = if i == 3 && c == k { 1.0 } else { 0.0 };
                        Dual2_64::new(base[i][c], v, 0.0)
                    })
                });
                let d2 = dihedral_angle(q2);
                let fd2 = (at(1e-4) - 2.0 * at(0.0) + at(-1e-4)) / 1e-8;
                // Second difference: truncation O(h^2) ~ 1e-8, rounding eps/h^2 ~ 2e-8.
                assert!(d2.v2.is_finite() && (d2.v2 - fd2).abs() < 1e-6, "{} vs {fd2}", d2.v2);
            }
        }
    }
}

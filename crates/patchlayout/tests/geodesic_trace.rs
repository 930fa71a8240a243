//! Straightest geodesics on a developable prism: the trace must match the unrolled straight
//! line (a closed ring around the prism, and a helix whose height grows linearly).

use mesh_core::geometry::face_normals;
use mesh_core::{Topology, TriMesh, Vec3};
use patchlayout::geodesic_trace::{Surface, trace_straightest};
use std::f64::consts::TAU;

/// A 24-sided prism of radius 1, rows of height `h`, quads split along one diagonal.
fn prism(n: usize, rows: usize, h: f64) -> TriMesh {
    let mut pos = Vec::new();
    for j in 0..=rows {
        for i in 0..n {
            let t = TAU * i as f64 / n as f64;
            pos.push(Vec3::new(t.cos(), t.sin(), j as f64 * h));
        }
    }
    let id = |i: usize, j: usize| j * n + i % n;
    let mut tris = Vec::new();
    for j in 0..rows {
        for i in 0..n {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::new(pos, tris).unwrap()
}

/// The face containing the point at angle-fraction 0.5 of side 0 and height z (row `z / h`).
fn start(m: &TriMesh, z: f64) -> (usize, Vec3) {
    let p = m.positions();
    let x = (p[0] + p[1]) * 0.5 + Vec3::new(0.0, 0.0, z);
    // Faces 2·(row·24) and +1 cover side 0 of that row; pick the one containing x.
    let row = (z / 0.25) as usize;
    for f in [2 * row * 24, 2 * row * 24 + 1] {
        let [a, b, c] = m.corners(f);
        let n = (b - a).cross(&(c - a));
        let inside =
            [(a, b), (b, c), (c, a)].iter().all(|(u, v)| (v - u).cross(&(x - u)).dot(&n) >= 0.0);
        if inside {
            return (f, x);
        }
    }
    panic!("no face");
}

#[test]
fn ring_around_the_prism_closes() {
    let (n, h) = (24, 0.25);
    let m = prism(n, 8, h);
    let topo = Topology::new(&m);
    let normals = face_normals(&m);
    let s = Surface { mesh: &m, topo: &topo, normals: &normals };
    let (f, x) = start(&m, 1.1);
    let side = 2.0 * (std::f64::consts::PI / n as f64).sin();
    let perimeter = n as f64 * side;
    let dir = Vec3::new(-x.y, x.x, 0.0); // horizontal, around the axis
    let end = trace_straightest(&s, f, x, dir, perimeter, &|_| false);
    assert!(!end.stopped);
    assert!((end.length - perimeter).abs() < 1e-12);
    // Unrolled, the path is a straight horizontal line of one perimeter: back to the start
    // (round-off over 24 edge rotations and 48 crossings).
    assert!((end.point - x).norm() < 1e-12, "{:?} vs {x:?}", end.point);
}

#[test]
fn helix_rises_linearly_and_stops_where_asked() {
    let (n, h) = (24, 0.25);
    let m = prism(n, 8, h);
    let topo = Topology::new(&m);
    let normals = face_normals(&m);
    let s = Surface { mesh: &m, topo: &topo, normals: &normals };
    let (f, x) = start(&m, 0.3);
    let side = 2.0 * (std::f64::consts::PI / n as f64).sin();
    let alpha = 0.3f64; // angle to the horizontal
    let tangent = Vec3::new(-x.y, x.x, 0.0).normalize();
    let dir = tangent * alpha.cos() + Vec3::z() * alpha.sin();
    let length = 1.5;
    let end = trace_straightest(&s, f, x, dir, length, &|_| false);
    // Unrolled: height z0 + L sin α, and L cos α further along the perimeter (the start is
    // half-way along side 0), on the chord of side k at fraction t. Round-off: 1e-12.
    assert!((end.point.z - (0.3 + length * alpha.sin())).abs() < 1e-12, "{:?}", end.point);
    let u = 0.5 * side + length * alpha.cos();
    let k = (u / side).floor();
    let t = u / side - k;
    let a = TAU * k / n as f64;
    let b = TAU * (k + 1.0) / n as f64;
    let expected =
        Vec3::new(a.cos(), a.sin(), 0.0) * (1.0 - t) + Vec3::new(b.cos(), b.sin(), 0.0) * t;
    let got = Vec3::new(end.point.x, end.point.y, 0.0);
    assert!((got - expected).norm() < 1e-12, "{got:?} vs {expected:?}");
    // Stop on entering the top row (z > 1.75): at the unrolled crossing height exactly.
    let top = |g: usize| g >= 2 * 7 * n;
    let end = trace_straightest(&s, f, x, dir, 100.0, &top);
    assert!(end.stopped);
    assert!((end.point.z - 1.75).abs() < 1e-12);
    assert!((end.length - (1.75 - 0.3) / alpha.sin()).abs() < 1e-12);
}

/// The triangle of `m` containing the point `x` (in the plane of the triangle).
fn face_containing(m: &TriMesh, x: &Vec3) -> usize {
    (0..m.n_triangles())
        .find(|&f| {
            let [a, b, c] = m.corners(f);
            let n = (b - a).cross(&(c - a));
            let off = (x - a).dot(&n.normalize()).abs();
            off < 1e-9
                && [(a, b), (b, c), (c, a)]
                    .iter()
                    .all(|(u, v)| (v - u).cross(&(x - u)).dot(&n) > 0.0)
        })
        .unwrap()
}

#[test]
fn through_a_flat_vertex_the_path_stays_straight() {
    // θ = 2π at an interior vertex of a plane: the θ/2 rule continues straight on. (Nudging the
    // path off the vertex instead would move it by about 1e-9 of an edge.)
    let m = mesh_core::generate::plate(&Default::default()).unwrap().mesh;
    let topo = Topology::new(&m);
    let normals = face_normals(&m);
    let s = Surface { mesh: &m, topo: &topo, normals: &normals };
    let x = Vec3::new(0.03, 0.01, 0.0);
    let through = Vec3::new(0.25, 0.25, 0.0); // a grid vertex (spacing 1/16)
    let d = (through - x).normalize();
    let f = face_containing(&m, &x);
    let end = trace_straightest(&s, f, x, d, 0.6, &|_| false);
    let expected = x + d * 0.6;
    assert!((end.point - expected).norm() < 1e-14, "{:?} vs {expected:?}", end.point);
}

#[test]
fn through_a_cone_apex_both_sides_get_half_the_angle() {
    // Apex (0, 0, 0.5) over a ring of 7 vertices at radius 1 and an outer ring at radius 2:
    // total apex angle θ < 2π. Unfold the fan: fan edge i gets polar angle Φ_i = Σ_{j<i} γ_j,
    // a direction u in triangle (i, i+1) gets Φ_i + ∠(e_i, u). The outgoing direction must sit
    // θ/2 from the reversed incoming one (Polthier–Schmies).
    let n = 7;
    let mut pos = vec![Vec3::new(0.0, 0.0, 0.5)];
    for ring in [1.0, 2.0] {
        for i in 0..n {
            let t = TAU * (i as f64 + 0.3 * ring) / n as f64;
            pos.push(Vec3::new(
                ring * t.cos(),
                ring * t.sin(),
                if ring > 1.5 { -0.3 } else { 0.0 },
            ));
        }
    }
    let inner = |i: usize| 1 + i % n;
    let outer = |i: usize| 1 + n + i % n;
    let mut tris = Vec::new();
    for i in 0..n {
        tris.push([0, inner(i), inner(i + 1)]);
        tris.push([inner(i), outer(i), outer(i + 1)]);
        tris.push([inner(i), outer(i + 1), inner(i + 1)]);
    }
    let m = TriMesh::new(pos.clone(), tris).unwrap();
    let topo = Topology::new(&m);
    let normals = face_normals(&m);
    let s = Surface { mesh: &m, topo: &topo, normals: &normals };
    let apex = pos[0];
    let e = |i: usize| (pos[inner(i)] - apex).normalize();
    let angle = |a: Vec3, b: Vec3| a.cross(&b).norm().atan2(a.dot(&b));
    let gamma: Vec<f64> = (0..n).map(|i| angle(e(i), e(i + 1))).collect();
    let theta: f64 = gamma.iter().sum();
    assert!(theta < TAU - 0.5, "the apex is a cone point (θ = {theta})");
    let polar = |face: usize, u: Vec3| {
        let i = face / 3; // apex triangles are 0, 3, 6, …
        gamma[..i].iter().sum::<f64>() + angle(e(i), u)
    };
    for i in 0..n {
        // Start inside apex triangle i, aim at the apex.
        let x = apex * 0.4 + pos[inner(i)] * 0.35 + pos[inner(i + 1)] * 0.25;
        let d = (apex - x).normalize();
        let dist = (apex - x).norm();
        let end = trace_straightest(&s, 3 * i, x, d, dist + 0.05, &|_| false);
        assert!(end.face.is_multiple_of(3), "ends in an apex triangle");
        let out = (end.point - apex).normalize();
        let diff = (polar(3 * i, -d) - polar(end.face, out)).rem_euclid(theta);
        // θ/2 to round-off of the angle sums (docs/patchlayout_reference.md §4: 1e-6 checked; here
        // 1e-12).
        assert!((diff - 0.5 * theta).abs() < 1e-12, "start {i}: {diff} vs {}", 0.5 * theta);
    }
}

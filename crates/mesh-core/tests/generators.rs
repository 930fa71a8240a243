//! Tests of `mesh_core::generate`: closed-form counts, topology (Euler characteristic, boundary
//! loops, orientation), exact normals, the parametrisations, and the analytic oracles of
//! `docs/oracles.md` (areas, the discrete-minimal catenoid, isometric bending, the trinoid's caps).
//!
//! The topology helpers are written here on purpose, independent of `mesh_core::Topology`; the
//! generic surface check also cross-checks against `Topology`.

use mesh_core::generate::*;
use mesh_core::{Error, Topology, TriMesh, Vec3};
use nalgebra::Complex;
use proptest::prelude::*;
use std::collections::{HashMap, HashSet};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Undirected edge → number of triangles using it.
fn edge_counts(m: &TriMesh) -> HashMap<(usize, usize), usize> {
    let mut e = HashMap::new();
    for t in m.triangles() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *e.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    e
}

/// V − E + F with E the number of distinct undirected edges.
fn euler(m: &TriMesh) -> i64 {
    m.n_vertices() as i64 - edge_counts(m).len() as i64 + m.n_triangles() as i64
}

/// Per vertex: on an edge used by exactly one triangle.
fn boundary_from_edges(m: &TriMesh) -> Vec<bool> {
    let mut b = vec![false; m.n_vertices()];
    for (&(u, v), &c) in &edge_counts(m) {
        if c == 1 {
            b[u] = true;
            b[v] = true;
        }
    }
    b
}

/// Number of boundary edges and of connected boundary loops.
fn boundary_loops(m: &TriMesh) -> (usize, usize) {
    let edges: Vec<(usize, usize)> =
        edge_counts(m).into_iter().filter(|&(_, c)| c == 1).map(|(e, _)| e).collect();
    let mut parent: HashMap<usize, usize> = HashMap::new();
    fn find(p: &mut HashMap<usize, usize>, x: usize) -> usize {
        let mut r = x;
        while p[&r] != r {
            r = p[&r];
        }
        p.insert(x, r);
        r
    }
    for &(a, b) in &edges {
        parent.entry(a).or_insert(a);
        parent.entry(b).or_insert(b);
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        parent.insert(ra, rb);
    }
    let keys: Vec<usize> = parent.keys().copied().collect();
    let roots: HashSet<usize> = keys.into_iter().map(|k| find(&mut parent, k)).collect();
    (edges.len(), roots.len())
}

/// Every directed edge appears at most once, every edge has at most two triangles, and each
/// interior edge appears once in each direction (consistent orientation, manifold edges).
fn assert_oriented(m: &TriMesh) {
    let mut directed = HashSet::new();
    for (t, tri) in m.triangles().iter().enumerate() {
        for k in 0..3 {
            let e = (tri[k], tri[(k + 1) % 3]);
            assert!(directed.insert(e), "directed edge {e:?} repeated (triangle {t})");
        }
    }
    for (&(a, b), &c) in &edge_counts(m) {
        assert!(c <= 2, "edge ({a},{b}) has {c} triangles");
        if c == 2 {
            assert!(directed.contains(&(a, b)) && directed.contains(&(b, a)));
        }
    }
}

fn face_normal(m: &TriMesh, t: usize) -> Vec3 {
    let [a, b, c] = m.corners(t);
    (b - a).cross(&(c - a))
}

fn area(m: &TriMesh) -> f64 {
    (0..m.n_triangles()).map(|t| 0.5 * face_normal(m, t).norm()).sum()
}

/// Smallest interior angle of any triangle, in degrees.
fn min_angle_deg(m: &TriMesh) -> f64 {
    let mut best = f64::INFINITY;
    for t in 0..m.n_triangles() {
        let p = m.corners(t);
        for k in 0..3 {
            let (u, v) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            best = best.min(u.angle(&v).to_degrees());
        }
    }
    best
}

/// Exact normals are unit and have a positive dot product with the face normal at every corner.
fn assert_normals_agree(g: &Generated) {
    let n = g.normals.as_ref().expect("normals");
    assert_eq!(n.len(), g.mesh.n_vertices());
    for v in n {
        assert!((v.norm() - 1.0).abs() < 1e-12, "normal not unit: {v}");
    }
    for (t, tri) in g.mesh.triangles().iter().enumerate() {
        let f = face_normal(&g.mesh, t).normalize();
        for &v in tri {
            assert!(
                f.dot(&n[v]) > 0.0,
                "triangle {t}: face normal {f} vs vertex {v} normal {}",
                n[v]
            );
        }
    }
}

/// Generic checks: boundary flags match the edge-based boundary, orientation is consistent,
/// the Euler characteristic and the number of boundary loops are as given, normals agree.
fn check_surface(g: &Generated, chi: i64, loops: usize) {
    assert_eq!(g.boundary.len(), g.mesh.n_vertices());
    assert_eq!(g.boundary, boundary_from_edges(&g.mesh), "boundary flags");
    assert_oriented(&g.mesh);
    assert_eq!(euler(&g.mesh), chi, "Euler characteristic");
    assert_eq!(boundary_loops(&g.mesh).1, loops, "boundary loops");
    // Cross-check with the crate's own topology module.
    let topo = Topology::new(&g.mesh);
    assert_eq!(topo.euler_characteristic(), chi);
    assert_eq!(topo.n_boundary_loops(), loops);
    assert_eq!(topo.vertex_on_boundary(), g.boundary);
    assert!(topo.is_manifold() && topo.is_oriented() && topo.n_components() == 1);
    if g.normals.is_some() {
        assert_normals_agree(g);
    }
}

/// Cotan area gradient `½ Σ_j (cot α_ij + cot β_ij)(x_i − x_j)` at every vertex.
fn cotan_area_gradient(p: &[Vec3], tris: &[[usize; 3]]) -> Vec<Vec3> {
    let mut g = vec![Vec3::zeros(); p.len()];
    for t in tris {
        for k in 0..3 {
            let (i, j, o) = (t[(k + 1) % 3], t[(k + 2) % 3], t[k]);
            let (a, b) = (p[i] - p[o], p[j] - p[o]);
            let cot = a.dot(&b) / a.cross(&b).norm();
            g[i] += 0.5 * cot * (p[i] - p[j]);
            g[j] += 0.5 * cot * (p[j] - p[i]);
        }
    }
    g
}

/// Cotan weights `½(cot α + cot β)` per undirected edge.
fn cotan_weights(m: &TriMesh) -> HashMap<(usize, usize), f64> {
    let p = m.positions();
    let mut w = HashMap::new();
    for t in m.triangles() {
        for k in 0..3 {
            let (i, j, o) = (t[(k + 1) % 3], t[(k + 2) % 3], t[k]);
            let (a, b) = (p[i] - p[o], p[j] - p[o]);
            *w.entry((i.min(j), i.max(j))).or_insert(0.0) += 0.5 * a.dot(&b) / a.cross(&b).norm();
        }
    }
    w
}

/// Angle sum at every vertex.
fn angle_sums(m: &TriMesh) -> Vec<f64> {
    let mut s = vec![0.0; m.n_vertices()];
    for t in 0..m.n_triangles() {
        let tri = m.triangles()[t];
        let p = m.corners(t);
        for k in 0..3 {
            s[tri[k]] += (p[(k + 1) % 3] - p[k]).angle(&(p[(k + 2) % 3] - p[k]));
        }
    }
    s
}

fn invalid_name(e: Error) -> &'static str {
    match e {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("expected InvalidParameter, got {other}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Plate and bent plate
// ---------------------------------------------------------------------------------------------

#[test]
fn plate_counts_layout_and_five_point_stencil() {
    let n = 8;
    let g = plate(&PlateParams { n, ..Default::default() }).unwrap();
    assert_eq!(g.mesh.n_vertices(), (n + 1) * (n + 1));
    assert_eq!(g.mesh.n_triangles(), 2 * n * n);
    check_surface(&g, 1, 1);
    let h = 1.0 / n as f64;
    for j in 0..=n {
        for i in 0..=n {
            let p = g.mesh.positions()[i + j * (n + 1)];
            assert!((p - Vec3::new(i as f64 * h, j as f64 * h, 0.0)).norm() < 1e-15);
            if i == n {
                assert_eq!(p.x, 1.0);
            }
        }
    }
    // Same diagonal everywhere: (i, j)–(i + 1, j + 1) has weight 0, axis edges weight 1 (or ½
    // on the boundary), the interior lumped mass is h².
    let w = cotan_weights(&g.mesh);
    for (&(a, b), &wt) in &w {
        let (ia, ja, ib, jb) = (a % (n + 1), a / (n + 1), b % (n + 1), b / (n + 1));
        if ia != ib && ja != jb {
            assert_eq!((ib - ia, jb - ja), (1, 1), "only the (1,1) diagonal is used");
            assert!(wt.abs() < 1e-14, "diagonal weight {wt}");
        } else {
            let boundary_edge =
                (ia == ib && (ia == 0 || ia == n)) || (ja == jb && (ja == 0 || ja == n));
            let expected = if boundary_edge { 0.5 } else { 1.0 };
            assert!((wt - expected).abs() < 1e-14, "axis edge weight {wt}");
        }
    }
    let mut mass = vec![0.0; g.mesh.n_vertices()];
    for t in 0..g.mesh.n_triangles() {
        let a = 0.5 * face_normal(&g.mesh, t).norm();
        for &v in &g.mesh.triangles()[t] {
            mass[v] += a / 3.0;
        }
    }
    for (v, &m) in mass.iter().enumerate() {
        if !g.boundary[v] {
            assert!((m - h * h).abs() < 1e-15);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn jittered_plate_stays_valid(n in 1usize..24, jitter in 0.0f64..0.4999, seed in any::<u64>()) {
        let g = plate(&PlateParams { n, size: 2.0, jitter, seed }).unwrap();
        let h = 2.0 / n as f64;
        for t in 0..g.mesh.n_triangles() {
            let f = face_normal(&g.mesh, t);
            prop_assert!(f.z > 0.0 && f.x == 0.0 && f.y == 0.0, "triangle {} flipped or tilted", t);
            prop_assert!(f.z > 1e-6 * h * h);
        }
        for (v, p) in g.mesh.positions().iter().enumerate() {
            let (i, j) = (v % (n + 1), v / (n + 1));
            let d = p - Vec3::new(i as f64 * h, j as f64 * h, 0.0);
            if g.boundary[v] {
                prop_assert!(d.norm() < 1e-14);
            } else {
                prop_assert!(d.norm() <= jitter * h / 2f64.sqrt() + 1e-14);
            }
        }
        // reproducible
        let again = plate(&PlateParams { n, size: 2.0, jitter, seed }).unwrap();
        prop_assert_eq!(&g, &again);
    }
}

#[test]
fn sharp_bent_plate_is_an_isometry_of_the_plate() {
    for (n, angle, fold) in
        [(16, 90.0, None), (10, -135.0, Some(3)), (5, 179.0, Some(4)), (2, 45.0, None)]
    {
        let flat = plate(&PlateParams { n, ..Default::default() }).unwrap();
        let bent = bent_plate(&BentPlateParams {
            n,
            angle_deg: angle,
            fold_index: fold,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(bent.mesh.triangles(), flat.mesh.triangles());
        assert_eq!(bent.boundary, flat.boundary);
        assert!(bent.normals.is_none());
        check_surface(&bent, 1, 1);
        for t in 0..flat.mesh.n_triangles() {
            let (a, b) = (flat.mesh.corners(t), bent.mesh.corners(t));
            for k in 0..3 {
                let la = (a[k] - a[(k + 1) % 3]).norm();
                let lb = (b[k] - b[(k + 1) % 3]).norm();
                assert!((la - lb).abs() < 1e-14, "triangle {t}: {la} vs {lb}");
            }
        }
        // The part x > x_fold is rotated: its points satisfy z = s sin θ, x = x_f + s cos θ.
        let h = 1.0 / n as f64;
        let xf = fold.unwrap_or(n / 2) as f64 * h;
        let th = angle.to_radians();
        for (v, q) in bent.mesh.positions().iter().enumerate() {
            let s = (v % (n + 1)) as f64 * h - xf;
            if s > 0.0 {
                assert!(
                    (q.x - (xf + s * th.cos())).abs() < 1e-14 && (q.z - s * th.sin()).abs() < 1e-14
                );
            } else {
                assert_eq!(q.z, 0.0);
            }
        }
    }
    // angle 0: the flat plate, with normals.
    let flat = bent_plate(&BentPlateParams { angle_deg: 0.0, ..Default::default() }).unwrap();
    assert_eq!(flat.mesh, plate(&PlateParams::default()).unwrap().mesh);
    assert!(flat.normals.is_some());
}

#[test]
fn filleted_bent_plate_is_developable_and_on_the_cylinder() {
    for (n, angle, radius, segs) in
        [(16, 90.0, 0.1, 4), (20, -60.0, 0.2, 7), (12, 150.0, 0.05, 2), (16, 90.0, 0.3, 1)]
    {
        let p = BentPlateParams {
            n,
            angle_deg: angle,
            fillet_radius: radius,
            fillet_segments: segs,
            ..Default::default()
        };
        let g = bent_plate(&p).unwrap();
        check_surface(&g, 1, 1);
        // Counts: L mesh lines x = const, (n + 1) L vertices, 2 n (L − 1) triangles.
        let h = 1.0 / n as f64;
        let th = angle.to_radians();
        let c = 2.0 * radius * (th.abs() / (2.0 * segs as f64)).sin();
        let (x0, x1) = (0.5 - 0.5 * segs as f64 * c, 0.5 + 0.5 * segs as f64 * c);
        let kept = (0..=n).filter(|&i| {
            let x = i as f64 * h;
            x0 - x >= 0.5 * h * (1.0 - 1e-9) || x - x1 >= 0.5 * h * (1.0 - 1e-9)
        });
        let l = kept.count() + segs + 1;
        assert_eq!(g.mesh.n_vertices(), (n + 1) * l);
        assert_eq!(g.mesh.n_triangles(), 2 * n * (l - 1));
        // Intrinsically flat: angle sum 2π at interior vertices, π/2 at corners.
        for (v, s) in angle_sums(&g.mesh).iter().enumerate() {
            if !g.boundary[v] {
                assert!((s - TAU).abs() < 1e-12, "vertex {v}: angle sum {s}");
            }
        }
        // Edges along y have length h; every vertex of the band lies on the cylinder of radius R
        // whose axis is the line (x₀, ·, σR).
        let sigma = th.signum();
        let pos = g.mesh.positions();
        let mut on_cylinder = 0;
        for (i, q) in pos.iter().enumerate().take(l) {
            let d = ((q.x - x0).powi(2) + (q.z - sigma * radius).powi(2)).sqrt();
            if (d - radius).abs() < 1e-12 {
                on_cylinder += 1;
            }
            assert!((pos[i + l] - q - Vec3::new(0.0, h, 0.0)).norm() < 1e-14);
        }
        assert_eq!(on_cylinder, segs + 1, "lines on the cylinder");
        // Flat parts: normals +z before the fillet, (−sin θ, 0, cos θ) after it.
        let nrm = g.normals.as_ref().unwrap();
        assert!((nrm[0] - Vec3::z()).norm() < 1e-15);
        assert!((nrm[l - 1] - Vec3::new(-th.sin(), 0.0, th.cos())).norm() < 1e-15);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bent_plates_are_valid(n in 2usize..30, angle in -179.0f64..179.0, r in 0.0f64..0.15,
                                     segs in 1usize..9, f in 0.0f64..1.0) {
        let fold = 1 + ((n - 1) as f64 * f) as usize;
        let fold = fold.min(n - 1);
        let p = BentPlateParams { n, angle_deg: angle, fold_index: Some(fold), fillet_radius: r,
                                  fillet_segments: segs, ..Default::default() };
        match bent_plate(&p) {
            Ok(g) => {
                check_surface(&g, 1, 1);
                for (v, s) in angle_sums(&g.mesh).iter().enumerate() {
                    if !g.boundary[v] { prop_assert!((s - TAU).abs() < 1e-10); }
                }
            }
            Err(e) => prop_assert_eq!(invalid_name(e), "fillet_radius"),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Spheres and torus
// ---------------------------------------------------------------------------------------------

#[test]
fn icosphere_counts_sphere_and_area_convergence() {
    let mut errors = vec![];
    for s in 0..=6 {
        let r = 1.5;
        let g = icosphere(&IcosphereParams { subdivisions: s, radius: r }).unwrap();
        assert_eq!(g.mesh.n_vertices(), 10 * 4usize.pow(s as u32) + 2);
        assert_eq!(g.mesh.n_triangles(), 20 * 4usize.pow(s as u32));
        check_surface(&g, 2, 0);
        assert!(g.boundary.iter().all(|&b| !b));
        let nrm = g.normals.as_ref().unwrap();
        for (p, n) in g.mesh.positions().iter().zip(nrm) {
            assert!((p.norm() - r).abs() < 1e-14);
            assert!((p / r - n).norm() < 1e-15);
        }
        for t in 0..g.mesh.n_triangles() {
            let [a, b, c] = g.mesh.corners(t);
            assert!(face_normal(&g.mesh, t).dot(&(a + b + c)) > 0.0, "outward");
        }
        errors.push(4.0 * PI - area(&g.mesh) / (r * r));
    }
    // The error decreases ~4× per level (second order in the edge length) from level 2 on.
    for s in 2..errors.len() {
        let ratio = errors[s - 1] / errors[s];
        assert!(
            errors[s] > 0.0 && (3.5..4.5).contains(&ratio),
            "level {s}: ratio {ratio} ({errors:?})"
        );
    }
}

#[test]
fn uv_sphere_counts_and_geometry() {
    for (n_lat, n_lon) in [(2, 3), (16, 32), (7, 5)] {
        let g = uv_sphere(&UvSphereParams { n_lat, n_lon, radius: 2.0 }).unwrap();
        assert_eq!(g.mesh.n_vertices(), (n_lat - 1) * n_lon + 2);
        assert_eq!(g.mesh.n_triangles(), 2 * n_lon * (n_lat - 1));
        check_surface(&g, 2, 0);
        assert_eq!(g.mesh.positions()[0], Vec3::new(0.0, 0.0, 2.0));
        assert_eq!(*g.mesh.positions().last().unwrap(), Vec3::new(0.0, 0.0, -2.0));
        for (p, n) in g.mesh.positions().iter().zip(g.normals.as_ref().unwrap()) {
            assert!((p.norm() - 2.0).abs() < 1e-14 && (p / 2.0 - n).norm() < 1e-15);
        }
    }
}

#[test]
fn torus_counts_and_implicit_equation() {
    let p = TorusParams::default();
    let g = torus(&p).unwrap();
    assert_eq!(g.mesh.n_vertices(), p.nu * p.nv);
    assert_eq!(g.mesh.n_triangles(), 2 * p.nu * p.nv);
    check_surface(&g, 0, 0);
    for (x, n) in g.mesh.positions().iter().zip(g.normals.as_ref().unwrap()) {
        let rho = x.x.hypot(x.y);
        assert!(((rho - 1.0).powi(2) + x.z * x.z - 0.16).abs() < 1e-14);
        // The normal points from the tube centre to the point.
        let centre = Vec3::new(x.x / rho, x.y / rho, 0.0);
        assert!(((x - centre) / 0.4 - n).norm() < 1e-13);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn closed_surfaces_have_the_right_euler_characteristic(
        nu in 3usize..40, nv in 3usize..40, n_lat in 2usize..30, n_lon in 3usize..40, s in 0usize..4,
        rr in 0.05f64..0.95,
    ) {
        let t = torus(&TorusParams { major_radius: 1.0, minor_radius: rr, nu, nv }).unwrap();
        prop_assert_eq!(euler(&t.mesh), 0); // genus 1
        assert_oriented(&t.mesh);
        let u = uv_sphere(&UvSphereParams { n_lat, n_lon, radius: 1.0 }).unwrap();
        prop_assert_eq!(euler(&u.mesh), 2);
        assert_normals_agree(&u);
        let i = icosphere(&IcosphereParams { subdivisions: s, radius: rr }).unwrap();
        prop_assert_eq!(euler(&i.mesh), 2);
    }
}

// ---------------------------------------------------------------------------------------------
// Catenoids
// ---------------------------------------------------------------------------------------------

#[test]
fn catenoid_parametrisation_counts_and_area() {
    let p = CatenoidParams::default();
    let g = catenoid(&p).unwrap();
    assert_eq!(g.mesh.n_vertices(), (p.nu + 1) * p.nv);
    assert_eq!(g.mesh.n_triangles(), 2 * p.nu * p.nv);
    check_surface(&g, 0, 2);
    assert_eq!(boundary_loops(&g.mesh).0, 2 * p.nv);
    for (v, (x, n)) in g.mesh.positions().iter().zip(g.normals.as_ref().unwrap()).enumerate() {
        assert!((x.x * x.x + x.y * x.y - x.z.cosh().powi(2)).abs() < 1e-13);
        let on_boundary = (x.z.abs() - 1.0).abs() < 1e-15;
        assert_eq!(g.boundary[v], on_boundary);
        // minimal-surface normal: (cos v, sin v, −sinh u) / cosh u, outward from the axis
        let expected = Vec3::new(x.x / x.z.cosh(), x.y / x.z.cosh(), -x.z.sinh()) / x.z.cosh();
        assert!((n - expected).norm() < 1e-14);
    }
    // Area of |u| < a: 2π ∫ cosh² u du = π (2a + sinh 2a); second order convergence.
    let mut errs = vec![];
    for (a, k) in [(1.0, 1usize), (1.0, 2), (1.0, 4), (0.5, 2), (1.5, 2)] {
        let q = CatenoidParams { nu: 16 * k, nv: 32 * k, ..CatenoidParams::symmetric(a) };
        let exact = PI * (2.0 * a + (2.0 * a).sinh());
        let rel = (exact - area(&catenoid(&q).unwrap().mesh)) / exact;
        assert!(rel > 0.0 && rel < 1e-2, "a = {a}: relative area error {rel}");
        errs.push(rel);
    }
    assert!(
        (3.5..4.5).contains(&(errs[0] / errs[1])) && (3.5..4.5).contains(&(errs[1] / errs[2])),
        "{errs:?}"
    );
    // Asymmetric piece
    let q = CatenoidParams { u_min: -0.5, u_max: 2.0, nu: 128, nv: 256 };
    let exact = PI * (2.5 + 0.5 * ((4.0f64).sinh() - (-1.0f64).sinh()));
    assert!(((area(&catenoid(&q).unwrap().mesh) - exact) / exact).abs() < 1e-3);
    assert_eq!(
        CatenoidParams::symmetric(0.7),
        CatenoidParams { u_min: -0.7, u_max: 0.7, nu: 32, nv: 64 }
    );
}

/// The discrete catenoid with the other diagonal of every quad.
fn flip_diagonals(k: usize, rings: usize) -> Vec<[usize; 3]> {
    let id = |i: usize, j: usize| i * k + j % k;
    let mut t = vec![];
    for i in 0..rings - 1 {
        for j in 0..k {
            let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j));
            t.push([a, b, d]);
            t.push([b, c, d]);
        }
    }
    t
}

#[test]
fn discrete_catenoid_is_discrete_minimal() {
    for (k, rings, r, delta) in
        [(16, 9, 1.0, 0.25), (3, 4, 1.0, 0.5), (7, 12, 0.7, 0.1), (40, 5, 2.0, 1.0)]
    {
        let p = DiscreteCatenoidParams { k, rings, r, delta };
        let g = discrete_catenoid(&p).unwrap();
        assert_eq!(g.mesh.n_vertices(), rings * k);
        assert_eq!(g.mesh.n_triangles(), 2 * (rings - 1) * k);
        check_surface(&g, 0, 2);
        assert!(g.normals.is_none());
        let alpha =
            (r / delta) * (1.0 + delta * delta / (r * r * (1.0 + (TAU / k as f64).cos()))).acosh();
        let pos = g.mesh.positions();
        for i in 0..rings {
            let z = (i as f64 - 0.5 * (rings - 1) as f64) * delta;
            for j in 0..k {
                let x = pos[i * k + j];
                assert!((x.z - z).abs() < 1e-14);
                assert!((x.x.hypot(x.y) - r * (alpha * z / r).cosh()).abs() < 1e-13);
                let ang = (j as f64 * TAU / k as f64 - x.y.atan2(x.x)).rem_euclid(TAU);
                assert!(ang.min(TAU - ang) < 1e-13);
            }
        }
        assert!((pos[0].z + pos[pos.len() - 1].z).abs() < 1e-14, "symmetric about z = 0");
        for tris in [g.mesh.triangles().to_vec(), flip_diagonals(k, rings)] {
            let grad = cotan_area_gradient(pos, &tris);
            let worst = grad
                .iter()
                .enumerate()
                .filter(|(v, _)| !g.boundary[*v])
                .map(|(_, d)| d.norm())
                .fold(0.0, f64::max);
            println!("discrete catenoid k={k} rings={rings}: max interior |∇A| = {worst:.1e}");
            assert!(worst < 1e-13 * r.max(1.0), "k={k} rings={rings}: |∇A| = {worst:e}");
            // At boundary vertices it does not vanish.
            assert!(grad[0].norm() > 1e-3 * delta);
        }
    }
    // The smooth catenoid sampled the same way is not discrete-minimal.
    let k = 16;
    let rings = 9;
    let pos: Vec<Vec3> = (0..rings)
        .flat_map(|i| {
            let z = (i as f64 - 4.0) * 0.25;
            (0..k).map(move |j| {
                let t = j as f64 * TAU / k as f64;
                Vec3::new(z.cosh() * t.cos(), z.cosh() * t.sin(), z)
            })
        })
        .collect();
    let grad = cotan_area_gradient(&pos, &flip_diagonals(k, rings));
    assert!(grad[4 * k].norm() > 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Enneper
// ---------------------------------------------------------------------------------------------

fn enneper_x(w: Complex<f64>, n: i32) -> Vec3 {
    let e = 2 * n + 1;
    let we = w.powi(e) / e as f64;
    Vec3::new(
        (w - we).re,
        (Complex::<f64>::i() * (w + we)).re,
        (w.powi(n + 1) * (2.0 / (n + 1) as f64)).re,
    )
}

fn ring_counts(nr: usize, ntheta: usize) -> Vec<usize> {
    (1..=nr).map(|k| ((ntheta as f64 * k as f64 / nr as f64).round() as usize).max(3)).collect()
}

/// Checks one Enneper mesh: counts, topology, the parametrisation through w recovered from the
/// normal (g = wⁿ), the boundary |w| = r.
fn check_enneper(p: &EnneperParams) -> Generated {
    let g = enneper(p).unwrap();
    let m = ring_counts(p.nr, p.ntheta);
    let s: usize = m.iter().sum();
    assert_eq!(g.mesh.n_vertices(), 1 + s);
    assert_eq!(g.mesh.n_triangles(), 2 * s - p.ntheta);
    assert_eq!(*m.last().unwrap(), p.ntheta);
    check_surface(&g, 1, 1);
    assert_eq!(boundary_loops(&g.mesh).0, p.ntheta);
    let n = p.n_power as i32;
    for (v, (x, nn)) in g.mesh.positions().iter().zip(g.normals.as_ref().unwrap()).enumerate() {
        let gm = Complex::new(nn.x, nn.y) / (1.0 - nn.z);
        let w = (0..n)
            .map(|l| {
                Complex::from_polar(
                    gm.norm().powf(1.0 / n as f64),
                    (gm.arg() + TAU * l as f64) / n as f64,
                )
            })
            .min_by(|a, b| (enneper_x(*a, n) - x).norm().total_cmp(&(enneper_x(*b, n) - x).norm()))
            .unwrap();
        let scale = 1.0 + p.r.powi(2 * n + 1);
        assert!(
            (enneper_x(w, n) - x).norm() < 1e-9 * scale,
            "vertex {v}: {x} vs X(w) {}",
            enneper_x(w, n)
        );
        if g.boundary[v] {
            assert!((w.norm() - p.r).abs() < 1e-9 * p.r, "boundary |w| = {}", w.norm());
        } else {
            assert!(w.norm() < p.r * (1.0 - 0.5 / p.nr as f64));
        }
    }
    g
}

#[test]
fn enneper_matches_the_oracle_normalisation() {
    let g = check_enneper(&EnneperParams::default());
    // n = 1: X(w) = Re(w − w³/3, i(w + w³/3), w²), N = (2u, 2v, |w|² − 1)/(|w|² + 1), checked
    // directly on the documented layout: centre, then ring k with 4k vertices at the angles
    // (l + s) 2π/4k, s = ½ on even rings.
    let mut v = 1;
    for k in 1..=16 {
        let s = if k % 2 == 0 { 0.5 } else { 0.0 };
        for l in 0..4 * k {
            let w = Complex::from_polar(k as f64 / 16.0, (l as f64 + s) * TAU / (4 * k) as f64);
            let (u, vv) = (w.re, w.im);
            let w3 = w * w * w;
            let x =
                Vec3::new((w - w3 / 3.0).re, (Complex::<f64>::i() * (w + w3 / 3.0)).re, (w * w).re);
            let nn = Vec3::new(2.0 * u, 2.0 * vv, w.norm_sqr() - 1.0) / (w.norm_sqr() + 1.0);
            assert!((g.mesh.positions()[v] - x).norm() < 1e-14);
            assert!((g.normals.as_ref().unwrap()[v] - nn).norm() < 1e-14);
            v += 1;
        }
    }
    assert_eq!(g.mesh.positions()[0], Vec3::zeros());
    assert_eq!(g.normals.as_ref().unwrap()[0], Vec3::new(0.0, 0.0, -1.0));
}

#[test]
fn generalised_enneper() {
    for (r, n_power, nr, ntheta) in
        [(1.3, 2, 12, 48), (1.2, 3, 10, 60), (0.8, 5, 8, 80), (0.5, 1, 1, 3)]
    {
        check_enneper(&EnneperParams { r, n_power, nr, ntheta });
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_enneper_disks(r in 0.1f64..2.0, n_power in 1u32..5, extra in 0usize..12, c in 2.0f64..8.0) {
        // Fine enough that the Gauss map turns by well under 90° across a triangle.
        let nr = (4.0 * r * n_power as f64).ceil() as usize + extra;
        let ntheta = ((c * nr as f64) as usize).max(3);
        check_enneper(&EnneperParams { r, n_power, nr, ntheta });
    }
}

// ---------------------------------------------------------------------------------------------
// Trinoid
// ---------------------------------------------------------------------------------------------

/// Oracle §5 closed form, in z only.
fn trinoid_x(z: Complex<f64>) -> Vec3 {
    let one = Complex::new(1.0, 0.0);
    let i = Complex::<f64>::i();
    let s3 = 3f64.sqrt();
    let d = z * z * z - one;
    Vec3::new(
        (z * (z - one) / (6.0 * d)).re
            + ((z * z + z + one).norm() / (z - one).norm_sqr()).ln() / 9.0,
        (-i * z * (z + one) / (6.0 * d)).re
            + s3 / 9.0 * ((2.0 * z + 1.0 - i * s3).norm() / (2.0 * z + 1.0 + i * s3).norm()).ln(),
        (-one / (3.0 * d)).re,
    )
}

#[test]
fn trinoid_closed_form_integrates_the_weierstrass_data() {
    // dX/du = Re Φ, dX/dv = Re(iΦ), Φ = (½ f (1 − g²), (i/2) f (1 + g²), f g), f = 1/(z³−1)².
    let i = Complex::<f64>::i();
    for z in [
        Complex::new(0.3, 0.2),
        Complex::new(-0.7, 1.4),
        Complex::new(2.5, -0.4),
        Complex::new(0.0, -0.6),
    ] {
        let f = 1.0 / (z * z * z - 1.0).powi(2);
        let g = z * z;
        let phi = [0.5 * f * (1.0 - g * g), 0.5 * i * f * (1.0 + g * g), f * g];
        let eps = 1e-6;
        let du = (trinoid_x(z + eps) - trinoid_x(z - eps)) / (2.0 * eps);
        let dv = (trinoid_x(z + i * eps) - trinoid_x(z - i * eps)) / (2.0 * eps);
        for a in 0..3 {
            assert!((du[a] - phi[a].re).abs() < 1e-7 * (1.0 + phi[a].norm()), "{z}: du[{a}]");
            assert!((dv[a] - (i * phi[a]).re).abs() < 1e-7 * (1.0 + phi[a].norm()), "{z}: dv[{a}]");
        }
        // N ∝ X_u × X_v
        let nn = Vec3::new(2.0 * g.re, 2.0 * g.im, g.norm_sqr() - 1.0) / (g.norm_sqr() + 1.0);
        assert!(du.cross(&dv).normalize().dot(&nn) > 1.0 - 1e-6);
    }
}

/// Vertex counts of the trinoid for `(rho, subdivisions)`: `(M, K)`.
fn trinoid_mk(rho: f64, s: usize) -> (usize, usize) {
    let m = 1usize << (s + 2);
    let db = TAU / m as f64;
    let psi = |x: f64| (0.5 * x).tan().ln();
    let span =
        (0..m).map(|i| psi(3f64.sqrt().atan2((i as f64 * db).cos().abs())) - psi(rho)).sum::<f64>()
            / m as f64;
    (m, ((span / db).round() as usize).max(1))
}

fn check_trinoid(p: &TrinoidParams) -> Generated {
    let g = trinoid(p).unwrap();
    let (m, k) = trinoid_mk(p.rho, p.subdivisions);
    assert_eq!(g.mesh.n_vertices(), 3 * k * m + 3 * (m / 2 - 1) + 2);
    assert_eq!(g.mesh.n_triangles(), 6 * k * m);
    check_surface(&g, -1, 3);
    assert_eq!(boundary_loops(&g.mesh).0, 3 * m);
    assert_eq!(g.boundary.iter().filter(|&&b| b).count(), 3 * m);
    let omegas: Vec<Vec3> = (0..3)
        .map(|j| {
            let l = j as f64 * TAU / 3.0;
            Vec3::new(l.cos(), l.sin(), 0.0)
        })
        .collect();
    let mut at_infinity = 0;
    for (v, (x, nn)) in g.mesh.positions().iter().zip(g.normals.as_ref().unwrap()).enumerate() {
        // Recover z from the normal (g = z²), choose the root whose X matches the position.
        let sphere_point = if (nn - Vec3::z()).norm() < 1e-15 {
            at_infinity += 1;
            assert!(x.norm() < 1e-15, "X(∞) = 0");
            Vec3::z()
        } else {
            let gz = Complex::new(nn.x, nn.y) / (1.0 - nn.z);
            let z = [gz.sqrt(), -gz.sqrt()]
                .into_iter()
                .min_by(|a, b| (trinoid_x(*a) - x).norm().total_cmp(&(trinoid_x(*b) - x).norm()))
                .unwrap();
            let err = (trinoid_x(z) - x).norm();
            assert!(err < 1e-9 * (1.0 + x.norm()), "vertex {v}: position off the trinoid by {err}");
            let d = 1.0 + z.norm_sqr();
            Vec3::new(2.0 * z.re / d, 2.0 * z.im / d, (z.norm_sqr() - 1.0) / d)
        };
        let dist = omegas
            .iter()
            .map(|c| c.dot(&sphere_point).clamp(-1.0, 1.0).acos())
            .fold(f64::INFINITY, f64::min);
        if g.boundary[v] {
            assert!(
                (dist - p.rho).abs() < 1e-9,
                "boundary vertex {v} at distance {dist} from its cap centre"
            );
        } else {
            assert!(dist > p.rho + 1e-6, "interior vertex {v} inside a cap ({dist})");
        }
    }
    assert_eq!(at_infinity, 1);
    g
}

#[test]
fn trinoid_default_boundary_on_the_cap_circles() {
    let g = check_trinoid(&TrinoidParams::default());
    // 3-fold symmetry: vertex (j + 1, k, i) is vertex (j, k, i) rotated by ±120° about z.
    let (m, k) = trinoid_mk(0.42, 5);
    let pos = g.mesh.positions();
    let rot = |x: &Vec3, a: f64| {
        Vec3::new(a.cos() * x.x - a.sin() * x.y, a.sin() * x.x + a.cos() * x.y, x.z)
    };
    let v0 = 3 * m + 5; // lune 0, ring 3, azimuth 5
    let v1 = k * m + 3 * m + 5;
    let e = (rot(&pos[v0], TAU / 3.0) - pos[v1])
        .norm()
        .min((rot(&pos[v0], -TAU / 3.0) - pos[v1]).norm());
    assert!(e < 1e-12, "{e}");
    // The disk form of docs/oracles.md §5: |z − ω/cos ρ| = tan ρ on the boundary.
    let rho: f64 = 0.42;
    for (v, nn) in g.normals.as_ref().unwrap().iter().enumerate() {
        if g.boundary[v] {
            let gz = Complex::new(nn.x, nn.y) / (1.0 - nn.z);
            let best = [gz.sqrt(), -gz.sqrt()]
                .iter()
                .flat_map(|z| {
                    (0..3).map(move |j| {
                        let w = Complex::from_polar(1.0 / rho.cos(), j as f64 * TAU / 3.0);
                        ((z - w).norm() - rho.tan()).abs()
                    })
                })
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-9);
        }
    }
}

#[test]
fn trinoid_other_pieces() {
    for (rho, s) in [(0.6, 3), (0.2, 3), (0.1, 2), (1.0, 2), (0.42, 0), (0.01, 1)] {
        check_trinoid(&TrinoidParams { rho, subdivisions: s });
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_trinoids(rho in 0.02f64..1.0, s in 0usize..4) {
        check_trinoid(&TrinoidParams { rho, subdivisions: s });
    }
}

// ---------------------------------------------------------------------------------------------
// Boxes
// ---------------------------------------------------------------------------------------------

fn box_counts(n: [usize; 3]) -> (usize, usize) {
    let [a, b, c] = n;
    ((a + 1) * (b + 1) * (c + 1) - (a - 1) * (b - 1) * (c - 1), 4 * (a * b + b * c + c * a))
}

fn assert_convex_outward(g: &Generated, centre: Vec3) {
    for t in 0..g.mesh.n_triangles() {
        let [a, b, c] = g.mesh.corners(t);
        assert!(
            face_normal(&g.mesh, t).dot(&((a + b + c) / 3.0 - centre)) > 0.0,
            "triangle {t} inward"
        );
    }
}

fn assert_no_duplicate_positions(m: &TriMesh) {
    let mut seen = HashSet::new();
    for p in m.positions() {
        assert!(seen.insert([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]), "duplicate vertex {p}");
    }
}

#[test]
fn block_is_a_welded_closed_box() {
    for n in [[4, 4, 4], [1, 1, 1], [3, 1, 5]] {
        let size = [1.0, 2.0, 0.5];
        let g = block(&BlockParams { size, n }).unwrap();
        let (v, f) = box_counts(n);
        assert_eq!((g.mesh.n_vertices(), g.mesh.n_triangles()), (v, f));
        check_surface(&g, 2, 0);
        assert_no_duplicate_positions(&g.mesh);
        assert_convex_outward(&g, Vec3::new(0.5, 1.0, 0.25));
        for p in g.mesh.positions() {
            let on_face = (0..3).any(|a| p[a] == 0.0 || p[a] == size[a]);
            assert!(on_face && (0..3).all(|a| (0.0..=size[a]).contains(&p[a])));
        }
        assert!((area(&g.mesh) - 2.0 * (2.0 + 0.5 + 1.0)).abs() < 1e-13);
    }
}

#[test]
fn rounded_box_is_at_distance_r_from_the_inner_box() {
    for (size, radius, segments, resolution) in
        [([2.0, 1.0, 1.0], 0.2, 4, 8), ([1.0, 1.0, 1.0], 0.45, 2, 1), ([3.0, 0.5, 1.0], 0.1, 8, 3)]
    {
        let p = RoundedBoxParams { size, radius, segments, resolution };
        let g = rounded_box(&p).unwrap();
        let flat = size.map(|s| s - 2.0 * radius);
        let min_flat = flat.iter().copied().fold(f64::INFINITY, f64::min);
        let n =
            flat.map(|l| ((resolution as f64 * l / min_flat).round() as usize).max(1) + segments);
        assert_eq!((g.mesh.n_vertices(), g.mesh.n_triangles()), box_counts(n));
        check_surface(&g, 2, 0);
        assert_no_duplicate_positions(&g.mesh);
        let centre = Vec3::new(size[0], size[1], size[2]) / 2.0;
        assert_convex_outward(&g, centre);
        let step = FRAC_PI_2 / segments as f64;
        for (x, nn) in g.mesh.positions().iter().zip(g.normals.as_ref().unwrap()) {
            let q = Vec3::from_fn(|a, _| x[a].clamp(radius, size[a] - radius));
            assert!(((x - q).norm() - radius).abs() < 1e-14);
            assert!(((x - q) / radius - nn).norm() < 1e-13);
            // On an edge fillet (exactly two coordinates outside the inner box) the angle is a
            // multiple of 90° / segments.
            let out: Vec<usize> = (0..3).filter(|&a| (x[a] - q[a]).abs() > 1e-12).collect();
            if out.len() == 2 {
                let ang = (x[out[1]] - q[out[1]]).abs().atan2((x[out[0]] - q[out[0]]).abs());
                let k = ang / step;
                assert!((k - k.round()).abs() < 1e-9, "fillet angle {ang}");
            }
        }
        // Area of the rounded box: faces + cylinders + sphere.
        let [a, b, c] = flat;
        let exact =
            2.0 * (a * b + b * c + c * a) + TAU * radius * (a + b + c) + 4.0 * PI * radius * radius;
        let rel = (exact - area(&g.mesh)) / exact;
        println!(
            "rounded box {size:?} r = {radius} segments = {segments}: relative area error {rel:.2e}"
        );
        let tol = 0.4 * (PI / (2.0 * segments as f64)).powi(2);
        assert!(rel >= 0.0 && rel < tol, "area error {rel}");
    }
    // radius 0: the block.
    let sharp = rounded_box(&RoundedBoxParams {
        size: [2.0, 1.0, 1.0],
        radius: 0.0,
        segments: 3,
        resolution: 2,
    })
    .unwrap();
    let blk = block(&BlockParams { size: [2.0, 1.0, 1.0], n: [4, 2, 2] }).unwrap();
    assert_eq!(sharp.mesh, blk.mesh);
    assert!(sharp.normals.is_none());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_rounded_boxes(sx in 0.2f64..3.0, sy in 0.2f64..3.0, sz in 0.2f64..3.0, f in 0.0f64..0.49,
                            half in 1usize..5, resolution in 1usize..6) {
        let radius = f * sx.min(sy).min(sz);
        let g = rounded_box(&RoundedBoxParams { size: [sx, sy, sz], radius, segments: 2 * half, resolution }).unwrap();
        check_surface(&g, 2, 0);
    }
}

// ---------------------------------------------------------------------------------------------
// Tetrahedral solids
// ---------------------------------------------------------------------------------------------

fn check_tets(g: &GeneratedTet, volume: f64) {
    let m = &g.mesh;
    let mut total = 0.0;
    for e in 0..m.n_tets() {
        let v = m.signed_volume(e);
        assert!(v > 0.0, "tet {e} has volume {v}");
        total += v;
    }
    assert!((total - volume).abs() < 1e-12 * volume, "volume {total} vs {volume}");
    // Conforming: every face is shared by at most two tets (boundary_faces = faces used once).
    let mut faces: HashMap<[usize; 3], usize> = HashMap::new();
    for t in m.tets() {
        for f in [[t[1], t[2], t[3]], [t[0], t[2], t[3]], [t[0], t[1], t[3]], [t[0], t[1], t[2]]] {
            let mut f = f;
            f.sort_unstable();
            *faces.entry(f).or_insert(0) += 1;
        }
    }
    assert!(faces.values().all(|&c| c <= 2));
    let surface = m.surface().unwrap();
    assert_eq!(surface.n_triangles(), faces.values().filter(|&&c| c == 1).count());
    let mut on_surface = vec![false; m.n_vertices()];
    for t in surface.triangles() {
        for &v in t {
            on_surface[v] = true;
        }
    }
    assert_eq!(g.boundary, on_surface);
    // The surface is a closed, oriented genus-0 surface (unreferenced interior vertices removed
    // from the count).
    let used = on_surface.iter().filter(|&&b| b).count() as i64;
    let e = edge_counts(&surface).len() as i64;
    assert_eq!(used - e + surface.n_triangles() as i64, 2);
    assert_oriented(&surface);
    for (v, p) in m.positions().iter().enumerate() {
        assert_eq!(g.clamped[v], p.x == 0.0);
    }
}

#[test]
fn tet_box_counts_and_orientation() {
    for n in [[4, 4, 4], [1, 1, 1], [2, 3, 5]] {
        let size = [1.0, 0.5, 2.0];
        let g = tet_box(&TetBoxParams { size, n }).unwrap();
        let [a, b, c] = n;
        assert_eq!(g.mesh.n_vertices(), (a + 1) * (b + 1) * (c + 1));
        assert_eq!(g.mesh.n_tets(), 6 * a * b * c);
        check_tets(&g, 1.0);
        assert_eq!(g.clamped.iter().filter(|&&c| c).count(), (b + 1) * (c + 1));
        if b >= 2 {
            // vertex (1, 2, 1)
            let p = g.mesh.positions()[1 + (a + 1) * (2 + (b + 1))];
            assert!(
                (p - Vec3::new(1.0 / a as f64, 2.0 * 0.5 / b as f64, 2.0 / c as f64)).norm()
                    < 1e-15
            );
        }
    }
}

#[test]
fn tet_bar_is_a_centred_cantilever() {
    let p = TetBarParams::default();
    let g = tet_bar(&p).unwrap();
    assert_eq!(g.mesh.n_vertices(), 41 * 5 * 5);
    assert_eq!(g.mesh.n_tets(), 6 * 40 * 16);
    check_tets(&g, 0.01);
    assert_eq!(g.clamped.iter().filter(|&&c| c).count(), 25);
    let (lo, hi) = g.mesh.bounding_box();
    assert!((lo - Vec3::new(0.0, -0.05, -0.05)).norm() < 1e-15);
    assert!((hi - Vec3::new(1.0, 0.05, 0.05)).norm() < 1e-15);
}

#[test]
fn tet_dumbbell_default_and_thin_bar() {
    let g = tet_dumbbell(&TetDumbbellParams::default()).unwrap();
    assert_eq!(g.mesh.n_tets(), 6336);
    // vertices: two 9³ cube lattices + the bar's interior cross-sections (7 slices of 3 × 3)
    assert_eq!(g.mesh.n_vertices(), 2 * 729 + 7 * 9);
    check_tets(&g, 2.0 + 32.0 / 512.0);
    assert_eq!(g.clamped.iter().filter(|&&c| c).count(), 81);
    // A bar thinner than a cell (centred between cell centres) disappears.
    let e = tet_dumbbell(&TetDumbbellParams { bar_width: 0.1, ..Default::default() }).unwrap_err();
    assert_eq!(invalid_name(e), "bar_width");
    // An odd resolution keeps the central column for any width.
    let g =
        tet_dumbbell(&TetDumbbellParams { bar_width: 0.05, resolution: 5, ..Default::default() })
            .unwrap();
    check_tets(&g, 2.0 + 5.0 * 0.2f64.powi(3));
}

// ---------------------------------------------------------------------------------------------
// Defaults, parameter validation, quality
// ---------------------------------------------------------------------------------------------

#[test]
fn defaults_work_and_min_angles() {
    let cases: Vec<(&str, Generated)> = vec![
        ("plate", plate(&PlateParams::default()).unwrap()),
        ("bent_plate", bent_plate(&BentPlateParams::default()).unwrap()),
        (
            "bent_plate (fillet 0.1)",
            bent_plate(&BentPlateParams { fillet_radius: 0.1, ..Default::default() }).unwrap(),
        ),
        ("icosphere", icosphere(&IcosphereParams::default()).unwrap()),
        ("uv_sphere", uv_sphere(&UvSphereParams::default()).unwrap()),
        ("torus", torus(&TorusParams::default()).unwrap()),
        ("catenoid", catenoid(&CatenoidParams::default()).unwrap()),
        ("discrete_catenoid", discrete_catenoid(&DiscreteCatenoidParams::default()).unwrap()),
        ("enneper", enneper(&EnneperParams::default()).unwrap()),
        ("trinoid", trinoid(&TrinoidParams::default()).unwrap()),
        ("rounded_box", rounded_box(&RoundedBoxParams::default()).unwrap()),
        ("block", block(&BlockParams::default()).unwrap()),
    ];
    for (name, g) in &cases {
        let a = min_angle_deg(&g.mesh);
        println!(
            "{name:>24}: {:>6} vertices {:>6} triangles, min angle {a:.2}°",
            g.mesh.n_vertices(),
            g.mesh.n_triangles()
        );
        // The latitude-longitude sphere has polar fans with apex angle 360° / n_lon.
        let bound = if *name == "uv_sphere" { 10.0 } else { 15.0 };
        assert!(a > bound, "{name}: min angle {a}");
    }
    for (name, g) in [
        ("tet_box", tet_box(&TetBoxParams::default()).unwrap()),
        ("tet_bar", tet_bar(&TetBarParams::default()).unwrap()),
        ("tet_dumbbell", tet_dumbbell(&TetDumbbellParams::default()).unwrap()),
    ] {
        println!("{name:>24}: {:>6} vertices {:>6} tets", g.mesh.n_vertices(), g.mesh.n_tets());
    }
}

#[test]
fn bad_parameters_are_rejected_by_name() {
    let nan = f64::NAN;
    let cases: Vec<(&str, Result<Generated, Error>)> = vec![
        ("n", plate(&PlateParams { n: 0, ..Default::default() })),
        ("n", plate(&PlateParams { n: 5000, ..Default::default() })),
        ("jitter", plate(&PlateParams { jitter: 0.5, ..Default::default() })),
        ("jitter", plate(&PlateParams { jitter: -0.1, ..Default::default() })),
        ("size", plate(&PlateParams { size: nan, ..Default::default() })),
        ("size", plate(&PlateParams { size: -1.0, ..Default::default() })),
        ("n", bent_plate(&BentPlateParams { n: 1, ..Default::default() })),
        ("angle_deg", bent_plate(&BentPlateParams { angle_deg: 180.0, ..Default::default() })),
        ("angle_deg", bent_plate(&BentPlateParams { angle_deg: nan, ..Default::default() })),
        ("fold_index", bent_plate(&BentPlateParams { fold_index: Some(16), ..Default::default() })),
        ("fold_index", bent_plate(&BentPlateParams { fold_index: Some(0), ..Default::default() })),
        (
            "fillet_radius",
            bent_plate(&BentPlateParams { fillet_radius: -0.1, ..Default::default() }),
        ),
        (
            "fillet_radius",
            bent_plate(&BentPlateParams { fillet_radius: 2.0, ..Default::default() }),
        ),
        (
            "fillet_segments",
            bent_plate(&BentPlateParams { fillet_segments: 0, ..Default::default() }),
        ),
        ("subdivisions", icosphere(&IcosphereParams { subdivisions: 10, radius: 1.0 })),
        ("radius", icosphere(&IcosphereParams { subdivisions: 1, radius: -1.0 })),
        ("radius", icosphere(&IcosphereParams { subdivisions: 1, radius: f64::INFINITY })),
        ("n_lat", uv_sphere(&UvSphereParams { n_lat: 1, ..Default::default() })),
        ("n_lon", uv_sphere(&UvSphereParams { n_lon: 2, ..Default::default() })),
        ("radius", uv_sphere(&UvSphereParams { radius: 0.0, ..Default::default() })),
        ("n_lon", uv_sphere(&UvSphereParams { n_lon: 5000, ..Default::default() })),
        ("minor_radius", torus(&TorusParams { minor_radius: 1.0, ..Default::default() })),
        ("major_radius", torus(&TorusParams { major_radius: nan, ..Default::default() })),
        ("nu", torus(&TorusParams { nu: 2, ..Default::default() })),
        ("nv", torus(&TorusParams { nv: 100_000, ..Default::default() })),
        ("u_max", catenoid(&CatenoidParams { u_min: 1.0, u_max: 1.0, ..Default::default() })),
        ("u_min", catenoid(&CatenoidParams { u_min: nan, ..Default::default() })),
        ("u_max", catenoid(&CatenoidParams { u_max: 60.0, ..Default::default() })),
        ("nu", catenoid(&CatenoidParams { nu: 0, ..Default::default() })),
        ("nv", catenoid(&CatenoidParams { nv: 2, ..Default::default() })),
        ("k", discrete_catenoid(&DiscreteCatenoidParams { k: 2, ..Default::default() })),
        ("rings", discrete_catenoid(&DiscreteCatenoidParams { rings: 1, ..Default::default() })),
        ("delta", discrete_catenoid(&DiscreteCatenoidParams { delta: 0.0, ..Default::default() })),
        ("r", discrete_catenoid(&DiscreteCatenoidParams { r: -1.0, ..Default::default() })),
        (
            "rings",
            discrete_catenoid(&DiscreteCatenoidParams {
                rings: 4000,
                delta: 1.0,
                ..Default::default()
            }),
        ),
        ("r", enneper(&EnneperParams { r: 0.0, ..Default::default() })),
        ("n_power", enneper(&EnneperParams { n_power: 0, ..Default::default() })),
        ("nr", enneper(&EnneperParams { nr: 0, ..Default::default() })),
        ("ntheta", enneper(&EnneperParams { ntheta: 31, ..Default::default() })),
        ("rho", trinoid(&TrinoidParams { rho: 0.0, ..Default::default() })),
        ("rho", trinoid(&TrinoidParams { rho: PI / 3.0, ..Default::default() })),
        ("rho", trinoid(&TrinoidParams { rho: nan, ..Default::default() })),
        ("rho", trinoid(&TrinoidParams { rho: 1e-300, ..Default::default() })),
        ("subdivisions", trinoid(&TrinoidParams { subdivisions: 10, ..Default::default() })),
        ("radius", rounded_box(&RoundedBoxParams { radius: 0.5, ..Default::default() })),
        ("radius", rounded_box(&RoundedBoxParams { radius: -0.1, ..Default::default() })),
        ("segments", rounded_box(&RoundedBoxParams { segments: 3, ..Default::default() })),
        ("segments", rounded_box(&RoundedBoxParams { segments: 0, ..Default::default() })),
        ("resolution", rounded_box(&RoundedBoxParams { resolution: 0, ..Default::default() })),
        ("size", rounded_box(&RoundedBoxParams { size: [1.0, nan, 1.0], ..Default::default() })),
        ("size", block(&BlockParams { size: [1.0, 0.0, 1.0], ..Default::default() })),
        ("n", block(&BlockParams { n: [4, 0, 4], ..Default::default() })),
        ("n", block(&BlockParams { n: [4096, 4096, 4096], ..Default::default() })),
    ];
    for (expected, r) in cases {
        let e = match r {
            Ok(g) => panic!("`{expected}`: accepted ({} vertices)", g.mesh.n_vertices()),
            Err(e) => e,
        };
        assert!(e.to_string().contains(expected), "`{expected}`: {e}");
        assert_eq!(invalid_name(e), expected);
    }
    let tet_cases: Vec<(&str, Result<GeneratedTet, Error>)> = vec![
        ("n", tet_box(&TetBoxParams { n: [0, 1, 1], ..Default::default() })),
        ("n", tet_box(&TetBoxParams { n: [4096, 4096, 4096], ..Default::default() })),
        ("size", tet_box(&TetBoxParams { size: [1.0, -1.0, 1.0], ..Default::default() })),
        ("length", tet_bar(&TetBarParams { length: nan, ..Default::default() })),
        ("n_width", tet_bar(&TetBarParams { n_width: 0, ..Default::default() })),
        ("bar_width", tet_dumbbell(&TetDumbbellParams { bar_width: 2.0, ..Default::default() })),
        ("cube_size", tet_dumbbell(&TetDumbbellParams { cube_size: 0.0, ..Default::default() })),
        ("resolution", tet_dumbbell(&TetDumbbellParams { resolution: 0, ..Default::default() })),
        ("resolution", tet_dumbbell(&TetDumbbellParams { resolution: 4000, ..Default::default() })),
    ];
    for (expected, r) in tet_cases {
        match r {
            Ok(g) => panic!("`{expected}`: accepted ({} vertices)", g.mesh.n_vertices()),
            Err(e) => assert_eq!(invalid_name(e), expected),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Jacobi index of the minimal pieces (docs/oracles.md §3–§5), as an end-to-end check of the meshes:
// J = S − M |A|² on the interior vertices (cotan stiffness S, lumped mass M, the exact |A|² of
// the smooth surface at the vertices); the index is the number of negative eigenvalues of J.
// ---------------------------------------------------------------------------------------------

/// Index (negative eigenvalues of J) and the five lowest generalised eigenvalues of
/// `J u = λ M u` (M lumped), from the symmetric `M^(−1/2) J M^(−1/2)`.
fn jacobi_index(g: &Generated, a2: &[f64]) -> (usize, Vec<f64>) {
    let m = &g.mesh;
    let interior: Vec<usize> = (0..m.n_vertices()).filter(|&v| !g.boundary[v]).collect();
    let mut slot = vec![usize::MAX; m.n_vertices()];
    for (k, &v) in interior.iter().enumerate() {
        slot[v] = k;
    }
    let n = interior.len();
    let mut j = faer::Mat::<f64>::zeros(n, n);
    for (&(a, b), &w) in &cotan_weights(m) {
        for (p, q) in [(a, b), (b, a)] {
            if slot[p] != usize::MAX {
                j[(slot[p], slot[p])] += w;
                if slot[q] != usize::MAX {
                    j[(slot[p], slot[q])] -= w;
                }
            }
        }
    }
    for t in 0..m.n_triangles() {
        let area = 0.5 * face_normal(m, t).norm();
        for &v in &m.triangles()[t] {
            if slot[v] != usize::MAX {
                j[(slot[v], slot[v])] -= area / 3.0 * a2[v];
            }
        }
    }
    let mut mass = vec![0.0; n];
    for t in 0..m.n_triangles() {
        let area = 0.5 * face_normal(m, t).norm();
        for &v in &m.triangles()[t] {
            if slot[v] != usize::MAX {
                mass[slot[v]] += area / 3.0;
            }
        }
    }
    for p in 0..n {
        for q in 0..n {
            j[(p, q)] /= (mass[p] * mass[q]).sqrt();
        }
    }
    let mut ev = j.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    ev.sort_by(f64::total_cmp);
    let scale = ev.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let index = ev.iter().filter(|&&x| x < -1e-10 * scale).count();
    ev.truncate(5);
    (index, ev)
}

#[test]
fn catenoid_and_enneper_jacobi_index() {
    for (a, expected) in [(1.0, 0), (1.1, 0), (1.3, 1), (1.5, 1), (2.5, 1)] {
        let g =
            catenoid(&CatenoidParams { nu: 24, nv: 32, ..CatenoidParams::symmetric(a) }).unwrap();
        let a2: Vec<f64> = g.mesh.positions().iter().map(|x| 2.0 / x.z.cosh().powi(4)).collect();
        let (index, ev) = jacobi_index(&g, &a2);
        println!("catenoid a = {a}: index {index}, lowest {ev:.4?}");
        assert_eq!(index, expected, "catenoid a = {a}");
    }
    // Lowest eigenvalues against docs/oracles.md §3 (a = 1: 0.59719, 1.47096 ×2; a = 1.5: −0.38684,
    // 0.36320 ×2), on a finer mesh.
    for (a, l1, l2) in [(1.0, 0.59719, 1.47096), (1.5, -0.38684, 0.36320)] {
        let g =
            catenoid(&CatenoidParams { nu: 32, nv: 48, ..CatenoidParams::symmetric(a) }).unwrap();
        let a2: Vec<f64> = g.mesh.positions().iter().map(|x| 2.0 / x.z.cosh().powi(4)).collect();
        let (_, ev) = jacobi_index(&g, &a2);
        println!("catenoid a = {a}: lowest {ev:.5?} (oracle {l1}, {l2} ×2)");
        assert!(
            (ev[0] - l1).abs() < 0.02 && (ev[1] - l2).abs() < 0.02 && (ev[2] - l2).abs() < 0.02
        );
    }
    // |A|² = 8 n² |w|^(2n−2) / (1 + |w|^(2n))⁴, w recovered from the normal.
    for (r, n_power, expected) in [(0.9, 1, 0), (1.1, 1, 1), (1.5, 1, 1), (1.2, 2, 1), (1.45, 2, 3)]
    {
        let g = enneper(&EnneperParams { r, n_power, nr: 14, ntheta: 56 }).unwrap();
        let n = n_power as i32;
        let a2: Vec<f64> = g
            .normals
            .as_ref()
            .unwrap()
            .iter()
            .map(|nn| {
                let gm = (Complex::new(nn.x, nn.y) / (1.0 - nn.z)).norm(); // |g| = |w|ⁿ
                let w = gm.powf(1.0 / n as f64);
                8.0 * (n * n) as f64 * w.powi(2 * n - 2) / (1.0 + gm * gm).powi(4)
            })
            .collect();
        let (index, ev) = jacobi_index(&g, &a2);
        println!("enneper r = {r} n = {n_power}: index {index}, lowest {ev:.4?}");
        assert_eq!(index, expected, "enneper r = {r}, n = {n_power}");
        // Oracles §4 (n = 1): r = 0.9: 0.77734, 7.8747 ×2; r = 1.1: −0.47205, 3.8199 ×2;
        // r = 1.5: −1.07649, 1.0597 ×2.
        let oracle = match (n_power, r) {
            (1, 0.9) => Some((0.77734, 7.8747)),
            (1, 1.1) => Some((-0.47205, 3.8199)),
            (1, 1.5) => Some((-1.07649, 1.0597)),
            _ => None,
        };
        if let Some((l1, l2)) = oracle {
            let close = |x: f64, y: f64| (x - y).abs() < 0.02 + 0.01 * y.abs();
            assert!(close(ev[0], l1) && close(ev[1], l2) && close(ev[2], l2), "{ev:?}");
        }
    }
}

#[test]
fn trinoid_jacobi_index() {
    // For g = z², f = 1/(z³−1)²: |A|² = 32 |g'|² / (|f|² (1 + |g|²)⁴) = 128 |z|² |z³−1|⁴ / (1 + |z|⁴)⁴.
    for (rho, s, expected) in [(0.6, 3, 0), (0.42, 4, 1), (0.2, 3, 3)] {
        let g = trinoid(&TrinoidParams { rho, subdivisions: s }).unwrap();
        let a2: Vec<f64> = g
            .mesh
            .positions()
            .iter()
            .zip(g.normals.as_ref().unwrap())
            .map(|(x, nn)| {
                if (nn - Vec3::z()).norm() < 1e-15 {
                    return 0.0; // z = ∞
                }
                let gz = Complex::new(nn.x, nn.y) / (1.0 - nn.z);
                let z = [gz.sqrt(), -gz.sqrt()]
                    .into_iter()
                    .min_by(|a, b| {
                        (trinoid_x(*a) - x).norm().total_cmp(&(trinoid_x(*b) - x).norm())
                    })
                    .unwrap();
                let z3 = (z * z * z - 1.0).norm();
                128.0 * z.norm_sqr() * z3.powi(4) / (1.0 + z.norm_sqr().powi(2)).powi(4)
            })
            .collect();
        let (index, ev) = jacobi_index(&g, &a2);
        println!(
            "trinoid rho = {rho} s = {s} ({} vertices): index {index}, lowest {ev:.4?}",
            g.mesh.n_vertices()
        );
        assert_eq!(index, expected, "trinoid rho = {rho}");
    }
}

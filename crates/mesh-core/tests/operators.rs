//! Properties of the discrete operators over random generator parameters (proptest):
//! the invariants that every later crate relies on.

use mesh_core::generate::{
    CatenoidParams, IcosphereParams, PlateParams, TorusParams, catenoid, icosphere, plate, torus,
};
use mesh_core::geometry::{cotan_weights, total_area};
use mesh_core::mass::{consistent_mass, lumped_mass};
use mesh_core::sparse::{mul_vec, symmetry_error, to_triplets};
use mesh_core::stiffness::cotan_stiffness;
use mesh_core::{Topology, TriMesh};
use proptest::prelude::*;

/// Checks shared by every mesh: S symmetric with zero row sums, masses summing to the area,
/// consistent-mass row sums equal to the lumped masses, S's off-diagonal entries equal to −w_ij.
fn operator_invariants(m: &TriMesh) -> Result<(), TestCaseError> {
    let s = cotan_stiffness(m).unwrap();
    let scale = s.val().iter().fold(0.0f64, |a, x| a.max(x.abs()));
    // Assembly sums the same two terms in both orders: symmetric to the last bit.
    prop_assert_eq!(symmetry_error(&s), 0.0);
    let rows = mul_vec(&s, &vec![1.0; m.n_vertices()]).unwrap();
    // Each row sums ~10 terms of size ≤ scale: rounding is below 1e-13 · scale.
    prop_assert!(
        rows.iter().all(|r| r.abs() <= 1e-13 * scale),
        "row sums {:?}",
        rows.iter().fold(0.0f64, |a, r| a.max(r.abs()))
    );
    let l = lumped_mass(m);
    let area = total_area(m);
    prop_assert!((l.iter().sum::<f64>() - area).abs() <= 1e-12 * area);
    let c = consistent_mass(m).unwrap();
    let cr = mul_vec(&c, &vec![1.0; m.n_vertices()]).unwrap();
    for (a, b) in cr.iter().zip(&l) {
        prop_assert!((a - b).abs() <= 1e-14 * area);
    }
    let topo = Topology::new(m);
    let w = cotan_weights(m, &topo);
    for t in to_triplets(&s) {
        if t.row < t.col {
            let e = topo.find_edge(t.row, t.col).unwrap();
            prop_assert!((t.val + w[e]).abs() <= 1e-14 * scale);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn plate_operators(n in 2usize..24, jitter in 0.0f64..0.3, seed in any::<u64>()) {
        let g = plate(&PlateParams { n, jitter, seed, ..Default::default() }).unwrap();
        operator_invariants(&g.mesh)?;
        // Linear precision: S annihilates linear functions at interior vertices of a planar mesh.
        let s = cotan_stiffness(&g.mesh).unwrap();
        let f: Vec<f64> = g.mesh.positions().iter().map(|p| 2.0 * p.x - 3.0 * p.y + 1.0).collect();
        let y = mul_vec(&s, &f).unwrap();
        let scale = s.val().iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for (v, &b) in g.boundary.iter().enumerate() {
            if !b {
                prop_assert!(y[v].abs() <= 1e-12 * scale, "vertex {}: {}", v, y[v]);
            }
        }
    }

    #[test]
    fn torus_operators(nu in 3usize..40, nv in 3usize..30, r in 0.1f64..0.9) {
        let g = torus(&TorusParams { nu, nv, minor_radius: r, ..Default::default() }).unwrap();
        operator_invariants(&g.mesh)?;
        let t = Topology::new(&g.mesh);
        prop_assert_eq!(t.euler_characteristic(), 0);
        prop_assert_eq!(t.genus(), Some(1));
    }

    #[test]
    fn catenoid_operators(a in 0.2f64..2.5, nu in 2usize..30, nv in 3usize..40) {
        let g = catenoid(&CatenoidParams { nu, nv, ..CatenoidParams::symmetric(a) }).unwrap();
        operator_invariants(&g.mesh)?;
        let t = Topology::new(&g.mesh);
        prop_assert_eq!(t.n_boundary_loops(), 2);
        prop_assert_eq!(t.euler_characteristic(), 0);
    }
}

#[test]
fn icosphere_operators_and_topology() {
    for s in 0..5 {
        let g = icosphere(&IcosphereParams { subdivisions: s, radius: 1.0 }).unwrap();
        operator_invariants(&g.mesh).unwrap();
        let t = Topology::new(&g.mesh);
        assert_eq!(t.euler_characteristic(), 2);
        assert_eq!(t.n_vertices(), 10 * 4usize.pow(s as u32) + 2);
        // Σ valence = 2E and every face's edges are incident to it.
        let valence: usize = (0..t.n_vertices()).map(|v| t.vertex_edges(v).len()).sum();
        assert_eq!(valence, 2 * t.n_edges());
        for (f, fe) in t.face_edges().iter().enumerate() {
            for &e in fe {
                assert!(t.edge_faces(e).contains(&f));
            }
        }
    }
}

//! Properties of the index counts: agreement of the three methods, invariance under rigid motions
//! and scaling (eigenvalues scale like 1/c²), and the eigen method's values against the dense
//! spectrum.

use cmc::{IndexOptions, JACOBI_T, Method, Normals, jacobi_operator, stability_index};
use mesh_core::TriMesh;
use mesh_core::curvature::NormalWeighting;
use mesh_core::generate::{self, CatenoidParams, EnneperParams};
use mesh_core::trimesh::Vec3;
use proptest::prelude::*;

fn transformed(mesh: &TriMesh, scale: f64, angle: f64, shift: [f64; 3]) -> TriMesh {
    let (s, c) = angle.sin_cos();
    let p = mesh
        .positions()
        .iter()
        .map(|x| {
            let r = Vec3::new(c * x[0] - s * x[1], s * x[0] + c * x[1], x[2]);
            r * scale + Vec3::new(shift[0], shift[1], shift[2])
        })
        .collect();
    mesh.with_positions(p).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn index_and_scaled_eigenvalues_are_invariant_under_similarities(
        scale in 0.2f64..5.0,
        angle in 0.0f64..6.3,
        dx in -3.0f64..3.0,
        a in prop::sample::select(vec![0.9, 1.5, 2.2]),
    ) {
        let base = generate::catenoid(&CatenoidParams { nu: 12, nv: 24, ..CatenoidParams::symmetric(a) }).unwrap();
        let moved = transformed(&base.mesh, scale, angle, [dx, -dx, 0.5 * dx]);
        let opts = IndexOptions::default();
        let op0 = jacobi_operator(&base.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T).unwrap();
        let op1 = jacobi_operator(&moved, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T).unwrap();
        let d0 = stability_index(&op0, Method::Dense, &opts).unwrap();
        for method in [Method::Inertia, Method::Eigen, Method::Dense] {
            let d1 = stability_index(&op1, method, &opts).unwrap();
            prop_assert_eq!((d0.index, d0.nullity), (d1.index, d1.nullity), "{:?}", method);
            if let (Some(v0), Some(v1)) = (&d0.negative_eigenvalues, &d1.negative_eigenvalues) {
                for (x, y) in v0.iter().zip(v1) {
                    // λ(c·X) = λ(X)/c²; the solves are accurate to ~1e-12 relative.
                    prop_assert!((x / (scale * scale) - y).abs() <= 1e-9 * x.abs(), "{} vs {}", x, y);
                }
            }
        }
    }
}

#[test]
fn eigen_method_values_match_the_dense_spectrum() {
    let g = generate::enneper(&EnneperParams { r: 1.5, n_power: 2, nr: 12, ntheta: 48 }).unwrap();
    let op =
        jacobi_operator(&g.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T).unwrap();
    let opts = IndexOptions::default();
    let e = stability_index(&op, Method::Eigen, &opts).unwrap();
    let d = stability_index(&op, Method::Dense, &opts).unwrap();
    // docs/oracles.md §4: n = 2 past r₁ = 3^(1/4): index 3 (mode 0 once, m = 1 twice).
    assert_eq!(e.index, 3);
    let (ve, vd) = (e.negative_eigenvalues.unwrap(), d.negative_eigenvalues.unwrap());
    for (x, y) in ve.iter().zip(&vd) {
        // Two backward-stable solvers: agreement to ~1e-12 relative to the spectral scale.
        assert!((x - y).abs() < 1e-9 * (1.0 + y.abs()), "{x} vs {y}");
    }
    assert!((e.smallest_positive.unwrap() - d.smallest_positive.unwrap()).abs() < 1e-9);
    assert!(e.worst_residual.unwrap() < 1e-10 && d.worst_residual.unwrap() < 1e-10);
    // Eigenvectors of the negative eigenvalues come back M-orthonormal.
    let v = e.vectors.unwrap();
    for i in 0..v.ncols() {
        for j in 0..v.ncols() {
            let dot: f64 = (0..v.nrows()).map(|r| op.mass[r] * v[(r, i)] * v[(r, j)]).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((dot - want).abs() < 1e-10, "({i}, {j}): {dot}");
        }
    }
}

#[test]
fn the_lanczos_path_gives_the_lowest_ten_eigenvalues_of_the_dense_spectrum() {
    // The eigen method on its Lanczos path (forced: this size would take the dense path), with
    // its doubling shift search and block 4.
    let g = generate::enneper(&EnneperParams { r: 1.5, n_power: 2, nr: 12, ntheta: 48 }).unwrap();
    let op =
        jacobi_operator(&g.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T).unwrap();
    let opts = IndexOptions {
        eigen: eigen::EigenOptions::default().with_method(eigen::Method::Lanczos),
        ..Default::default()
    };
    let e = stability_index(&op, Method::Eigen, &opts).unwrap();
    let d = stability_index(&op, Method::Dense, &opts).unwrap();
    assert_eq!((e.index, e.nullity), (d.index, d.nullity));
    let (le, ld) = (e.lowest_eigenvalues.unwrap(), d.lowest_eigenvalues.unwrap());
    assert_eq!(le.len(), cmc::INDEX_EIGENVALUES);
    assert_eq!(ld.len(), cmc::INDEX_EIGENVALUES);
    assert!(le.windows(2).all(|w| w[0] <= w[1]), "{le:?}");
    for (x, y) in le.iter().zip(&ld) {
        // Two backward-stable solvers, as above.
        assert!((x - y).abs() < 1e-9 * (1.0 + y.abs()), "{x} vs {y}");
    }
}

#[test]
fn disagreement_is_an_error_naming_every_method() {
    let e = cmc::Error::Disagree { counts: vec![(Method::Inertia, 1, 0), (Method::Eigen, 2, 0)] };
    let msg = e.to_string();
    assert!(msg.contains("inertia gives index 1, nullity 0"), "{msg}");
    assert!(msg.contains("eigen gives index 2"), "{msg}");
}

#[test]
fn the_dense_method_refuses_large_problems() {
    let g =
        generate::catenoid(&CatenoidParams { nu: 100, nv: 100, ..CatenoidParams::symmetric(1.0) })
            .unwrap();
    let op =
        jacobi_operator(&g.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T).unwrap();
    assert!(matches!(
        stability_index(&op, Method::Dense, &IndexOptions::default()),
        Err(cmc::Error::TooLargeForDense { .. })
    ));
}

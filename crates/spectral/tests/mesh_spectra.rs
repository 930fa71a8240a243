//! Spectra of mesh operators against the oracles of docs/oracles.md §1–2.

use eigen::{EigenOptions, Method};
use mesh_core::generate::{
    BentPlateParams, IcosphereParams, PlateParams, bent_plate, icosphere, plate,
};
use spectral::operator::{OperatorKind, mesh_modes};
use spectral::{Boundary, Error};
use std::f64::consts::PI;

fn exact_plate(n: usize, k: usize) -> Vec<f64> {
    let h = 1.0 / n as f64;
    let s = |q: usize| (q as f64 * PI * h / 2.0).sin().powi(2);
    let mut v: Vec<f64> =
        (1..n).flat_map(|a| (1..n).map(move |b| 4.0 / (h * h) * (s(a) + s(b)))).collect();
    v.sort_by(f64::total_cmp);
    v.truncate(k);
    v
}

#[test]
fn plate_dirichlet_spectrum_is_exact_on_both_paths() {
    let g = plate(&PlateParams { n: 32, ..Default::default() }).unwrap();
    for method in [Method::Dense, Method::Lanczos] {
        let opts = EigenOptions::default().with_method(method);
        let m = mesh_modes(&g.mesh, OperatorKind::Laplace, Boundary::Dirichlet, 20, &opts).unwrap();
        let exact = exact_plate(32, m.values.len());
        for (a, b) in m.values.iter().zip(&exact) {
            // docs/oracles.md §1: the regular split plate's cotan spectrum is the 5-point
            // stencil's.
            assert!(((a - b) / b).abs() < 1e-9, "{method:?}: {a} vs {b}");
        }
        assert!(m.info.residuals.iter().all(|&r| r < 1e-10), "{method:?}: {:?}", m.info.residuals);
        // Dirichlet modes vanish on the boundary.
        for (v, &b) in g.boundary.iter().enumerate() {
            if b {
                assert_eq!(m.vectors[(v, 0)], 0.0);
            }
        }
    }
}

/// Number of eigenvalues within ±10 % of l(l+1) for each l (discretisation error at this
/// resolution is below 3 % for l ≤ 5; the windows do not overlap).
fn band_counts(values: &[f64], lmax: usize) -> Vec<usize> {
    (1..=lmax)
        .map(|l| {
            let c = (l * (l + 1)) as f64;
            values.iter().filter(|&&x| (x - c).abs() < 0.1 * c).count()
        })
        .collect()
}

#[test]
fn sphere_multiplicities_are_complete() {
    // Level 4: 2562 vertices, above the dense threshold, so the Lanczos path runs.
    let g = icosphere(&IcosphereParams { subdivisions: 4, radius: 1.0 }).unwrap();
    let m =
        mesh_modes(&g.mesh, OperatorKind::Laplace, Boundary::Free, 36, &EigenOptions::default())
            .unwrap();
    assert_eq!(m.info.method, Method::Lanczos);
    assert!(m.values[0].abs() < 1e-9, "{}", m.values[0]);
    assert_eq!(band_counts(&m.values, 5), vec![3, 5, 7, 9, 11], "{:?}", m.values);
    // The dense solve of the same problem agrees as a multiset.
    let d = mesh_modes(
        &g.mesh,
        OperatorKind::Laplace,
        Boundary::Free,
        36,
        &EigenOptions::default().with_method(Method::Dense),
    )
    .unwrap();
    assert_eq!(d.values.len(), m.values.len());
    for (a, b) in d.values.iter().zip(&m.values) {
        assert!((a - b).abs() < 1e-9 * a.abs().max(1.0), "{a} vs {b}");
    }
}

#[test]
fn bending_keeps_the_laplace_spectrum_and_changes_the_modified_one() {
    let flat = plate(&PlateParams { n: 24, ..Default::default() }).unwrap();
    let bent =
        bent_plate(&BentPlateParams { n: 24, angle_deg: 90.0, ..Default::default() }).unwrap();
    let opts = EigenOptions::default();
    let lf = mesh_modes(&flat.mesh, OperatorKind::Laplace, Boundary::Free, 12, &opts).unwrap();
    let lb = mesh_modes(&bent.mesh, OperatorKind::Laplace, Boundary::Free, 12, &opts).unwrap();
    for (a, b) in lf.values.iter().zip(&lb.values) {
        // docs/oracles.md §1: the fold is an isometry of the triangulation: identical to rounding.
        assert!((a - b).abs() < 1e-10 * a.abs().max(1.0), "{a} vs {b}");
    }
    let w = mesh_core::curvature::NormalWeighting::Uniform;
    let af = mesh_modes(&flat.mesh, OperatorKind::Modified(w), Boundary::Free, 12, &opts).unwrap();
    let ab = mesh_modes(&bent.mesh, OperatorKind::Modified(w), Boundary::Free, 12, &opts).unwrap();
    // On the flat plate all normals agree, so A = S.
    for (a, b) in af.values.iter().zip(&lf.values) {
        assert!((a - b).abs() < 1e-10 * a.abs().max(1.0));
    }
    let changed =
        af.values.iter().zip(&ab.values).skip(1).any(|(a, b)| (a - b).abs() > 1e-3 * a.abs());
    assert!(changed, "{:?} vs {:?}", af.values, ab.values);
}

#[test]
fn disconnected_mesh_has_one_zero_per_component() {
    let a = icosphere(&IcosphereParams { subdivisions: 2, radius: 1.0 }).unwrap().mesh;
    let (mut p, mut t) = a.clone().into_parts();
    let off = p.len();
    p.extend(a.positions().iter().map(|q| q + mesh_core::Vec3::new(5.0, 0.0, 0.0)));
    t.extend(a.triangles().iter().map(|tr| tr.map(|v| v + off)));
    let two = mesh_core::TriMesh::new(p, t).unwrap();
    let m = mesh_modes(&two, OperatorKind::Laplace, Boundary::Free, 4, &EigenOptions::default())
        .unwrap();
    let zeros = m.values.iter().filter(|x| x.abs() < 1e-9).count();
    assert_eq!(zeros, 2, "{:?}", m.values);
}

#[test]
fn dirichlet_without_interior_is_an_error() {
    let tri = mesh_core::TriMesh::new(
        vec![
            mesh_core::Vec3::new(0., 0., 0.),
            mesh_core::Vec3::new(1., 0., 0.),
            mesh_core::Vec3::new(0., 1., 0.),
        ],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let e =
        mesh_modes(&tri, OperatorKind::Laplace, Boundary::Dirichlet, 1, &EigenOptions::default())
            .unwrap_err();
    assert!(matches!(e, Error::NoInteriorVertex), "{e}");
}

#[test]
fn torus_and_jittered_plate_agree_with_dense_as_multisets() {
    use mesh_core::generate::{TorusParams, torus};
    // The torus has exact pairs (rotations about its axis); the jittered plate has obtuse
    // triangles, hence positive off-diagonal entries of S (allowed; the solver must not care).
    let t = torus(&TorusParams { nu: 48, nv: 36, ..Default::default() }).unwrap();
    let p = plate(&PlateParams { n: 40, jitter: 0.45, seed: 7, ..Default::default() }).unwrap();
    let s = mesh_core::stiffness::cotan_stiffness(&p.mesh).unwrap();
    assert!(
        mesh_core::sparse::to_triplets(&s).iter().any(|x| x.row != x.col && x.val > 0.0),
        "expected an obtuse pair"
    );
    for (mesh, b) in [(&t.mesh, Boundary::Free), (&p.mesh, Boundary::Dirichlet)] {
        let lan = mesh_modes(
            mesh,
            OperatorKind::Laplace,
            b,
            40,
            &EigenOptions::default().with_method(Method::Lanczos),
        )
        .unwrap();
        let den = mesh_modes(
            mesh,
            OperatorKind::Laplace,
            b,
            40,
            &EigenOptions::default().with_method(Method::Dense),
        )
        .unwrap();
        assert_eq!(lan.values.len(), den.values.len());
        for (a, d) in lan.values.iter().zip(&den.values) {
            assert!((a - d).abs() < 1e-9 * d.abs().max(1.0), "{a} vs {d}");
        }
    }
}

#[test]
fn eigenvalues_do_not_depend_on_the_thread_count() {
    let g = icosphere(&IcosphereParams { subdivisions: 4, radius: 1.0 }).unwrap();
    let opts = EigenOptions::default().with_method(Method::Lanczos);
    faer::set_global_parallelism(faer::Par::Seq);
    let one = mesh_modes(&g.mesh, OperatorKind::Laplace, Boundary::Free, 30, &opts).unwrap();
    faer::set_global_parallelism(faer::Par::rayon(2));
    let two = mesh_modes(&g.mesh, OperatorKind::Laplace, Boundary::Free, 30, &opts).unwrap();
    faer::set_global_parallelism(faer::Par::rayon(0));
    assert_eq!(one.values.len(), two.values.len());
    for (a, b) in one.values.iter().zip(&two.values) {
        // Dense kernels may round differently with more threads: agreement to 1e-12 relative.
        assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} vs {b}");
    }
}

#[test]
fn spectra_follow_translation_and_extreme_scales() {
    use mesh_core::generate::jittered;
    use mesh_core::{TriMesh, Vec3};
    // An irregular closed surface (a jittered icosphere, 642 vertices): the Laplacian's and
    // A's eigenvalues scale like 1/c² and do not move under translation.
    let base = icosphere(&IcosphereParams { subdivisions: 3, radius: 1.0 }).unwrap().mesh;
    let mesh = jittered(&base, 0.02, 11).unwrap();
    let moved = |c: f64, t: f64| {
        let p: Vec<Vec3> = mesh.positions().iter().map(|x| x * c + Vec3::new(t, -t, t)).collect();
        TriMesh::new(p, mesh.triangles().to_vec()).unwrap()
    };
    let opts = EigenOptions::default();
    for kind in [
        OperatorKind::Laplace,
        OperatorKind::Modified(mesh_core::curvature::NormalWeighting::Uniform),
    ] {
        let want = mesh_modes(&mesh, kind, Boundary::Free, 12, &opts).unwrap().values;
        for (c, t, tol) in [
            // Coordinates near 1e6 keep about 10 of 16 digits of the unit-size edges (ulp(1e6)
            // ≈ 1.2e-10 against edges of 0.1): 1e-7 relative leaves two decades of margin.
            (1.0, 1e6, 1e-7),
            // Pure scalings are exact up to rounding of the products: 1e-11.
            (1e-6, 0.0, 1e-11),
            (1e6, 0.0, 1e-11),
        ] {
            let got = mesh_modes(&moved(c, t), kind, Boundary::Free, 12, &opts).unwrap().values;
            assert_eq!(got.len(), want.len());
            let scale = want.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for (g, w) in got.iter().zip(&want) {
                let g = g * c * c;
                assert!((g - w).abs() <= tol * scale, "{kind:?} c = {c}, t = {t}: {g} vs {w}");
            }
        }
    }
}

#[test]
fn needle_and_sliver_triangles_agree_with_the_dense_path() {
    // A plate jittered near the limit of its generator (0.49 h): obtuse slivers whose cotan
    // weights are negative. Lanczos (shift-invert, certified) and the dense spectrum agree.
    let g = plate(&PlateParams { n: 24, jitter: 0.49, seed: 3, ..Default::default() }).unwrap();
    let s = mesh_core::stiffness::cotan_stiffness(&g.mesh).unwrap();
    let negative = (0..s.ncols())
        .flat_map(|j| s.row_idx_of_col(j).zip(s.val_of_col(j)).map(move |(i, &v)| (i, j, v)))
        .filter(|&(i, j, v)| i != j && v > 0.0)
        .count();
    assert!(negative > 0, "the jitter must make some weights negative");
    let solve = |method| {
        let opts = EigenOptions::default().with_method(method);
        mesh_modes(&g.mesh, OperatorKind::Laplace, Boundary::Dirichlet, 15, &opts).unwrap().values
    };
    let (dense, lanczos) = (solve(Method::Dense), solve(Method::Lanczos));
    assert_eq!(dense.len(), lanczos.len());
    for (a, b) in dense.iter().zip(&lanczos) {
        // Two backward-stable solvers on the same pencil: 1e-9 relative (as the plate test).
        assert!((a - b).abs() < 1e-9 * a.abs(), "{a} vs {b}");
    }
}

#[test]
fn many_tiny_components_beside_a_large_one_give_one_zero_each() {
    use mesh_core::{TriMesh, Vec3};
    // An icosphere (2562 vertices) and 30 tiny separate triangles (edges 1e-3): the free
    // Laplacian has one zero eigenvalue per component, 31 of them, a cluster far wider than the
    // block; the tiny triangles' other eigenvalues are near 1e7, far above the sphere's.
    let s = icosphere(&IcosphereParams { subdivisions: 4, radius: 1.0 }).unwrap().mesh;
    let (mut p, mut t) = s.into_parts();
    for c in 0..30 {
        let o = Vec3::new(3.0 + c as f64, 0.0, 0.0);
        let b = p.len();
        p.extend([o, o + Vec3::new(1e-3, 0.0, 0.0), o + Vec3::new(0.0, 1e-3, 0.0)]);
        t.push([b, b + 1, b + 2]);
    }
    let mesh = TriMesh::new(p, t).unwrap();
    let opts = EigenOptions::default().with_method(Method::Lanczos);
    let m = mesh_modes(&mesh, OperatorKind::Laplace, Boundary::Free, 34, &opts).unwrap();
    let zeros = m.values.iter().filter(|&&l| l.abs() < 1e-8).count();
    // The kernel: exactly the 31 components (the sphere's first non-zero eigenvalue is 2).
    assert_eq!(zeros, 31, "{:?}", &m.values[..34.min(m.values.len())]);
    // Then the sphere's l = 1 triple, near 2 (level 4: within 1 %).
    assert!(m.values[31..34].iter().all(|&l| (l - 2.0).abs() < 0.02), "{:?}", &m.values[31..34]);
}

//! n-chains: the pendulum oracles (docs/oracles.md §7), kernels, the Jacobian against finite
//! differences, derivatives of V against finite differences.

use dynamics::chain::Rod;
use dynamics::dense_modes::rod_linear_model;
use dynamics::kernel::KernelOptions;
use proptest::prelude::*;

const G: f64 = 9.81;

#[test]
fn pendulum_eigenvalue_is_g_over_l() {
    let rod = Rod::uniform(1, 2.0, 3.0, 0.0, G, false).unwrap();
    let lin = rod_linear_model(&rod, &rod.rest_state(), &KernelOptions::default()).unwrap();
    // Exact up to rounding of the dense reduction.
    assert!((lin.eigenvalues[0] - G / 2.0).abs() <= 1e-13 * G, "{:?}", lin.eigenvalues);
}

#[test]
fn double_pendulum_eigenvalues() {
    let (l, m) = (0.7, 1.3);
    let rod =
        Rod { masses: vec![0.0, m, m], ..Rod::uniform(2, 2.0 * l, m, 0.0, G, false).unwrap() };
    let lin = rod_linear_model(&rod, &rod.rest_state(), &KernelOptions::default()).unwrap();
    let s2 = 2f64.sqrt();
    let want = [G / l * (2.0 - s2), G / l * (2.0 + s2)];
    for (a, b) in lin.eigenvalues.iter().zip(want) {
        assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
    }
    assert!(lin.residuals.iter().all(|r| *r < 1e-14));
}

#[test]
fn rod_kernels() {
    // Fixed root, bending only (no gravity): the clamp f₁ = θ₁ removes the rotation: kernel 0.
    let rod = Rod::uniform(4, 4.0, 1.0, 0.5, 0.0, false).unwrap();
    let lin = rod_linear_model(&rod, &rod.rest_state(), &KernelOptions::default()).unwrap();
    assert_eq!(lin.kernel_dim, 0, "{:?}", lin.eigenvalues);
    // Free root with gravity: the two planar translations remain.
    let rod = Rod::uniform(4, 4.0, 1.0, 0.5, G, true).unwrap();
    let lin = rod_linear_model(&rod, &rod.rest_state(), &KernelOptions::default()).unwrap();
    assert_eq!(lin.kernel_dim, 2, "{:?}", lin.eigenvalues);
    // M(x_b)-orthonormal modes (Cholesky reduction: rounding-level, 1e-12).
    let m = rod.mass_matrix(&rod.rest_state()).unwrap();
    for (i, a) in lin.modes.iter().enumerate() {
        for (j, b) in lin.modes.iter().enumerate() {
            let (a, b) =
                (nalgebra::DVector::from_column_slice(a), nalgebra::DVector::from_column_slice(b));
            let d = a.dot(&(&m * &b));
            assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12, "{i} {j} {d}");
        }
    }
    // Gravity stiffens the hanging rod: every eigenvalue grows (thesis fig. 2.2).
    let a = rod_linear_model(
        &Rod::uniform(4, 4.0, 1.0, 0.5, 0.0, false).unwrap(),
        &rod.rest_state()[2..],
        &KernelOptions::default(),
    )
    .unwrap();
    let b = rod_linear_model(
        &Rod::uniform(4, 4.0, 1.0, 0.5, G, false).unwrap(),
        &rod.rest_state()[2..],
        &KernelOptions::default(),
    )
    .unwrap();
    assert!(a.eigenvalues.iter().zip(&b.eigenvalues).all(|(x, y)| y > x));
}

#[test]
fn bad_rod_parameters() {
    assert!(Rod::uniform(0, 1.0, 1.0, 0.0, G, false).is_err());
    assert!(Rod::uniform(3, 1.0, -1.0, 0.0, G, false).is_err());
    assert!(Rod::uniform(3, -1.0, 1.0, 0.0, G, false).is_err());
    let rod = Rod::uniform(3, 1.0, 1.0, 0.0, G, false).unwrap();
    assert!(rod.gradient(&[0.0; 2]).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    #[test]
    fn jacobian_and_derivatives_match_finite_differences(
        th in proptest::collection::vec(-3.0f64..3.0, 5), free in any::<bool>()
    ) {
        let mut rod = Rod::uniform(3, 2.5, 1.0, 0.8, G, free).unwrap();
        rod.lengths = vec![0.5, 1.0, 0.9];
        rod.masses = vec![0.3, 1.0, 2.0, 0.5];
        let x: Vec<f64> = th[..rod.dim()].to_vec();
        let d = rod.jacobian(&x).unwrap();
        let h = 1e-6;
        let g = rod.gradient(&x).unwrap();
        let hess = rod.hessian(&x).unwrap();
        for j in 0..x.len() {
            let (mut a, mut b) = (x.clone(), x.clone());
            a[j] += h;
            b[j] -= h;
            let (pa, pb) = (rod.points(&a), rod.points(&b));
            for i in 0..pa.len() {
                for c in 0..2 {
                    let fd = (pa[i][c] - pb[i][c]) / (2.0 * h);
                    // O(h²) truncation on O(1) lengths plus 1e-16/h rounding: ≤ 1e-9.
                    prop_assert!((fd - d[(2 * i + c, j)]).abs() < 1e-8);
                }
            }
            let gfd = (rod.value(&a).unwrap() - rod.value(&b).unwrap()) / (2.0 * h);
            // Same bound scaled by the potential (|V| ≲ 100 here).
            prop_assert!((gfd - g[j]).abs() < 1e-6);
            let (ga, gb) = (rod.gradient(&a).unwrap(), rod.gradient(&b).unwrap());
            for i in 0..x.len() {
                prop_assert!(((ga[i] - gb[i]) / (2.0 * h) - hess[(i, j)]).abs() < 1e-6);
            }
        }
        let m = rod.mass_matrix(&x).unwrap();
        prop_assert!((&m - m.transpose()).abs().max() == 0.0 || (&m - m.transpose()).abs().max() < 1e-14);
        prop_assert!(m.clone().cholesky().is_some(), "M positive definite");
    }
}

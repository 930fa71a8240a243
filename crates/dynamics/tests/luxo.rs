//! The Luxo lamp: kernel 2 (docs/oracles.md §7), the rigid-body metric against a quadrature of
//! finite-difference point Jacobians, derivatives of V against finite differences.

use dynamics::kernel::KernelOptions;
use dynamics::luxo::{Luxo, luxo_linear_model};

fn lamp() -> Luxo {
    let mut l = Luxo::standard(1.0, 2.0, 9.81).unwrap();
    // Linearly varying densities, different per link.
    l.densities = [(1.0, 2.0), (0.5, 1.5), (2.0, 1.0), (1.0, 1.0), (3.0, 0.5), (0.7, 0.9)];
    l
}

#[test]
fn kernel_is_the_two_translations() {
    let l = lamp();
    let lin = luxo_linear_model(&l, &l.rest_state(), &KernelOptions::default()).unwrap();
    assert_eq!(lin.kernel_dim, 2, "{:?}", lin.eigenvalues);
    // The kernel modes move only x₁, y₁ (the angles are untouched, to rounding). The rest state
    // of the bending is not an equilibrium under gravity, so K may also have negative values.
    let scale = lin.eigenvalues.iter().fold(0.0f64, |a, l| a.max(l.abs()));
    let kernel: Vec<_> =
        lin.modes.iter().zip(&lin.eigenvalues).filter(|(_, l)| l.abs() <= 1e-9 * scale).collect();
    assert_eq!(kernel.len(), 2);
    for (phi, _) in kernel {
        assert!(phi[2..].iter().all(|v| v.abs() < 1e-10), "{phi:?}");
    }
    assert!(lin.residuals.iter().all(|r| *r < 1e-13));
}

#[test]
fn metric_matches_quadrature_of_point_velocities() {
    let l = lamp();
    let x = [0.3, -0.2, 1.1, 0.2, 1.7, -0.5];
    let m = l.mass_matrix(&x).unwrap();
    // T = ½ ∫ ρ |ṗ(r)|² dr per link; ρ linear × |ṗ|² quadratic in r: 2-point Gauss is exact.
    let h = 1e-6;
    let point = |x: &[f64], i: usize, r: f64| {
        let (p, th) = l.frames(x)[i];
        [p[0] + r * th.cos(), p[1] + r * th.sin()]
    };
    let mut mq = nalgebra::DMatrix::<f64>::zeros(6, 6);
    for i in 0..6 {
        let len = l.lengths[i];
        let (ra, rb) = l.densities[i];
        for s in [-1.0, 1.0] {
            let r = 0.5 * len * (1.0 + s / 3f64.sqrt());
            let rho = ra + r / len * (rb - ra);
            let d = nalgebra::DMatrix::from_fn(2, 6, |c, j| {
                let (mut a, mut b) = (x.to_vec(), x.to_vec());
                a[j] += h;
                b[j] -= h;
                (point(&a, i, r)[c] - point(&b, i, r)[c]) / (2.0 * h)
            });
            mq += d.transpose() * &d * (0.5 * len * rho);
        }
    }
    // Central differences, h = 1e-6: errors ≈ 1e-10 on O(1) entries.
    let err = (&m - &mq).abs().max();
    assert!(err < 1e-8, "metric differs by {err:e}");
    assert_eq!((&m - m.transpose()).abs().max(), 0.0, "symmetrised");
    assert!(m.clone().cholesky().is_some());
}

#[test]
fn derivatives_match_finite_differences() {
    let l = lamp();
    let x = [0.1, 0.4, 0.9, 0.3, 1.2, -0.1];
    let (g, hess) = l.derivatives(&x).unwrap();
    let h = 1e-5;
    for j in 0..6 {
        let (mut a, mut b) = (x.to_vec(), x.to_vec());
        a[j] += h;
        b[j] -= h;
        let fd = (l.potential(&a) - l.potential(&b)) / (2.0 * h);
        // O(h²) ≈ 1e-10 times third derivatives of size ≲ 100.
        assert!((fd - g[j]).abs() < 1e-7, "{fd} vs {}", g[j]);
        let (ga, _) = l.derivatives(&a).unwrap();
        let (gb, _) = l.derivatives(&b).unwrap();
        for i in 0..6 {
            assert!(((ga[i] - gb[i]) / (2.0 * h) - hess[(i, j)]).abs() < 1e-7);
        }
    }
    assert!(Luxo { densities: [(0.0, 1.0); 6], ..l.clone() }.validate().is_err());
}

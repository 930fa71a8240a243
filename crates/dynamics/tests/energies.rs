//! Derivatives of the deformation energies: gradients and Hessians against central finite
//! differences on random states, symmetry, the Lemma 1 rest path, StVK against linear elasticity.

mod common;

use common::*;
use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use dynamics::stvk::{Material, StvkParams, linear_elasticity_stiffness};
use mesh_core::generate::{self, IcosphereParams, TetBoxParams};
use mesh_core::sparse::symmetry_error;
use proptest::prelude::*;

fn sphere() -> mesh_core::TriMesh {
    generate::icosphere(&IcosphereParams { subdivisions: 1, radius: 1.0 }).unwrap().mesh
}

fn cube() -> mesh_core::TetMesh {
    generate::tet_box(&TetBoxParams { size: [1.0, 0.7, 0.5], n: [2, 1, 1] }).unwrap().mesh
}

const STVK: StvkParams =
    StvkParams { material: Material::Young { young: 10.0, poisson: 0.3 }, density: 2.0 };
const SHELL: ShellParams = ShellParams { bending: 0.5, stretch: 3.0, density: 1.5 };

/// Rest state plus a deterministic perturbation of relative size `amp` driven by `seed`.
fn perturbed(rest: &[f64], seed: u64, amp: f64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    rest.iter()
        .map(|&v| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            v + amp * (((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5)
        })
        .collect()
}

fn check_derivatives(model: &MeshModel, x: &[f64]) {
    let p = &model.potential;
    let g = p.gradient(x).unwrap();
    let gfd = fd_gradient(p, x, 1e-6);
    let gs = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let ge = g.iter().zip(&gfd).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // Central differences with h = 1e-6 on O(1) energies: truncation O(h²) ≈ 1e-12 and rounding
    // ≈ 1e-16/h ≈ 1e-10 relative; 1e-7 leaves three orders of margin.
    assert!(ge <= 1e-7 * gs, "gradient error {ge:e} (scale {gs:e})");
    let h = p.hessian(x).unwrap();
    assert_eq!(symmetry_error(&h), 0.0, "Hessian assembled symmetric by construction");
    let hd = dense(&h);
    let hfd = fd_hessian(p, x, 1e-5);
    let he = max_diff(&hd, &hfd);
    // Differences of exact gradients, h = 1e-5: O(h²) truncation ≈ 1e-10 · third derivatives,
    // rounding ≈ 1e-16 · |g| / h ≈ 1e-11; 1e-6 relative is safe and still catches any wrong term.
    assert!(he <= 1e-6 * max_abs(&hd), "Hessian error {he:e} (scale {:e})", max_abs(&hd));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4))]

    #[test]
    fn shell_derivatives_match_finite_differences(seed in 0u64..1000, amp in 0.01f64..0.2, mesh_seed in 0u64..1000) {
        // A random rest mesh: the icosphere with jittered vertices (10% of the radius).
        let s = sphere();
        let p = perturbed(&dynamics::shell::flatten(s.positions()), mesh_seed, 0.1);
        let pts = p.chunks(3).map(|c| mesh_core::Vec3::new(c[0], c[1], c[2])).collect();
        let m = MeshModel::shell(&s.with_positions(pts).unwrap(), &SHELL, 9.81).unwrap();
        check_derivatives(&m, &perturbed(&m.rest, seed, amp));
    }

    #[test]
    fn stvk_derivatives_match_finite_differences(seed in 0u64..1000, amp in 0.01f64..0.2, mesh_seed in 0u64..1000) {
        // A random rest mesh: the box with vertices jittered by ±0.01 (2% of the 0.5 cell size: no inversion).
        let (pos, tets) = cube().into_parts();
        let p = perturbed(&dynamics::shell::flatten(&pos), mesh_seed, 0.02);
        let pts = p.chunks(3).map(|c| mesh_core::Vec3::new(c[0], c[1], c[2])).collect();
        let m = MeshModel::stvk(&mesh_core::TetMesh::new(pts, tets).unwrap(), &STVK, 9.81).unwrap();
        check_derivatives(&m, &perturbed(&m.rest, seed, amp));
    }
}

#[test]
fn lemma1_rest_hessian_equals_full_hessian() {
    for m in [
        MeshModel::shell(&sphere(), &SHELL, 1.0).unwrap(),
        MeshModel::stvk(&cube(), &STVK, 1.0).unwrap(),
    ] {
        let full = dense(&m.potential.hessian(&m.rest).unwrap());
        let rest = dense(&m.potential.rest_hessian().unwrap());
        // The full Hessian adds Σ ω (f − f̄) ∂²f, which vanishes up to rounding of f − f̄ (≈1e-16).
        let e = max_diff(&full, &rest);
        assert!(e <= 1e-12 * max_abs(&full), "rest path differs by {e:e}");
        assert_eq!(symmetry_error(&m.potential.rest_hessian().unwrap()), 0.0);
    }
}

#[test]
fn rest_gradient_and_hessian_in_one_pass_equal_the_separate_ones_bit_for_bit() {
    for m in [
        MeshModel::shell(&sphere(), &SHELL, 9.81).unwrap(),
        MeshModel::stvk(&cube(), &STVK, 9.81).unwrap(),
    ] {
        let (g, k) = m.potential.rest_gradient_and_hessian(&m.rest).unwrap();
        assert_eq!(g, m.potential.gradient(&m.rest).unwrap());
        let separate = m.potential.rest_hessian().unwrap();
        assert_eq!(k.col_ptr(), separate.col_ptr());
        assert_eq!(k.row_idx(), separate.row_idx());
        assert_eq!(k.val(), separate.val());
    }
}

#[test]
fn stvk_rest_hessian_is_linear_elasticity() {
    let mesh =
        generate::tet_box(&TetBoxParams { size: [1.0, 2.0, 0.5], n: [2, 2, 1] }).unwrap().mesh;
    let mat = Material::Lame { lambda: 3.0, mu: 1.7 };
    let m = MeshModel::stvk(&mesh, &StvkParams { material: mat, density: 1.0 }, 0.0).unwrap();
    let k = dense(&m.potential.rest_hessian().unwrap());
    let lin = dense(&linear_elasticity_stiffness(&mesh, &mat).unwrap());
    // Two independent assemblies of the same bilinear form: agreement to rounding.
    assert!(max_diff(&k, &lin) <= 1e-12 * max_abs(&lin), "{:e}", max_diff(&k, &lin));
}

#[test]
fn gravity_gradient_is_weight() {
    let m = MeshModel::stvk(&cube(), &STVK, 9.81).unwrap();
    let g = m.potential.gradient(&m.rest).unwrap();
    // At rest the elastic gradient vanishes; dV/dy summed over vertices is the total weight m g.
    let total_mass: f64 = m.mass.iter().step_by(3).sum();
    let fy: f64 = g.iter().skip(1).step_by(3).sum();
    assert!((fy - total_mass * 9.81).abs() <= 1e-12 * total_mass * 9.81);
    assert!(g.iter().step_by(3).all(|v| v.abs() <= 1e-12));
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let m = MeshModel::shell(&sphere(), &SHELL, 1.0).unwrap();
    let x = perturbed(&m.rest, 7, 0.1);
    let a = m.potential.hessian(&x).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let b = pool.install(|| m.potential.hessian(&x).unwrap());
    let key = |s: &mesh_core::sparse::SparseMatrix| {
        s.val().iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(key(&a), key(&b));
}

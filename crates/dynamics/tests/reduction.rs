//! Algorithm 2: poses lie in the reduced space, the basis is M-orthonormal, reduced eigenvalues
//! bound the full ones from above (Rayleigh–Ritz), bad poses are rejected.

use dynamics::Error;
use dynamics::constraints::Subspace;
use dynamics::linear::{LinearOptions, linearise};
use dynamics::model::MeshModel;
use dynamics::reduction::{ReductionOptions, reduced_space};
use dynamics::shell::{ShellParams, flatten};
use mesh_core::generate::{self, IcosphereParams};
use mesh_core::{TriMesh, Vec3};

fn mesh() -> TriMesh {
    generate::icosphere(&IcosphereParams { subdivisions: 2, radius: 1.0 }).unwrap().mesh
}

/// Smooth poses: a bend, a squash and a twist of the sphere.
fn poses(m: &TriMesh) -> Vec<Vec<f64>> {
    let f: [fn(&Vec3) -> Vec3; 3] = [
        |p| Vec3::new(p.x, p.y + 0.2 * p.x * p.x, p.z),
        |p| Vec3::new(1.1 * p.x, 0.8 * p.y, p.z),
        |p| {
            let a = 0.3 * p.y;
            Vec3::new(p.x * a.cos() - p.z * a.sin(), p.y, p.x * a.sin() + p.z * a.cos())
        },
    ];
    f.iter().map(|g| flatten(&m.positions().iter().map(g).collect::<Vec<_>>())).collect()
}

const P: ShellParams = ShellParams { bending: 1.0, stretch: 10.0, density: 1.0 };

#[test]
fn algorithm2_span_orthonormality_and_rayleigh_ritz() {
    let m = mesh();
    let model = MeshModel::shell(&m, &P, 0.0).unwrap();
    let sub = Subspace::full(model.n_vertices(), 3).unwrap();
    let opts = LinearOptions { k: 10, ..Default::default() };
    let ps = poses(&m);
    let space = reduced_space(
        &ps,
        &model.rest,
        &model.mass,
        |_, x| {
            let pts: Vec<Vec3> = x.chunks(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
            let at = MeshModel::shell(&m.with_positions(pts)?, &P, 0.0)?;
            Ok(linearise(&at, &at.rest, &sub, &opts)?.modes)
        },
        &ReductionOptions::default(),
    )
    .unwrap();
    assert!(space.dim() <= space.collected && space.dim() >= 3);
    // M-orthonormal basis (thin SVD of unit columns: orthonormal to ~1e-14; 1e-11 margin).
    for a in 0..space.dim() {
        for b in 0..=a {
            let d: f64 = (0..model.mass.len())
                .map(|i| space.basis[a][i] * model.mass[i] * space.basis[b][i])
                .sum();
            assert!((d - if a == b { 1.0 } else { 0.0 }).abs() < 1e-11);
        }
    }
    // Poses exactly in the affine space: x_i = x_b + V q_i up to rounding.
    for x in &ps {
        let q = space.coordinates(x, &model.mass);
        let y = space.state(&q);
        let err = x.iter().zip(&y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "pose off the reduced space by {err:e}");
    }
    // Rayleigh–Ritz: λ_i(reduced) ≥ λ_i(full) for i < d̄.
    let k = model.potential.rest_hessian().unwrap();
    let g = model.potential.gradient(&model.rest).unwrap();
    let red = space.project(&k, &model.mass, &g).unwrap();
    let full = linearise(
        &model,
        &model.rest,
        &sub,
        &LinearOptions { k: space.dim(), ..Default::default() },
    )
    .unwrap();
    let scale = full.eigenvalues.iter().fold(1.0f64, |a, l| a.max(l.abs()));
    for (i, (r, f)) in red.eigenvalues.iter().zip(&full.eigenvalues).enumerate() {
        // Kernel values are ±1e-12 noise on both sides: allow 1e-9 of the largest eigenvalue.
        assert!(*r >= f - 1e-9 * scale, "pair {i}: reduced {r} below full {f}");
    }
    // Symmetric reduced operators.
    let d = space.dim();
    for a in 0..d {
        for b in 0..d {
            assert_eq!(red.stiffness[a * d + b], red.stiffness[b * d + a]);
        }
    }
}

#[test]
fn mismatched_pose_is_rejected() {
    let m = mesh();
    let model = MeshModel::shell(&m, &P, 0.0).unwrap();
    let bad = vec![vec![0.0; model.rest.len() - 3]];
    let r = reduced_space(
        &bad,
        &model.rest,
        &model.mass,
        |_, _| Ok(vec![]),
        &ReductionOptions::default(),
    );
    assert!(matches!(r, Err(Error::Shape { .. })));
}

#[test]
fn dense_metric_of_a_chain_is_orthonormal_and_keeps_the_poses() {
    use dynamics::chain::Rod;
    use dynamics::reduction::{Metric, reduced_space_with_metric};
    // A fixed-root 6-chain: M(x) = DᵀND is dense (every angle moves all later points).
    let rod = Rod::uniform(6, 3.0, 1.0, 1.0, 9.81, false).unwrap();
    let base = rod.rest_state();
    let m = rod.mass_matrix(&base).unwrap();
    let ps: Vec<Vec<f64>> = (0..2)
        .map(|k| {
            base.iter().enumerate().map(|(i, a)| a + 0.2 * ((3 * k + i) as f64).sin()).collect()
        })
        .collect();
    // Unit directions stand in for the modes (the orthonormalisation is tested): e₀, e₁ for
    // pose 0; e₂, e₃ and the dependent e₀ + e₁ for pose 1.
    let unit = |c: usize| -> Vec<f64> { (0..6).map(|i| if i == c { 1.0 } else { 0.0 }).collect() };
    let extra = |i: usize| -> Vec<Vec<f64>> {
        if i == 0 {
            vec![unit(0), unit(1)]
        } else {
            let mut d = unit(0);
            d[1] = 1.0;
            vec![unit(2), unit(3), d]
        }
    };
    let space = reduced_space_with_metric(
        &ps,
        &base,
        Metric::Dense(&m),
        |i, _| Ok(extra(i)),
        &ReductionOptions::default(),
    )
    .unwrap();
    // Seven directions of rank 6: the dependency is a singular value at rounding level
    // (below the rank tolerance 1e-8 σ₁).
    assert_eq!(space.collected, 7);
    assert_eq!(space.dim(), 6, "singular values {:?}", space.singular_values);
    let mv = |v: &[f64]| -> Vec<f64> {
        (0..6).map(|i| (0..6).map(|j| m[(i, j)] * v[j]).sum()).collect()
    };
    // VᵀMV = I: the Cholesky factor and the SVD are backward stable, M has condition ~10³;
    // measured ~1e-15, bound 1e-12.
    for a in 0..space.dim() {
        let ma = mv(&space.basis[a]);
        for b in 0..=a {
            let d: f64 = ma.iter().zip(&space.basis[b]).map(|(x, y)| x * y).sum();
            assert!((d - if a == b { 1.0 } else { 0.0 }).abs() < 1e-12, "({a}, {b}): {d}");
        }
    }
    // Every pose is x_b + V Vᵀ M (x − x_b) to rounding.
    for x in &ps {
        let dx: Vec<f64> = x.iter().zip(&base).map(|(a, b)| a - b).collect();
        let mdx = mv(&dx);
        let q: Vec<f64> =
            space.basis.iter().map(|v| v.iter().zip(&mdx).map(|(a, b)| a * b).sum()).collect();
        let y = space.state(&q);
        let err = x.iter().zip(&y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "pose off the reduced space by {err:e}");
    }
    // M_r of the dense projection is the identity too.
    let k = nalgebra::DMatrix::<f64>::identity(6, 6);
    let ks = {
        let t: Vec<_> = (0..6).map(|i| faer::sparse::Triplet::new(i, i, k[(i, i)])).collect();
        mesh_core::sparse::from_triplets(6, 6, &t).unwrap()
    };
    let red = space.project_with_metric(&ks, Metric::Dense(&m), &[0.0; 6]).unwrap();
    for a in 0..6 {
        for b in 0..6 {
            let want = if a == b { 1.0 } else { 0.0 };
            assert!((red.mass[a * 6 + b] - want).abs() < 1e-12);
        }
    }
    // A metric that is not positive definite is a typed error.
    let bad = -m.clone();
    let r = reduced_space_with_metric(
        &ps,
        &base,
        Metric::Dense(&bad),
        |_, _| Ok(vec![]),
        &ReductionOptions::default(),
    );
    assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
}

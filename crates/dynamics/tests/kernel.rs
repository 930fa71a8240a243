//! The kernel decision by relative gap (dynamics::kernel) on a strongly graded closed shell, and
//! gravity as an acceleration vector.

use dynamics::constraints::Subspace;
use dynamics::kernel::{KernelOptions, confirm_by_inertia, kernel_dim, spectral_scale};
use dynamics::linear::{LinearOptions, linearise};
use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use dynamics::stvk::{Material, StvkParams};
use eigen::Mass;
use mesh_core::generate::{self, IcosphereParams, TetBoxParams};
use mesh_core::{TriMesh, Vec3};

/// An icosphere whose polar angle is remapped `θ → π (θ/π)^p`: triangles near the north pole
/// shrink by many orders of magnitude while the surface stays closed and embedded.
fn graded_sphere(p: f64) -> TriMesh {
    let m = generate::icosphere(&IcosphereParams { subdivisions: 2, radius: 1.0 }).unwrap().mesh;
    let pts: Vec<Vec3> = m
        .positions()
        .iter()
        .map(|q| {
            let u = q.normalize();
            let theta = u.z.clamp(-1.0, 1.0).acos();
            let phi = u.y.atan2(u.x);
            let t = std::f64::consts::PI * (theta / std::f64::consts::PI).powf(p);
            Vec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos())
        })
        .collect();
    m.with_positions(pts).unwrap()
}

fn area_span(m: &TriMesh) -> f64 {
    let areas: Vec<f64> = (0..m.n_triangles())
        .map(|t| {
            let [a, b, c] = m.corners(t);
            0.5 * (b - a).cross(&(c - a)).norm()
        })
        .collect();
    let (lo, hi) = areas.iter().fold((f64::MAX, 0.0f64), |(l, h), &a| (l.min(a), h.max(a)));
    hi / lo
}

#[test]
fn graded_free_shell_has_six_rigid_modes_by_gap_and_inertia() {
    let mesh = graded_sphere(3.5);
    let span = area_span(&mesh);
    assert!(span >= 1e6, "triangle areas span only {span:e}");
    let p = ShellParams { bending: 1.0, stretch: 100.0, density: 1.0 };
    let model = MeshModel::shell(&mesh, &p, 0.0).unwrap();
    let sub = Subspace::full(model.n_vertices(), 3).unwrap();
    let lin = linearise(&model, &model.rest, &sub, &LinearOptions { k: 16, ..Default::default() })
        .unwrap();
    let k = model.potential.rest_hessian().unwrap();
    let m = Mass::Diagonal(&model.mass);
    let s = spectral_scale(&k, &m);
    let d = kernel_dim(&lin.eigenvalues, s, &KernelOptions::default()).unwrap();
    // A free closed shell: three translations and three rotations (docs/dynamics.md). Measured:
    // areas span 1.3e6, noise 5.6e-5, first elastic value 123 (gap 2.2e6).
    assert_eq!(d.dim, 6, "values {:?}, scale {s:e}", &lin.eigenvalues[..8]);
    assert!(d.gap >= 1e3, "gap {:e}", d.gap);
    // `modal vib`'s code path (dynamics::linear) decides the same way.
    assert_eq!(lin.kernel_dim, 6, "values {:?}", &lin.eigenvalues[..8]);
    // The absolute threshold it used before, |λ| ≤ 1e-9 · max K_ii/M_ii, counts every one of
    // the 16 computed values as kernel here (the scale is set by the tiny polar triangles).
    let old = lin.eigenvalues.iter().filter(|l| l.abs() <= 1e-9 * s).count();
    assert!(old > 6, "the old threshold would count {old}");
    // Independent check: Sylvester inertia at a shift inside the gap.
    assert_eq!(confirm_by_inertia(&k, &m, &d).unwrap(), Some(6));
}

#[test]
fn too_few_pairs_on_a_free_body_are_extended_until_the_gap_shows() {
    // k = 4 < 6 on a free sphere: every computed value is noise, so `linearise` asks for more
    // pairs until one is above the cap, decides the kernel there and returns the first four.
    let mesh = graded_sphere(3.5);
    let p = ShellParams { bending: 1.0, stretch: 100.0, density: 1.0 };
    let model = MeshModel::shell(&mesh, &p, 0.0).unwrap();
    let sub = Subspace::full(model.n_vertices(), 3).unwrap();
    let lin = linearise(&model, &model.rest, &sub, &LinearOptions { k: 4, ..Default::default() })
        .unwrap();
    assert_eq!(lin.kernel_dim, 6, "{:?}", lin.eigenvalues);
    assert!(lin.eigenvalues.len() < 6 && lin.modes.len() == lin.eigenvalues.len());
    // Without the extension (the per-pose modes of Algorithm 2) the same pairs come back and
    // every one of them counts as kernel: a lower bound.
    let o = LinearOptions { k: 4, kernel_extend: false, ..Default::default() };
    let short = linearise(&model, &model.rest, &sub, &o).unwrap();
    assert_eq!(short.kernel_dim, short.eigenvalues.len());
    assert_eq!(short.eigenvalues.len(), lin.eigenvalues.len());
}

#[test]
fn clamped_solid_has_no_kernel() {
    let g = generate::tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [2, 2, 2] }).unwrap();
    let p = StvkParams { material: Material::Young { young: 1e3, poisson: 0.3 }, density: 1.0 };
    let model = MeshModel::stvk(&g.mesh, &p, 0.0).unwrap();
    let mut c = dynamics::constraints::Constraints::new(model.n_vertices(), 3);
    for (v, q) in g.mesh.positions().iter().enumerate() {
        if q.x == 0.0 {
            c.fix_point(v).unwrap();
        }
    }
    let sub = c.subspace().unwrap();
    let lin = linearise(&model, &model.rest, &sub, &LinearOptions { k: 8, ..Default::default() })
        .unwrap();
    let kc = sub.project(&model.potential.rest_hessian().unwrap()).unwrap();
    let mc = sub.project_diagonal(&model.mass).unwrap();
    let s = spectral_scale(&kc, &Mass::Diagonal(&mc));
    assert_eq!(kernel_dim(&lin.eigenvalues, s, &KernelOptions::default()).unwrap().dim, 0);
    assert_eq!(lin.kernel_dim, 0);
}

#[test]
fn gravity_vector_matches_the_scalar_form_and_any_direction() {
    let g = generate::tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [1, 1, 1] }).unwrap();
    let p = StvkParams { material: Material::Young { young: 1e3, poisson: 0.3 }, density: 2.0 };
    let a = MeshModel::stvk(&g.mesh, &p, 9.81).unwrap();
    let b = MeshModel::stvk_with_gravity(&g.mesh, &p, [0.0, -9.81, 0.0]).unwrap();
    // −y with g = 9.81 is the same external term, bit for bit (m · g · (−1) = m · (−9.81)).
    assert_eq!(a.potential.external(), b.potential.external());
    let c = MeshModel::stvk_with_gravity(&g.mesh, &p, [1.0, 2.0, -3.0]).unwrap();
    let gr = c.potential.gradient(&c.rest).unwrap();
    let total: f64 = c.mass.iter().step_by(3).sum();
    for (d, acc) in [1.0, 2.0, -3.0].iter().enumerate() {
        // dV/dx_d summed over vertices is −(total mass) a_d; the elastic part vanishes at rest.
        let f: f64 = gr.iter().skip(d).step_by(3).sum();
        assert!((f + total * acc).abs() <= 1e-12 * total * 3.0, "axis {d}: {f}");
    }
    let z = MeshModel::stvk_with_gravity(&g.mesh, &p, [0.0; 3]).unwrap();
    assert!(z.potential.external().iter().all(|&e| e == 0.0));
    assert!(MeshModel::stvk_with_gravity(&g.mesh, &p, [f64::NAN, 0.0, 0.0]).is_err());
    let s = generate::icosphere(&IcosphereParams { subdivisions: 1, radius: 1.0 }).unwrap().mesh;
    let sp = ShellParams { bending: 1.0, stretch: 10.0, density: 1.0 };
    let a = MeshModel::shell(&s, &sp, 2.0).unwrap();
    let b = MeshModel::shell_with_gravity(&s, &sp, [0.0, -2.0, 0.0]).unwrap();
    assert_eq!(a.potential.external(), b.potential.external());
}

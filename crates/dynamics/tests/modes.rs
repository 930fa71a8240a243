//! Vibration modes: kernel dimensions, constraints, typed errors, serde round trip.

use dynamics::Error;
use dynamics::constraints::{Constraints, Subspace};
use dynamics::linear::{LinearOptions, linearise};
use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use dynamics::stvk::{Material, StvkParams};
use mesh_core::generate::{self, IcosphereParams, TetBarParams, TetBoxParams};

const STVK: StvkParams =
    StvkParams { material: Material::Young { young: 100.0, poisson: 0.3 }, density: 1.0 };

fn opts(k: usize) -> LinearOptions {
    LinearOptions { k, ..Default::default() }
}

#[test]
fn free_shell_has_six_rigid_modes() {
    let mesh = generate::icosphere(&IcosphereParams { subdivisions: 2, radius: 1.0 }).unwrap().mesh;
    let m = MeshModel::shell(&mesh, &ShellParams::default(), 0.0).unwrap();
    let sub = Subspace::full(m.n_vertices(), 3).unwrap();
    let lin = linearise(&m, &m.rest, &sub, &opts(10)).unwrap();
    assert_eq!(lin.kernel_dim, 6, "{:?}", &lin.eigenvalues[..8]);
    assert!(lin.eigenvalues[6] > 1e-3, "first elastic mode clearly non-zero");
    // M-orthonormal modes: φᵢᵀ M φⱼ = δᵢⱼ to solver accuracy (1e-10, the solver's own bound).
    for i in 0..lin.modes.len() {
        for j in 0..=i {
            let d: f64 =
                (0..lin.n_full).map(|a| lin.modes[i][a] * m.mass[a] * lin.modes[j][a]).sum();
            assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-10);
        }
    }
}

#[test]
fn free_stvk_has_six_rigid_modes() {
    let mesh =
        generate::tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [3, 3, 3] }).unwrap().mesh;
    let m = MeshModel::stvk(&mesh, &STVK, 9.81).unwrap();
    let lin =
        linearise(&m, &m.rest, &Subspace::full(m.n_vertices(), 3).unwrap(), &opts(10)).unwrap();
    assert_eq!(lin.kernel_dim, 6, "{:?}", &lin.eigenvalues[..8]);
    // Gravity enters G only: g = ΦᵀG is the weight projected on the modes; for the rigid
    // y-translation mode (a multiple of e_y) |g| = total weight / sqrt(total mass).
    let gmax = lin.modal_gradient[..6].iter().fold(0.0f64, |a, g| a.max(g.abs()));
    let total: f64 = m.mass.iter().step_by(3).sum();
    assert!(gmax <= 9.81 * total.sqrt() * (1.0 + 1e-9));
}

#[test]
fn tetrahedra_of_both_orientations_give_the_same_modes() {
    // A clamped bar, then the same bar with every other tetrahedron's vertex order reversed
    // (as Kuhn-split files write them): the rest orientation is a convention, so the modes
    // agree to rounding.
    let bar = generate::tet_bar(&TetBarParams {
        n_length: 6,
        n_width: 1,
        n_height: 1,
        ..Default::default()
    })
    .unwrap();
    let (p, t) = bar.mesh.clone().into_parts();
    let mixed: Vec<[usize; 4]> = t
        .iter()
        .enumerate()
        .map(|(e, &x)| if e % 2 == 0 { [x[0], x[1], x[3], x[2]] } else { x })
        .collect();
    let mixed = mesh_core::TetMesh::new(p.clone(), mixed).unwrap();
    assert!((0..mixed.n_tets()).any(|e| mixed.signed_volume(e) < 0.0));
    assert!((0..mixed.n_tets()).any(|e| mixed.signed_volume(e) > 0.0));
    let modes = |mesh: &mesh_core::TetMesh| {
        let m = MeshModel::stvk(mesh, &STVK, 0.0).unwrap();
        let mut c = Constraints::new(m.n_vertices(), 3);
        for (v, x) in p.iter().enumerate() {
            if x.x.abs() < 1e-12 {
                c.fix_point(v).unwrap();
            }
        }
        linearise(&m, &m.rest, &c.subspace().unwrap(), &opts(8)).unwrap()
    };
    let (a, b) = (modes(&bar.mesh), modes(&mixed));
    assert_eq!(a.eigenvalues.len(), b.eigenvalues.len());
    for (x, y) in a.eigenvalues.iter().zip(&b.eigenvalues) {
        // The same matrices up to the summation order of the element terms: 1e-10 relative.
        assert!((x - y).abs() <= 1e-10 * x.abs().max(1.0), "{x} vs {y}");
    }
    // Read from a file, the mixed bar comes back with every volume positive and says how many
    // it turned.
    let mut tets = mixed.tets().to_vec();
    let flipped = mesh_core::tetmesh::orient_positive(&p, &mut tets);
    assert_eq!(flipped, mixed.n_tets().div_ceil(2));
    let fixed = mesh_core::TetMesh::new(p.clone(), tets).unwrap();
    assert!((0..fixed.n_tets()).all(|e| fixed.signed_volume(e) > 0.0));
}

#[test]
fn clamped_bar_has_no_kernel_and_sliding_keeps_one_translation() {
    let bar = generate::tet_bar(&TetBarParams {
        n_length: 8,
        n_width: 1,
        n_height: 1,
        ..Default::default()
    })
    .unwrap();
    let m = MeshModel::stvk(&bar.mesh, &STVK, 0.0).unwrap();
    let mut c = Constraints::new(m.n_vertices(), 3);
    for (v, &cl) in bar.clamped.iter().enumerate() {
        if cl {
            c.fix_point(v).unwrap();
        }
    }
    let lin = linearise(&m, &m.rest, &c.subspace().unwrap(), &opts(4)).unwrap();
    assert_eq!(lin.kernel_dim, 0);
    assert_eq!(lin.dofs, m.rest.len() - 3 * bar.clamped.iter().filter(|&&b| b).count());
    // Every vertex slides on a plane z = const: the free body keeps the in-plane rigid motions
    // (x, y translations and the rotation about z): kernel 3.
    let mut c = Constraints::new(m.n_vertices(), 3);
    for v in 0..m.n_vertices() {
        c.slide(v, &[0.0, 0.0, 1.0]).unwrap();
    }
    let lin = linearise(&m, &m.rest, &c.subspace().unwrap(), &opts(5)).unwrap();
    assert_eq!(lin.kernel_dim, 3, "{:?}", lin.eigenvalues);
    assert!(lin.modes.iter().all(|phi| phi.iter().skip(2).step_by(3).all(|z| *z == 0.0)));
}

#[test]
fn typed_errors() {
    let mesh =
        generate::tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [1, 1, 1] }).unwrap().mesh;
    let bad_nu =
        StvkParams { material: Material::Young { young: 1.0, poisson: 0.5 }, density: 1.0 };
    assert!(matches!(
        MeshModel::stvk(&mesh, &bad_nu, 0.0),
        Err(Error::InvalidParameter { name: "poisson", .. })
    ));
    let bad_rho = StvkParams { density: 0.0, ..STVK };
    assert!(matches!(
        MeshModel::stvk(&mesh, &bad_rho, 0.0),
        Err(Error::InvalidParameter { name: "density", .. })
    ));
    let sphere =
        generate::icosphere(&IcosphereParams { subdivisions: 0, radius: 1.0 }).unwrap().mesh;
    let bad = ShellParams { density: -1.0, ..Default::default() };
    assert!(matches!(
        MeshModel::shell(&sphere, &bad, 0.0),
        Err(Error::InvalidParameter { name: "density", .. })
    ));
    let mut c = Constraints::new(8, 3);
    assert!(matches!(c.fix_point(8), Err(Error::IndexOutOfRange { index: 8, .. })));
    assert!(matches!(c.fix_coordinate(24), Err(Error::IndexOutOfRange { index: 24, .. })));
    for v in 0..8 {
        c.fix_point(v).unwrap();
    }
    assert!(matches!(c.subspace(), Err(Error::OverConstrained { .. })));
    let m = MeshModel::stvk(&mesh, &STVK, 0.0).unwrap();
    assert!(matches!(m.potential.gradient(&[0.0; 3]), Err(Error::Shape { .. })));
    assert!(matches!(Subspace::full(0, 3), Err(Error::OverConstrained { .. })));
    let sub = Subspace::full(8, 3).unwrap();
    assert!(matches!(sub.expand(&[0.0]), Err(Error::Shape { .. })));
    assert!(matches!(sub.restrict(&[0.0]), Err(Error::Shape { .. })));
    let k = m.potential.rest_hessian().unwrap();
    assert!(matches!(Subspace::full(7, 3).unwrap().project(&k), Err(Error::Shape { .. })));
    assert!(matches!(
        Constraints::new(2, 3).slide(0, &[0.0, 0.0, 0.0]),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn linear_model_round_trips_through_json() {
    let mesh =
        generate::tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [1, 1, 2] }).unwrap().mesh;
    let m = MeshModel::stvk(&mesh, &STVK, 1.0).unwrap();
    let lin =
        linearise(&m, &m.rest, &Subspace::full(m.n_vertices(), 3).unwrap(), &opts(8)).unwrap();
    let back: dynamics::linear::LinearModel =
        serde_json::from_str(&lin.to_json().unwrap()).unwrap();
    // serde_json's default float parser may be off by one ulp (no `float_roundtrip` feature).
    let close = |a: &[f64], b: &[f64]| {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 4e-16 * x.abs().max(y.abs()))
    };
    assert!(close(&back.eigenvalues, &lin.eigenvalues));
    assert!(back.modes.iter().zip(&lin.modes).all(|(a, b)| close(a, b)));
    assert_eq!(back.kernel_dim, lin.kernel_dim);
    assert!(lin.timing.total >= lin.timing.eigensolve);
    // x = x_b + Σ qᵢ φᵢ
    let x = lin.state(&[1.0]);
    assert!(
        x.iter().zip(&lin.base).zip(&lin.modes[0]).all(|((x, b), p)| (x - b - p).abs() < 1e-15)
    );
}

#[test]
fn progress_reports_the_hessian_then_the_eigenpairs_and_changes_nothing() {
    // Level 3 icosphere: 1926 unknowns, above the dense limit, so the Lanczos path reports.
    let mesh = generate::icosphere(&IcosphereParams { subdivisions: 3, radius: 1.0 }).unwrap().mesh;
    let m = MeshModel::shell(&mesh, &ShellParams::default(), 0.0).unwrap();
    let sub = Subspace::full(m.n_vertices(), 3).unwrap();
    let seen = std::sync::Mutex::new(Vec::<(String, u64, u64)>::new());
    let record = |stage: &str, done: u64, total: u64| {
        seen.lock().unwrap().push((stage.to_string(), done, total));
    };
    let with =
        dynamics::linear::linearise_with_progress(&m, &m.rest, &sub, &opts(10), &record).unwrap();
    let without = linearise(&m, &m.rest, &sub, &opts(10)).unwrap();
    assert_eq!(with.eigenvalues, without.eigenvalues);
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen.first(), Some(&("hessian".to_string(), 0, 1)), "{seen:?}");
    assert!(seen.contains(&("hessian".to_string(), 1, 1)), "{seen:?}");
    let last = seen.last().unwrap();
    assert_eq!(last.0, "eigenpairs", "{seen:?}");
    assert_eq!(last.1, last.2, "the last report is complete: {seen:?}");
}

#[test]
fn truncate_keeps_the_lowest_modes_and_the_solve_report() {
    use dynamics::chain::Rod;
    use dynamics::dense_modes::rod_linear_model;
    use dynamics::kernel::KernelOptions;
    // A free planar 4-chain without gravity: 10 coordinates, kernel 3 (two translations and
    // the rotation in the plane).
    let rod = Rod::uniform(4, 4.0, 1.0, 1.0, 0.0, true).unwrap();
    let full = rod_linear_model(&rod, &rod.rest_state(), &KernelOptions::default()).unwrap();
    assert_eq!(full.kernel_dim, 3, "{:?}", full.eigenvalues);
    let n = full.eigenvalues.len();
    assert!(n > 4);
    let mut t = full.clone();
    t.truncate(2);
    assert_eq!(t.eigenvalues, full.eigenvalues[..2]);
    assert_eq!(t.modes, full.modes[..2]);
    assert_eq!(t.modal_gradient, full.modal_gradient[..2]);
    assert_eq!(t.residuals.len(), full.residuals.len().min(2));
    // What describes the solve is kept: the kernel found is still 3, more than the 2 modes left.
    assert_eq!((t.kernel_dim, t.dofs, t.n_full), (full.kernel_dim, full.dofs, full.n_full));
    assert_eq!((&t.base, &t.gradient), (&full.base, &full.gradient));
    // More than there are: nothing changes.
    let mut u = full.clone();
    u.truncate(n + 5);
    assert_eq!((u.eigenvalues, u.modes), (full.eigenvalues, full.modes));
}

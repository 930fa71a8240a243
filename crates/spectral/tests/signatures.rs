//! Heat kernel and feature signatures and the feature distance on meshes with known answers.

use eigen::EigenOptions;
use mesh_core::generate::{BentPlateParams, IcosphereParams, bent_plate, icosphere};
use spectral::Boundary;
use spectral::distance::{feature_distance, similar_points};
use spectral::operator::{OperatorKind, mesh_modes};
use spectral::signature::{default_time_range, heat_kernel_signature, log_times};
use std::f64::consts::PI;

#[test]
fn sphere_hks_matches_the_addition_theorem() {
    // On the unit sphere Σ_m Y_lm(p)² = (2l+1)/(4π), so HKS_t(p) = Σ_l (2l+1) e^{−l(l+1)t} / (4π)
    // at every point. With l ≤ 6 (49 modes) and t = 0.3, the truncation is e^{−56·0.3} ≈ 5e-8.
    let g = icosphere(&IcosphereParams { subdivisions: 4, radius: 1.0 }).unwrap();
    let m =
        mesh_modes(&g.mesh, OperatorKind::Laplace, Boundary::Free, 49, &EigenOptions::default())
            .unwrap();
    let t = 0.3;
    let hks = heat_kernel_signature(&m.values, m.vectors.as_ref(), &[t], false).unwrap();
    let exact: f64 =
        (0..=6).map(|l| (2 * l + 1) as f64 * (-((l * (l + 1)) as f64) * t).exp()).sum::<f64>()
            / (4.0 * PI);
    let (lo, hi) = hks[0].iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    // Level 4 (2562 vertices): eigenvalue errors below 1 % for l ≤ 6 and lumped-mass
    // non-uniformity of a few percent between the 12 valence-5 vertices and the rest; 3 % bounds both.
    assert!(
        (lo - exact).abs() < 0.03 * exact && (hi - exact).abs() < 0.03 * exact,
        "[{lo}, {hi}] vs {exact}"
    );
    // The scaled signature of a homogeneous space is 1/area at every point.
    let s = heat_kernel_signature(&m.values, m.vectors.as_ref(), &[t], true).unwrap();
    assert!(s[0].iter().all(|&x| (x * 4.0 * PI - 1.0).abs() < 0.03));
}

#[test]
fn time_samples_are_log_uniform() {
    let t = log_times(0.01, 1.0, 3).unwrap();
    assert!((t[1] - 0.1).abs() < 1e-15);
    let (t1, t2) = default_time_range(&[0.0, 2.0, 6.0, 12.0]).unwrap();
    assert!((t1 - 4.0 * std::f64::consts::LN_10 / 12.0).abs() < 1e-15);
    assert!((t2 - 4.0 * std::f64::consts::LN_10 / 2.0).abs() < 1e-15);
    assert!(log_times(0.0, 1.0, 3).is_err());
}

#[test]
fn feature_distance_finds_the_fold() {
    // On a plate folded by 90°, fold vertices are similar to fold vertices and unlike the rest.
    let n = 20;
    let g = bent_plate(&BentPlateParams { n, angle_deg: 90.0, ..Default::default() }).unwrap();
    let w = mesh_core::curvature::NormalWeighting::Uniform;
    let m = mesh_modes(
        &g.mesh,
        OperatorKind::Modified(w),
        Boundary::Free,
        60,
        &EigenOptions::default(),
    )
    .unwrap();
    let (t1, t2) = default_time_range(&m.values).unwrap();
    // A fold vertex in the middle of the fold line x = n/2 · h, away from the plate's edges.
    let p = g.mesh.positions();
    let fold_x = 0.5;
    let on_fold: Vec<bool> =
        p.iter().map(|q| (q.x - fold_x).abs() < 1e-9 && q.z.abs() < 1e-9).collect();
    let from = (0..p.len()).find(|&v| on_fold[v] && (p[v].y - 0.5).abs() < 1e-9).unwrap();
    let d = feature_distance(&m.values, m.vectors.as_ref(), from, t1, t2, 64).unwrap();
    assert_eq!(d[from], 0.0);
    let mut fold_d: Vec<f64> =
        (0..p.len()).filter(|&v| on_fold[v] && v != from && !g.boundary[v]).map(|v| d[v]).collect();
    fold_d.sort_by(f64::total_cmp);
    let mut far: Vec<f64> = (0..p.len())
        .filter(|&v| (p[v].x - fold_x).abs() > 0.2 && !g.boundary[v])
        .map(|v| d[v])
        .collect();
    far.sort_by(f64::total_cmp);
    // The median interior fold vertex is closer than the median interior vertex far from it.
    assert!(
        fold_d[fold_d.len() / 2] < far[far.len() / 2],
        "{} vs {}",
        fold_d[fold_d.len() / 2],
        far[far.len() / 2]
    );
    let sim = similar_points(&d, fold_d[fold_d.len() / 2]);
    assert!(sim.contains(&from));
}

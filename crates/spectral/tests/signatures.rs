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

#[test]
fn default_feature_distance_separates_the_edges_of_a_box_from_its_faces() {
    use mesh_core::generate::{BlockParams, block};
    use spectral::distance::{DistanceDefaults, default_modes};
    // A 1 × 0.62 × 0.41 box, 1266 vertices: the crease vertices are those with two coordinates
    // on the box's bounds. The benchmark's gmsh parts (docs/spectral.md) are irregular; this
    // regular one keeps the contract of the defaults in the test suite.
    let size = [1.0, 0.62, 0.41];
    let g = block(&BlockParams { size, n: [22, 14, 9] }).unwrap();
    let mesh = &g.mesh;
    let bounds = |v: usize| {
        let x = mesh.positions()[v];
        (0..3).filter(|&a| x[a].abs() < 1e-12 || (x[a] - size[a]).abs() < 1e-12).count()
    };
    let n = mesh.n_vertices();
    let crease: Vec<bool> = (0..n).map(|v| bounds(v) >= 2).collect();
    // Grid steps (rings of this grid mesh).
    let h = [size[0] / 22.0, size[1] / 14.0, size[2] / 9.0];
    let modes = mesh_modes(
        mesh,
        OperatorKind::Modified(mesh_core::curvature::NormalWeighting::Uniform),
        Boundary::Free,
        default_modes(n),
        &EigenOptions::default(),
    )
    .unwrap();
    let d = DistanceDefaults::for_values(&modes.values).unwrap();
    let similar_from = |v: usize| {
        let dist =
            feature_distance(&modes.values, modes.vectors.as_ref(), v, d.t1, d.t2(), 64).unwrap();
        let dmax = dist.iter().copied().fold(0.0, f64::max);
        similar_points(&dist, d.threshold_fraction * dmax)
    };
    // From the middle of the long edge y = z = 0.
    let edge = (0..n)
        .filter(|&v| crease[v] && bounds(v) == 2)
        .min_by(|&a, &b| {
            let (pa, pb) = (mesh.positions()[a], mesh.positions()[b]);
            let da = (pa[0] - 0.5).abs() + pa[1].abs() + pa[2].abs();
            let db = (pb[0] - 0.5).abs() + pb[1].abs() + pb[2].abs();
            da.total_cmp(&db)
        })
        .unwrap();
    let sim = similar_from(edge);
    // A vertex lies on a face, where one of its three step counts to the bounds is 0; its ring
    // distance to the nearest crease is the second smallest.
    let near = |v: usize| {
        let x = mesh.positions()[v];
        let mut s: Vec<usize> =
            (0..3).map(|a| ((x[a].min(size[a] - x[a])) / h[a]).round() as usize).collect();
        s.sort();
        s[1] <= 2
    };
    let precision = sim.iter().filter(|&&q| near(q)).count() as f64 / sim.len() as f64;
    let ncrease = crease.iter().filter(|&&c| c).count() as f64;
    let recall = sim.iter().filter(|&&q| crease[q]).count() as f64 / ncrease;
    // The goals of issue 20 (item 5): precision ≥ 0.9 at recall ≥ 0.7.
    assert!(precision >= 0.9 && recall >= 0.7, "precision {precision}, recall {recall}");
    // From the middle of the largest face z = 0: no crease vertex is similar.
    let face = (0..n)
        .min_by(|&a, &b| {
            let (pa, pb) = (mesh.positions()[a], mesh.positions()[b]);
            let da = (pa[0] - 0.5).abs() + (pa[1] - 0.31).abs() + pa[2].abs();
            let db = (pb[0] - 0.5).abs() + (pb[1] - 0.31).abs() + pb[2].abs();
            da.total_cmp(&db)
        })
        .unwrap();
    let from_face = similar_from(face);
    assert!(
        from_face.iter().all(|&q| !crease[q]),
        "{} crease vertices",
        from_face.iter().filter(|&&q| crease[q]).count()
    );
}

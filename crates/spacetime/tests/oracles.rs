//! The oracles of docs/spacetime.md §6 ("Tests"): every expected value comes from outside the
//! code under test (an exact free vibration, an independent clamped cubic spline, the full
//! solution, the time-scaling law). Each tolerance says where it comes from.

mod common;

use common::*;
use dynamics::chain::Rod;
use dynamics::constraints::{Constraints, Subspace};
use dynamics::linear::LinearOptions;
use eigen::NoProgress;
use mesh_core::generate::{self, TetBoxParams};
use spacetime::{
    Acceleration, Animation, Damping, DecoupledModel, Keyframe, LinearisedModel, PreprocessOptions,
    ReducedSpec, Space, StvkPoseModes, Velocity, preprocess,
};
use std::sync::Arc;
use test_support::cubic::clamped_cubic;
use test_support::free_vibration::FreeVibration;

fn full(model: &LinearisedModel, sub: &Subspace) -> DecoupledModel {
    preprocess(model, sub, &Space::Full, None, &PreprocessOptions::default(), &NoProgress).unwrap()
}

fn vibration(
    alpha: f64,
    beta: f64,
) -> (FreeVibration, LinearisedModel, Subspace, mesh_core::TetMesh) {
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, [0.0; 3]);
    let sub = clamped_subspace(&clamped);
    let coef = vec![(0.02, -0.01), (0.008, 0.004), (-0.005, 0.006)];
    let fv = FreeVibration::of_modes(&mm, &sub, 6, &[0, 2, 3], coef, alpha, beta).unwrap();
    (fv, LinearisedModel::from_mesh_model(&mm, None).unwrap(), sub, mesh)
}

/// What the ends of the vibration keyframes prescribe (the exact values of the motion).
#[derive(Debug, Clone, Copy)]
enum EndKind {
    Velocity,
    Acceleration,
}

fn vibration_keyframes(fv: &FreeVibration, times: &[f64], ends: [EndKind; 2]) -> Vec<Keyframe> {
    let m = times.len();
    times
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let (x, v, a) = fv.motion(t);
            let kf = Keyframe::hard(t, x);
            let end = match k {
                0 => ends[0],
                k if k + 1 == m => ends[1],
                _ => return kf,
            };
            match end {
                EndKind::Velocity => kf.with_velocity(Velocity::Field(v)),
                EndKind::Acceleration => kf.with_acceleration(Acceleration::Field(a)),
            }
        })
        .collect()
}

fn check_vibration(dec: DecoupledModel, fv: &FreeVibration, tol: f64) {
    check_vibration_with(dec, fv, tol, [EndKind::Velocity; 2]);
}

fn check_vibration_with(dec: DecoupledModel, fv: &FreeVibration, tol: f64, ends: [EndKind; 2]) {
    let times = VIBRATION_TIMES;
    let mut anim = Animation::new(Arc::new(dec), vibration_keyframes(fv, &times, ends));
    anim.damping = Damping { alpha: fv.alpha, beta: fv.beta };
    let motion = anim.solve().unwrap();
    let ts: Vec<f64> = (0..=60).map(|j| 1.2 * j as f64 / 60.0).collect();
    let frames = motion.frames(&ts).unwrap();
    let n = fv.base.len();
    let amp = (0..=60).map(|j| max_abs_diff(&fv.state(ts[j]).0, &fv.base)).fold(0.0, f64::max);
    let mut err = 0.0f64;
    for (j, &t) in ts.iter().enumerate() {
        let e = max_abs_diff(&frames[j * n..(j + 1) * n], &fv.state(t).0);
        err = err.max(e);
    }
    assert!(
        err <= tol * amp,
        "free vibration ({ends:?} ends) reproduced to {:e} of the amplitude {amp:e}",
        err / amp
    );
    // E_f2 of the exact motion is 0; the minimiser's is rounding (relative to ∫|ü|² ~ λ² amp²).
    let rep = motion.report(&anim).unwrap();
    let lmax = fv.lambda_max();
    assert!(rep.energy_f2 <= 1e-12 * (lmax * amp).powi(2), "E_f2 = {:e}", rep.energy_f2);
}

#[test]
fn free_vibration_is_reproduced_in_the_full_space() {
    let (fv, model, sub, _) = vibration(0.2, 0.002);
    let dec = full(&model, &sub);
    assert_eq!(dec.kernel().dim, 0, "a clamped bar has no kernel");
    // The motion is the minimiser (E_f2 = 0) up to the oracle's eigenpairs: they come from
    // `eigen`'s dense path (relative residuals up to ~1e-11 on this bar), which leaks ~1e-12
    // into the stiffest modes (λ ~ 1e7). Measured 1.4e-10 of the amplitude; bound 1e-9.
    check_vibration(dec, &fv, 1e-9);
}

/// The keyframe times of the vibration oracles.
const VIBRATION_TIMES: [f64; 4] = [0.0, 0.35, 0.8, 1.2];

/// The Algorithm 2 space of the vibration's keyframe poses ([`VIBRATION_TIMES`]):
/// k = 4 ≤ 6 modes per keyframe of the energy at each pose, in the clamped subspace; the
/// excited modes enter only through the keyframe differences (not inserted by hand).
fn vibration_space(
    fv: &FreeVibration,
    model: &LinearisedModel,
    sub: &Subspace,
    mesh: &mesh_core::TetMesh,
) -> DecoupledModel {
    let poses: Vec<Vec<f64>> = VIBRATION_TIMES.iter().map(|&t| fv.state(t).0).collect();
    let pm = StvkPoseModes { mesh, params: STVK, options: LinearOptions::default() };
    let space = Space::Reduced(ReducedSpec::new(poses, 4));
    preprocess(model, sub, &space, Some(&pm), &PreprocessOptions::default(), &NoProgress).unwrap()
}

#[test]
fn free_vibration_is_reproduced_in_the_algorithm2_space() {
    let (fv, model, sub, mesh) = vibration(0.2, 0.002);
    let dec = vibration_space(&fv, &model, &sub, &mesh);
    assert!(dec.dim() <= 4 * 5 && dec.dim() >= 4, "dim {}", dec.dim());
    // The keyframe differences span the three excited modes (SVD rank tolerance 1e-8, columns
    // accurate to ~1e-12), so the reduced eigenpairs contain them. Measured 3e-11 of the
    // amplitude; bound 1e-9 (as the full space).
    check_vibration(dec, &fv, 1e-9);
}

#[test]
fn free_vibration_is_reproduced_with_exact_end_accelerations() {
    // The oracle above with its exact end accelerations ü = Σ φ_j ω̈_j instead of the
    // velocities (and mixed ends): the exact motion has f ≡ 0, is C² with L*L ω = 0 in every
    // segment and meets the conditions, so it is the spline (the acceleration-end system is
    // regular away from resonances).
    let (fv, model, sub, mesh) = vibration(0.2, 0.002);
    let (a, v) = (EndKind::Acceleration, EndKind::Velocity);
    for ends in [[a, a], [a, v], [v, a]] {
        // Same budget as the velocity ends (the same eigenpairs leak into the stiff modes):
        // measured 1.4e-10 of the amplitude for every combination; bound 1e-9.
        check_vibration_with(full(&model, &sub), &fv, 1e-9, ends);
    }
    let dec = vibration_space(&fv, &model, &sub, &mesh);
    // The Algorithm 2 space of the keyframes contains the excited modes (see above): measured
    // 3.3e-11; bound 1e-9.
    check_vibration_with(dec, &fv, 1e-9, [a, a]);
}

#[test]
fn hard_keyframes_are_interpolated_and_fixed_vertices_never_move() {
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, [0.0, -9.81, 0.0]);
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let sub = clamped_subspace(&clamped);
    let poses = vec![
        mm.rest.clone(),
        bend(&mm.rest, 0.15, 0.05),
        bend(&mm.rest, -0.1, 0.12),
        bend(&mm.rest, 0.05, -0.02),
    ];
    let times = [0.0, 0.4, 0.9, 1.3];
    let pm = StvkPoseModes { mesh: &mesh, params: STVK, options: LinearOptions::default() };
    let spaces = [Space::Full, Space::Reduced(ReducedSpec::new(poses.clone(), 5))];
    for space in &spaces {
        let dec =
            preprocess(&model, &sub, space, Some(&pm), &PreprocessOptions::default(), &NoProgress)
                .unwrap();
        let kfs: Vec<Keyframe> =
            times.iter().zip(&poses).map(|(&t, x)| Keyframe::hard(t, x.clone())).collect();
        let mut anim = Animation::new(Arc::new(dec), kfs);
        anim.damping = Damping { alpha: 0.5, beta: 0.001 };
        let motion = anim.solve().unwrap();
        let rep = motion.report(&anim).unwrap();
        // Rounding of ω = ΦᵀM(x − x_b) and x_b + Φω over d ≤ 162 terms of size ≤ 1: ~1e-14;
        // 1e-12 (the bar is 1 long).
        assert!(rep.keyframe_error <= 1e-12, "{space:?}: keyframe error {:e}", rep.keyframe_error);
        let n = mm.rest.len();
        let ts: Vec<f64> = (0..40).map(|j| 1.3 * j as f64 / 39.0).collect();
        let frames = motion.frames(&ts).unwrap();
        for (j, t) in ts.iter().enumerate() {
            let f = &frames[j * n..(j + 1) * n];
            // Batch frames equal the lazy single-time path to rounding (wiggly evaluates uniform
            // runs by one-step recurrences, ≤ 32 ε relative: docs/wiggly.md §8): 1e-13.
            if j % 7 == 0 {
                let g = motion.frame(*t).unwrap();
                assert!(max_abs_diff(f, &g) <= 1e-13, "{:e}", max_abs_diff(f, &g));
            }
            for (v, _) in clamped.iter().enumerate().filter(|c| *c.1) {
                // Φ has exact zeros at fixed coordinates: the vertex stays at x_b bit for bit.
                assert_eq!(&f[3 * v..3 * v + 3], &mm.rest[3 * v..3 * v + 3]);
            }
        }
    }
}

/// An independent cubic spline with prescribed second derivatives `a0`, `a1` at the ends (the
/// natural spline when both are 0), in the moment form: `M_k = s''(t_k)` from
/// `h_{k−1} M_{k−1} + 2(h_{k−1} + h_k) M_k + h_k M_{k+1} = 6(Δ_k − Δ_{k−1})`, then
/// `s = M_j (t_{j+1} − t)³/6h + M_{j+1}(t − t_j)³/6h + (y_j/h − M_j h/6)(t_{j+1} − t)
/// + (y_{j+1}/h − M_{j+1} h/6)(t − t_j)` (a different form from `clamped_cubic`'s slopes).
fn second_derivative_cubic(t: &[f64], y: &[f64], a0: f64, a1: f64, at: f64) -> f64 {
    let m = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mut mm = vec![0.0; m];
    mm[0] = a0;
    mm[m - 1] = a1;
    if m > 2 {
        let n = m - 2;
        let (mut a, mut b, mut c, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in 1..m - 1 {
            let (dl, dr) = ((y[k] - y[k - 1]) / h[k - 1], (y[k + 1] - y[k]) / h[k]);
            a[k - 1] = h[k - 1];
            b[k - 1] = 2.0 * (h[k - 1] + h[k]);
            c[k - 1] = h[k];
            r[k - 1] = 6.0 * (dr - dl);
        }
        r[0] -= a[0] * a0;
        r[n - 1] -= c[n - 1] * a1;
        // Thomas algorithm (diagonally dominant).
        for i in 1..n {
            let w = a[i] / b[i - 1];
            b[i] -= w * c[i - 1];
            r[i] -= w * r[i - 1];
        }
        mm[n] = r[n - 1] / b[n - 1];
        for i in (0..n - 1).rev() {
            mm[i + 1] = (r[i] - c[i] * mm[i + 2]) / b[i];
        }
    }
    let j = (0..m - 1).find(|&j| at <= t[j + 1]).unwrap_or(m - 2);
    let (hh, p, q) = (h[j], t[j + 1] - at, at - t[j]);
    mm[j] * p.powi(3) / (6.0 * hh)
        + mm[j + 1] * q.powi(3) / (6.0 * hh)
        + (y[j] / hh - mm[j] * hh / 6.0) * p
        + (y[j + 1] / hh - mm[j + 1] * hh / 6.0) * q
}

#[test]
fn zero_stiffness_with_acceleration_ends_gives_second_derivative_cubic_splines() {
    // As below (the rod, s = 0, α = β = 0, non-uniform knots), with accelerations at both ends:
    // every coordinate is the cubic spline with those second derivatives there (Φ spans the
    // whole space, so ΦΦᵀM a = a), and the natural spline for zero accelerations.
    let rod = Rod::uniform(4, 1.0, 1.0, 2.0, 9.81, false).unwrap();
    let model = LinearisedModel::from_rod(&rod, None).unwrap();
    let dec = Arc::new(full(&model, &Subspace::full(4, 1).unwrap()));
    let rest = rod.rest_state();
    let times = [0.0, 0.3, 1.1, 1.5, 2.4];
    let poses: Vec<Vec<f64>> = (0..5)
        .map(|k| {
            rest.iter().enumerate().map(|(i, a)| a + 0.3 * ((k * 3 + i) as f64).sin()).collect()
        })
        .collect();
    for (a0, a1) in
        [(vec![1.5, -0.7, 0.2, 2.0], vec![-0.9, 0.4, 0.0, 1.1]), (vec![0.0; 4], vec![0.0; 4])]
    {
        let mut kfs: Vec<Keyframe> =
            times.iter().zip(&poses).map(|(&t, x)| Keyframe::hard(t, x.clone())).collect();
        kfs[0].acceleration = Some(Acceleration::Field(a0.clone()));
        kfs[4] = kfs[4].clone().with_acceleration(Acceleration::Field(a1.clone()));
        let mut anim = Animation::new(Arc::clone(&dec), kfs);
        anim.stiffness_scale = 0.0;
        let motion = anim.solve().unwrap();
        let mut err = 0.0f64;
        for j in 0..=96 {
            let t = 2.4 * j as f64 / 96.0;
            let x = motion.frame(t).unwrap();
            for c in 0..4 {
                let y: Vec<f64> = poses.iter().map(|p| p[c]).collect();
                err = err.max((x[c] - second_derivative_cubic(&times, &y, a0[c], a1[c], t)).abs());
            }
        }
        // The same cubic through the modal detour (M of condition ~10²): a few ulps of the O(1)
        // angles, as for the clamped ends (measured 1.3e-15); bound 1e-12.
        assert!(err <= 1e-12, "ends {a0:?} {a1:?}: cubic limit differs by {err:e}");
    }
}

#[test]
fn zero_stiffness_without_damping_gives_clamped_cubic_splines() {
    // The 4-link rod under gravity (its dense metric): s = 0 removes K and G, α = β = 0.
    let rod = Rod::uniform(4, 1.0, 1.0, 2.0, 9.81, false).unwrap();
    let model = LinearisedModel::from_rod(&rod, None).unwrap();
    let dec = full(&model, &Subspace::full(4, 1).unwrap());
    let rest = rod.rest_state();
    let times = [0.0, 0.3, 1.1, 1.5, 2.4];
    let poses: Vec<Vec<f64>> = (0..5)
        .map(|k| {
            rest.iter().enumerate().map(|(i, a)| a + 0.3 * ((k * 3 + i) as f64).sin()).collect()
        })
        .collect();
    let (v0, v1) = (vec![0.5, -0.2, 0.1, 0.3], vec![-0.4, 0.0, 0.2, 0.6]);
    let mut kfs: Vec<Keyframe> =
        times.iter().zip(&poses).map(|(&t, x)| Keyframe::hard(t, x.clone())).collect();
    kfs[0].velocity = Some(Velocity::Field(v0.clone()));
    kfs[4].velocity = Some(Velocity::Field(v1.clone()));
    let mut anim = Animation::new(Arc::new(dec), kfs);
    anim.stiffness_scale = 0.0;
    let motion = anim.solve().unwrap();
    let mut err = 0.0f64;
    for j in 0..=96 {
        let t = 2.4 * j as f64 / 96.0;
        let x = motion.frame(t).unwrap();
        for c in 0..4 {
            let y: Vec<f64> = poses.iter().map(|p| p[c]).collect();
            err = err.max((x[c] - clamped_cubic(&times, &y, v0[c], v1[c], &[t])[0][0]).abs());
        }
    }
    // Both are the same cubic; the modal detour (ω = ΦᵀM(x − x̂), x = x̂ + Φω with an M of
    // condition ~10²) costs a few ulps of the O(1) angles: 1e-12.
    assert!(err <= 1e-12, "cubic limit differs by {err:e}");
}

#[test]
fn reduced_equals_full_when_the_basis_spans_everything() {
    // A free cube on a sliding base (z = 0 vertices slide in the plane), gravity on, damped.
    let g = generate::tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [1, 1, 1] }).unwrap();
    let mm =
        dynamics::model::MeshModel::stvk_with_gravity(&g.mesh, &STVK, [0.0, 0.0, -9.81]).unwrap();
    let mut c = Constraints::new(g.mesh.n_vertices(), 3);
    for (v, p) in g.mesh.positions().iter().enumerate() {
        if p.z == 0.0 {
            c.slide(v, &[0.0, 0.0, 1.0]).unwrap();
        }
    }
    let sub = c.subspace().unwrap();
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let squash = |a: f64, b: f64| -> Vec<f64> {
        let mut x = mm.rest.clone();
        for q in x.chunks_mut(3) {
            q[0] += a * q[2] + 0.1 * b;
            q[2] *= 1.0 - 0.1 * b;
        }
        x
    };
    let poses = vec![mm.rest.clone(), squash(0.1, 0.5), squash(-0.05, 1.0)];
    let pm = StvkPoseModes { mesh: &g.mesh, params: STVK, options: LinearOptions::default() };
    let opts = PreprocessOptions::default();
    let fd = preprocess(&model, &sub, &Space::Full, None, &opts, &NoProgress).unwrap();
    // Sliding base: in-plane translations and the rotation about z are free (kernel 3).
    assert_eq!(fd.kernel().dim, 3, "eigenvalues {:?}", &fd.eigenvalues()[..5]);
    let rd = preprocess(
        &model,
        &sub,
        &Space::Reduced(ReducedSpec::new(poses.clone(), 24)),
        Some(&pm),
        &opts,
        &NoProgress,
    )
    .unwrap();
    assert_eq!(rd.dim(), sub.dim(), "V spans the whole constrained space");
    let kfs = |_: ()| -> Vec<Keyframe> {
        vec![
            Keyframe::hard(0.0, poses[0].clone()).with_velocity(Velocity::Uniform {
                vector: vec![0.5, 0.0, 0.0],
                vertices: (0..8).collect(),
            }),
            Keyframe::hard(0.7, poses[1].clone()),
            Keyframe::soft(1.1, poses[2].clone(), 50.0),
            Keyframe::hard(1.6, poses[0].clone()),
        ]
    };
    let mut a = Animation::new(Arc::new(fd), kfs(()));
    let mut b = Animation::new(Arc::new(rd), kfs(()));
    for x in [&mut a, &mut b] {
        x.damping = Damping { alpha: 0.3, beta: 0.01 };
    }
    let (ma, mb) = (a.solve().unwrap(), b.solve().unwrap());
    let ts: Vec<f64> = (0..=32).map(|j| 1.6 * j as f64 / 32.0).collect();
    let (fa, fb) = (ma.frames(&ts).unwrap(), mb.frames(&ts).unwrap());
    // Two orthonormal bases of one space: the same motion up to the dense eigensolvers'
    // rounding (~1e-13 relative) through the wiggly solves; 1e-9 of the displacement.
    let disp = max_abs_diff(&fa, &ts.iter().flat_map(|_| mm.rest.clone()).collect::<Vec<_>>());
    let err = max_abs_diff(&fa, &fb);
    assert!(err <= 1e-9 * disp, "full vs reduced {err:e} (displacement {disp:e})");
}

#[test]
fn time_scaling_law_with_damping_and_gravity() {
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, [0.0, -9.81, 2.0]);
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let dec = Arc::new(full(&model, &clamped_subspace(&clamped)));
    let poses = [bend(&mm.rest, 0.1, 0.0), bend(&mm.rest, -0.1, 0.05), bend(&mm.rest, 0.02, 0.02)];
    let times = [0.0, 0.5, 1.2];
    let vel: Vec<f64> = mm.rest.iter().map(|x| 0.3 * x * x).collect();
    let make = |sigma: f64| {
        let kfs: Vec<Keyframe> = times
            .iter()
            .zip(&poses)
            .enumerate()
            .map(|(k, (&t, x))| {
                let kf = Keyframe::hard(t / sigma, x.clone());
                if k == 0 {
                    // v(t) → σ v: the end condition of x(σt).
                    kf.with_velocity(Velocity::Field(vel.iter().map(|v| sigma * v).collect()))
                } else {
                    kf
                }
            })
            .collect();
        let mut a = Animation::new(Arc::clone(&dec), kfs);
        a.damping = Damping { alpha: 0.4 * sigma, beta: 0.002 / sigma };
        a.stiffness_scale = 0.8 * sigma * sigma;
        a
    };
    let (a, b) = (make(1.0), make(1.7));
    let (ma, mb) = (a.solve().unwrap(), b.solve().unwrap());
    let ts: Vec<f64> = (0..=40).map(|j| 1.2 * j as f64 / 40.0).collect();
    let scaled: Vec<f64> = ts.iter().map(|t| t / 1.7).collect();
    let (fa, fb) = (ma.frames(&ts).unwrap(), mb.frames(&scaled).unwrap());
    let rest: Vec<f64> = ts.iter().flat_map(|_| mm.rest.clone()).collect();
    let disp = max_abs_diff(&fa, &rest);
    // The law is exact (every condition is invariant); rounding of the two solves in
    // different regimes: 1e-10 of the displacement.
    let err = max_abs_diff(&fa, &fb);
    assert!(err <= 1e-10 * disp, "time scaling off by {err:e} (displacement {disp:e})");
}

#[test]
fn saved_and_reloaded_preprocess_gives_bit_identical_frames() {
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, [0.0, -9.81, 0.0]);
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let sub = clamped_subspace(&clamped);
    let poses = vec![mm.rest.clone(), bend(&mm.rest, 0.2, 0.1), bend(&mm.rest, -0.1, 0.0)];
    let pm = StvkPoseModes { mesh: &mesh, params: STVK, options: LinearOptions::default() };
    let dec = preprocess(
        &model,
        &sub,
        &Space::Reduced(ReducedSpec::new(poses.clone(), 3)),
        Some(&pm),
        &PreprocessOptions::default(),
        &NoProgress,
    )
    .unwrap();
    let json = dec.to_json().unwrap();
    let back = DecoupledModel::from_json(&json).unwrap();
    assert_eq!(dec, back);
    let mut buf = Vec::new();
    dec.write_json(&mut buf).unwrap();
    assert_eq!(DecoupledModel::read_json(buf.as_slice()).unwrap(), dec);
    let kfs: Vec<Keyframe> =
        [0.0, 0.6, 1.0].iter().zip(&poses).map(|(&t, x)| Keyframe::hard(t, x.clone())).collect();
    let ts: Vec<f64> = (0..=25).map(|j| j as f64 / 25.0).collect();
    let f1 = Animation::new(Arc::new(dec), kfs.clone()).solve().unwrap().frames(&ts).unwrap();
    let f2 = Animation::new(Arc::new(back), kfs).solve().unwrap().frames(&ts).unwrap();
    assert!(f1.iter().zip(&f2).all(|(a, b)| a.to_bits() == b.to_bits()));
    // A tampered file is a typed error, not a panic.
    assert!(DecoupledModel::from_json(&json.replace("\"format\":1", "\"format\":9")).is_err());
    assert!(DecoupledModel::from_json("{").is_err());
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, [0.0, -9.81, 0.0]);
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let sub = clamped_subspace(&clamped);
    let poses = vec![mm.rest.clone(), bend(&mm.rest, 0.2, 0.1), bend(&mm.rest, -0.1, 0.0)];
    let pm = StvkPoseModes { mesh: &mesh, params: STVK, options: LinearOptions::default() };
    let run = || {
        let dec = preprocess(
            &model,
            &sub,
            &Space::Reduced(ReducedSpec::new(poses.clone(), 4)),
            Some(&pm),
            &PreprocessOptions::default(),
            &NoProgress,
        )
        .unwrap();
        let kfs = vec![
            Keyframe::hard(0.0, poses[0].clone()),
            Keyframe::soft(0.5, poses[1].clone(), 10.0),
            Keyframe::partial(0.8, vec![3, 40], vec![0.5, 0.0, 0.0, 0.8, 0.1, 0.1], 100.0),
            Keyframe::hard(1.0, poses[2].clone()),
        ];
        let ts: Vec<f64> = (0..=30).map(|j| j as f64 / 30.0).collect();
        Animation::new(Arc::new(dec), kfs).solve().unwrap().frames(&ts).unwrap()
    };
    let a = run();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let b = pool.install(run);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
}

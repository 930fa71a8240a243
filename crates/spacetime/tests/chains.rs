//! Algorithm 2 for chains (the rod and the Luxo lamp, generalized coordinates with a dense
//! metric): the per-pose modes of `RodPoseModes`/`LuxoPoseModes`, keyframes interpolated to
//! rounding in the reduced space (with fixed coordinates that never move), and reduced = full
//! when the basis spans everything.

mod common;

use common::max_abs_diff;
use dynamics::chain::Rod;
use dynamics::constraints::{Constraints, Subspace};
use dynamics::luxo::Luxo;
use eigen::NoProgress;
use nalgebra::{DMatrix, DVector};
use spacetime::{
    Animation, Damping, DecoupledModel, Keyframe, LinearisedModel, LuxoPoseModes, PoseModes,
    PreprocessOptions, ReducedSpec, RodPoseModes, Space, Velocity, preprocess,
};
use std::sync::Arc;

fn reduced(
    model: &LinearisedModel,
    sub: &Subspace,
    poses: &[Vec<f64>],
    k: usize,
    pm: &dyn PoseModes,
) -> DecoupledModel {
    let spec = Space::Reduced(ReducedSpec::new(poses.to_vec(), k));
    preprocess(model, sub, &spec, Some(pm), &PreprocessOptions::default(), &NoProgress).unwrap()
}

fn full(model: &LinearisedModel, sub: &Subspace) -> DecoupledModel {
    preprocess(model, sub, &Space::Full, None, &PreprocessOptions::default(), &NoProgress).unwrap()
}

/// `rest + a · sin(3k + i)` per coordinate: smooth, distinct poses.
fn wiggle(rest: &[f64], k: usize, a: f64) -> Vec<f64> {
    rest.iter().enumerate().map(|(i, x)| x + a * ((3 * k + i) as f64).sin()).collect()
}

#[test]
fn rod_pose_modes_solve_the_bending_problem_at_the_pose() {
    // Fixed root, 5 links: the bending with rest angles θ̄ = θ_pose has the Hessian ω AᵀA with
    // A the difference operator (f₁ = θ₁, f_j = θ_j − θ_{j−1}), written here independently of
    // num-dual; the metric is M(x_pose).
    let rod = Rod::uniform(5, 2.0, 1.0, 3.0, 9.81, false).unwrap();
    let pose = wiggle(&rod.rest_state(), 1, 0.4);
    let mut a = DMatrix::<f64>::zeros(5, 5);
    for j in 0..5 {
        a[(j, j)] = 1.0;
        if j > 0 {
            a[(j, j - 1)] = -1.0;
        }
    }
    let k = a.transpose() * &a * 3.0;
    let m = rod.mass_matrix(&pose).unwrap();
    let sub = Subspace::full(5, 1).unwrap();
    let modes = RodPoseModes { rod: &rod }.modes(0, &pose, &sub, 3, &NoProgress).unwrap();
    assert_eq!(modes.len(), 3);
    let mut prev = f64::NEG_INFINITY;
    for (i, phi) in modes.iter().enumerate() {
        let p = DVector::from_column_slice(phi);
        for (j, q) in modes.iter().enumerate() {
            let d = p.dot(&(&m * DVector::from_column_slice(q)));
            // M(x)-orthonormal to rounding of the dense solve (M has condition ~10²): 1e-12.
            assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12, "({i}, {j}): {d}");
        }
        let lambda = p.dot(&(&k * &p));
        let r = (&k * &p - &m * &p * lambda).norm();
        // A backward-stable eigensolver: residual ~ε‖K‖; 1e-11 ‖K‖ (‖K‖ ~ 10).
        assert!(r <= 1e-11 * k.norm(), "mode {i}: residual {r:e}");
        assert!(lambda >= prev, "ascending");
        prev = lambda;
    }
    // The pose moves the metric, not the (quadratic) bending: another pose, other modes
    // (measured: the lowest mode changes by 5e-4 between these poses; rounding is ~1e-15).
    let other = RodPoseModes { rod: &rod }
        .modes(1, &wiggle(&rod.rest_state(), 2, 0.4), &sub, 3, &NoProgress)
        .unwrap();
    assert!(max_abs_diff(&other[0], &modes[0]) > 1e-4, "{:?} {:?}", other[0], modes[0]);
}

#[test]
fn rod_keyframes_are_interpolated_in_the_algorithm2_space_and_fixed_angles_stay() {
    // A 10-link rod hanging from a fixed root under gravity, its first angle fixed as well
    // (coordinate 0: the top link is clamped), so the constrained space has dimension 9.
    let rod = Rod::uniform(10, 2.0, 1.0, 4.0, 9.81, false).unwrap();
    let model = LinearisedModel::from_rod(&rod, None).unwrap();
    let mut c = Constraints::new(10, 1);
    c.fix_coordinate(0).unwrap();
    let sub = c.subspace().unwrap();
    let rest = rod.rest_state();
    let pose = |k: usize| {
        let mut x = wiggle(&rest, k, 0.3);
        x[0] = rest[0];
        x
    };
    let poses = vec![rest.clone(), pose(1), pose(2)];
    let dec = reduced(&model, &sub, &poses, 1, &RodPoseModes { rod: &rod });
    // Two keyframe differences and one mode per pose: at most 5 < 9 directions.
    assert!(dec.dim() <= 5 && dec.dim() >= 2, "dim {}", dec.dim());
    let times = [0.0, 0.6, 1.1, 1.8];
    let kfs: Vec<Keyframe> = times
        .iter()
        .zip([&poses[0], &poses[1], &poses[2], &poses[0]])
        .map(|(&t, x)| Keyframe::hard(t, x.clone()))
        .collect();
    let mut anim = Animation::new(Arc::new(dec), kfs);
    anim.damping = Damping { alpha: 0.3, beta: 0.01 };
    let motion = anim.solve().unwrap();
    let rep = motion.report(&anim).unwrap();
    // Poses are in the space; ω = ΦᵀM(x − x_b), x_b + Φω over ≤ 5 terms of O(1) angles with a
    // dense M of condition ~10³: measured 9e-16; bound 1e-12.
    assert!(rep.keyframe_error <= 1e-12, "keyframe error {:e}", rep.keyframe_error);
    let ts: Vec<f64> = (0..=36).map(|j| 1.8 * j as f64 / 36.0).collect();
    let frames = motion.frames(&ts).unwrap();
    for f in frames.chunks(10) {
        // Φ has exact zeros on the fixed coordinate (projected back onto range P).
        assert_eq!(f[0], rest[0]);
    }
}

#[test]
fn luxo_keyframes_are_interpolated_in_the_algorithm2_space_with_the_foot_pinned() {
    let lamp = Luxo::standard(1.0, 2.0, 9.81).unwrap();
    let model = LinearisedModel::from_luxo(&lamp, None).unwrap();
    // The foot point (x₁, y₁) is pinned: 4 free angles.
    let mut c = Constraints::new(6, 1);
    c.fix_coordinate(0).unwrap();
    c.fix_coordinate(1).unwrap();
    let sub = c.subspace().unwrap();
    let rest = lamp.rest_state();
    let mut crouch = rest.clone();
    for (i, d) in [(2, -0.3), (3, 0.5), (4, -0.4), (5, 0.2)] {
        crouch[i] += d;
    }
    let dec =
        reduced(&model, &sub, &[rest.clone(), crouch.clone()], 1, &LuxoPoseModes { lamp: &lamp });
    // One difference and one mode per pose: at most 3 < 4.
    assert!(dec.dim() <= 3 && dec.dim() >= 1, "dim {}", dec.dim());
    let kfs = vec![
        Keyframe::hard(0.0, rest.clone()),
        Keyframe::hard(0.4, crouch.clone()),
        Keyframe::hard(1.0, rest.clone()),
    ];
    let anim = Animation::new(Arc::new(dec), kfs);
    let motion = anim.solve().unwrap();
    let rep = motion.report(&anim).unwrap();
    // As for the rod (6 coordinates of size ≤ 2): measured 2e-16; bound 1e-12.
    assert!(rep.keyframe_error <= 1e-12, "keyframe error {:e}", rep.keyframe_error);
    for t in [0.1, 0.25, 0.7, 0.95] {
        let x = motion.frame(t).unwrap();
        assert_eq!(&x[..2], &rest[..2], "the pinned foot moved at t = {t}");
    }
}

/// Frames of the same keyframes (a start velocity, a soft keyframe, damping) in two models.
fn same_animation(a: DecoupledModel, b: DecoupledModel, poses: &[Vec<f64>], v0: Vec<f64>) -> f64 {
    let kfs = vec![
        Keyframe::hard(0.0, poses[0].clone()).with_velocity(Velocity::Field(v0)),
        Keyframe::hard(0.5, poses[1].clone()),
        Keyframe::soft(0.9, poses[2].clone(), 40.0),
        Keyframe::hard(1.4, poses[0].clone()),
    ];
    let run = |d: DecoupledModel| {
        let mut x = Animation::new(Arc::new(d), kfs.clone());
        x.damping = Damping { alpha: 0.2, beta: 0.005 };
        let ts: Vec<f64> = (0..=28).map(|j| 1.4 * j as f64 / 28.0).collect();
        x.solve().unwrap().frames(&ts).unwrap()
    };
    let (fa, fb) = (run(a), run(b));
    let n = poses[0].len();
    let base: Vec<f64> = (0..=28).flat_map(|_| poses[0].clone()).collect();
    let disp = max_abs_diff(&fa, &base);
    assert!(disp > 1e-2 && fa.len() == 29 * n);
    max_abs_diff(&fa, &fb) / disp
}

#[test]
fn reduced_equals_full_for_chains_when_the_basis_spans_everything() {
    // A free-root 4-link rod (6 coordinates, dense metric, kernel: the two translations).
    let rod = Rod::uniform(4, 2.0, 1.0, 2.0, 9.81, true).unwrap();
    let model = LinearisedModel::from_rod(&rod, None).unwrap();
    let sub = Subspace::full(6, 1).unwrap();
    let rest = rod.rest_state();
    let poses = vec![rest.clone(), wiggle(&rest, 1, 0.3), wiggle(&rest, 2, 0.2)];
    let fd = full(&model, &sub);
    assert_eq!(fd.kernel().dim, 2, "{:?}", fd.eigenvalues());
    let rd = reduced(&model, &sub, &poses, 6, &RodPoseModes { rod: &rod });
    assert_eq!(rd.dim(), 6, "V spans the whole space");
    assert_eq!(rd.kernel().dim, 2, "{:?}", rd.eigenvalues());
    // Two M-orthonormal bases of one space: the same motion up to the dense eigensolvers'
    // rounding through the wiggly solves: measured 2e-15 (rod and lamp); bound 1e-9 of the
    // displacement, as for the meshes.
    let err = same_animation(fd, rd, &poses, vec![0.3, -0.1, 0.2, 0.0, -0.4, 0.1]);
    assert!(err <= 1e-9, "rod: full vs reduced {err:e} of the displacement");

    // The Luxo lamp, free (6 coordinates; K indefinite at its rest angles under gravity).
    let lamp = Luxo::standard(1.0, 2.0, 9.81).unwrap();
    let model = LinearisedModel::from_luxo(&lamp, None).unwrap();
    let rest = lamp.rest_state();
    let poses = vec![rest.clone(), wiggle(&rest, 1, 0.2), wiggle(&rest, 3, 0.15)];
    let fd = full(&model, &sub);
    // The two translations lie above three negative eigenvalues (dynamics::kernel orders by
    // magnitude).
    assert_eq!(fd.kernel().dim, 2, "{:?}", fd.eigenvalues());
    let rd = reduced(&model, &sub, &poses, 6, &LuxoPoseModes { lamp: &lamp });
    assert_eq!(rd.dim(), 6);
    let err = same_animation(fd, rd, &poses, vec![0.5, 0.8, 0.0, 0.3, -0.2, 0.1]);
    assert!(err <= 1e-9, "Luxo: full vs reduced {err:e} of the displacement");
}

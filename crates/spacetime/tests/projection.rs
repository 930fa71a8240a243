//! The projection cache of the interaction phase (`spacetime::Projection`): a cached solve is
//! the plain solve bit for bit, stays valid when times, weights, damping and the stiffness scale
//! change, needs `forget` when a pose changes, and clears itself for another animation shape.

mod common;

use common::*;
use eigen::NoProgress;
use spacetime::{
    Animation, Damping, Joint, Keyframe, LinearisedModel, Piece, PreprocessOptions, Projection,
    ReducedSpec, Space, StvkPoseModes, Velocity, preprocess,
};
use std::sync::Arc;

/// A reduced clamped bar with a soft middle keyframe and a second piece.
fn animation() -> (Animation, Vec<f64>) {
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, [0.0, -9.81, 0.0]);
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let rest = mm.rest.clone();
    let (a, b) = (bend(&rest, 0.2, 0.1), bend(&rest, -0.1, 0.05));
    let sub = clamped_subspace(&clamped);
    let modes = StvkPoseModes {
        mesh: &mesh,
        params: STVK,
        options: dynamics::linear::LinearOptions::default(),
    };
    let space = Space::Reduced(ReducedSpec::new(vec![rest.clone(), a.clone(), b.clone()], 4));
    let opts = PreprocessOptions::default();
    let dec = Arc::new(preprocess(&model, &sub, &space, Some(&modes), &opts, &NoProgress).unwrap());
    let up = Velocity::Uniform { vector: vec![0.0, 0.3, 0.0], vertices: vec![60, 61, 62] };
    let anim = Animation {
        models: vec![dec],
        pieces: vec![
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![
                    Keyframe::hard(0.0, rest.clone()),
                    Keyframe::soft(0.4, a.clone(), 50.0),
                    Keyframe::hard(0.8, b.clone()).with_velocity(up),
                ],
                joint: Joint::Smooth,
            },
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![Keyframe::hard(1.3, rest.clone())],
                joint: Joint::Smooth,
            },
        ],
        damping: Damping { alpha: 0.1, beta: 0.001 },
        stiffness_scale: 1.0,
        method: spacetime::Method::OnePoint,
    };
    (anim, a)
}

fn frames(a: &Animation, cache: Option<&mut Projection>) -> Vec<u64> {
    let m = match cache {
        Some(c) => a.solve_cached(c).unwrap(),
        None => a.solve().unwrap(),
    };
    let (t0, t1) = (m.start(), m.end());
    let ts: Vec<f64> = (0..=26).map(|j| (t0 + (t1 - t0) * j as f64 / 26.0).min(t1)).collect();
    m.frames(&ts).unwrap().iter().map(|x| x.to_bits()).collect()
}

#[test]
fn a_cached_solve_is_the_plain_solve_after_every_allowed_change() {
    let (mut a, _) = animation();
    let mut cache = Projection::new();
    assert_eq!(frames(&a, Some(&mut cache)), frames(&a, None));
    let filled = cache.len();
    assert!(filled >= 6, "poses, velocities and the joint are cached: {filled}");
    // Times (the soft keyframe now first), a weight, damping, stiffness: no re-projection.
    a.pieces[0].keyframes[0].time = 0.3;
    a.pieces[0].keyframes[1].time = 0.1;
    a.pieces[0].keyframes[1].weight = Some(5.0);
    a.damping = Damping { alpha: 0.3, beta: 0.0 };
    a.stiffness_scale = 2.0;
    assert_eq!(frames(&a, Some(&mut cache)), frames(&a, None), "bit for bit");
    // The soft keyframe became the first, an end with velocity 0: that zero vector is the one
    // new entry (no product); every pose and velocity projected before was reused.
    assert_eq!(cache.len(), filled + 1);
}

#[test]
fn a_changed_pose_needs_forget() {
    let (mut a, bent) = animation();
    let mut cache = Projection::new();
    let before = frames(&a, Some(&mut cache));
    // Move keyframe 1's pose: the stale cache still gives the old motion…
    a.pieces[0].keyframes[1] = Keyframe::soft(0.4, bent.iter().map(|x| 0.5 * x).collect(), 50.0);
    assert_eq!(frames(&a, Some(&mut cache)), before);
    // …and after forgetting that keyframe, the new one (as a fresh solve).
    cache.forget(0, 1);
    let after = frames(&a, Some(&mut cache));
    assert_ne!(after, before);
    let fresh = frames(&a, None);
    let close = after.iter().zip(&fresh).all(|(x, y)| {
        let (x, y) = (f64::from_bits(*x), f64::from_bits(*y));
        // One pose projected alone instead of in a batch: the same sums in another blocking,
        // rounding of |x| ≤ 1.2 over ~200 terms: 1e-13.
        (x - y).abs() <= 1e-13
    });
    assert!(close);
}

#[test]
fn another_shape_clears_the_cache() {
    let (mut a, _) = animation();
    let mut cache = Projection::new();
    frames(&a, Some(&mut cache));
    // One keyframe fewer in the first piece: the old entries would be misread.
    a.pieces[0].keyframes.remove(1);
    assert_eq!(frames(&a, Some(&mut cache)), frames(&a, None));
}

#[test]
fn a_keyframe_pose_that_inverts_a_tetrahedron_is_refused() {
    use spacetime::PoseModes;
    // The bar mirrored in x = 0.5 inverts every tetrahedron: its per-pose modes are refused,
    // naming the element and the pose, though StVK accepts either rest orientation.
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, [0.0, 0.0, 0.0]);
    let mirrored: Vec<f64> =
        mm.rest.chunks_exact(3).flat_map(|c| [1.0 - c[0], c[1], c[2]]).collect();
    let modes = StvkPoseModes {
        mesh: &mesh,
        params: STVK,
        options: dynamics::linear::LinearOptions::default(),
    };
    let sub = clamped_subspace(&clamped);
    let e = modes.modes(2, &mirrored, &sub, 4, &NoProgress).unwrap_err().to_string();
    assert!(e.contains("tetrahedron 0") && e.contains("inverted at keyframe pose 2"), "{e}");
    // The rest pose itself is fine.
    assert!(modes.modes(0, &mm.rest, &sub, 4, &NoProgress).is_ok());
}

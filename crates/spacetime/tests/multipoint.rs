//! Multi-point dynamics (thesis §2.8): blending and coupling of models linearised at the
//! keyframes. Oracles: with every state equal both reproduce the one-point motion; the motion
//! interpolates every keyframe; it is C² across every fade boundary, switch and keyframe
//! (one-sided jets from `Motion::jet`); negative eigenvalues are kept, never clamped.

use spacetime::{Method, PreprocessOptions, Scene, Side};
use std::f64::consts::FRAC_PI_2;
use std::path::Path;

/// A 4-link rod hanging from a fixed root (Fig. 2.10), three keyframes of growing bend; the
/// last one swings the tip above the root, where gravity makes `K(z)` indefinite.
fn rod_scene(method: &str, linearise_at: &str, extra: &str) -> Scene {
    let pose = |b: f64| -> Vec<f64> { (0..4).map(|i| -FRAC_PI_2 + b * (i + 1) as f64).collect() };
    let text = format!(
        r#"{{"version": 1,
 "model": {{"kind": "rod", "links": 4, "length": 4.0, "mass": 1.0, "bending": 1.0, "fix_root": true}},
 "gravity": [0, -9.81, 0],
 "method": "{method}", "linearise_at": {linearise_at} {extra},
 "keyframes": [
  {{"time": 0.0, "pose": {:?}}},
  {{"time": 1.0, "pose": {:?}}},
  {{"time": 2.5, "pose": {:?}, "velocity": [0.1, 0.2, 0.3, 0.4]}}]}}"#,
        pose(0.0),
        pose(0.5),
        pose(1.1),
    );
    Scene::from_json(&text, Path::new("rod.json")).unwrap_or_else(|e| panic!("{e}"))
}

fn solve(scene: &Scene) -> (spacetime::Prepared, spacetime::Motion) {
    let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress).unwrap();
    let motion = prepared.animation.solve().unwrap();
    (prepared, motion)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn times(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
}

#[test]
fn equal_states_reproduce_the_one_point_motion() {
    let (_, one) = solve(&rod_scene("one-point", r#""rest""#, ""));
    let ts = times(0.0, 2.5, 97);
    let reference = one.frames(&ts).unwrap();
    for method in ["blend", "couple"] {
        let (prepared, motion) = solve(&rod_scene(method, r#""rest""#, ""));
        // Every knot shares the one rest model.
        assert_eq!(prepared.animation.models.len(), 1, "{method}");
        let frames = motion.frames(&ts).unwrap();
        // Blending the same curve: 1·x + 0 rounding; coupling: the same spline re-solved with
        // the switches as extra knots (condition ~1e3 on angles of size 1).
        assert!(
            max_diff(&frames, &reference) < 1e-10,
            "{method}: {}",
            max_diff(&frames, &reference)
        );
    }
}

#[test]
fn blending_at_the_keyframes_interpolates_and_is_c2() {
    let scene = rod_scene("blend", r#""keyframes""#, "");
    assert_eq!(scene.method, Method::Blend);
    let (prepared, motion) = solve(&scene);
    assert_eq!(prepared.animation.models.len(), 3);
    let report = motion.report(&prepared.animation).unwrap();
    // Hard keyframes in the full space: rounding of the wiggly solve.
    assert!(report.keyframe_error < 1e-10, "{}", report.keyframe_error);
    let knots = [0.0, 1.0, 2.5];
    let mut checks: Vec<f64> = spacetime::multipoint::fade_boundaries(&knots);
    checks.extend([1.0]);
    for t in checks {
        let (l, r) = (motion.jet(t, Side::Left).unwrap(), motion.jet(t, Side::Right).unwrap());
        // Both one-sided formulas at the same time: equal to rounding (S, S', S'' vanish at the
        // window ends; the members are C² inside the piece).
        assert!(max_diff(&l.x, &r.x) < 1e-12, "x at {t}");
        assert!(max_diff(&l.v, &r.v) < 1e-10, "v at {t}");
        assert!(max_diff(&l.a, &r.a) < 1e-8, "a at {t}: {}", max_diff(&l.a, &r.a));
    }
    // The blend differs from every single member between keyframes (it really mixes).
    let (_, one) = solve(&rod_scene("one-point", r#""rest""#, ""));
    let mid = motion.frame(0.5).unwrap();
    assert!(max_diff(&mid, &one.frame(0.5).unwrap()) > 1e-3);
}

#[test]
fn negative_eigenvalues_are_kept() {
    let (prepared, motion) = solve(&rod_scene("blend", r#""keyframes""#, ""));
    let smallest: Vec<f64> = prepared.animation.models.iter().map(|m| m.eigenvalues()[0]).collect();
    // The rest state is a minimum (λ > 0); the last keyframe lifts the tip above the root.
    assert!(smallest[0] > 0.0, "{smallest:?}");
    assert!(smallest.iter().any(|&l| l < 0.0), "no negative λ: {smallest:?}");
    let report = motion.report(&prepared.animation).unwrap();
    assert!(report.keyframe_error < 1e-10);
    assert!(report.energy_f2.is_finite() && report.energy_f2 > 0.0);
}

#[test]
fn scene_errors_name_the_field() {
    let err = |method: &str, lin: &str, extra: &str| -> String {
        let pose =
            "[-1.5707963267948966, -1.5707963267948966, -1.5707963267948966, -1.5707963267948966]";
        let text = format!(
            r#"{{"version": 1, "model": {{"kind": "rod", "fix_root": true}}, "gravity": [0, -9.81, 0],
             "method": "{method}", "linearise_at": {lin},
             "keyframes": [{{"time": 0.0, "pose": {pose}}}, {{"time": 1.0, "pose": {pose} {extra}}}]}}"#
        );
        Scene::from_json(&text, Path::new("s.json")).unwrap_err().to_string()
    };
    let e = err("one-point", r#""keyframes""#, "");
    assert!(e.contains("linearise_at") && e.contains("blend"), "{e}");
    let e = err("wobble", r#""rest""#, "");
    assert!(e.contains("method"), "{e}");
    let e = err("couple", r#""keyframes""#, r#", "weight": 2.0"#);
    assert!(e.contains("keyframes[1].weight") && e.contains("coupling"), "{e}");
    // A missing pose file is named.
    let e = err("blend", r#"["a.txt"]"#, "");
    assert!(e.contains("a.txt"), "{e}");
    let e = err("blend", r#"["a.txt", "b.txt", "c.txt"]"#, "");
    assert!(e.contains("a.txt"), "{e}");
}

#[test]
fn coupling_at_the_keyframes_interpolates_and_is_c2_at_every_switch() {
    let (prepared, motion) = solve(&rod_scene("couple", r#""keyframes""#, ""));
    assert_eq!(motion.pieces().len(), 3, "one solved piece per model interval");
    let report = motion.report(&prepared.animation).unwrap();
    assert!(report.keyframe_error < 1e-10, "{}", report.keyframe_error);
    let knots = [0.0, 1.0, 2.5];
    let mut checks = spacetime::multipoint::switch_times(&knots);
    checks.push(1.0);
    for t in checks {
        let (l, r) = (motion.jet(t, Side::Left).unwrap(), motion.jet(t, Side::Right).unwrap());
        // The coupled KKT solve: C² through T_j to its backward error (≤ 1e-8 relative on
        // coordinates of size ~1, second derivatives of size ~10).
        assert!(max_diff(&l.x, &r.x) < 1e-10, "x at {t}: {}", max_diff(&l.x, &r.x));
        assert!(max_diff(&l.v, &r.v) < 1e-9, "v at {t}: {}", max_diff(&l.v, &r.v));
        assert!(max_diff(&l.a, &r.a) < 1e-8, "a at {t}: {}", max_diff(&l.a, &r.a));
    }
    // Coupling and blending are different motions between keyframes.
    let (_, blend) = solve(&rod_scene("blend", r#""keyframes""#, ""));
    assert!(max_diff(&motion.frame(0.5).unwrap(), &blend.frame(0.5).unwrap()) > 1e-4);
}

/// A quadratic potential `V(x) = ½ (x − x̄)ᵀ K (x − x̄) + Gᵀx` has the same linear model
/// wherever it is linearised: blending and coupling at any states give the one-point motion.
#[test]
fn a_quadratic_potential_gives_the_one_point_motion_at_any_states() {
    use dynamics::constraints::Subspace;
    use spacetime::{Animation, Keyframe, LinearisedModel, MassMatrix, Piece, Space};
    let n = 6;
    // A chain of springs with a soft anchor: K SPD, lumped masses.
    let mut t = Vec::new();
    for i in 0..n {
        t.push(faer::sparse::Triplet::new(i, i, 2.5 + 0.1 * i as f64));
        if i + 1 < n {
            t.push(faer::sparse::Triplet::new(i, i + 1, -1.0));
            t.push(faer::sparse::Triplet::new(i + 1, i, -1.0));
        }
    }
    let k = mesh_core::sparse::from_triplets(n, n, &t).unwrap();
    let xbar = vec![0.0; n];
    let g0: Vec<f64> = (0..n).map(|i| 0.3 - 0.05 * i as f64).collect();
    let mass = MassMatrix::Lumped((0..n).map(|i| 1.0 + 0.2 * i as f64).collect());
    let at = |z: &[f64]| {
        let mut grad = g0.clone();
        for tr in mesh_core::sparse::to_triplets(&k) {
            grad[tr.row] += tr.val * (z[tr.col] - xbar[tr.col]);
        }
        LinearisedModel::new(1, z.to_vec(), mass.clone(), k.clone(), grad).unwrap()
    };
    let poses: Vec<Vec<f64>> = (0..4)
        .map(|j| (0..n).map(|i| ((i * 7 + j * 3) % 5) as f64 * 0.2 - 0.4).collect())
        .collect();
    let times = [0.0, 0.7, 1.5, 2.0];
    let keyframes: Vec<Keyframe> =
        times.iter().zip(&poses).map(|(&t, x)| Keyframe::hard(t, x.clone())).collect();
    let sub = Subspace::full(n, 1).unwrap();
    let opts = PreprocessOptions::default();
    let linear: Vec<LinearisedModel> = poses.iter().map(|z| at(z)).collect();
    let refs: Vec<&LinearisedModel> = linear.iter().collect();
    let models =
        spacetime::preprocess_many(&refs, &sub, &Space::Full, None, &opts, &eigen::NoProgress)
            .unwrap();
    let one =
        spacetime::preprocess(&at(&xbar), &sub, &Space::Full, None, &opts, &eigen::NoProgress)
            .unwrap();
    let mut all: Vec<std::sync::Arc<spacetime::DecoupledModel>> =
        models.into_iter().map(std::sync::Arc::new).collect();
    all.push(std::sync::Arc::new(one));
    let ts = times_between(0.0, 2.0, 61);
    let mut one_point = Animation::new(std::sync::Arc::clone(&all[4]), keyframes.clone());
    one_point.damping.alpha = 0.3;
    let reference = one_point.solve().unwrap().frames(&ts).unwrap();
    for method in [Method::Blend, Method::Couple] {
        let anim = Animation {
            models: all.clone(),
            pieces: vec![Piece {
                model: 0,
                models: vec![0, 1, 2, 3],
                keyframes: keyframes.clone(),
                joint: spacetime::Joint::Smooth,
            }],
            damping: one_point.damping,
            stiffness_scale: 1.0,
            method,
        };
        let frames = anim.solve().unwrap().frames(&ts).unwrap();
        // Each model is the same linear model in other coordinates (eigenvectors of equal λ
        // may rotate): agreement to the rounding of the dense decouple and the solves.
        let e = max_diff(&frames, &reference);
        assert!(e < 1e-9, "{method:?}: {e}");
    }
}

fn times_between(a: f64, b: f64, n: usize) -> Vec<f64> {
    times(a, b, n)
}

/// Two pieces joined at a shared keyframe (the joint knot takes the previous piece's last
/// state): both methods interpolate every keyframe and join C¹ (the joint velocity is given).
#[test]
fn compound_pieces_join_at_their_shared_keyframe() {
    let pose = |b: f64| -> Vec<f64> { (0..4).map(|i| -FRAC_PI_2 + b * (i + 1) as f64).collect() };
    for method in ["blend", "couple"] {
        let text = format!(
            r#"{{"version": 1,
 "model": {{"kind": "rod", "links": 4, "length": 4.0, "mass": 1.0, "bending": 1.0, "fix_root": true}},
 "gravity": [0, -9.81, 0], "method": "{method}", "linearise_at": "keyframes",
 "pieces": [
  {{"keyframes": [{{"time": 0.0, "pose": {:?}}}, {{"time": 1.0, "pose": {:?}}},
                 {{"time": 2.0, "pose": {:?}, "velocity": [0.3, 0.1, -0.2, 0.4]}}]}},
  {{"keyframes": [{{"time": 2.8, "pose": {:?}}}, {{"time": 3.5, "pose": {:?}}}]}}]}}"#,
            pose(0.0),
            pose(0.4),
            pose(0.7),
            pose(0.2),
            pose(-0.3),
        );
        let scene = Scene::from_json(&text, Path::new("two.json")).unwrap();
        let (prepared, motion) = solve(&scene);
        // Piece 1 has three knots (joint + 2 keyframes), each its own model; the joint's
        // state is piece 0's last keyframe, in piece 1's (equal) constraints: shared.
        assert_eq!(prepared.animation.pieces[1].models.len(), 3, "{method}");
        let report = motion.report(&prepared.animation).unwrap();
        assert!(report.keyframe_error < 1e-10, "{method}: {}", report.keyframe_error);
        let (l, r) = (motion.jet(2.0, Side::Left).unwrap(), motion.jet(2.0, Side::Right).unwrap());
        assert!(max_diff(&l.x, &r.x) < 1e-12, "{method}: x at the joint");
        // The joint velocity is prescribed on both sides.
        assert!(max_diff(&l.v, &r.v) < 1e-10, "{method}: v at the joint {}", max_diff(&l.v, &r.v));
        assert!(max_diff(&l.v, &[0.3, 0.1, -0.2, 0.4]) < 1e-10, "{method}");
    }
}

/// A cross-faded joint (`"joint": "cross-fade"`): for every method the motion still
/// interpolates every keyframe and the joint velocity, and is C² across the joint and the end of
/// its window (the change of ẍ over [t − ε, t + ε] shrinks like ε), where a smooth joint's ẍ
/// jumps; the jet is the derivative of the frames; frames (the batch path) agree with the jet,
/// and the glTF-style weights sum to one.
#[test]
fn a_cross_faded_joint_is_c2() {
    let pose = |b: f64| -> Vec<f64> { (0..4).map(|i| -FRAC_PI_2 + b * (i + 1) as f64).collect() };
    for method in ["one-point", "blend", "couple"] {
        let text = |joint: &str| {
            let lin = if method == "one-point" { "rest" } else { "keyframes" };
            format!(
                r#"{{"version": 1,
 "model": {{"kind": "rod", "links": 4, "length": 4.0, "mass": 1.0, "bending": 1.0, "fix_root": true}},
 "gravity": [0, -9.81, 0], "method": "{method}", "linearise_at": "{lin}",
 "pieces": [
  {{"keyframes": [{{"time": 0.0, "pose": {:?}}}, {{"time": 1.0, "pose": {:?}}},
                 {{"time": 2.0, "pose": {:?}, "velocity": [0.3, 0.1, -0.2, 0.4]}}]}},
  {{"joint": {joint}, "keyframes": [{{"time": 2.8, "pose": {:?}}}, {{"time": 3.5, "pose": {:?}}}]}}]}}"#,
                pose(0.0),
                pose(0.4),
                pose(0.7),
                pose(0.2),
                pose(-0.3),
            )
        };
        // max |ẍ(t + ε) − ẍ(t − ε)| and the same for x and ẋ.
        let change = |motion: &spacetime::Motion, t: f64, e: f64| {
            let (l, r) =
                (motion.jet(t - e, Side::Left).unwrap(), motion.jet(t + e, Side::Right).unwrap());
            [max_diff(&l.x, &r.x), max_diff(&l.v, &r.v), max_diff(&l.a, &r.a)]
        };
        let smooth = Scene::from_json(&text(r#""smooth""#), Path::new("two.json")).unwrap();
        let (_, smooth) = solve(&smooth);
        let a_jump = change(&smooth, 2.0, 1e-6)[2];
        // The two pieces' accelerations at the joint differ by O(1) (observed 0.4–3).
        assert!(a_jump > 1e-2, "{method}: smooth joint acceleration jump {a_jump}");

        let scene = Scene::from_json(&text(r#""cross-fade""#), Path::new("two.json")).unwrap();
        let (prepared, motion) = solve(&scene);
        let report = motion.report(&prepared.animation).unwrap();
        assert!(report.keyframe_error < 1e-10, "{method}: {}", report.keyframe_error);
        // The window: the first quarter of [2, 2.8].
        let (lo, hi) = spacetime::multipoint::join_window(2.0, 2.8);
        assert_eq!((lo, hi), (2.0, 2.2));
        for t in [lo, hi] {
            let (big, small) = (change(&motion, t, 1e-4), change(&motion, t, 1e-5));
            // C²: each change is O(ε) (the next derivative times 2ε): a tenth of the change at
            // ten times ε, 0.2 with margin for the O(ε²) terms; 1e-9 for rounding of values ≲ 20.
            for q in 0..3 {
                assert!(
                    small[q] <= 0.2 * big[q] + 1e-9,
                    "{method} t = {t} order {q}: {small:?} {big:?}"
                );
            }
            assert!(small[2] < 1e-2 * a_jump, "{method} t = {t}: {small:?}");
        }
        let at = motion.jet(2.0, Side::Right).unwrap();
        assert!(max_diff(&at.v, &[0.3, 0.1, -0.2, 0.4]) < 1e-10, "{method}: joint velocity");
        // The jet is the derivative of the frames inside the window: central differences with
        // h = 1e-5 (truncation h²/6 · |x‴| ≲ 1e-9, rounding 1e-16/h ≈ 1e-11).
        for t in [2.03, 2.1, 2.17] {
            let h = 1e-5;
            let jet = motion.jet(t, Side::Left).unwrap();
            let (xp, xm) = (motion.frame(t + h).unwrap(), motion.frame(t - h).unwrap());
            let fd: Vec<f64> = xp.iter().zip(&xm).map(|(p, m)| (p - m) / (2.0 * h)).collect();
            assert!(max_diff(&fd, &jet.v) < 1e-7, "{method} t = {t}: v {}", max_diff(&fd, &jet.v));
            let (vp, vm) = (motion.velocity(t + h).unwrap(), motion.velocity(t - h).unwrap());
            let fa: Vec<f64> = vp.iter().zip(&vm).map(|(p, m)| (p - m) / (2.0 * h)).collect();
            assert!(max_diff(&fa, &jet.a) < 1e-6, "{method} t = {t}: a {}", max_diff(&fa, &jet.a));
        }
        // Outside the window the motion is the smooth-joint motion itself.
        for t in [0.5, 1.7, 1.99, 2.25, 3.2] {
            let d = max_diff(&motion.frame(t).unwrap(), &smooth.frame(t).unwrap());
            assert!(d < 1e-12, "{method} t = {t}: {d}");
        }
        // Inside it, frames (batched) equal the jet, and the weights of the morph-target export
        // sum to one.
        let ts = times(lo, hi, 9);
        let frames = motion.frames(&ts).unwrap();
        for (q, &t) in ts.iter().enumerate() {
            let jet = motion.jet(t, Side::Left).unwrap();
            let d = max_diff(&frames[q * 4..(q + 1) * 4], &jet.x);
            assert!(d < 1e-12, "{method} t = {t}: frames vs jet {d}");
            let w: f64 = motion.weighted_coordinates(t).unwrap().iter().map(|s| s.1).sum();
            assert!((w - 1.0).abs() < 1e-15, "{method} t = {t}: weights {w}");
        }
        // And the cross-fade changes the motion inside it (it is not a no-op).
        let d = max_diff(&motion.frame(2.1).unwrap(), &smooth.frame(2.1).unwrap());
        assert!(d > 1e-6, "{method}: {d}");
    }
    // The first piece has no joint to cross-fade.
    let text = format!(
        r#"{{"version": 1, "model": {{"kind": "rod", "fix_root": true}},
 "pieces": [{{"joint": "cross-fade", "keyframes": [{{"time": 0.0, "pose": {:?}}}, {{"time": 1.0, "pose": {:?}}}]}}]}}"#,
        pose(0.0),
        pose(0.3)
    );
    let e = Scene::from_json(&text, Path::new("s.json")).unwrap_err().to_string();
    assert!(e.contains("pieces[0].joint") && e.contains("no joint"), "{e}");
}

/// A multi-point piece keeps its fixed coordinates where its keyframes have them, not at rest:
/// refused for one-point (linearised at rest), accepted and held for multi-point.
#[test]
fn fixed_points_follow_the_pieces_states_not_rest() {
    let pose = |b: f64| -> Vec<f64> {
        (0..4).map(|i| if i == 0 { -FRAC_PI_2 + 0.3 } else { -FRAC_PI_2 + b * i as f64 }).collect()
    };
    let text = |method: &str, lin: &str| {
        format!(
            r#"{{"version": 1,
 "model": {{"kind": "rod", "links": 4, "length": 4.0, "mass": 1.0, "bending": 1.0, "fix_root": true}},
 "gravity": [0, -9.81, 0], "method": "{method}", "linearise_at": "{lin}", "fixed": {{"vertices": [0]}},
 "keyframes": [{{"time": 0.0, "pose": {:?}}}, {{"time": 1.0, "pose": {:?}}}, {{"time": 2.0, "pose": {:?}}}]}}"#,
            pose(0.1),
            pose(0.5),
            pose(-0.2)
        )
    };
    let e = Scene::from_json(&text("one-point", "rest"), Path::new("f.json")).unwrap_err();
    assert!(e.to_string().contains("is fixed but the pose moves it"), "{e}");
    for method in ["blend", "couple"] {
        let scene = Scene::from_json(&text(method, "keyframes"), Path::new("f.json")).unwrap();
        let (_, motion) = solve(&scene);
        for t in times(0.0, 2.0, 40) {
            // A fixed coordinate is outside every Φ_j: its state's value, up to the rounding
            // of the constraint basis' zero rows times |ω| ≲ 10 (a few ulps of 1.27).
            let x0 = motion.frame(t).unwrap()[0];
            assert!((x0 - (-FRAC_PI_2 + 0.3)).abs() < 1e-14, "{method} t = {t}: {x0}");
        }
    }
}

/// `Scene::preprocess_cached` keeps a multi-point preprocess (every knot's model) and reloads it
/// bit for bit.
#[test]
fn a_multipoint_preprocess_file_reloads_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("modal-multipoint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("pre.json");
    let scene = rod_scene("couple", r#""keyframes""#, "");
    let opts = PreprocessOptions::default();
    let (a, cached) = scene.preprocess_cached(&file, &opts, &eigen::NoProgress).unwrap();
    assert!(!cached);
    let (b, cached) = scene.preprocess_cached(&file, &opts, &eigen::NoProgress).unwrap();
    assert!(cached);
    assert_eq!(a.model_states, b.model_states);
    assert_eq!(a.animation.pieces, b.animation.pieces);
    let ts = times(0.0, 2.5, 31);
    let fa = a.animation.solve().unwrap().frames(&ts).unwrap();
    let fb = b.animation.solve().unwrap().frames(&ts).unwrap();
    assert!(fa.iter().zip(&fb).all(|(x, y)| x.to_bits() == y.to_bits()));
    // Another linearisation is another key: recomputed.
    let other = rod_scene("couple", r#""rest""#, "");
    assert!(!other.preprocess_cached(&file, &opts, &eigen::NoProgress).unwrap().1);
    let _ = std::fs::remove_dir_all(&dir);
}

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

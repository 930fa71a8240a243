//! The scenes under `examples/scenes/` (thesis Figs. 2.10–2.13, 2.16, 2.17, 2.19, 2.20): they
//! are exactly what the generator (`examples/scenes/` of this crate) writes, they load, and the
//! small ones show the figures' behaviour (stiffer swings more often; a heavier soft keyframe jumps
//! higher; a sliding base stays on the floor).

#[allow(dead_code)] // the example's `main` and figure code are not used here
#[path = "../examples/scenes/main.rs"]
mod scenes;

use spacetime::{PreprocessOptions, Scene};
use std::path::{Path, PathBuf};

fn committed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes")
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "README.md")
        .collect();
    v.sort();
    v
}

#[test]
fn committed_scenes_are_what_the_generator_writes() {
    let fresh = std::env::temp_dir().join(format!("modal-scenes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&fresh);
    scenes::generate(&fresh).unwrap();
    assert_eq!(names(&fresh), names(&committed()));
    for n in names(&fresh) {
        let a = std::fs::read(fresh.join(&n)).unwrap();
        let b = std::fs::read(committed().join(&n)).unwrap();
        assert!(a == b, "examples/scenes/{n} differs from the generator's output: rerun it");
    }
    let _ = std::fs::remove_dir_all(&fresh);
}

#[test]
fn every_scene_loads() {
    for n in names(&committed()).into_iter().filter(|n| n.ends_with(".json")) {
        let s = Scene::load(&committed().join(&n)).unwrap_or_else(|e| panic!("{n}: {e}"));
        assert!(!s.pieces.is_empty(), "{n}");
    }
}

/// `f` of the drawn points at `count + 1` uniform times, and the motion's keyframe error.
fn sampled(
    name: &str,
    count: usize,
    f: impl Fn(&[mesh_core::Vec3]) -> f64,
) -> (Vec<f64>, f64, Scene) {
    let scene = Scene::load(&committed().join(name)).unwrap();
    let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress).unwrap();
    let motion = prepared.animation.solve().unwrap();
    let report = motion.report(&prepared.animation).unwrap();
    let (a, b) = (motion.start(), motion.end());
    let times: Vec<f64> =
        (0..=count).map(|k| (a + (b - a) * k as f64 / count as f64).min(b)).collect();
    let frames = motion.frames(&times).unwrap();
    let values =
        frames.chunks_exact(motion.n()).map(|x| f(&scene.body.points(x).unwrap())).collect();
    (values, report.keyframe_error, scene)
}

fn turns(v: &[f64]) -> usize {
    v.windows(3).filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0).count()
}

#[test]
fn the_stiffer_rod_swings_more_often() {
    let tip = |p: &[mesh_core::Vec3]| p[p.len() - 1].x;
    let (soft, e1, _) = sampled("rod_swing.json", 3000, tip);
    let (stiff, e4, _) = sampled("rod_swing_stiff.json", 3000, tip);
    // Hard keyframes to rounding (|θ| ≤ 2, the dense decoupling's residual ~1e-15).
    assert!(e1 < 1e-12 && e4 < 1e-12, "{e1} {e4}");
    // Fig. 2.10: stiffness scale 4 doubles every frequency: more turning points of the tip.
    assert!(turns(&stiff) >= turns(&soft) + 2, "{} vs {}", turns(&stiff), turns(&soft));
}

#[test]
fn a_heavier_soft_keyframe_makes_the_lamp_jump_higher() {
    let base = |p: &[mesh_core::Vec3]| p[0].y;
    let top = |v: &[f64]| v.iter().fold(f64::NEG_INFINITY, |m, &y| m.max(y));
    let (light, _, _) = sampled("luxo_jump_light.json", 1000, base);
    let (heavy, _, _) = sampled("luxo_jump_heavy.json", 1000, base);
    // Fig. 2.11: the weight of the middle keyframe (base height 0.8) sets the jump's height.
    assert!(top(&heavy) > 0.5 && top(&heavy) < 0.8, "{}", top(&heavy));
    assert!(top(&light) < 0.1 * top(&heavy), "{} vs {}", top(&light), top(&heavy));
}

#[test]
fn the_sliding_base_stays_on_the_floor() {
    let scene = Scene::load(&committed().join("solid_slide.json")).unwrap();
    let rest = scene.body.points(&scene.body.rest_state()).unwrap();
    let floor: Vec<usize> = (0..rest.len()).filter(|&v| rest[v].y == 0.0).collect();
    let (lift, err, _) = sampled("solid_slide.json", 200, |p| {
        floor.iter().map(|&v| p[v].y.abs()).fold(0.0, f64::max)
    });
    // The basis lies in the sliding subspace (y components of base vertices are exactly 0).
    assert_eq!(lift.iter().fold(0.0f64, |m, &y| m.max(y)), 0.0);
    assert!(err < 1e-12, "{err}");
    let (x, _, _) =
        sampled("solid_slide.json", 400, |p| p.iter().map(|v| v.x).sum::<f64>() / p.len() as f64);
    // The sideways start velocity carries it away and the end keyframe brings it back.
    let far = x.iter().fold(0.0f64, |m, &c| m.max(c - x[0]));
    assert!(far > 0.1, "{far}");
    assert!((x[x.len() - 1] - x[0]).abs() < 1e-12);
}

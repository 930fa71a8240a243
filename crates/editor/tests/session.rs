//! The editing session without HTTP: edits re-solve and change the motion, bad edits leave
//! every byte of the state as it was, the downloaded scene reproduces the frames exactly, and
//! the morph-target form the page draws equals the motion.

use editor::{Edit, Representation, Session};
use spacetime::export::MorphBasis;
use spacetime::{PreprocessOptions, Scene};
use std::path::{Path, PathBuf};

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes").join(name)
}

fn session(name: &str) -> Session {
    let path = scene_path(name);
    let text = std::fs::read_to_string(&path).unwrap();
    session_from(&text, &path)
}

fn session_from(text: &str, path: &Path) -> Session {
    let scene = Scene::from_json(text, path).unwrap();
    let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress).unwrap();
    Session::new(scene, text, prepared, 30.0).unwrap()
}

fn edit(json: &str) -> Edit {
    Edit::from_json(json.as_bytes()).unwrap()
}

#[test]
fn an_edit_changes_the_frames_and_keeps_the_keyframes() {
    let mut s = session("walker_blend.json");
    let before = s.frames().values.clone();
    let id = s.info().keyframes.len() / 2;
    let t = s.info().keyframes[id].time;
    let (lo, hi) = (s.info().keyframes[id - 1].time, s.info().keyframes[id + 1].time);
    let new_t = t + 0.25 * (hi - t);
    assert!(new_t > lo && new_t < hi);
    s.apply(&edit(&format!(
        r#"{{"stiffness_scale": 2.0, "alpha": 0.5, "keyframes": [{{"id": {id}, "time": {new_t}}}]}}"#
    )))
    .unwrap();
    assert_eq!(s.serial(), 1);
    assert_eq!(s.info().keyframes[id].time, new_t);
    assert_eq!(s.animation().stiffness_scale, 2.0);
    assert_ne!(s.frames().values, before);
    // Hard keyframes are still interpolated at their new times: the residual is rounding of
    // the wiggly solve (the validate fixtures hold one-point scenes to 1e-9 relative).
    let report = s.motion().report(s.animation()).unwrap();
    assert!(report.keyframe_error < 1e-8, "keyframe error {}", report.keyframe_error);
}

#[test]
fn a_bad_edit_changes_nothing() {
    let mut s = session("solid_slide.json");
    s.apply(&edit(r#"{"beta": 0.01}"#)).unwrap();
    let frames = s.frames_bytes();
    let json = s.scene_json().unwrap();
    let n = s.info().keyframes.len();
    for (bad, says) in [
        (r#"{"alpha": -1}"#.to_string(), "negative"),
        (r#"{"alpha": null}"#.to_string(), "finite"),
        (r#"{"stiffness_scale": null, "beta": 0.5}"#.to_string(), "finite"),
        (r#"{"keyframes": [{"id": 0, "time": 3.0}]}"#.to_string(), "increase"),
        (r#"{"keyframes": [{"id": 1, "time": null}]}"#.to_string(), "finite"),
        (format!(r#"{{"keyframes": [{{"id": {n}, "time": 1}}]}}"#), "no keyframe"),
        (r#"{"keyframes": [{"id": 1, "weight": 2}]}"#.to_string(), "hard"),
        (r#"{"keyframes": [{"id": 0, "velocity": [1, 0]}]}"#.to_string(), "components"),
        (r#"{"keyframes": [{"id": 0, "velocity": [0, 0, 1]}]}"#.to_string(), "reduced space"),
        // Removing or zeroing the velocity a reduced space was built with: the downloaded
        // scene would build another space.
        (r#"{"keyframes": [{"id": 0, "velocity": null}]}"#.to_string(), "scale it"),
        (r#"{"keyframes": [{"id": 0, "velocity": [0, 0, 0]}]}"#.to_string(), "reduced space"),
        (r#"{"keyframes": [{"id": 1, "velocity": [1, 0, 0]}]}"#.to_string(), "not be edited"),
        (r#"{"keyframes": [{"id": 1, "time": 2.5}, {"id": 1, "time": 2.6}]}"#.to_string(), "twice"),
        // A good change before a bad one in the same edit is not applied either.
        (r#"{"beta": 0.2, "keyframes": [{"id": 1, "time": -1}]}"#.to_string(), "increase"),
    ] {
        let e = s.apply(&edit(&bad)).unwrap_err().to_string();
        assert!(e.contains(says), "{bad}: {e}");
        assert_eq!(s.frames_bytes(), frames, "{bad} changed the frames");
        assert_eq!(s.scene_json().unwrap(), json, "{bad} changed the scene");
        assert_eq!(s.serial(), 1);
    }
    // The reduced space holds the scene's velocity direction: scaling it is accepted.
    s.apply(&edit(r#"{"keyframes": [{"id": 0, "velocity": [3.0, 0, 0]}]}"#)).unwrap();
    assert_ne!(s.frames_bytes(), frames);
}

#[test]
fn the_downloaded_scene_reproduces_the_frames_bit_for_bit() {
    for name in ["block_jump.json", "solid_slide.json"] {
        let mut s = session(name);
        let info = s.info();
        let id = 1;
        let t = 0.5 * (info.keyframes[0].time + info.keyframes[1].time).max(info.keyframes[0].time);
        let t = if id + 1 < info.keyframes.len() {
            0.5 * (t + info.keyframes[id].time)
        } else {
            info.keyframes[id].time - 0.1
        };
        let velocity = match info.keyframes[0].velocity_editable {
            Some(_) if name == "solid_slide.json" => r#", "velocity": [2.5, 0, 0]"#,
            Some(_) => r#", "velocity": [0.1, 0.2, 0.3]"#,
            None => "",
        };
        s.apply(&edit(&format!(
            r#"{{"stiffness_scale": 0.5, "alpha": 0.3, "beta": 0.001,
                "keyframes": [{{"id": {id}, "time": {t}}}, {{"id": 0{velocity}}}]}}"#
        )))
        .unwrap();
        let text = s.scene_json().unwrap();
        // Saved beside the original, the file reads the same poses: from_json with its path.
        let again = session_from(&text, &scene_path(name));
        assert_eq!(again.frames().times, s.frames().times, "{name}");
        assert_eq!(again.frames().values, s.frames().values, "{name}");
        assert_eq!(again.info().keyframes[id].time, t);
    }
}

#[test]
fn the_morph_targets_are_the_motion() {
    for name in ["walker_blend.json", "walker_couple.json", "solid_slide.json"] {
        let s = session(name);
        assert_eq!(s.representation(), Representation::Targets, "{name}");
        let body = &s.scene().body;
        let basis = MorphBasis::new(body, s.motion(), 128).unwrap().unwrap();
        let times = &s.frames().times;
        let w = basis.weights(s.motion(), times).unwrap();
        let x = s.motion().frames(times).unwrap();
        let n = s.motion().n();
        let k = basis.targets.len();
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for f in 0..times.len() {
            for (i, &v) in basis.vertices.iter().enumerate() {
                let mut p = basis.base[i];
                for t in 0..k {
                    p += basis.targets[t][i] * w[f * k + t];
                }
                let q = &x[f * n + 3 * v..f * n + 3 * v + 3];
                worst =
                    worst.max((p.x - q[0]).abs().max((p.y - q[1]).abs()).max((p.z - q[2]).abs()));
                scale = scale.max(q[0].abs().max(q[1].abs()).max(q[2].abs()));
            }
        }
        // Two evaluations of x_b + Φω (the batch frames use one-step recurrences, ≤ 32 ε
        // relative per mode, docs of Motion::frame) summed over ≤ 128 targets.
        assert!(worst <= 1e-10 * scale.max(1.0), "{name}: {worst:e}");
    }
}

#[test]
fn rods_are_sent_as_positions() {
    let mut s = session("rod_swing.json");
    assert_eq!(s.representation(), Representation::Positions);
    let info = s.info();
    assert_eq!(info.drawing, "segments");
    assert_eq!(s.frames().width, 3 * info.vertices);
    let before = s.frames().values.clone();
    s.apply(&edit(r#"{"stiffness_scale": 4}"#)).unwrap();
    assert_ne!(s.frames().values, before);
}

#[test]
fn a_time_range_too_long_to_send_is_refused() {
    let mut s = session("solid_slide.json");
    let frames = s.frames_bytes();
    // 10⁵ s at 30 fps: 3·10⁶ frames of 15 weights, 4.5·10⁷ values: over MAX_FRAME_VALUES.
    let e = s.apply(&edit(r#"{"keyframes": [{"id": 1, "time": 1e5}]}"#)).unwrap_err();
    assert!(e.to_string().contains("more than the editor sends"), "{e}");
    assert_eq!(s.frames_bytes(), frames);
}

#[test]
fn a_baked_gltf_too_long_to_write_is_refused() {
    let path = scene_path("rod_swing.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let scene = Scene::from_json(&text, &path).unwrap();
    let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress).unwrap();
    // A rod is baked (one target per frame): at 1000 fps, 5 s are 5001 frames, over 4096.
    let mut s = Session::new(scene, &text, prepared, 1000.0).unwrap();
    let last = s.info().keyframes.len() - 1;
    s.apply(&edit(&format!(r#"{{"keyframes": [{{"id": {last}, "time": 5.0}}]}}"#))).unwrap();
    assert_eq!(s.frames().times.len(), 5001);
    let e = s.glb().unwrap_err().to_string();
    assert!(e.contains("too many to bake"), "{e}");
}

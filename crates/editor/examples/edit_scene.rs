//! Edit a scene without a browser: preprocess once, then a few edits of the interaction
//! parameters, each re-solving only the wiggly splines (thesis Algorithm 1), and the scene file
//! with the edits. `modal serve` does the same behind its HTTP routes.
//!
//! `cargo run -p modal-editor --example edit_scene [SCENE.json]` (default: the sliding solid).

use editor::{Edit, Session};
use spacetime::{PreprocessOptions, Scene};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes/solid_slide.json")
    });
    let text = std::fs::read_to_string(&path)?;
    let scene = Scene::from_json(&text, &path)?;
    let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress)?;
    println!("preprocess: {:.3} s", prepared.seconds);
    let mut session = Session::new(scene, &text, prepared, 30.0)?;
    let info = session.info();
    println!(
        "{}: {} keyframes, {} drawn vertices, {} morph targets, {:?} frames",
        info.name,
        info.keyframes.len(),
        info.vertices,
        info.targets,
        session.frames().times.len()
    );
    let last = info.keyframes.len() - 1;
    let later = info.keyframes[last].time + 0.5;
    for edit in [
        r#"{"stiffness_scale": 2.0}"#.to_string(),
        r#"{"alpha": 0.5, "beta": 0.002}"#.to_string(),
        format!(r#"{{"keyframes": [{{"id": {last}, "time": {later}}}]}}"#),
        // Refused (times must increase): the session stays as it was.
        r#"{"keyframes": [{"id": 0, "time": 100}]}"#.to_string(),
    ] {
        let t = Instant::now();
        match session.apply(&Edit::from_json(edit.as_bytes())?) {
            Ok(()) => println!(
                "{edit}: update {:.3} ms, serial {}",
                1e3 * t.elapsed().as_secs_f64(),
                session.serial()
            ),
            Err(e) => println!("{edit}: refused: {e}"),
        }
    }
    println!("{}", session.scene_json()?);
    Ok(())
}

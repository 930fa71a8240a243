//! The example scenes of thesis chapter 2 (Figs. 2.10–2.13, 2.16; the multi-point ones of
//! Figs. 2.17, 2.19, 2.20 in `multipoint.rs`), generated from code:
//!
//! ```sh
//! cargo run --release -p modal-spacetime --example scenes -- examples/scenes
//! cargo run --release -p modal-spacetime --example scenes -- examples/scenes --figures --pictures docs/spacetime
//! ```
//!
//! The first writes the scene files, meshes and poses into the folder (what is committed under
//! `examples/scenes/`); `--figures` then animates every scene and prints the figures quoted in
//! `docs/spacetime.md` (swings, jump heights, the wave's lag, sliding), and `--pictures DIR`
//! writes each scene's contact sheet (the same picture as `modal animate --preview`);
//! `--multipoint` limits `--figures` to the multi-point scenes.
//!
//! `scenes --real MESH OUT_DIR` writes the real-mesh scene of issue 17 (a closed scan as a free
//! shell, rest → smooth bend → rest) for `modal animate OUT_DIR/real_bend.json`.

use mesh_core::Vec3;
use mesh_core::VertexAttributes;
use mesh_core::generate::{BlockParams, TetBoxParams, block, tet_box};
use mesh_core::io::{AnyMesh, WriteOptions};
use spacetime::export::contact_sheet;
use spacetime::{PreprocessOptions, Scene};
use std::f64::consts::FRAC_PI_2;
use std::path::Path;

#[path = "multipoint.rs"]
mod multipoint;

type Error = Box<dyn std::error::Error>;

/// The block of Figs. 2.12–2.13: a closed shell 1 × 2 × 1, 6 × 16 × 6 cells (458 vertices).
const BLOCK_SIZE: [f64; 3] = [1.0, 2.0, 1.0];

fn write(dir: &Path, name: &str, text: &str) -> Result<(), Error> {
    mesh_core::io::write_atomic(&dir.join(name), text.as_bytes())?;
    Ok(())
}

/// `x y z` lines at full precision (Rust's shortest round-trip digits).
fn points_text(p: &[Vec3]) -> String {
    p.iter().map(|v| format!("{} {} {}\n", v.x, v.y, v.z)).collect()
}

fn rod_scenes(dir: &Path) -> Result<(), Error> {
    // Fig. 2.10: a 4-link rod hanging from a fixed root, from straight (rest) to bent and back
    // to rest's velocity 0, at stiffness scales 1 and 4 (σ = 2: twice the frequencies).
    let straight = [-FRAC_PI_2; 4];
    let bent: Vec<f64> = (0..4).map(|i| -FRAC_PI_2 + 0.35 * (i + 1) as f64).collect();
    for (name, s) in [("rod_swing.json", 1.0), ("rod_swing_stiff.json", 4.0)] {
        let text = format!(
            r#"{{"version": 1,
 "model": {{"kind": "rod", "links": 4, "length": 4.0, "mass": 1.0, "bending": 1.0, "fix_root": true}},
 "gravity": [0, -9.81, 0],
 "keyframes": [
  {{"time": 0.0, "pose": {straight:?}}},
  {{"time": 3.0, "pose": {bent:?}}}],
 "stiffness_scale": {s:?}}}
"#
        );
        write(dir, name, &text)?;
    }
    Ok(())
}

fn luxo_scenes(dir: &Path) -> Result<(), Error> {
    // Fig. 2.11: the lamp crouches, jumps and lands 1.2 further; the middle keyframe (base
    // raised to 0.8, arm stretched) is soft, and its weight sets the jump's height.
    let rest = [0.0, 0.0, 1.2, 0.4, 1.5, -0.3];
    let air = [0.6, 0.8, 1.35, 0.9, 1.2, 0.1];
    let land = [1.2, 0.0, 1.2, 0.4, 1.5, -0.3];
    for (name, w) in [("luxo_jump_light.json", 1.0), ("luxo_jump_heavy.json", 1000.0)] {
        let text = format!(
            r#"{{"version": 1,
 "model": {{"kind": "luxo", "density": 1.0, "bending": 2.0}},
 "gravity": [0, -9.81, 0],
 "keyframes": [
  {{"time": 0.0, "pose": {rest:?}}},
  {{"time": 0.5, "pose": {air:?}, "weight": {w:?}}},
  {{"time": 1.0, "pose": {land:?}}}]}}
"#
        );
        write(dir, name, &text)?;
    }
    Ok(())
}

fn block_scenes(dir: &Path) -> Result<(), Error> {
    let g = block(&BlockParams { size: BLOCK_SIZE, n: [6, 16, 6] })?;
    let mesh = g.mesh;
    mesh_core::io::write_tri(&dir.join("block.obj"), &mesh, &VertexAttributes::default())?;
    let [w, h, d] = BLOCK_SIZE;
    let (cx, cz) = (w / 2.0, d / 2.0);
    // Crouch: squashed by 25 % with a bulge (the base ring stays put).
    let crouch: Vec<Vec3> = mesh
        .positions()
        .iter()
        .map(|p| {
            let s = 1.0 + 0.15 * (std::f64::consts::PI * p.y / h).sin();
            Vec3::new(cx + (p.x - cx) * s, 0.75 * p.y, cz + (p.z - cz) * s)
        })
        .collect();
    // Take-off: stretched by 10 %, slimmer in the middle.
    let stretch: Vec<Vec3> = mesh
        .positions()
        .iter()
        .map(|p| {
            let s = 1.0 - 0.06 * (std::f64::consts::PI * p.y / h).sin();
            Vec3::new(cx + (p.x - cx) * s, 1.1 * p.y, cz + (p.z - cz) * s)
        })
        .collect();
    // In the air: the rest shape 0.6 up.
    let air: Vec<Vec3> = mesh.positions().iter().map(|p| p + Vec3::new(0.0, 0.6, 0.0)).collect();
    write(dir, "block_crouch.txt", &points_text(&crouch))?;
    write(dir, "block_stretch.txt", &points_text(&stretch))?;
    write(dir, "block_air.txt", &points_text(&air))?;
    let above: Vec<usize> =
        (0..mesh.n_vertices()).filter(|&v| mesh.positions()[v].y > 0.0).collect();
    // Fig. 2.12: three compound pieces. 1: base fixed, rest → crouch → take-off with an upward
    // velocity of everything above the base; 2 (free, C¹ joint): in the air, then landing at rest
    // with a downward velocity; 3: base fixed again, restarted (C⁰ joint: the collision) with
    // the downward velocity above the base, settling back to rest.
    for (name, s) in [("block_jump.json", 1.0), ("block_jump_cubic.json", 0.0)] {
        let text = format!(
            r#"{{"version": 1,
 "mesh": "block.obj",
 "model": {{"kind": "shell", "bending": 1.0, "stretch": 100.0, "density": 1.0}},
 "gravity": [0, -9.81, 0],
 "fixed": {{"plane": "y=0"}},
 "space": {{"kind": "full"}},
 "stiffness_scale": {s:?},
 "pieces": [
  {{"keyframes": [
    {{"time": 0.0, "pose": "block.obj"}},
    {{"time": 0.4, "pose": "block_crouch.txt"}},
    {{"time": 0.7, "pose": "block_stretch.txt", "velocity": {{"uniform": [0, 3.0, 0], "vertices": {above:?}}}}}]}},
  {{"fixed": [],
   "keyframes": [
    {{"time": 1.1, "pose": "block_air.txt"}},
    {{"time": 1.5, "pose": "block.obj", "velocity": {{"uniform": [0, -3.0, 0]}}}}]}},
  {{"joint": {{"jump": {{"uniform": [0, -3.0, 0], "vertices": {above:?}}}}},
   "keyframes": [
    {{"time": 2.3, "pose": "block.obj"}}]}}]}}
"#
        );
        write(dir, name, &text)?;
    }
    Ok(())
}

fn solid_scene(dir: &Path) -> Result<(), Error> {
    // Fig. 2.16: a StVK block whose base slides on the floor y = 0, starting with a sideways
    // velocity and ending where it started, at rest, in a reduced space of dimension about 15.
    let g = tet_box(&TetBoxParams { size: [0.6, 1.2, 0.6], n: [3, 6, 3] })?;
    let any = AnyMesh::Tet(g.mesh);
    mesh_core::io::write(
        &dir.join("solid.msh"),
        &any,
        &VertexAttributes::default(),
        &WriteOptions::default(),
    )?;
    let text = r#"{"version": 1,
 "mesh": "solid.msh",
 "model": {"kind": "stvk", "young": 20000.0, "poisson": 0.3, "density": 100.0},
 "sliding": {"plane": "y=0"},
 "keyframes": [
  {"time": 0.0, "pose": "solid.msh", "velocity": {"uniform": [1.5, 0, 0]}},
  {"time": 2.0, "pose": "solid.msh"}],
 "space": {"kind": "reduced", "modes_per_keyframe": 15},
 "damping": {"alpha": 0.2, "beta": 0.0}}
"#;
    write(dir, "solid_slide.json", text)
}

/// Sample `f(x(t))` on `count + 1` uniform times of the motion.
fn sampled(
    scene: &Scene,
    count: usize,
    f: impl Fn(&[Vec3]) -> f64,
) -> Result<Vec<(f64, f64)>, Error> {
    let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress)?;
    let motion = prepared.animation.solve()?;
    let (a, b) = (motion.start(), motion.end());
    let times: Vec<f64> =
        (0..=count).map(|k| (a + (b - a) * k as f64 / count as f64).min(b)).collect();
    let frames = motion.frames(&times)?;
    let n = motion.n();
    times
        .iter()
        .zip(frames.chunks_exact(n))
        .map(|(&t, x)| Ok((t, f(&scene.body.points(x)?))))
        .collect()
}

/// Interior local extrema of a sampled curve (turning points of a swing).
fn turns(s: &[(f64, f64)]) -> usize {
    s.windows(3).filter(|w| (w[1].1 - w[0].1) * (w[2].1 - w[1].1) < 0.0).count()
}

fn figures(dir: &Path, pictures: Option<&Path>) -> Result<(), Error> {
    println!("| scene | figure | value |\n|---|---|---|");
    for name in ["rod_swing.json", "rod_swing_stiff.json"] {
        let scene = Scene::load(&dir.join(name))?;
        let tip = sampled(&scene, 3000, |p| p[p.len() - 1].x)?;
        println!("| {name} | turning points of the tip's x in (0, 3 s) | {} |", turns(&tip));
    }
    for name in ["luxo_jump_light.json", "luxo_jump_heavy.json"] {
        let scene = Scene::load(&dir.join(name))?;
        let base = sampled(&scene, 2000, |p| p[0].y)?;
        let top = base.iter().fold(f64::NEG_INFINITY, |m, s| m.max(s.1));
        println!("| {name} | highest base height (the soft keyframe asks 0.8) | {top:.3} |");
    }
    for name in ["block_jump.json", "block_jump_cubic.json"] {
        let scene = Scene::load(&dir.join(name))?;
        let h = |p: &[Vec3]| p.iter().fold(f64::NEG_INFINITY, |m, v| m.max(v.y));
        let top = sampled(&scene, 2300, h)?;
        // After the landing at 1.5 s the base stops; the top keeps going down: the wave.
        let after: Vec<&(f64, f64)> = top.iter().filter(|s| s.0 > 1.5).collect();
        let low =
            after.iter().fold((0.0, f64::INFINITY), |m, s| if s.1 < m.1 { (s.0, s.1) } else { m });
        println!(
            "| {name} | top's lowest point after the landing (1.5 s): lag, height | {:.3} s, {:.3} |",
            low.0 - 1.5,
            low.1
        );
        let y_base = sampled(&scene, 2300, |p| p.iter().fold(f64::INFINITY, |m, v| m.min(v.y)))?;
        let take_off = y_base.iter().find(|s| s.1 > 1e-3).map_or(f64::NAN, |s| s.0);
        let peak = y_base
            .iter()
            .fold((0.0, f64::NEG_INFINITY), |m, s| if s.1 > m.1 { (s.0, s.1) } else { m });
        println!(
            "| {name} | base leaves the floor (take-off keyframe 0.7 s); highest base | {take_off:.3} s; {:.3} at {:.3} s |",
            peak.1, peak.0
        );
    }
    let scene = Scene::load(&dir.join("solid_slide.json"))?;
    let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress)?;
    println!(
        "| solid_slide.json | reduced dimension, kernel | {}, {} |",
        prepared.animation.models[0].dim(),
        prepared.animation.models[0].kernel().dim
    );
    let x = sampled(&scene, 2000, |p| p.iter().map(|v| v.x).sum::<f64>() / p.len() as f64)?;
    let far = x.iter().fold(0.0f64, |m, s| m.max(s.1 - x[0].1));
    println!("| solid_slide.json | farthest slide of the centroid | {far:.3} |");
    let rest = scene.body.points(&scene.body.rest_state())?;
    let floor: Vec<usize> = (0..rest.len()).filter(|&v| rest[v].y == 0.0).collect();
    let lift = sampled(&scene, 2000, |p| floor.iter().map(|&v| p[v].y.abs()).fold(0.0, f64::max))?;
    let off = lift.iter().fold(0.0f64, |m, s| m.max(s.1));
    println!("| solid_slide.json | largest height of a base vertex above the floor | {off:e} |");
    if let Some(out) = pictures {
        std::fs::create_dir_all(out)?;
        for name in [
            "rod_swing.json",
            "rod_swing_stiff.json",
            "luxo_jump_light.json",
            "luxo_jump_heavy.json",
            "block_jump.json",
            "block_jump_cubic.json",
            "solid_slide.json",
        ] {
            let scene = Scene::load(&dir.join(name))?;
            let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress)?;
            let motion = prepared.animation.solve()?;
            let png = contact_sheet(&scene.body, &motion, &scene.keyframe_times(), 8, 240)?;
            let file = out.join(name.replace(".json", ".png"));
            mesh_core::io::write_atomic(&file, &png)?;
            println!("wrote {}", file.display());
        }
    }
    Ok(())
}

/// Write every scene, mesh and pose file into `dir` (created if needed).
pub fn generate(dir: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(dir)?;
    rod_scenes(dir)?;
    luxo_scenes(dir)?;
    block_scenes(dir)?;
    solid_scene(dir)?;
    multipoint::generate(dir)
}

/// The real-mesh check of issue 17: a closed scan `mesh` as a free shell (bending 1, stretch
/// 100, density 1, no gravity), rest at 0 s, a smooth bend at 0.6 s, rest at 1.4 s, no
/// velocities, Algorithm 2 with 10 modes per keyframe, α = 0.1, β = 0.001. The bend shifts
/// every vertex sideways by `0.1 H ((y − y₀)/H)²` (`H` the height): smooth, and far from a rigid
/// motion. Writes `real_bend.json` and `real_bend_pose.txt` into `dir`; the mesh is named by
/// the path given.
pub fn real_mesh_scene(mesh: &Path, dir: &Path) -> Result<(), Error> {
    let (m, _) = mesh_core::io::read_tri(mesh)?;
    let (lo, hi) = m.bounding_box();
    let h = hi.y - lo.y;
    let bent: Vec<Vec3> = m
        .positions()
        .iter()
        .map(|p| {
            let u = (p.y - lo.y) / h;
            Vec3::new(p.x + 0.1 * h * u * u, p.y, p.z)
        })
        .collect();
    std::fs::create_dir_all(dir)?;
    write(dir, "real_bend_pose.txt", &points_text(&bent))?;
    let name = mesh.to_str().ok_or("mesh path is not UTF-8")?;
    let text = format!(
        r#"{{"version": 1, "mesh": {name:?},
 "model": {{"kind": "shell", "bending": 1.0, "stretch": 100.0, "density": 1.0}},
 "keyframes": [
  {{"time": 0.0, "pose": {name:?}}},
  {{"time": 0.6, "pose": "real_bend_pose.txt"}},
  {{"time": 1.4, "pose": {name:?}}}],
 "space": {{"kind": "reduced", "modes_per_keyframe": 10}},
 "damping": {{"alpha": 0.1, "beta": 0.001}}}}
"#
    );
    write(dir, "real_bend.json", &text)
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--real") {
        let (Some(mesh), Some(out)) = (args.get(i + 1), args.get(i + 2)) else {
            return Err("usage: scenes --real MESH OUT_DIR".into());
        };
        return real_mesh_scene(Path::new(mesh), Path::new(out));
    }
    let dir = Path::new(args.first().map_or("examples/scenes", String::as_str));
    generate(dir)?;
    if args.iter().any(|a| a == "--figures") {
        let pictures = args.iter().position(|a| a == "--pictures").and_then(|i| args.get(i + 1));
        if !args.iter().any(|a| a == "--multipoint") {
            figures(dir, pictures.map(Path::new))?;
        }
        multipoint::figures(dir, pictures.map(Path::new))?;
    }
    Ok(())
}

//! Integration tests of `modal animate`: a clamped StVK bar bent at its middle keyframe, written
//! as glTF (modes as morph targets, and baked), PC2 and `.msh` frames, each read back and
//! compared with the keyframe pose; compound pieces with a velocity jump; partial keyframes;
//! and bad scenes, which exit 1 with one `error:` line naming the field or file and write
//! nothing.

mod common;

use common::{modal, ok_json};
use mesh_core::Vec3;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A 10×2×2-cell bar clamped at x = 0, its rest pose, and a bend `y += 0.1 x²` (0 at the clamp).
struct Bar {
    dir: PathBuf,
    rest: Vec<Vec3>,
    bent: Vec<Vec3>,
}

fn bar(test: &str) -> Bar {
    let dir = common::scratch("animate", test);
    let mesh = dir.join("bar.msh");
    let g = modal(&[
        "gen",
        "tet-bar",
        "--n-length",
        "10",
        "--n-width",
        "2",
        "--n-height",
        "2",
        "-o",
        mesh.to_str().unwrap(),
    ]);
    assert!(g.status.success(), "{}", String::from_utf8_lossy(&g.stderr));
    let rest = mesh_core::io::read_tet(&mesh).unwrap().positions().to_vec();
    let bent: Vec<Vec3> = rest.iter().map(|p| Vec3::new(p.x, p.y + 0.1 * p.x * p.x, p.z)).collect();
    let text: String = bent.iter().map(|p| format!("{:e} {:e} {:e}\n", p.x, p.y, p.z)).collect();
    std::fs::write(dir.join("bent.txt"), text).unwrap();
    Bar { dir, rest, bent }
}

fn scene(b: &Bar, name: &str, space: &str, extra: &str) -> String {
    let text = format!(
        r#"{{"version": 1, "mesh": "bar.msh",
 "model": {{"kind": "stvk", "young": 1e5, "poisson": 0.3, "density": 1000}},
 "fixed": {{"plane": "x=0"}},
 "keyframes": [
   {{"time": 0.0, "pose": "bar.msh"}},
   {{"time": 0.5, "pose": "bent.txt"}},
   {{"time": 1.0, "pose": "bar.msh"}}],
 "space": {space},
 "damping": {{"alpha": 0.1, "beta": 0.001}}{extra}}}"#
    );
    let path = b.dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

const REDUCED: &str = r#"{"kind": "reduced", "modes_per_keyframe": 6}"#;

/// The GLB's JSON and binary chunks.
fn glb(path: &Path) -> (Value, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let doc: Value = serde_json::from_slice(&bytes[20..20 + len]).unwrap();
    let bin = bytes[20 + len + 8..].to_vec();
    (doc, bin)
}

/// The f32 values of accessor `a` (tightly packed, as our writer stores them).
fn accessor(doc: &Value, bin: &[u8], a: usize) -> Vec<f32> {
    let acc = &doc["accessors"][a];
    let view = &doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    let off = view["byteOffset"].as_u64().unwrap() as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    bin[off..off + len].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
}

/// The shape at key `k` of the glTF: base + Σ_j w_kj d_j, per drawn vertex.
fn glb_shape(doc: &Value, bin: &[u8], k: usize) -> Vec<[f64; 3]> {
    let prim = &doc["meshes"][0]["primitives"][0];
    let base = accessor(doc, bin, prim["attributes"]["POSITION"].as_u64().unwrap() as usize);
    let targets: Vec<Vec<f32>> = prim["targets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| accessor(doc, bin, t["POSITION"].as_u64().unwrap() as usize))
        .collect();
    let sampler = &doc["animations"][0]["samplers"][0];
    let w = accessor(doc, bin, sampler["output"].as_u64().unwrap() as usize);
    let m = targets.len();
    let mut out: Vec<[f64; 3]> =
        base.chunks_exact(3).map(|c| [c[0] as f64, c[1] as f64, c[2] as f64]).collect();
    for (j, t) in targets.iter().enumerate() {
        let wj = w[k * m + j] as f64;
        for (p, d) in out.iter_mut().zip(t.chunks_exact(3)) {
            for a in 0..3 {
                p[a] += wj * d[a] as f64;
            }
        }
    }
    out
}

/// The drawn (surface) vertices of the bar, in the model's order (what the glTF keeps).
fn surface_vertices(b: &Bar) -> Vec<usize> {
    let mesh = mesh_core::io::read_tet(&b.dir.join("bar.msh")).unwrap();
    let mut v: Vec<usize> = mesh.boundary_faces().iter().flatten().copied().collect();
    v.sort_unstable();
    v.dedup();
    v
}

fn max_dist(a: &[[f64; 3]], b: &[Vec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| ((p[0] - q.x).powi(2) + (p[1] - q.y).powi(2) + (p[2] - q.z).powi(2)).sqrt())
        .fold(0.0, f64::max)
}

#[test]
fn reduced_bar_as_glb_modes_pc2_and_msh_frames_hits_the_keyframes() {
    let b = bar("formats");
    let s = scene(&b, "scene.json", REDUCED, "");
    // glTF with the modes as morph targets; 31 frames at 30 fps over [0, 1]; frame 15 is t = 0.5.
    let out = b.dir.join("anim.glb");
    let j = ok_json(&["animate", &s, "-o", out.to_str().unwrap(), "--json"]);
    assert_eq!(j["frames"], 31, "{j}");
    assert_eq!(j["baked"], false);
    let dim = j["dim"].as_u64().unwrap() as usize;
    assert!((3..=19).contains(&dim), "k = 6 per pose, 2 distinct poses, rank-deduplicated: {j}");
    assert_eq!(j["morph_targets"].as_u64().unwrap() as usize, dim);
    // Hard keyframes are interpolated to rounding (the wiggly solve, |x| ≤ 1.1: 1e-12).
    assert!(j["keyframe_error"].as_f64().unwrap() < 1e-12, "{j}");
    assert_eq!(j["kernel_dim"], 0, "clamped");
    for key in ["preprocess_seconds", "update_seconds", "energy_f2"] {
        assert!(j[key].as_f64().unwrap() >= 0.0, "{key}: {j}");
    }
    let (doc, bin) = glb(&out);
    let surf = surface_vertices(&b);
    let bent: Vec<Vec3> = surf.iter().map(|&v| b.bent[v]).collect();
    let shape = glb_shape(&doc, &bin, 15);
    // f32 storage of positions, modes and weights: a few ulps of f32 (6e-8) of |x| ≤ 1.1 times
    // the sum of |w_j|·|d_j| terms (≤ 20 of them, each ≤ 0.2 here): 1e-6.
    assert!(max_dist(&shape, &bent) < 1e-6, "{}", max_dist(&shape, &bent));
    let rest: Vec<Vec3> = surf.iter().map(|&v| b.rest[v]).collect();
    assert!(max_dist(&glb_shape(&doc, &bin, 0), &rest) < 1e-6);

    // The same animation baked (--bake): one target per frame, one-hot weights.
    let baked = b.dir.join("baked.glb");
    let j = ok_json(&["animate", &s, "-o", baked.to_str().unwrap(), "--json", "--bake"]);
    assert_eq!(j["baked"], true);
    assert_eq!(j["morph_targets"], 31);
    let (doc, bin) = glb(&baked);
    assert!(max_dist(&glb_shape(&doc, &bin, 15), &bent) < 1e-6);

    // PC2: header, then every surface vertex (in the model's order, as the glTF) per frame.
    let pc2 = b.dir.join("anim.pc2");
    ok_json(&["animate", &s, "-o", pc2.to_str().unwrap(), "--json"]);
    let bytes = std::fs::read(&pc2).unwrap();
    assert_eq!(&bytes[..12], b"POINTCACHE2\0");
    let int = |o: usize| i32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let flt = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let n = surf.len();
    assert_eq!((int(12), int(16) as usize, flt(20), flt(24), int(28)), (1, n, 0.0, 1.0, 31));
    assert_eq!(bytes.len(), 32 + 31 * n * 12);
    let frame15: Vec<[f64; 3]> = (0..n)
        .map(|v| {
            let o = 32 + (15 * n + v) * 12;
            [flt(o) as f64, flt(o + 4) as f64, flt(o + 8) as f64]
        })
        .collect();
    // One f32 rounding of |x| ≤ 1.1: 1.3e-7 per coordinate.
    assert!(max_dist(&frame15, &bent) < 3e-7);

    // .msh frames at exactly the keyframe times: full precision, the model's vertex order.
    let pattern = b.dir.join("frames").join("f_%03d.msh");
    let j =
        ok_json(&["animate", &s, "-o", pattern.to_str().unwrap(), "--times", "0,0.5,1", "--json"]);
    assert_eq!(j["files"], 3);
    let raw = mesh_core::io::read_raw(&b.dir.join("frames").join("f_001.msh")).unwrap();
    let got: Vec<[f64; 3]> = raw.positions.iter().map(|p| [p.x, p.y, p.z]).collect();
    assert!(max_dist(&got, &b.bent) < 1e-12, "keyframe error at full precision");
    let text = std::fs::read_to_string(b.dir.join("frames").join("f_001.msh")).unwrap();
    assert!(text.starts_with("$MeshFormat\n2.2 0 8\n"));
}

#[test]
fn full_space_bakes_and_compound_pieces_keep_their_keyframes() {
    let b = bar("pieces");
    let s = scene(&b, "full.json", r#"{"kind": "full"}"#, "");
    let out = b.dir.join("full.glb");
    let j = ok_json(&["animate", &s, "-o", out.to_str().unwrap(), "--json", "--fps", "10"]);
    assert_eq!(j["baked"], true, "a full space is baked");
    assert_eq!(j["frames"], 11);
    assert_eq!(j["dim"].as_u64().unwrap() as usize, 3 * (b.rest.len() - 9), "9 clamped vertices");
    assert!(j["keyframe_error"].as_f64().unwrap() < 1e-12);
    // Three pieces: clamped, then free with an upward jump of the velocity, then clamped.
    let pieces = r#"{"version": 1, "mesh": "bar.msh",
 "model": {"kind": "stvk", "young": 1e5, "poisson": 0.3, "density": 1000},
 "fixed": {"plane": "x=0"},
 "space": {"kind": "full"},
 "pieces": [
   {"keyframes": [{"time": 0.0, "pose": "bar.msh"}, {"time": 0.3, "pose": "bent.txt"}]},
   {"keyframes": [{"time": 0.6, "pose": "bar.msh"}], "fixed": [],
    "joint": {"jump": {"uniform": [0, 0.5, 0]}}},
   {"keyframes": [{"time": 1.0, "pose": "bent.txt"}]}]}"#;
    let path = b.dir.join("pieces.json");
    std::fs::write(&path, pieces).unwrap();
    let out = b.dir.join("pieces.pc2");
    let j = ok_json(&["animate", path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--json"]);
    assert_eq!(j["pieces"], 3);
    assert_eq!(j["dims"].as_array().unwrap().len(), 2, "pieces 1 and 3 share the clamped model");
    assert_eq!(j["kernel_dim"], 0);
    assert!(j["keyframe_error"].as_f64().unwrap() < 1e-12, "{j}");
}

#[test]
fn partial_and_soft_keyframes_are_least_squares_terms() {
    let b = bar("partial");
    // Pin only the tip vertices (x = 1) at the bent pose, with a large weight.
    let tip: Vec<usize> = (0..b.rest.len()).filter(|&v| b.rest[v].x > 1.0 - 1e-9).collect();
    let list = format!("{tip:?}");
    let text = format!(
        r#"{{"version": 1, "mesh": "bar.msh",
 "model": {{"kind": "stvk", "young": 1e5, "poisson": 0.3, "density": 1000}},
 "fixed": {{"plane": "x=0"}},
 "keyframes": [
   {{"time": 0.0, "pose": "bar.msh"}},
   {{"time": 0.5, "pose": "bent.txt", "vertices": {list}, "weight": 1e8}},
   {{"time": 0.7, "pose": "bent.txt", "weight": 0.0}},
   {{"time": 1.0, "pose": "bar.msh"}}],
 "space": {{"kind": "reduced", "modes_per_keyframe": 6}}}}"#
    );
    let path = b.dir.join("partial.json");
    std::fs::write(&path, text).unwrap();
    let out = b.dir.join("p.glb");
    let sheet = b.dir.join("sheet.png");
    let j = ok_json(&[
        "animate",
        path.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
        "--preview",
        sheet.to_str().unwrap(),
        "--preview-panels",
        "5",
    ]);
    // The contact sheet: a PNG whose width grows with the panels (5 × 240 px plus margins).
    let png = std::fs::read(&sheet).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    assert!((5 * 240..6 * 240).contains(&width), "{width}");
    let errs: Vec<f64> =
        j["keyframe_errors"][0].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(errs[0] < 1e-12 && errs[3] < 1e-12, "hard ends: {errs:?}");
    // The tip is pulled to within a small fraction of its 0.1 displacement (weight 1e8 against
    // E_f2 of order 1e2..1e4); a weight-0 keyframe does not pull at all.
    assert!(errs[1] < 1e-3, "{errs:?}");
}

/// Run a failing command: exit 1, exactly one stderr line `error: …` containing `needle`.
fn fails(args: &[&str], needle: &str) {
    let out = modal(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: ") && err.contains(needle), "{needle:?} not in {err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_scenes_exit_1_naming_the_field_and_write_nothing() {
    let b = bar("bad");
    let out = b.dir.join("never.glb");
    let o = out.to_str().unwrap();
    let s = scene(&b, "typo.json", REDUCED, r#", "stifness_scale": 2"#);
    fails(&["animate", &s, "-o", o], "unknown field `stifness_scale`");
    let s = scene(&b, "space.json", r#"{"kind": "reduce"}"#, "");
    fails(&["animate", &s, "-o", o], "space");
    let text = std::fs::read_to_string(b.dir.join("space.json")).unwrap();
    let missing =
        text.replace(r#""kind": "reduce""#, r#""kind": "full""#).replace("bent.txt", "nope.txt");
    std::fs::write(b.dir.join("missing.json"), missing).unwrap();
    fails(&["animate", b.dir.join("missing.json").to_str().unwrap(), "-o", o], "nope.txt");
    // A pose with one vertex too few.
    let short: String = b.bent[1..].iter().map(|p| format!("{} {} {}\n", p.x, p.y, p.z)).collect();
    std::fs::write(b.dir.join("bent.txt"), short).unwrap();
    let s = scene(&b, "short.json", REDUCED, "");
    fails(&["animate", &s, "-o", o], "keyframes[1].pose");
    // A pose that moves a clamped vertex.
    let moved: String =
        b.rest.iter().map(|p| format!("{} {} {}\n", p.x + 0.01, p.y, p.z)).collect();
    std::fs::write(b.dir.join("bent.txt"), moved).unwrap();
    fails(&["animate", &s, "-o", o], "is fixed but the pose moves it");
    fails(&["animate", &s, "-o", b.dir.join("x.stl").to_str().unwrap()], "expected OUT.glb");
    fails(&["animate", b.dir.join("absent.json").to_str().unwrap(), "-o", o], "absent.json");
    let good: String = b.bent.iter().map(|p| format!("{} {} {}\n", p.x, p.y, p.z)).collect();
    std::fs::write(b.dir.join("bent.txt"), good).unwrap();
    let s = scene(&b, "ok.json", REDUCED, "");
    let nowhere = b.dir.join("no").join("such").join("a.glb");
    fails(&["animate", &s, "-o", nowhere.to_str().unwrap()], "its folder does not exist");
    let sheet = b.dir.join("no").join("sheet.png");
    fails(&["animate", &s, "-o", o, "--preview", sheet.to_str().unwrap()], "sheet.png");
    assert!(!out.exists(), "no output file on error");
}

#[test]
fn the_preprocess_file_is_reused_while_the_scene_keeps_its_preprocess() {
    let b = bar("cache");
    let cache = b.dir.join("pre.json");
    let c = cache.to_str().unwrap();
    let run = |scene: &str, out: &str| {
        let o = b.dir.join(out);
        let j =
            ok_json(&["animate", scene, "-o", o.to_str().unwrap(), "--json", "--preprocessed", c]);
        (j["preprocess_cached"].as_bool().unwrap(), std::fs::read(o).unwrap())
    };
    let s = scene(&b, "a.json", REDUCED, "");
    let (first, a) = run(&s, "a.pc2");
    assert!(!first && cache.exists(), "computed and written");
    let (second, a2) = run(&s, "a2.pc2");
    assert!(second, "read back");
    assert_eq!(a, a2, "bit-identical frames from the saved preprocess");
    // Interaction parameters do not touch the preprocess…
    let s = scene(&b, "b.json", REDUCED, r#", "stiffness_scale": 2.0"#);
    let (third, b1) = run(&s, "b.pc2");
    assert!(third);
    assert_ne!(a, b1);
    // …a reduced space's poses do.
    let moved: String = b
        .rest
        .iter()
        .zip(&b.bent)
        .map(|(r, q)| format!("{} {} {}\n", q.x, r.y + 0.5 * (q.y - r.y), q.z))
        .collect();
    std::fs::write(b.dir.join("bent.txt"), moved).unwrap();
    let (fourth, _) = run(&s, "c.pc2");
    assert!(!fourth, "a changed pose recomputes");
    // A file that is not a preprocess is refused, naming it, and left as it is.
    std::fs::write(&cache, "not json").unwrap();
    let out =
        modal(&["animate", &s, "-o", b.dir.join("d.pc2").to_str().unwrap(), "--preprocessed", c]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("pre.json"));
    assert_eq!(std::fs::read_to_string(&cache).unwrap(), "not json");
}

/// Multi-point dynamics (§2.8): the bar linearised at its keyframes (rest and bent: two
/// models), blended and coupled, written as glTF (both models' modes as morph targets, with the
/// blending weights) and PC2; the keyframes are hit and `--json` lists the models.
#[test]
fn multipoint_scenes_hit_the_keyframes_in_every_format() {
    let b = bar("multipoint");
    let surf = surface_vertices(&b);
    let bent: Vec<Vec3> = surf.iter().map(|&v| b.bent[v]).collect();
    for method in ["blend", "couple"] {
        let extra = format!(r#", "method": "{method}", "linearise_at": "keyframes""#);
        let s = scene(&b, &format!("{method}.json"), REDUCED, &extra);
        let out = b.dir.join(format!("{method}.glb"));
        let j = ok_json(&["animate", &s, "-o", out.to_str().unwrap(), "--json"]);
        assert_eq!(j["method"], method, "{j}");
        let piece = &j["piece_models"][0];
        assert_eq!(piece["method"], method);
        let models = piece["models"].as_array().unwrap();
        assert_eq!(models.len(), 2, "rest and bent: {j}");
        assert_eq!(models[0]["linearised_at"], "keyframes[0]");
        assert_eq!(models[1]["linearised_at"], "keyframes[1]");
        assert!(piece["energy_f2"].as_f64().unwrap() > 0.0);
        // Rounding of the wiggly (and, coupling, the banded KKT) solves on |x| ≤ 1.1.
        assert!(j["keyframe_error"].as_f64().unwrap() < 1e-10, "{j}");
        assert_eq!(j["baked"], false, "two reduced models fit as morph targets: {j}");
        let (doc, bin) = glb(&out);
        // f32 storage of positions, modes and weights (see the one-point test): 1e-6.
        assert!(max_dist(&glb_shape(&doc, &bin, 15), &bent) < 1e-6, "{method}");
        let pc2 = b.dir.join(format!("{method}.pc2"));
        ok_json(&["animate", &s, "-o", pc2.to_str().unwrap(), "--json"]);
        let bytes = std::fs::read(&pc2).unwrap();
        let points = u32::from_le_bytes(bytes[16..20].try_into().unwrap()) as usize;
        let frame = |k: usize, v: usize| -> Vec3 {
            let at = 32 + 12 * (k * points + v);
            let f = |o: usize| f32::from_le_bytes(bytes[at + o..at + o + 4].try_into().unwrap());
            Vec3::new(f(0) as f64, f(4) as f64, f(8) as f64)
        };
        let shape: Vec<[f64; 3]> =
            (0..points).map(|v| frame(15, v)).map(|p| [p.x, p.y, p.z]).collect();
        assert!(max_dist(&shape, &bent) < 1e-6, "{method} pc2");
    }
    let s = scene(&b, "bad.json", REDUCED, r#", "linearise_at": "keyframes""#);
    fails(&["animate", &s, "-o", b.dir.join("x.glb").to_str().unwrap()], "linearise_at");
}

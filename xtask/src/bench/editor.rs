//! `cargo xtask bench editor`: the editor on the dinosaur-size scene of `bench spacetime`
//! (27 338 vertices, 11 keyframes, 5 pieces in Algorithm 2 spaces), measured in a real
//! browser: headless Debian Chromium with software WebGL (SwiftShader), driven by
//! `crates/editor/browser/bench.mjs` (playwright-core). The server runs in this process
//! (`editor::Server`, port 0). Rows: the median, over 20 stiffness-slider edits, of the time
//! from the slider's input event to the first frame drawn with the new q(t) (the page's
//! `modalEditor.latencies`: the event's timestamp to the end of the render and a 1-pixel
//! read-back), against the thesis's update time (Table 2.1, 0.6 s), and the playback frame
//! rate beside it.
//!
//! Needs Chromium and playwright-core: `bash crates/editor/browser/check.sh` installs both
//! (and runs the browser tests).

use super::BenchRow;
use super::spacetime::{
    DINO_DT, DINO_K, DINO_KEYFRAMES, DINO_PIECES, THESIS, dino_mesh, dino_pose,
};
use crate::fixtures::BoxError;
use crate::paths;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The thesis's interaction update of the dinosaur (Table 2.1, `tu`), ms.
const THESIS_UPDATE_MS: f64 = 600.0;
/// The issue's goal for edit-to-frame, ms.
const GOAL_MS: f64 = 50.0;

/// Write the dinosaur as a scene folder: `dino.obj`, `dino_kNN.txt` poses, `dino.json`.
fn write_scene(dir: &Path) -> Result<PathBuf, BoxError> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let (mesh, fixed) = dino_mesh()?;
    mesh_core::io::write(
        &dir.join("dino.obj"),
        &mesh_core::io::AnyMesh::Tri(mesh.clone()),
        &Default::default(),
        &Default::default(),
    )?;
    let mut keyframes: Vec<String> = Vec::new();
    for k in 0..DINO_KEYFRAMES {
        let pose = dino_pose(mesh.positions(), k);
        let mut text = String::with_capacity(pose.len() * 20);
        for p in pose.chunks_exact(3) {
            // Rust's shortest round-trip formatting: the file holds the pose bit for bit.
            writeln!(text, "{} {} {}", p[0], p[1], p[2])?;
        }
        let name = format!("dino_k{k:02}.txt");
        mesh_core::io::write_atomic(&dir.join(&name), text.as_bytes())?;
        keyframes.push(format!(r#"{{"time": {}, "pose": "{name}"}}"#, k as f64 * DINO_DT));
    }
    // Piece 0 holds keyframes 0–2; piece p > 0 starts at the previous piece's last keyframe
    // (2p) and holds 2p + 1 and 2p + 2, as the spacetime bench's pieces of 3 poses.
    let mut pieces = Vec::new();
    for p in 0..DINO_PIECES {
        let ks: Vec<&str> = if p == 0 {
            keyframes[0..3].iter().map(String::as_str).collect()
        } else {
            keyframes[2 * p + 1..2 * p + 3].iter().map(String::as_str).collect()
        };
        pieces.push(format!(r#"{{"keyframes": [{}]}}"#, ks.join(", ")));
    }
    let fixed: Vec<String> =
        fixed.iter().enumerate().filter(|f| *f.1).map(|(v, _)| v.to_string()).collect();
    let scene = format!(
        r#"{{"version": 1, "mesh": "dino.obj",
 "model": {{"kind": "shell", "bending": 1.0, "stretch": 100.0, "density": 1.0}},
 "gravity": [0, -9.81, 0],
 "fixed": {{"vertices": [{}]}},
 "space": {{"kind": "reduced", "modes_per_keyframe": {DINO_K}}},
 "damping": {{"alpha": 0.1, "beta": 0.001}},
 "pieces": [
  {}]}}
"#,
        fixed.join(", "),
        pieces.join(",\n  ")
    );
    let path = dir.join("dino.json");
    mesh_core::io::write_atomic(&path, scene.as_bytes())?;
    Ok(path)
}

/// The browser run's output line.
#[derive(serde::Deserialize)]
struct BrowserRun {
    latency_ms: Vec<f64>,
    median_ms: f64,
    playback_fps: f64,
    vertices: usize,
    targets: usize,
    /// The POST /api/update requests alone (resource timing), median ms.
    request_median_ms: Option<f64>,
    /// Input event → frames in the page's hands, median ms.
    answer_median_ms: Option<f64>,
    /// Frames in hand → frame drawn, median ms.
    draw_median_ms: Option<f64>,
    /// Where x = x_b + Σ w T is formed (`cpu` under a software renderer, `gpu` morph targets).
    morph: Option<String>,
    /// WebGL's renderer string.
    renderer: Option<String>,
}

/// The benchmark.
pub fn run(dir: &Path) -> Result<Vec<BenchRow>, BoxError> {
    let root = paths::workspace_root();
    let script = root.join("crates/editor/browser/bench.mjs");
    if !Path::new("/usr/bin/chromium").exists() {
        return Err(
            "bench editor: no /usr/bin/chromium; run `bash crates/editor/browser/check.sh` \
                    once (it installs Chromium and playwright-core)"
                .into(),
        );
    }
    eprintln!("bench editor: writing the dinosaur scene");
    let scene = write_scene(&dir.join("editor/dino"))?;
    let mut opts = editor::ServeOptions::new(&scene);
    opts.port = 0;
    let t0 = Instant::now();
    let server = editor::Server::start(opts)?;
    let url = server.url();
    eprintln!("bench editor: serving {url}; the browser waits for the preprocess");
    let out = Command::new("node")
        .arg(&script)
        .arg(&url)
        .current_dir(&root)
        .output()
        .map_err(|e| format!("bench editor: node {}: {e}", script.display()))?;
    let wall = t0.elapsed();
    let status = fetch_status(server.addr());
    server.stop()?;
    if !out.status.success() {
        return Err(format!(
            "bench editor: the browser run failed ({}):\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        )
        .into());
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with('{'))
        .ok_or_else(|| format!("bench editor: no JSON line from the browser run:\n{stdout}"))?;
    let run: BrowserRun = serde_json::from_str(line)?;
    let mut sorted = run.latency_ms.clone();
    sorted.sort_by(f64::total_cmp);
    let (lo, hi) = (sorted.first().copied().unwrap_or(0.0), sorted.last().copied().unwrap_or(0.0));
    let verdict = if run.median_ms <= GOAL_MS { "met" } else { "MISSED" };
    let server_note = status.map_or_else(String::new, |s| {
        format!(
            "; server side per update (re-solve + sampling) {:.2} ms, preprocess {:.1} s",
            1e3 * s["last_update_seconds"].as_f64().unwrap_or(f64::NAN),
            s["seconds"].as_f64().unwrap_or(f64::NAN)
        )
    });
    let ms = |v: Option<f64>| v.map_or_else(|| "?".to_string(), |v| format!("{v:.1}"));
    let notes = format!(
        "{} stiffness-slider edits in headless Chromium (SwiftShader WebGL, playwright-core), \
         median of input event → first frame drawn with the new q(t) (render + 1-pixel \
         read-back); min {lo:.1} ms, max {hi:.1} ms; split (medians): request {} ms, event → \
         frames in hand {} ms, drawing {} ms; x formed on the {} ({}); {} drawn vertices, {} \
         morph targets; playback {:.1} fps{server_note}; goal ≤ {GOAL_MS} ms: {verdict}; whole \
         run {:.0} s",
        run.latency_ms.len(),
        ms(run.request_median_ms),
        ms(run.answer_median_ms),
        ms(run.draw_median_ms),
        run.morph.as_deref().unwrap_or("?"),
        run.renderer.as_deref().unwrap_or("renderer not reported"),
        run.vertices,
        run.targets,
        run.playback_fps,
        wall.as_secs_f64()
    );
    Ok(vec![
        BenchRow {
            name: "editor_dino_edit_to_frame".into(),
            value: run.median_ms,
            unit: "ms".into(),
            peer: Some(format!("{THESIS}: the update alone")),
            peer_value: Some(THESIS_UPDATE_MS),
            ratio: Some(THESIS_UPDATE_MS / run.median_ms),
            notes,
        },
        BenchRow {
            name: "editor_dino_playback".into(),
            value: run.playback_fps,
            unit: "fps".into(),
            peer: None,
            peer_value: None,
            ratio: None,
            notes: format!(
                "frames drawn per second over 5 s of playback with no edits, headless Chromium \
                 with SwiftShader (no GPU), {} vertices, {} morph targets",
                run.vertices, run.targets
            ),
        },
    ])
}

/// `GET /api/status` of the server, parsed (a raw HTTP/1.0 request).
fn fetch_status(addr: std::net::SocketAddr) -> Option<serde_json::Value> {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(addr).ok()?;
    s.set_read_timeout(Some(Duration::from_secs(10))).ok()?;
    write!(s, "GET /api/status HTTP/1.0\r\nHost: 127.0.0.1:{}\r\n\r\n", addr.port()).ok()?;
    let mut out = Vec::new();
    s.read_to_end(&mut out).ok()?;
    let text = String::from_utf8_lossy(&out);
    serde_json::from_str(text.split("\r\n\r\n").nth(1)?).ok()
}

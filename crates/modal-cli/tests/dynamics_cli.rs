//! Integration tests of `modal vib` (shell, stvk, rod): kernel dimensions, the pendulum oracle,
//! the animated glTF, and bad input.

mod common;

use common::{modal, ok_json};
use serde_json::Value;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn free_solid_and_shell_have_six_rigid_modes_and_write_glb() {
    let dir = common::scratch("dyn", "free");
    let tet = dir.join("box.msh");
    let t = tet.to_str().unwrap();
    let g = modal(&["gen", "tet-box", "--n", "3,3,3", "-o", t]);
    assert!(g.status.success(), "{}", String::from_utf8_lossy(&g.stderr));
    let glb = dir.join("modes.glb");
    let j =
        ok_json(&["vib", t, "--model", "stvk", "--k", "10", "--json", "-o", glb.to_str().unwrap()]);
    assert_eq!(j["kernel_dim"], 6, "{j}");
    assert_eq!(j["dofs"], 3 * 64);
    assert!(floats(&j["eigenvalues"]).len() >= 10);
    assert!(j["seconds"].as_f64().unwrap() >= 0.0);
    let bytes = std::fs::read(&glb).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    // The JSON chunk: one morph target per mode and the swing animation (4 keys per mode + 1).
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let doc: Value = serde_json::from_slice(&bytes[20..20 + len]).unwrap();
    let modes = floats(&j["eigenvalues"]).len();
    assert_eq!(doc["meshes"][0]["primitives"][0]["targets"].as_array().unwrap().len(), modes);
    let input = doc["animations"][0]["samplers"][0]["input"].as_u64().unwrap() as usize;
    assert_eq!(doc["accessors"][input]["count"], 4 * modes + 1);
    let sphere = dir.join("s.obj");
    let s = sphere.to_str().unwrap();
    assert!(modal(&["gen", "icosphere", "--subdivisions", "2", "-o", s]).status.success());
    let j = ok_json(&["vib", s, "--model", "shell", "--k", "8", "--json"]);
    assert_eq!(j["kernel_dim"], 6, "{j}");
    // Clamping the x = 0 face removes the kernel.
    let j = ok_json(&["vib", t, "--model", "stvk", "--k", "4", "--fix-plane", "x=0", "--json"]);
    assert_eq!(j["kernel_dim"], 0, "{j}");
    assert_eq!(j["dofs"], 3 * (64 - 16));
}

#[test]
fn pendulum_and_rod() {
    let j = ok_json(&[
        "vib",
        "--model",
        "rod",
        "--links",
        "1",
        "--length",
        "2",
        "--fix-root",
        "--bending",
        "0",
        "--gravity",
        "9.81",
        "--json",
    ]);
    let ev = floats(&j["eigenvalues"]);
    // docs/oracles.md §7: λ = g / l, exact to rounding.
    assert!((ev[0] - 9.81 / 2.0).abs() < 1e-12, "{ev:?}");
    let j = ok_json(&["vib", "--model", "rod", "--links", "4", "--gravity", "9.81", "--json"]);
    assert_eq!(j["kernel_dim"], 2);
    assert_eq!(j["dofs"], 6);
    // docs/oracles.md §7: the Luxo lamp keeps the two planar translations.
    let j = ok_json(&["vib", "--model", "luxo", "--gravity", "9.81", "--json"]);
    assert_eq!(j["kernel_dim"], 2, "{j}");
    assert_eq!(floats(&j["eigenvalues"]).len(), 6);
}

#[test]
fn bad_input_is_one_error_line() {
    let dir = common::scratch("dyn", "bad");
    let tet = dir.join("box.msh");
    let t = tet.to_str().unwrap();
    assert!(modal(&["gen", "tet-box", "--n", "1,1,1", "-o", t]).status.success());
    for (args, needle) in [
        (vec!["vib", t, "--model", "stvk", "--poisson", "0.5"], "poisson"),
        (vec!["vib", t, "--model", "stvk", "--density", "0"], "density"),
        (vec!["vib", t, "--model", "stvk", "--fix", "99"], "out of range"),
        (vec!["vib", t, "--model", "stvk", "--fix", "0,1,2,3,4,5,6,7"], "over-constrained"),
    ] {
        let out = modal(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error:") && err.contains(needle), "{err}");
    }
    let out = modal(&["vib", t, "--model", "rod"]);
    assert_eq!(out.status.code(), Some(2));
    let out = modal(&["vib", t, "--model", "stvk", "--fix-plane", "w=1"]);
    assert_eq!(out.status.code(), Some(2));
}

//! Integration tests of the spectral commands (`operator`, `modes`, `signature`, `distance`) and
//! of `--repair`, against closed-form answers.

mod common;

use common::{modal, ok_json};
use serde_json::Value;
use std::f64::consts::PI;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn modes_of_the_plate_are_the_exact_discrete_spectrum() {
    let dir = common::scratch("spectral", "plate");
    let plate = dir.join("plate.obj");
    let p = plate.to_str().unwrap();
    assert!(modal(&["gen", "plate", "--n", "16", "-o", p]).status.success());
    let j = ok_json(&["modes", p, "--k", "5", "--dirichlet", "--json"]);
    let ev = floats(&j["eigenvalues"]);
    let h = 1.0 / 16.0;
    let exact = |m: f64, n: f64| {
        4.0 / (h * h) * ((m * PI * h / 2.0).sin().powi(2) + (n * PI * h / 2.0).sin().powi(2))
    };
    // docs/oracles.md §1: (1,1), (1,2)×2, (2,2), (1,3)×2 — k = 5 ends inside the (1,3) pair, so
    // whole clusters give 6.
    let want =
        [exact(1., 1.), exact(1., 2.), exact(1., 2.), exact(2., 2.), exact(1., 3.), exact(1., 3.)];
    assert_eq!(ev.len(), 6, "{j}");
    for (a, b) in ev.iter().zip(&want) {
        assert!(((a - b) / b).abs() < 1e-10, "{a} vs {b}");
    }
    assert_eq!(j["k"], 6);
    assert_eq!(j["requested_k"], 5);
    assert_eq!(j["vertices"], 17 * 17);
    assert_eq!(j["unknowns"], 15 * 15);
    assert!(floats(&j["residuals"]).iter().all(|&r| r < 1e-12));
    // Coloured output: one scalar per mode.
    let out = dir.join("modes.ply");
    assert!(
        modal(&["modes", p, "--k", "5", "--dirichlet", "-o", out.to_str().unwrap()])
            .status
            .success()
    );
    let info = ok_json(&["info", out.to_str().unwrap(), "--json"]);
    assert_eq!(info["vertices"], 17 * 17);
}

#[test]
fn operator_files_round_trip_and_are_symmetric() {
    let dir = common::scratch("spectral", "operator");
    let mesh = dir.join("s.obj");
    let m = mesh.to_str().unwrap();
    assert!(modal(&["gen", "icosphere", "--subdivisions", "2", "-o", m]).status.success());
    for kind in ["laplace", "mass", "consistent-mass", "modified", "jacobi"] {
        let f = dir.join(format!("{kind}.mtx"));
        let out = modal(&["operator", m, "--kind", kind, "-o", f.to_str().unwrap()]);
        assert!(out.status.success(), "{kind}: {}", String::from_utf8_lossy(&out.stderr));
        let a = mesh_core::mtx::read_mtx(&f).unwrap();
        assert_eq!(a.nrows(), 162);
        assert_eq!(mesh_core::sparse::symmetry_error(&a), 0.0, "{kind}");
    }
    let f = dir.join("e.mtx");
    assert!(
        modal(&["operator", m, "--kind", "extended", "--t", "-0.5", "-o", f.to_str().unwrap()])
            .status
            .success()
    );
    // Usage errors exit 2 with one line.
    let out = modal(&["operator", m, "--kind", "extended", "-o", f.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
}

#[test]
fn signature_and_distance_contracts() {
    let dir = common::scratch("spectral", "sig");
    let mesh = dir.join("s.obj");
    let m = mesh.to_str().unwrap();
    assert!(modal(&["gen", "icosphere", "--subdivisions", "3", "-o", m]).status.success());
    let j = ok_json(&["signature", m, "--k", "16", "--times", "4", "--scaled", "--json"]);
    assert_eq!(j["times"].as_array().unwrap().len(), 4);
    let values = j["values"].as_array().unwrap();
    assert_eq!(values.len(), 4);
    assert_eq!(values[0].as_array().unwrap().len(), 642);
    let j = ok_json(&["distance", m, "--from", "0", "--k", "16", "--json"]);
    let d = floats(&j["distances"]);
    assert_eq!(d.len(), 642);
    assert_eq!(d[0], 0.0);
    let similar: Vec<u64> =
        j["similar"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert!(similar.contains(&0));
    let out = modal(&["distance", m, "--from", "100000", "--json"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn repair_makes_a_degenerate_file_usable() {
    let dir = common::scratch("spectral", "repair");
    let f = dir.join("deg.obj");
    std::fs::write(
        &f,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 1 1 0\nf 1 2 3\nf 1 2 4\nf 2 5 3\nf 2 5 3\n",
    )
    .unwrap();
    let p = f.to_str().unwrap();
    // The analysis commands refuse it, naming the element.
    let out = modal(&["modes", p, "--k", "1", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("triangle 1") && err.contains("deg.obj"), "{err}");
    // `info` diagnoses it instead: a warning naming the refusal and the defects, and a
    // `diagnosis` object; the other fields describe the mesh --repair would leave.
    let out = modal(&["info", p, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning:") && err.contains("triangle 1"), "{err}");
    assert!(err.contains("1 degenerate element(s) (first: 1)"), "{err}");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d = &j["diagnosis"];
    assert_eq!(
        (d["as_read_vertices"].as_u64(), d["as_read_elements"].as_u64()),
        (Some(5), Some(4))
    );
    assert_eq!(d["degenerate_elements"]["count"], 1, "{j}");
    assert_eq!(d["degenerate_elements"]["first"][0], 1, "{j}");
    assert_eq!(d["duplicate_elements"]["first"][0], 3, "{j}");
    assert_eq!(d["removed_vertices"], 1, "{j}");
    assert_eq!(j["faces"], 2);
    assert!(j.get("repair").is_none(), "{j}");
    let j = ok_json(&["info", p, "--repair", "--json"]);
    assert_eq!(j["faces"], 2);
    assert_eq!(j["repair"]["degenerate_elements"], 1);
    assert_eq!(j["repair"]["duplicate_elements"], 1);
    assert_eq!(j["repair"]["removed_vertices"], 1);
    let out = dir.join("clean.ply");
    assert!(modal(&["convert", p, out.to_str().unwrap(), "--repair"]).status.success());
    assert_eq!(ok_json(&["info", out.to_str().unwrap(), "--json"])["faces"], 2);
}

//! `modal curvature` and `modal layout` end to end: JSON contract fields, output files, errors.

mod common;
use common::{modal, ok_json, scratch};

#[test]
fn curvature_json_per_vertex_and_per_face() {
    let dir = scratch("pl", "curvature");
    let m = dir.join("s.obj");
    let ms = m.to_str().unwrap();
    assert!(modal(&["gen", "icosphere", "--subdivisions", "3", "-o", ms]).status.success());
    let v = ok_json(&["curvature", ms, "--json"]);
    let kmax = v["kmax"].as_array().unwrap();
    assert_eq!(kmax.len(), 642); // 10·4³ + 2 vertices
    // Unit sphere: κ = 1 within the per-vertex max error 0.145 of the curvature tests.
    for (a, b) in kmax.iter().zip(v["kmin"].as_array().unwrap()) {
        assert!(
            (a.as_f64().unwrap() - 1.0).abs() < 0.16 && (b.as_f64().unwrap() - 1.0).abs() < 0.16
        );
    }
    for d in v["dir_min"].as_array().unwrap() {
        let n: f64 = d.as_array().unwrap().iter().map(|x| x.as_f64().unwrap().powi(2)).sum();
        assert!((n - 1.0).abs() < 1e-12, "dir_min not unit: {n}");
    }
    let out = dir.join("k.ply");
    let f = ok_json(&["curvature", ms, "--per-face", "--json", "-o", out.to_str().unwrap()]);
    assert_eq!(f["per"], "face");
    assert_eq!(f["kmax"].as_array().unwrap().len(), 1280);
    let info = ok_json(&["info", out.to_str().unwrap(), "--json"]);
    assert_eq!(info["vertices"], 3 * 1280); // unwelded: one vertex per corner
}

#[test]
fn layout_of_the_rounded_box() {
    let dir = scratch("pl", "layout");
    let m = dir.join("box.obj");
    let ms = m.to_str().unwrap();
    assert!(modal(&["gen", "rounded-box", "-o", ms]).status.success());
    let ply = dir.join("layout.ply");
    let curves = dir.join("curves.obj");
    let v = ok_json(&[
        "layout",
        ms,
        "--json",
        "-o",
        ply.to_str().unwrap(),
        "--curves",
        curves.to_str().unwrap(),
    ]);
    assert_eq!(v["counts"]["face"], 6);
    assert_eq!(v["counts"]["fillet"], 12);
    assert_eq!(v["counts"]["node"], 8);
    let labels = v["labels"].as_array().unwrap();
    assert_eq!(labels.len(), 2976);
    assert_eq!(v["patch"].as_array().unwrap().len(), 2976);
    assert_eq!(v["nodes"].as_array().unwrap().len(), 8);
    assert_eq!(v["feature_edges"].as_array().unwrap().len(), 12);
    assert!(v["seconds"].as_f64().unwrap() >= 0.0);
    for l in labels {
        assert!(["face", "fillet", "node"].contains(&l.as_str().unwrap()));
    }
    let text = std::fs::read_to_string(&curves).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("g feature_")).count(), 12);
    assert_eq!(text.lines().filter(|l| l.starts_with("g node_")).count(), 24);
    assert_eq!(text.lines().filter(|l| l.starts_with("g offset_")).count(), 24);
    let info = ok_json(&["info", ply.to_str().unwrap(), "--json"]);
    assert_eq!(info["faces"], 2976);
}

#[test]
fn layout_errors_are_one_line() {
    let dir = scratch("pl", "errors");
    let m = dir.join("s.obj");
    let ms = m.to_str().unwrap();
    assert!(modal(&["gen", "icosphere", "-o", ms]).status.success());
    let out = modal(&["layout", ms, "--tau", "0.1"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: no flat region at tau = 1e-1"), "{err}");
    let out = modal(&["layout", ms, "--tau=-1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("tau = -1"));
    let out = modal(&["layout"]);
    assert_eq!(out.status.code(), Some(2));
    // A degenerate triangle is rejected with the element named (as everywhere).
    let bad = dir.join("degenerate.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 4\nf 1 2 3\n").unwrap();
    for cmd in ["layout", "curvature"] {
        let out = modal(&[cmd, bad.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("degenerate.obj") && err.contains("triangle 1"), "{err}");
    }
    // Two neighbours with opposite orientation: a typed error naming the shared edge.
    let flip = dir.join("flipped.obj");
    std::fs::write(&flip, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n").unwrap();
    let out = modal(&["curvature", flip.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("oriented inconsistently") && err.contains("vertices 1–2"), "{err}");
}

//! Integration tests of `modal index` against docs/oracles.md §2–4.

mod common;

use common::{modal, ok_json};

fn generate(dir: &std::path::Path, name: &str, args: &[&str]) -> String {
    let path = dir.join(name);
    let p = path.to_str().unwrap().to_string();
    let mut all = vec!["gen"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", &p]);
    let out = modal(&all);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    p
}

#[test]
fn sphere_has_index_one_and_nullity_three_by_every_method() {
    let dir = common::scratch("cmc", "sphere");
    let p = generate(&dir, "sphere.ply", &["icosphere", "--subdivisions", "3"]);
    let j = ok_json(&["index", &p, "--json"]);
    // docs/oracles.md §2: −Δ − 2 on the unit sphere has −2 (×1), 0 (×3).
    assert_eq!(j["index"], 1, "{j}");
    assert_eq!(j["nullity"], 3, "{j}");
    assert_eq!(j["method"], "all");
    let methods: Vec<&str> =
        j["methods"].as_array().unwrap().iter().map(|m| m["method"].as_str().unwrap()).collect();
    assert_eq!(methods, ["inertia", "eigen", "dense"]);
    assert_eq!(j["interior_vertices"], 642);
    let neg = j["negative_eigenvalues"].as_array().unwrap();
    // Measured −2.0044 at level 3 (O(h²) error).
    assert!((neg[0].as_f64().unwrap() + 2.0).abs() < 0.01, "{j}");
    assert!(j["warnings"].as_array().unwrap().is_empty(), "{j}");
    assert!(j["smallest_positive"].as_f64().unwrap() > 0.0);
    // Exact normals from the file give the same counts.
    let f = ok_json(&["index", &p, "--normals", "file", "--method", "eigen", "--json"]);
    assert_eq!((f["index"].as_u64(), f["nullity"].as_u64()), (Some(1), Some(3)), "{f}");
    assert_eq!(f["normals"], "given");
}

#[test]
fn catenoid_pieces_switch_at_the_threshold_and_modes_are_written() {
    let dir = common::scratch("cmc", "catenoid");
    // docs/oracles.md §3: index 0 below t₀ = 1.19968, 1 above.
    for (a, want) in [("1.0", 0), ("1.5", 1)] {
        let p = generate(
            &dir,
            &format!("c{a}.obj"),
            &["catenoid", "--u-min", &format!("-{a}"), "--u-max", a],
        );
        let j = ok_json(&["index", &p, "--method", "inertia", "--json"]);
        assert_eq!(j["index"], want, "a = {a}: {j}");
        assert!(j["negative_eigenvalues"].is_null(), "inertia gives no eigenvalues");
    }
    let p = dir.join("c1.5.obj");
    let out = dir.join("negative.ply");
    let o = out.to_str().unwrap();
    let r = modal(&["index", p.to_str().unwrap(), "--method", "eigen", "-o", o]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read(&out).unwrap();
    let head = String::from_utf8_lossy(&text[..400.min(text.len())]).to_string();
    assert!(head.contains("negative_0"), "{head}");
    // Only one negative eigenfunction: --color 1 is a usage error.
    let r = modal(&["index", p.to_str().unwrap(), "--method", "eigen", "-o", o, "--color", "1"]);
    assert_eq!(r.status.code(), Some(2));
    // The printed t = −2 reports a wrong index (docs/errata.md §1) and is flagged.
    let j = ok_json(&["index", dir.join("c1.0.obj").to_str().unwrap(), "--t", "-2", "--json"]);
    assert_eq!(j["index"], 3, "{j}");
    assert!(j["warnings"].to_string().contains("not the Jacobi operator"));
}

#[test]
fn non_minimal_surfaces_get_a_warning_and_bad_input_fails_cleanly() {
    let dir = common::scratch("cmc", "bad");
    let t = generate(&dir, "torus.obj", &["torus"]);
    let r = modal(&["index", &t, "--method", "inertia"]);
    assert!(r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("warning: the mean curvature is not constant"), "{err}");
    // -o with inertia only is a usage error.
    let r = modal(&["index", &t, "--method", "inertia", "-o", dir.join("x.ply").to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    // An OBJ has no normals unless written with them: --normals file fails with one line.
    let plain = dir.join("plain.obj");
    std::fs::write(&plain, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.1\nf 1 2 3\nf 2 4 3\n").unwrap();
    let r = modal(&["index", plain.to_str().unwrap(), "--normals", "file"]);
    assert_eq!(r.status.code(), Some(2));
    // Non-manifold: three triangles on one edge.
    let nm = dir.join("nm.obj");
    std::fs::write(
        &nm,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
    )
    .unwrap();
    let r = modal(&["index", nm.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("not a manifold"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

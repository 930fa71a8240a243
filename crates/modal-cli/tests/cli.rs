//! Integration tests of the `modal` binary: every generator through `gen` and `info --json`,
//! conversions, and the exit-code contract (0 ok, 1 bad input with one `error:` line, 2 usage).

mod common;

use common::modal;
use serde_json::Value;
use std::path::Path;

fn ok(args: &[&str]) -> String {
    let out = modal(args);
    assert!(
        out.status.success(),
        "modal {args:?} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn info(path: &Path) -> Value {
    serde_json::from_str(&ok(&["info", path.to_str().unwrap(), "--json"])).unwrap()
}

fn gen_info(dir: &Path, file: &str, shape_and_params: &[&str]) -> Value {
    let out = dir.join(file);
    let mut args = vec!["gen"];
    args.extend_from_slice(shape_and_params);
    args.extend_from_slice(&["-o", out.to_str().unwrap()]);
    ok(&args);
    info(&out)
}

/// Asserts the fields every closed-form check uses; `None` skips a field.
#[track_caller]
fn check(j: &Value, vertices: Option<u64>, faces: Option<u64>, chi: i64, genus: Option<i64>) {
    if let Some(v) = vertices {
        assert_eq!(j["vertices"], v, "{j}");
    }
    if let Some(f) = faces {
        assert_eq!(j["faces"], f, "{j}");
    }
    assert_eq!(j["euler_characteristic"], chi, "{j}");
    match genus {
        Some(g) => assert_eq!(j["genus"], g, "{j}"),
        None => assert!(j["genus"].is_null(), "{j}"),
    }
}

#[test]
fn every_shape_generates_with_defaults() {
    let dir = common::scratch("cli", "defaults");
    let expect: &[(&str, i64, Option<i64>, u64, &str)] = &[
        // shape, χ, genus, boundary loops, kind
        ("plate", 1, Some(0), 1, "triangle"),
        ("bent-plate", 1, Some(0), 1, "triangle"),
        ("icosphere", 2, Some(0), 0, "triangle"),
        ("uv-sphere", 2, Some(0), 0, "triangle"),
        ("spherical-cap", 1, Some(0), 1, "triangle"),
        ("torus", 0, Some(1), 0, "triangle"),
        ("catenoid", 0, Some(0), 2, "triangle"),
        ("discrete-catenoid", 0, Some(0), 2, "triangle"),
        ("enneper", 1, Some(0), 1, "triangle"),
        ("trinoid", -1, Some(0), 3, "triangle"),
        ("rounded-box", 2, Some(0), 0, "triangle"),
        ("block", 2, Some(0), 0, "triangle"),
        ("tet-box", 2, Some(0), 0, "tetrahedral"),
        ("tet-bar", 2, Some(0), 0, "tetrahedral"),
        ("tet-dumbbell", 2, Some(0), 0, "tetrahedral"),
    ];
    for &(shape, chi, genus, loops, kind) in expect {
        let ext = if kind == "tetrahedral" { "msh" } else { "obj" };
        let j = gen_info(&dir, &format!("{shape}.{ext}"), &[shape]);
        check(&j, None, None, chi, genus);
        assert_eq!(j["boundary_loops"], loops, "{shape}: {j}");
        assert_eq!(j["kind"], kind, "{shape}: {j}");
        assert_eq!(j["components"], 1, "{shape}: {j}");
        assert_eq!(j["manifold"], true, "{shape}: {j}");
        assert_eq!(j["oriented"], true, "{shape}: {j}");
        assert!(j["area"].as_f64().unwrap() > 0.0, "{shape}: {j}");
        assert!(j["min_angle_deg"].as_f64().unwrap() > 0.0, "{shape}: {j}");
        assert_eq!(j["volume"].is_null(), kind == "triangle", "{shape}: {j}");
    }
}

#[test]
fn closed_form_counts() {
    let dir = common::scratch("cli", "counts");
    for s in 0..4u32 {
        let j = gen_info(&dir, "ico.ply", &["icosphere", "--subdivisions", &s.to_string()]);
        let v = 10 * 4u64.pow(s) + 2;
        // V − E + F = 2 with E = 3F/2: F = 2(V − 2).
        check(&j, Some(v), Some(2 * (v - 2)), 2, Some(0));
        assert_eq!(j["edges"], 3 * (v - 2), "{j}");
    }
    let j = gen_info(&dir, "torus.obj", &["torus", "--nu", "12", "--nv", "8"]);
    check(&j, Some(96), Some(192), 0, Some(1));
    assert_eq!(j["edges"], 288);
    let j = gen_info(&dir, "plate.off", &["plate", "--n", "4"]);
    check(&j, Some(25), Some(32), 1, Some(0));
    assert_eq!(j["boundary_loops"], 1);
    let j = gen_info(&dir, "cat.glb", &["catenoid", "--a", "1.5", "--nu", "8", "--nv", "16"]);
    check(&j, None, Some(2 * 8 * 16), 0, Some(0));
    assert_eq!(j["boundary_loops"], 2);
    let bbox = &j["bbox"];
    assert!((bbox[0][2].as_f64().unwrap() + 1.5).abs() < 1e-6, "{j}");
    assert!((bbox[1][2].as_f64().unwrap() - 1.5).abs() < 1e-6, "{j}");
    let j =
        gen_info(&dir, "cat2.obj", &["catenoid", "--u-min", "-0.5", "--u-max", "1", "--nu", "6"]);
    assert!((j["bbox"][0][2].as_f64().unwrap() + 0.5).abs() < 1e-12, "{j}");
}

#[test]
fn tet_mesh_info_describes_the_boundary() {
    let dir = common::scratch("cli", "tet");
    let msh = gen_info(&dir, "box.msh", &["tet-box"]);
    assert_eq!(msh["kind"], "tetrahedral");
    let volume = msh["volume"].as_f64().unwrap();
    let [lo, hi] = [&msh["bbox"][0], &msh["bbox"][1]];
    let box_volume: f64 =
        (0..3).map(|k| hi[k].as_f64().unwrap() - lo[k].as_f64().unwrap()).product();
    assert!((volume - box_volume).abs() < 1e-9 * box_volume, "{msh}");
    // Written as TetGen, read back: same mesh.
    let node = gen_info(&dir, "box.node", &["tet-box"]);
    assert_eq!(node, msh);
    // Written to a surface format: only the boundary surface, as a triangle mesh.
    let surf = gen_info(&dir, "box.obj", &["tet-box"]);
    assert_eq!(surf["kind"], "triangle");
    assert_eq!(surf["euler_characteristic"], 2);
    assert_eq!(surf["area"], msh["area"]);
    assert!(surf["volume"].is_null());
}

#[test]
fn convert_round_trips() {
    let dir = common::scratch("cli", "convert");
    let src = dir.join("t.obj");
    ok(&["gen", "torus", "--nu", "10", "--nv", "6", "-o", src.to_str().unwrap()]);
    let reference = info(&src);
    for (file, encoding) in [
        ("t_ascii.ply", Some("ascii")),
        ("t_le.ply", Some("binary-le")),
        ("t_be.ply", Some("binary-be")),
        ("t.off", None),
        ("t2.obj", None),
    ] {
        let out = dir.join(file);
        let mut args = vec!["convert", src.to_str().unwrap(), out.to_str().unwrap()];
        if let Some(e) = encoding {
            args.extend_from_slice(&["--ply-encoding", e]);
        }
        ok(&args);
        assert_eq!(info(&out), reference, "{file}");
        // And back to OBJ, byte-identical to the source.
        let back = dir.join(format!("{file}.obj"));
        ok(&["convert", out.to_str().unwrap(), back.to_str().unwrap()]);
        assert_eq!(std::fs::read(&back).unwrap(), std::fs::read(&src).unwrap(), "{file}");
    }
    // Tet meshes through both Gmsh versions and TetGen.
    let tets = dir.join("bar.node");
    ok(&["gen", "tet-bar", "--n-length", "6", "-o", tets.to_str().unwrap()]);
    let tet_ref = info(&tets);
    for (file, version) in [("bar22.msh", "2.2"), ("bar41.msh", "4.1")] {
        let out = dir.join(file);
        ok(&["convert", tets.to_str().unwrap(), out.to_str().unwrap(), "--msh-version", version]);
        assert_eq!(info(&out), tet_ref, "{file}");
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with(&format!("$MeshFormat\n{version}")), "{file}: {}", &text[..40]);
    }
    let ascii = std::fs::read(dir.join("t_ascii.ply")).unwrap();
    assert!(ascii.starts_with(b"ply\nformat ascii 1.0"));
    let be = std::fs::read(dir.join("t_be.ply")).unwrap();
    assert!(be.starts_with(b"ply\nformat binary_big_endian 1.0"));
    // glTF stores f32: counts and topology survive, coordinates to f32 precision.
    let glb = dir.join("t.glb");
    ok(&["convert", src.to_str().unwrap(), glb.to_str().unwrap()]);
    let j = info(&glb);
    for k in ["vertices", "faces", "edges", "euler_characteristic", "genus"] {
        assert_eq!(j[k], reference[k], "{k}");
    }
}

#[test]
fn human_readable_table() {
    let dir = common::scratch("cli", "table");
    let path = dir.join("ico.obj");
    ok(&["gen", "icosphere", "--subdivisions", "1", "-o", path.to_str().unwrap()]);
    let text = ok(&["info", path.to_str().unwrap()]);
    assert!(text.contains("vertices") && text.contains("42"), "{text}");
    assert!(text.contains("euler characteristic"), "{text}");
    // Values start in one column.
    let cols: Vec<usize> =
        text.lines().map(|l| l.len() - l[l.find("  ").unwrap()..].trim_start().len()).collect();
    assert!(cols.windows(2).all(|w| w[0] == w[1]), "{text}");
}

/// Bad input: exit 1, exactly one stderr line starting `error: `, no partial output file.
#[track_caller]
fn assert_bad_input(args: &[&str], needle: &str) {
    let out = modal(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "modal {args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "modal {args:?}: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains(needle), "expected `{needle}` in: {stderr}");
}

#[test]
fn bad_input_exits_1_with_one_error_line() {
    let dir = common::scratch("cli", "bad");
    let missing = dir.join("missing.obj");
    assert_bad_input(&["info", missing.to_str().unwrap()], "missing.obj");
    let garbage = dir.join("garbage.obj");
    std::fs::write(&garbage, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    assert_bad_input(&["info", garbage.to_str().unwrap()], "garbage.obj");
    let text = dir.join("mesh.txt");
    std::fs::write(&text, "hello").unwrap();
    assert_bad_input(&["info", text.to_str().unwrap()], "extension");
    let binary = dir.join("junk.ply");
    std::fs::write(&binary, [0xffu8, 0xfe, 0x00, 0x01, 0x02]).unwrap();
    assert_bad_input(&["info", binary.to_str().unwrap()], "junk.ply");
    let out = dir.join("x.obj");
    assert_bad_input(
        &["gen", "icosphere", "--radius", "-1", "-o", out.to_str().unwrap()],
        "radius",
    );
    assert_bad_input(&["gen", "torus", "--nu", "0", "-o", out.to_str().unwrap()], "nu");
    assert!(!out.exists());
    let bad_ext = dir.join("x.xyz");
    assert_bad_input(&["gen", "plate", "-o", bad_ext.to_str().unwrap()], "x.xyz");
    assert_bad_input(&["convert", garbage.to_str().unwrap(), out.to_str().unwrap()], "garbage.obj");
    let src = dir.join("t.obj");
    ok(&["gen", "plate", "-o", src.to_str().unwrap()]);
    let no_dir = dir.join("no/such/dir/t.ply");
    assert_bad_input(&["convert", src.to_str().unwrap(), no_dir.to_str().unwrap()], "t.ply");
}

#[test]
fn bad_usage_exits_2() {
    for args in [
        &[][..],
        &["frobnicate"],
        &["info"],
        &["gen"],
        &["gen", "torus"],
        &["gen", "dodecahedron", "-o", "x.obj"],
        &["gen", "torus", "--nu", "many", "-o", "x.obj"],
        &["gen", "torus", "--no-such-flag", "1", "-o", "x.obj"],
        &["gen", "catenoid", "--a", "1", "--u-min", "0", "-o", "x.obj"],
        &["gen", "block", "--size", "1,2", "-o", "x.obj"],
        &["convert", "a.obj"],
        &["convert", "a.obj", "b.ply", "--ply-encoding", "utf8"],
        &["convert", "a.obj", "b.msh", "--msh-version", "3"],
    ] {
        let out = modal(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "modal {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn help_lists_every_shape_and_its_parameters() {
    let help = ok(&["gen", "--help"]);
    for shape in [
        "plate",
        "bent-plate",
        "icosphere",
        "uv-sphere",
        "spherical-cap",
        "torus",
        "catenoid",
        "discrete-catenoid",
        "enneper",
        "trinoid",
        "rounded-box",
        "block",
        "tet-box",
        "tet-bar",
        "tet-dumbbell",
    ] {
        assert!(help.contains(shape), "{shape} missing from gen --help");
        // Each shape's own help works too.
        ok(&["gen", shape, "--help"]);
    }
    for flag in [
        "--jitter",
        "--seed",
        "--subdivisions",
        "--n-power",
        "--ntheta",
        "--rho",
        "--fillet-radius",
    ] {
        assert!(help.contains(flag), "{flag} missing from gen --help:\n{help}");
    }
    let torus = ok(&["gen", "torus", "--help"]);
    assert!(torus.contains("--major-radius") && torus.contains("default"), "{torus}");
    ok(&["--version"]);
}

/// docs/cli.md documents every flag of every shape, under the shape's own heading.
#[test]
fn docs_list_every_generator_flag() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/cli.md")).unwrap();
    let help = ok(&["gen", "--help"]);
    let reference = help.split("Shapes and their parameters").nth(1).unwrap();
    let mut shape = "";
    for line in reference.lines() {
        if let Some(rest) = line.strip_prefix("  ").filter(|r| !r.starts_with(' ')) {
            shape = rest.split_whitespace().next().unwrap();
            assert!(
                docs.contains(&format!("### `modal gen {shape}`")),
                "docs/cli.md lacks {shape}"
            );
        } else if let Some(flag) = line.trim_start().strip_prefix("--") {
            let flag = flag.split_whitespace().next().unwrap();
            let section = docs.split(&format!("### `modal gen {shape}`")).nth(1).unwrap();
            let section = section.split("\n## ").next().unwrap().split("\n### ").next().unwrap();
            assert!(
                section.contains(&format!("`--{flag}`")),
                "docs/cli.md lacks --{flag} of {shape}"
            );
        }
    }
    assert!(!shape.is_empty());
}

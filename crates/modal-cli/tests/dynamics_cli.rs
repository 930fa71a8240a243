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

/// An icosphere whose polar angle is remapped `θ → π (θ/π)^3.5` (as in `dynamics`'
/// tests/kernel.rs), written as OBJ with shortest round-trip decimals: a closed free shell whose
/// triangle areas span more than six orders of magnitude.
fn graded_sphere_obj(path: &std::path::Path) -> f64 {
    use mesh_core::generate::{self, IcosphereParams};
    let m = generate::icosphere(&IcosphereParams { subdivisions: 2, radius: 1.0 }).unwrap().mesh;
    let pi = std::f64::consts::PI;
    let pts: Vec<[f64; 3]> = m
        .positions()
        .iter()
        .map(|q| {
            let u = q.normalize();
            let theta = u.z.clamp(-1.0, 1.0).acos();
            let phi = u.y.atan2(u.x);
            let t = pi * (theta / pi).powf(3.5);
            [t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos()]
        })
        .collect();
    let mut s = String::new();
    for p in &pts {
        s += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    let (mut lo, mut hi) = (f64::MAX, 0.0f64);
    for t in m.triangles() {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        let [a, b, c] = [pts[t[0]], pts[t[1]], pts[t[2]]];
        let (e, f) =
            ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
        let x = [e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]];
        let area = 0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        (lo, hi) = (lo.min(area), hi.max(area));
    }
    std::fs::write(path, s).unwrap();
    hi / lo
}

#[test]
fn graded_free_shell_has_kernel_six() {
    // Issue 17: `modal vib` counted |λ| ≤ 1e-9 · max K_ii/M_ii as kernel, a threshold set by the
    // smallest triangles; on this sphere it counted all 16 computed values (dynamics'
    // tests/kernel.rs shows that count). The relative spectral gap finds the six rigid motions.
    let dir = common::scratch("dyn", "graded");
    let obj = dir.join("graded.obj");
    let span = graded_sphere_obj(&obj);
    assert!(span >= 1e6, "triangle areas span only {span:e}");
    let j = ok_json(&["vib", obj.to_str().unwrap(), "--model", "shell", "--k", "16", "--json"]);
    assert_eq!(j["kernel_dim"], 6, "{j}");
    let ev = floats(&j["eigenvalues"]);
    // The six kernel values are rounding noise far below the first elastic one (measured
    // 5.6e-5 against 123 in dynamics' test): at least the default minimum gap of 100.
    let noise = ev[..6].iter().fold(0.0f64, |a, l| a.max(l.abs()));
    assert!(ev[6] >= 100.0 * noise, "{ev:?}");
}

#[test]
fn a_kuhn_split_bar_with_both_orientations_is_reoriented_and_vibrates() {
    // A 4 × 1 × 1 bar of unit cubes, each split into the six Kuhn tetrahedra along its main
    // diagonal, written in the order many scripts use: half of them negatively oriented.
    let dir = common::scratch("dyn", "kuhn");
    let (nx, ny, nz) = (4usize, 1usize, 1usize);
    let id = |i: usize, j: usize, k: usize| i + (nx + 1) * (j + (ny + 1) * k);
    let mut node = format!("{} 3 0 0\n", (nx + 1) * (ny + 1) * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                node += &format!("{} {i} {j} {k}\n", id(i, j, k) + 1);
            }
        }
    }
    // The six paths from corner 000 to 111 through the cube's vertices.
    let paths = [[0, 1, 3], [0, 2, 3], [1, 0, 3], [1, 2, 3], [2, 0, 3], [2, 1, 3]];
    let mut tets = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                for p in paths {
                    let mut c = [i, j, k];
                    let mut t = vec![id(c[0], c[1], c[2])];
                    for &a in &p[..2] {
                        c[a] += 1;
                        t.push(id(c[0], c[1], c[2]));
                    }
                    t.push(id(i + 1, j + 1, k + 1));
                    tets.push(t);
                }
            }
        }
    }
    let mut ele = format!("{} 4 0\n", tets.len());
    for (e, t) in tets.iter().enumerate() {
        ele += &format!("{} {} {} {} {}\n", e + 1, t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1);
    }
    std::fs::write(dir.join("bar.node"), node).unwrap();
    std::fs::write(dir.join("bar.ele"), ele).unwrap();
    let bar = dir.join("bar.node");
    let b = bar.to_str().unwrap();
    let out = modal(&["info", b, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("note:") && stderr.contains("of 24 tetrahedra reoriented"), "{stderr}");
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["reoriented_tets"], 12, "{j}");
    // The six Kuhn tetrahedra fill the cube: volume 4 exactly (to rounding).
    assert!((j["volume"].as_f64().unwrap() - 4.0).abs() < 1e-12, "{j}");
    assert_eq!(j["oriented"], true, "{j}");
    // It vibrates: clamped at x = 0, no kernel.
    let j = ok_json(&["vib", b, "--model", "stvk", "--k", "4", "--fix-plane", "x=0", "--json"]);
    assert_eq!(j["kernel_dim"], 0, "{j}");
    assert_eq!(j["reoriented_tets"], 12, "{j}");
    // --repair is accepted, and refused with --fix when it would renumber vertices: this file
    // has none to merge or remove, so it is accepted here.
    let j =
        ok_json(&["vib", b, "--model", "stvk", "--k", "4", "--fix", "0,5", "--repair", "--json"]);
    assert_eq!(j["dofs"], 3 * (20 - 2), "{j}");
    // With an unreferenced node at the end, the repair renumbers vertices: refused with --fix.
    let node = std::fs::read_to_string(dir.join("bar.node")).unwrap();
    let mut lines: Vec<String> = node.lines().map(str::to_string).collect();
    lines[0] = format!("{} 3 0 0", (nx + 1) * (ny + 1) * (nz + 1) + 1);
    lines.push(format!("{} 9 9 9", (nx + 1) * (ny + 1) * (nz + 1) + 1));
    std::fs::write(dir.join("extra.node"), lines.join("\n") + "\n").unwrap();
    std::fs::copy(dir.join("bar.ele"), dir.join("extra.ele")).unwrap();
    let extra = dir.join("extra.node");
    let out = modal(&["vib", extra.to_str().unwrap(), "--model", "stvk", "--fix", "0", "--repair"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--repair renumbered them"), "{err}");
}

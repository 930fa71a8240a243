//! Integration tests of `modal wiggly`: the JSON contract, every mode, the SVG plot, the exit
//! codes (1 for bad values with one `error:` line, 2 for usage), and that docs/cli.md documents
//! every flag and JSON field.

mod common;

use common::{modal, ok_json};
use serde_json::Value;

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The common part: a lightly damped mode under gravity, five keyframes.
const BASE: &[&str] = &[
    "wiggly",
    "--lambda",
    "40",
    "--alpha",
    "0.2",
    "--beta",
    "0.01",
    "--g",
    "-9.81",
    "--times",
    "0,0.6,1.2,1.7,2.5",
    "--values",
    "0,-1,0.2,0.8,0",
];

fn run(extra: &[&str]) -> Value {
    let mut args = BASE.to_vec();
    args.extend_from_slice(extra);
    args.push("--json");
    ok_json(&args)
}

/// Checks the fields every mode has, interpolation at the knots and the sample grid.
#[track_caller]
fn check_contract(j: &Value, mode: &str, n: usize) {
    let times = [0.0, 0.6, 1.2, 1.7, 2.5];
    let values = [0.0, -1.0, 0.2, 0.8, 0.0];
    assert_eq!(j["mode"], mode, "{j}");
    let p = &j["params"];
    assert_eq!(f(&p["lambda"]), 40.0);
    assert!((f(&p["delta"]) - 0.3).abs() < 1e-15, "δ = ½(α + βλ) = 0.3: {p}");
    assert_eq!(f(&p["g"]), -9.81);
    assert!((f(&p["rest_position"]) - 9.81 / 40.0).abs() < 1e-15);
    let case = j["case"].as_array().unwrap();
    assert_eq!(case.len(), 4, "one case per segment");
    assert!(case.iter().all(|c| c == "oscillating"), "{j}");
    assert_eq!(j["regime"].as_array().unwrap().len(), 4);
    for k in ["f2", "l2", "velocity", "acceleration"] {
        assert!(f(&j["energy"][k]) >= 0.0, "energy.{k}");
    }
    let samples = j["samples"].as_array().unwrap();
    assert_eq!(samples.len(), n);
    for s in samples {
        for k in ["t", "value", "velocity", "acceleration", "force"] {
            assert!(f(&s[k]).is_finite(), "{k} in {s}");
        }
        // The artificial force is the equation of motion's residual.
        let force = f(&s["acceleration"]) + 0.6 * f(&s["velocity"]) + 40.0 * f(&s["value"]) - 9.81;
        assert!((force - f(&s["force"])).abs() < 1e-9, "{s}");
    }
    assert_eq!(f(&samples[0]["t"]), 0.0);
    assert_eq!(f(&samples[n - 1]["t"]), 2.5);
    let knots = j["knots"].as_array().unwrap();
    assert_eq!(knots.len(), 5);
    for (k, (t, v)) in times.iter().zip(values).enumerate() {
        assert_eq!(f(&knots[k]["t"]), *t);
        assert!((f(&knots[k]["value"]) - v).abs() < 1e-12, "knot {k}: {}", knots[k]);
    }
    assert_eq!(j["times"].as_array().unwrap().len(), 5);
    assert_eq!(j["values"].as_array().unwrap().len(), 5);
}

#[test]
fn json_contract_and_velocity_ends() {
    // 26 samples on [0, 2.5]: step 0.1, so the knots 0.6, 1.2, 1.7 are sample times too.
    let j = run(&["--v0", "0.5", "--v1", "-0.25", "--samples", "26"]);
    check_contract(&j, "velocity", 26);
    assert!(j.get("objective").is_none(), "objective only with --energy");
    let s = j["samples"].as_array().unwrap();
    assert!((f(&s[0]["velocity"]) - 0.5).abs() < 1e-12);
    assert!((f(&s[25]["velocity"]) + 0.25).abs() < 1e-12);
    for (i, v) in [(6, -1.0), (12, 0.2), (17, 0.8)] {
        assert!((f(&s[i]["t"]) - 0.1 * i as f64).abs() < 1e-15);
        assert!((f(&s[i]["value"]) - v).abs() < 1e-12, "sample {i}: {}", s[i]);
    }
    // Default sample count.
    let j = run(&["--v0", "0", "--v1", "0"]);
    assert_eq!(j["samples"].as_array().unwrap().len(), 101);
}

#[test]
fn acceleration_mixed_and_periodic_ends() {
    let j = run(&["--a0", "1.5", "--a1", "-2", "--samples", "11"]);
    check_contract(&j, "acceleration", 11);
    let s = j["samples"].as_array().unwrap();
    assert!((f(&s[0]["acceleration"]) - 1.5).abs() < 1e-9);
    assert!((f(&s[10]["acceleration"]) + 2.0).abs() < 1e-9);
    let j = run(&["--v0", "0", "--a1", "0", "--samples", "11"]);
    check_contract(&j, "mixed", 11);
    let j = run(&["--periodic", "--samples", "51"]);
    check_contract(&j, "periodic", 51);
    let s = j["samples"].as_array().unwrap();
    for k in ["value", "velocity", "acceleration"] {
        let (a, b) = (f(&s[0][k]), f(&s[50][k]));
        assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "periodic {k}: {a} vs {b}");
    }
}

#[test]
fn energy_mode_with_soft_constraints() {
    let plain = run(&["--energy", "--w-l2", "0.01", "--samples", "21"]);
    check_contract(&plain, "energy", 21);
    let j = run(&[
        "--energy",
        "--w-l2",
        "0.01",
        "--w-v",
        "0.001",
        "--w-a",
        "0",
        "--soft",
        "0.3:-0.8:50,2.1:0:20:velocity",
        "--soft",
        "1.0:0:1:acceleration",
        "--samples",
        "21",
    ]);
    check_contract(&j, "energy", 21);
    // The objective is reported and is at least the regularised energy.
    let e = &j["energy"];
    let reg = f(&e["f2"]) + 0.01 * f(&e["l2"]) + 0.001 * f(&e["velocity"]);
    assert!(f(&j["objective"]) >= reg - 1e-12 * reg.abs(), "{j}");
    // A heavy soft position target pulls the curve towards it.
    let at = |j: &Value, t: f64| {
        j["samples"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| (f(&s["t"]) - t).abs() < 1e-12)
            .map(|s| f(&s["value"]))
            .unwrap()
    };
    let heavy = run(&["--energy", "--w-l2", "0.01", "--soft", "0.375:-0.3:1e6", "--samples", "21"]);
    assert!((at(&heavy, 0.375) + 0.3).abs() < 1e-3, "{}", at(&heavy, 0.375));
    assert!((at(&plain, 0.375) + 0.3).abs() > 1e-2);
}

#[test]
fn negative_numbers_parse() {
    let j = ok_json(&[
        "wiggly",
        "--lambda",
        "-4",
        "--delta",
        "-0.5",
        "--g",
        "-9.81",
        "--times",
        "-1,0,1",
        "--values",
        "0,-1,2",
        "--v0",
        "-1",
        "--v1",
        "-2e-1",
        "--samples",
        "3",
        "--json",
    ]);
    assert_eq!(f(&j["params"]["lambda"]), -4.0);
    assert_eq!(f(&j["params"]["delta"]), -0.5);
    assert!((f(&j["samples"][1]["value"]) + 1.0).abs() < 1e-12);
    assert_eq!(j["case"][0], "exponential");
}

#[test]
fn csv_table_without_json() {
    let mut args = BASE.to_vec();
    args.extend_from_slice(&["--v0", "0", "--v1", "0", "--samples", "5"]);
    let out = modal(&args);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows[0], "t,value,velocity,acceleration,force");
    assert_eq!(rows.len(), 6);
    assert!(
        rows[1..]
            .iter()
            .all(|r| r.split(',').count() == 5 && r.split(',').all(|x| x.parse::<f64>().is_ok()))
    );
}

#[test]
fn svg_plot_is_written_and_well_formed() {
    let dir = common::scratch("wiggly", "plot");
    let svg = dir.join("spline.svg");
    let mut args = BASE.to_vec();
    args.extend_from_slice(&[
        "--energy",
        "--w-l2",
        "0.01",
        "--soft",
        "2.1:0.3:10",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let out = modal(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"), "{}", &text[..80]);
    assert!(text.trim_end().ends_with("</svg>"));
    assert!(text.contains("<path class=\"spline\""));
    assert!(text.contains("class=\"force-squared\""));
    assert_eq!(text.matches("class=\"keyframe\"").count(), 5);
    assert_eq!(text.matches("class=\"tangent\"").count(), 2);
    assert_eq!(text.matches("class=\"soft\"").count(), 1);
    assert!(text.contains(">time t<"), "x axis label");
    assert!(text.contains("ω(t)") && text.contains("f(t)²"), "y axis labels");
    // Balanced groups and no unescaped ampersands: a cheap well-formedness check.
    assert_eq!(text.matches("<g").count(), text.matches("</g>").count());
    assert!(!text.replace("&amp;", "").replace("&lt;", "").replace("&gt;", "").contains('&'));
    // Writing into a missing folder is bad input (exit 1), not a panic.
    let bad = dir.join("no/such/dir/x.svg");
    let mut args = BASE.to_vec();
    args.extend_from_slice(&["--periodic", "--plot", bad.to_str().unwrap()]);
    assert_bad_input(&args, "x.svg");
}

/// Bad values: exit 1, exactly one stderr line `error: …` containing `needle`.
#[track_caller]
fn assert_bad_input(args: &[&str], needle: &str) {
    let out = modal(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "modal {args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "modal {args:?}: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains(needle), "expected `{needle}` in: {stderr}");
    assert!(out.stdout.is_empty(), "no output on error");
}

/// `modal wiggly --lambda 4 --delta 0.5 REST…` must fail with exit 1 and `needle`.
#[track_caller]
fn bad(rest: &[&str], needle: &str) {
    let mut args = vec!["wiggly", "--lambda", "4", "--delta", "0.5"];
    args.extend_from_slice(rest);
    assert_bad_input(&args, needle);
}

#[test]
fn bad_values_exit_1() {
    let ends = ["--v0", "0", "--v1", "0"];
    for (times, values, needle) in [
        ("0,2,1", "0,1,0", "strictly increasing"),
        ("0,1,1", "0,1,0", "strictly increasing"),
        ("0,1,2", "0,nan,0", "not finite"),
        ("0,1,2", "0,inf,0", "not finite"),
        ("0,nan,2", "0,1,0", "not finite"),
        ("0,1,2", "0,1", "length mismatch"),
        ("0", "0", "at least 2 knots"),
    ] {
        let mut rest = vec!["--times", times, "--values", values];
        rest.extend_from_slice(&ends);
        bad(&rest, needle);
    }
    let base = ["--times", "0,1,2", "--values", "0,1,0"];
    let with = |extra: &[&'static str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        v
    };
    bad(&with(&["--energy", "--soft", "2.5:0:1"]), "outside [0, 2]");
    bad(&with(&["--energy", "--soft", "-0.5:0:1:velocity"]), "outside [0, 2]");
    bad(&with(&["--energy", "--soft", "1:0:-1"]), "soft weight");
    bad(&with(&["--energy", "--w-l2", "-1"]), "l2");
    bad(&["--times", "0,1,2", "--values", "0,1,0.5", "--periodic"], "periodic");
    for (alpha, beta, needle) in [("-0.1", "0.1", "alpha"), ("0.1", "-0.1", "beta")] {
        assert_bad_input(
            &[
                "wiggly",
                "--lambda",
                "4",
                "--alpha",
                alpha,
                "--beta",
                beta,
                "--times",
                "0,1",
                "--values",
                "0,0",
                "--periodic",
            ],
            needle,
        );
    }
    // Undamped acceleration ends at the resonance λ = (π/h)²: singular, reported.
    assert_bad_input(
        &[
            "wiggly",
            "--lambda",
            "9.869604401089358",
            "--delta",
            "0",
            "--times",
            "0,1",
            "--values",
            "0,0",
            "--a0",
            "0",
            "--a1",
            "0",
        ],
        "singular",
    );
}

#[test]
fn usage_errors_exit_2() {
    let common = ["wiggly", "--lambda", "4", "--times", "0,1,2", "--values", "0,1,0"];
    for extra in [
        &["--delta", "0"][..],                                          // no mode
        &["--v0", "0", "--v1", "0"],                                    // no damping
        &["--delta", "0", "--alpha", "1", "--beta", "1", "--periodic"], // both damping forms
        &["--alpha", "1", "--periodic"],                                // --alpha without --beta
        &["--delta", "0", "--v0", "0"],                                 // start without end
        &["--delta", "0", "--v1", "0"],                                 // end without start
        &["--delta", "0", "--v0", "0", "--a0", "0", "--v1", "0"],       // two start conditions
        &["--delta", "0", "--periodic", "--energy"],                    // two modes
        &["--delta", "0", "--periodic", "--v0", "0", "--v1", "0"],
        &["--delta", "0", "--periodic", "--soft", "1:0:1"], // --soft needs --energy
        &["--delta", "0", "--periodic", "--w-l2", "1"],     // weights need --energy
        &["--delta", "0", "--energy", "--soft", "1:0"],     // malformed soft
        &["--delta", "0", "--energy", "--soft", "1:0:1:jerk"], // unknown order
        &["--delta", "0", "--periodic", "--samples", "1"],  // too few samples
        &["--delta", "x", "--periodic"],                    // unparsable number
    ] {
        let mut args = common.to_vec();
        args.extend_from_slice(extra);
        let out = modal(&args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "modal {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: "));
    }
    assert_eq!(modal(&["wiggly", "--delta", "0", "--periodic"]).status.code(), Some(2));
}

/// docs/cli.md documents every flag of `modal wiggly` and every JSON field, in its section.
#[test]
fn docs_list_every_wiggly_flag_and_field() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/cli.md")).unwrap();
    let section =
        docs.split("## `modal wiggly").nth(1).expect("docs/cli.md lacks a `modal wiggly` section");
    let section = section.split("\n## ").next().unwrap();
    let out = modal(&["wiggly", "--help"]);
    let help = String::from_utf8(out.stdout).unwrap();
    let mut flags = 0;
    for line in help.lines() {
        let Some(rest) = line.trim_start().strip_prefix("--") else { continue };
        let flag = rest.split(|c: char| c.is_whitespace() || c == '=' || c == ',').next().unwrap();
        if flag == "help" {
            continue;
        }
        assert!(section.contains(&format!("`--{flag}")), "docs/cli.md lacks --{flag}");
        flags += 1;
    }
    assert!(flags >= 20, "only {flags} flags found in:\n{help}");
    let j = run(&["--energy", "--w-l2", "0.01", "--soft", "1:0:1", "--samples", "2"]);
    let mut fields: Vec<String> = j.as_object().unwrap().keys().cloned().collect();
    for nested in ["params", "energy"] {
        fields.extend(j[nested].as_object().unwrap().keys().map(|k| format!("{nested}.{k}")));
    }
    fields.extend(j["samples"][0].as_object().unwrap().keys().cloned());
    for field in fields {
        let leaf = field.rsplit('.').next().unwrap();
        assert!(
            section.contains(&format!("`{field}`")) || section.contains(&format!("`{leaf}`")),
            "docs/cli.md lacks JSON field `{field}`"
        );
    }
}

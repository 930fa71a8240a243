//! `cargo xtask bench [NAME] [--peer]`: benchmarks against peer tools.
//!
//! Benchmarks always measure optimised code: `bench` re-runs this binary as
//! `cargo run --release -p xtask -- bench-inner …` unless it already is a release build, so the
//! numbers never come from the dev profile. Each benchmark writes `target/bench/NAME.json`, an
//! array of [`BenchRow`].

mod cmc;
mod cpu;
mod distance;
mod dynamics;
mod editor;
mod io;
mod ordering;
mod patchlayout;
mod peer;
mod spacetime;
mod spectral;
mod wiggly;

use crate::fixtures::BoxError;
use crate::paths;
use serde::Serialize;
use std::path::PathBuf;
use std::process::Command;

/// Arguments of `cargo xtask bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// The benchmark to run (all when omitted). Known: `io`, `spectral`, `distance`, `ordering`, `wiggly`, `cmc`, `dynamics`, `patchlayout`, `spacetime`, `editor`.
    pub name: Option<String>,
    /// Also run the peer scripts, creating their Python environment under target/peer-venv
    /// if needed (needs PyPI access the first time).
    #[arg(long)]
    pub peer: bool,
}

/// One row of `target/bench/NAME.json`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// What was measured.
    pub name: String,
    /// Our value.
    pub value: f64,
    /// Its unit (`s`).
    pub unit: String,
    /// The peer tool and function, or `null` when no peer ran.
    pub peer: Option<String>,
    /// The peer's value in the same unit, or `null`.
    pub peer_value: Option<f64>,
    /// `peer_value / value`: above 1 means we are faster.
    pub ratio: Option<f64>,
    /// How it was measured, and how to enable a missing peer.
    pub notes: String,
}

/// Names of the benchmarks, in the order `bench` without NAME runs them.
const BENCHES: &[&str] = &[
    "io",
    "spectral",
    "distance",
    "ordering",
    "wiggly",
    "cmc",
    "dynamics",
    "patchlayout",
    "spacetime",
    "editor",
];

/// `cargo xtask bench`: run in release mode (re-invoking cargo when this is a debug build).
pub fn run(args: &BenchArgs) -> Result<bool, BoxError> {
    if !cfg!(debug_assertions) {
        return run_inner(args);
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let root = paths::workspace_root();
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&root).args(["run", "--release", "--quiet", "--package", "xtask", "--"]);
    cmd.arg("bench-inner");
    if let Some(name) = &args.name {
        cmd.arg(name);
    }
    if args.peer {
        cmd.arg("--peer");
    }
    eprintln!("bench: building and running xtask in release mode (cargo run --release)");
    let status = cmd.status().map_err(|e| format!("running cargo: {e}"))?;
    Ok(status.success())
}

/// `cargo xtask bench-inner`: run the benchmarks in this process.
pub fn run_inner(args: &BenchArgs) -> Result<bool, BoxError> {
    if cfg!(debug_assertions) {
        eprintln!("bench: warning: this is a debug build; timings are not representative");
    }
    let names: Vec<&str> = match &args.name {
        Some(n) if BENCHES.contains(&n.as_str()) => vec![n.as_str()],
        Some(n) => {
            return Err(format!("unknown benchmark `{n}` (known: {})", BENCHES.join(", ")).into());
        }
        None => BENCHES.to_vec(),
    };
    let dir = paths::target_dir().join("bench");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for name in names {
        let rows = match name {
            "io" => io::run(&dir, args.peer)?,
            "spectral" => spectral::run(&dir, args.peer)?,
            "distance" => distance::run(&dir, args.peer)?,
            "ordering" => ordering::run(&dir, args.peer)?,
            "wiggly" => wiggly::run(&dir, args.peer)?,
            "cmc" => cmc::run(&dir, args.peer)?,
            "dynamics" => dynamics::run(&dir, args.peer)?,
            "patchlayout" => patchlayout::run(&dir, args.peer)?,
            "spacetime" => spacetime::run(&dir, args.peer)?,
            "editor" => editor::run(&dir)?,
            _ => unreachable!("checked against BENCHES"),
        };
        let path = write_rows(&dir, name, &rows)?;
        print_rows(&rows);
        println!("{}", path.display());
    }
    Ok(true)
}

fn write_rows(dir: &std::path::Path, name: &str, rows: &[BenchRow]) -> Result<PathBuf, BoxError> {
    let path = dir.join(format!("{name}.json"));
    mesh_core::io::write_atomic(&path, &serde_json::to_vec_pretty(rows)?)?;
    Ok(path)
}

fn print_rows(rows: &[BenchRow]) {
    let width = rows.iter().map(|r| r.name.len()).max().unwrap_or(4);
    let peer_width =
        rows.iter().filter_map(|r| r.peer.as_ref()).map(|p| p.len()).max().unwrap_or(4);
    let opt = |v: Option<f64>, p: usize| v.map_or_else(|| "-".to_string(), |v| format!("{v:.p$}"));
    println!(
        "{:<width$}  {:>10}  {:<peer_width$}  {:>10}  {:>7}",
        "name", "ours", "peer", "peer", "ratio"
    );
    for r in rows {
        println!(
            "{:<width$}  {:>8.4} {}  {:<peer_width$}  {:>8} {}  {:>7}",
            r.name,
            r.value,
            r.unit,
            r.peer.as_deref().unwrap_or("-"),
            opt(r.peer_value, 4),
            if r.peer_value.is_some() { r.unit.as_str() } else { " " },
            opt(r.ratio, 2),
        );
    }
}

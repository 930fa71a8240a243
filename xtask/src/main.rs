//! Project tasks, run as `cargo xtask …` (alias in `.cargo/config.toml`):
//!
//! - `cargo xtask validate [--quick] [--filter NAME]`: run the fixture registry (generator +
//!   computation + expected value + tolerance + source) and write `target/validate/report.json`.
//! - `cargo xtask bench [NAME] [--peer]`: run a benchmark in release mode and write
//!   `target/bench/NAME.json`.
//!
//! xtask only defines fixtures and compares numbers: every computation is a `mesh-core` call.

mod bench;
mod fixtures;
mod paths;
mod validate;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Workspace tasks: validation against oracles and benchmarks against peers.
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", about, long_about = None)]
struct Cli {
    /// The task to run.
    #[command(subcommand)]
    task: Task,
}

/// The tasks.
#[derive(Debug, Subcommand)]
enum Task {
    /// Run the validation fixtures, print a table and write target/validate/report.json.
    Validate(validate::ValidateArgs),
    /// Run benchmarks (built in release mode) and write target/bench/NAME.json.
    Bench(bench::BenchArgs),
    /// Run benchmarks in this process (what `bench` re-invokes in release mode).
    #[command(hide = true)]
    BenchInner(bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.task {
        Task::Validate(args) => validate::run(args),
        Task::Bench(args) => bench::run(args),
        Task::BenchInner(args) => bench::run_inner(args),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

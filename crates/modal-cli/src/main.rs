//! `modal`: the command-line front end of the workspace.
//!
//! This file only parses arguments, dispatches to one module per subcommand and maps errors to
//! exit codes: 0 on success, 1 when the input is bad (one `error: …` line on stderr), 2 on bad
//! usage (clap's own exit code). The commands themselves hold no algorithms: they call
//! `mesh-core` and write files. See `docs/cli.md` for the full reference.

mod animate;
mod convert;
mod curvature;
mod distance;
mod error;
mod r#gen;
mod index;
mod info;
mod layout;
mod load;
mod modes;
mod operator;
mod output;
mod plot;
mod serve;
mod signature;
mod spectral_common;
mod vib;
mod wiggly;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

/// Geometry processing on triangle and tetrahedral meshes.
#[derive(Debug, Parser)]
#[command(name = "modal", version, about, long_about = None)]
struct Cli {
    /// The command to run.
    #[command(subcommand)]
    command: Command,
}

/// The subcommands of `modal`.
#[derive(Debug, Subcommand)]
enum Command {
    /// Print a mesh's counts, topology and geometry (as a table, or JSON with --json).
    Info(info::InfoArgs),
    /// Generate a parametrised mesh (run `modal gen --help` for every shape and parameter).
    Gen(r#gen::GenArgs),
    /// Convert a mesh file to another format (chosen by the output extension).
    Convert(convert::ConvertArgs),
    /// Write an operator (S, M, A, E(t), Jacobi) as a MatrixMarket file.
    Operator(operator::OperatorArgs),
    /// The lowest eigenpairs of a mesh operator (JSON, table, or coloured mesh).
    Modes(modes::ModesArgs),
    /// Heat kernel or feature signatures at several times.
    Signature(signature::SignatureArgs),
    /// Feature distance from one vertex to all, and its similar points.
    Distance(distance::DistanceArgs),
    /// Stability index and nullity of a minimal or cmc surface (Jacobi operator 2S − A).
    Index(index::IndexArgs),
    /// One wiggly spline (a mode's keyframe curve): solve, sample, plot (JSON with --json).
    Wiggly(wiggly::WigglyArgs),
    /// Vibration modes of a shell, StVK solid or planar rod (JSON, table, or animated glTF).
    Vib(vib::VibArgs),
    /// Keyframe animation of a deformable scene (spacetime constraints), written as glTF, PC2
    /// or frames.
    Animate(animate::AnimateArgs),
    /// Edit a scene interactively in the browser: preprocess once, re-solve at every edit.
    Serve(serve::ServeArgs),
    /// Principal curvatures (Hildebrandt–Polthier shape operator), per vertex or per face.
    Curvature(curvature::CurvatureArgs),
    /// Feature graph and face/fillet/node patch layout of a CAD mesh.
    Layout(layout::LayoutArgs),
}

fn main() -> ExitCode {
    let mut cmd = Cli::command().mut_subcommand("gen", r#gen::with_shape_reference);
    let matches = cmd.get_matches_mut();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.format(&mut cmd).exit(),
    };
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Gen(args) => r#gen::run(&args),
        Command::Convert(args) => convert::run(&args),
        Command::Operator(args) => operator::run(&args),
        Command::Modes(args) => modes::run(&args),
        Command::Signature(args) => signature::run(&args),
        Command::Distance(args) => distance::run(&args),
        Command::Wiggly(args) => wiggly::run(&args),
        Command::Index(args) => index::run(&args),
        Command::Vib(args) => vib::run(&args),
        Command::Animate(args) => animate::run(&args),
        Command::Serve(args) => serve::run(&args),
        Command::Curvature(args) => curvature::run(&args),
        Command::Layout(args) => layout::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is_broken_pipe() => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", e.chain_message());
            ExitCode::from(if matches!(e, error::CliError::Usage(_)) { 2 } else { 1 })
        }
    }
}

//! `modal modes MESH --operator … --k K`: the lowest eigenpairs of a mesh operator.

use crate::error::{CliError, Result};
use crate::output::ModesOutput;
use crate::output::{JsonStyle, print_report};
use crate::spectral_common::{
    NormalsArg, OperatorArg, boundary, load_surface, operator_kind, solve_with_bar, write_fields,
};
use mesh_core::ScalarField;
use spectral::boundary::scatter;
use spectral::operator::eigenproblem;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `modal modes`.
#[derive(Debug, clap::Args)]
pub struct ModesArgs {
    /// The triangle mesh.
    pub mesh: PathBuf,
    /// Repair the mesh first (see `modal convert --repair`; summary on stderr).
    #[arg(long)]
    pub repair: bool,
    /// Which operator.
    #[arg(long, value_enum, default_value_t = OperatorArg::Laplace)]
    pub operator: OperatorArg,
    /// The family parameter t of `--operator extended`.
    #[arg(long, allow_hyphen_values = true)]
    pub t: Option<f64>,
    /// Number of eigenpairs (whole clusters are returned, so possibly a few more).
    #[arg(long, default_value_t = 20)]
    pub k: usize,
    /// Dirichlet boundary (functions vanish on the boundary) instead of free.
    #[arg(long)]
    pub dirichlet: bool,
    /// Vertex-normal weighting for A and E(t).
    #[arg(long, value_enum, default_value_t = NormalsArg::Uniform)]
    pub normals: NormalsArg,
    /// Print JSON (eigenvalues, residuals, vertices, k, seconds, …; see docs/cli.md).
    #[arg(long)]
    pub json: bool,
    /// Write the modes as per-vertex scalars `mode_0`, `mode_1`, … (.ply or .glb/.gltf), coloured
    /// by mode `--color` with the diverging map (blue positive, white zero, orange negative).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Which mode colours the output (default: the first non-constant one).
    #[arg(long)]
    pub color: Option<usize>,
}

/// Run `modal modes`.
pub fn run(args: &ModesArgs) -> Result<()> {
    let start = Instant::now();
    let mesh = load_surface(&args.mesh, args.repair)?;
    let kind = operator_kind(args.operator, args.t, args.normals)?;
    let b = boundary(args.dirichlet);
    let p = eigenproblem(&mesh, kind, b)?;
    let info = solve_with_bar(&p, args.k)?;
    let n = mesh.n_vertices();
    let r = info.values.len();
    // Mode j on every vertex (0 on a Dirichlet boundary).
    let field = |j: usize| scatter(info.vectors.col_as_slice(j), &p.index, n);
    if let Some(out) = &args.output {
        let fields: Vec<ScalarField> =
            (0..r).map(|j| ScalarField { name: format!("mode_{j}"), values: field(j) }).collect();
        let default = if args.dirichlet || r < 2 { 0 } else { 1 };
        let c = args.color.unwrap_or(default);
        if c >= r {
            return Err(CliError::Usage(format!("--color {c}: only {r} modes were computed")));
        }
        let colors = mesh_core::color::diverging(&fields[c].values);
        write_fields(out, &mesh, fields, colors)?;
    }
    let report = ModesOutput {
        eigenvalues: info.values.clone(),
        residuals: info.residuals.clone(),
        vertices: n,
        unknowns: p.index.len(),
        k: r,
        requested_k: args.k,
        method: info.method,
        shift: if info.shift.is_finite() { Some(info.shift) } else { None },
        iterations: info.iterations,
        cluster_cut: info.cluster_cut,
        orthogonality_error: info.orthogonality_error,
        seconds: start.elapsed().as_secs_f64(),
    };
    let json = args.json.then_some(JsonStyle::Pretty);
    print_report(&report, json, |out| {
        writeln!(out, "{:>5}  {:>22}  {:>10}", "j", "eigenvalue", "residual")?;
        for (j, (l, res)) in report.eigenvalues.iter().zip(&report.residuals).enumerate() {
            writeln!(out, "{j:>5}  {l:>22.15e}  {res:>10.2e}")?;
        }
        writeln!(out, "{} pairs, {} unknowns, {:.3} s", r, report.unknowns, report.seconds)?;
        Ok(())
    })
}

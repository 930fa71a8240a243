//! `modal signature MESH --kind hks|feature`: heat kernel or feature signatures.

use crate::error::Result;
use crate::output::SignatureOutput;
use crate::output::{JsonStyle, print_report};
use crate::spectral_common::{NormalsArg, load_surface, solve_with_bar, write_fields};
use mesh_core::ScalarField;
use spectral::Boundary;
use spectral::operator::{OperatorKind, eigenproblem};
use spectral::signature::{default_time_range, diffusion_signature, log_times};
use std::path::PathBuf;
use std::time::Instant;

/// Which signature (`--kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SignatureKind {
    /// Heat kernel signature (Laplacian modes).
    Hks,
    /// Feature signature SF_t (modes of A, thesis eq. 3.18).
    Feature,
}

/// Arguments of `modal signature`.
#[derive(Debug, clap::Args)]
pub struct SignatureArgs {
    /// The triangle mesh.
    pub mesh: PathBuf,
    /// Repair the mesh first (see `modal convert --repair`; summary on stderr).
    #[arg(long)]
    pub repair: bool,
    /// Which signature.
    #[arg(long, value_enum, default_value_t = SignatureKind::Hks)]
    pub kind: SignatureKind,
    /// Explicit times, comma separated (otherwise `--times` samples of the default range).
    #[arg(long, value_delimiter = ',')]
    pub t: Option<Vec<f64>>,
    /// Number of eigenpairs used.
    #[arg(long, default_value_t = 100)]
    pub k: usize,
    /// Number of log-uniform times in [4 ln 10 / λ_max, 4 ln 10 / λ_min⁺] (Sun et al. 2009).
    #[arg(long, default_value_t = 8)]
    pub times: usize,
    /// Divide by the heat trace Σ e^{−λ t}.
    #[arg(long)]
    pub scaled: bool,
    /// Vertex-normal weighting of A (feature signature).
    #[arg(long, value_enum, default_value_t = NormalsArg::Uniform)]
    pub normals: NormalsArg,
    /// Print JSON (`times`, `values`: one array per time, one value per vertex).
    #[arg(long)]
    pub json: bool,
    /// Write the signatures as scalars `sig_0`, … (.ply/.glb), coloured by the middle time.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// Run `modal signature`.
pub fn run(args: &SignatureArgs) -> Result<()> {
    let start = Instant::now();
    let mesh = load_surface(&args.mesh, args.repair)?;
    let kind = match args.kind {
        SignatureKind::Hks => OperatorKind::Laplace,
        SignatureKind::Feature => OperatorKind::Modified(args.normals.into()),
    };
    let p = eigenproblem(&mesh, kind, Boundary::Free)?;
    let k = args.k.min(p.index.len().saturating_sub(1));
    let info = solve_with_bar(&p, k)?;
    let times = match &args.t {
        Some(t) => t.clone(),
        None => {
            let (t1, t2) = default_time_range(&info.values)?;
            log_times(t1, t2, args.times)?
        }
    };
    let values = diffusion_signature(&info.values, info.vectors.as_ref(), &times, args.scaled)?;
    if let Some(out) = &args.output {
        let mid = values.len() / 2;
        let colors = mesh_core::color::sequential(&values[mid]);
        let fields = values
            .iter()
            .enumerate()
            .map(|(s, v)| ScalarField { name: format!("sig_{s}"), values: v.clone() })
            .collect();
        write_fields(out, &mesh, fields, colors)?;
    }
    let report = SignatureOutput {
        kind: match args.kind {
            SignatureKind::Hks => "hks",
            SignatureKind::Feature => "feature",
        },
        scaled: args.scaled,
        k: info.values.len(),
        eigenvalues: info.values.clone(),
        times,
        values,
        seconds: start.elapsed().as_secs_f64(),
    };
    let json = args.json.then_some(JsonStyle::Compact);
    print_report(&report, json, |out| {
        for (t, v) in report.times.iter().zip(&report.values) {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
            writeln!(out, "t = {t:<12.6e} min {lo:<12.6e} max {hi:<12.6e}")?;
        }
        Ok(())
    })
}

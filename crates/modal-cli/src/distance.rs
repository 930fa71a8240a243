//! `modal distance MESH --from VERTEX`: the feature distance (thesis eq. 3.19) from one vertex
//! to all, and the similar points within a threshold.

use crate::error::{CliError, Result};
use crate::output::DistanceOutput;
use crate::output::{JsonStyle, print_report};
use crate::spectral_common::{NormalsArg, load_surface, solve_with_bar, write_fields};
use mesh_core::ScalarField;
use spectral::Boundary;
use spectral::distance::{DistanceDefaults, default_modes, feature_distance, similar_points};
use spectral::operator::{OperatorKind, eigenproblem};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `modal distance`.
#[derive(Debug, clap::Args)]
pub struct DistanceArgs {
    /// The triangle mesh.
    pub mesh: PathBuf,
    /// Repair the mesh first (see `modal convert --repair`; summary on stderr).
    #[arg(long)]
    pub repair: bool,
    /// The picked vertex (0-based index).
    #[arg(long)]
    pub from: usize,
    /// Lower end of the time range (default 0.4 ln 10 / λ_max: a tenth of the signature's).
    #[arg(long)]
    pub t1: Option<f64>,
    /// Upper end of the time range (default max(0.04 ln 10 / λ_min⁺, 2 t1)).
    #[arg(long)]
    pub t2: Option<f64>,
    /// Number of eigenpairs of A used (default ⌈vertices/50⌉, between 100 and 200).
    #[arg(long)]
    pub k: Option<usize>,
    /// Quadrature samples in log t.
    #[arg(long, default_value_t = 64)]
    pub samples: usize,
    /// Similar points: distance at most this (default: 15 % of the largest distance).
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Vertex-normal weighting of A.
    #[arg(long, value_enum, default_value_t = NormalsArg::Uniform)]
    pub normals: NormalsArg,
    /// Print JSON (`distances`, one per vertex, and `similar`).
    #[arg(long)]
    pub json: bool,
    /// Write `distance` and `similar` (1/0) scalars (.ply/.glb); similar points blue, others grey.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// Run `modal distance`.
pub fn run(args: &DistanceArgs) -> Result<()> {
    let start = Instant::now();
    let mesh = load_surface(&args.mesh, args.repair)?;
    if args.from >= mesh.n_vertices() {
        return Err(CliError::Usage(format!(
            "--from {}: the mesh has {} vertices",
            args.from,
            mesh.n_vertices()
        )));
    }
    let p = eigenproblem(&mesh, OperatorKind::Modified(args.normals.into()), Boundary::Free)?;
    let k = args.k.unwrap_or(default_modes(mesh.n_vertices())).min(p.index.len().saturating_sub(1));
    let info = solve_with_bar(&p, k)?;
    let defaults = DistanceDefaults::for_values(&info.values)?;
    let t1 = args.t1.unwrap_or(defaults.t1);
    let t2 = args.t2.unwrap_or(defaults.t2_for(t1));
    let distances =
        feature_distance(&info.values, info.vectors.as_ref(), args.from, t1, t2, args.samples)?;
    let dmax = distances.iter().copied().fold(0.0, f64::max);
    let threshold = args.threshold.unwrap_or(defaults.threshold_fraction * dmax);
    let similar = similar_points(&distances, threshold);
    if let Some(out) = &args.output {
        let mut flag = vec![0.0; distances.len()];
        similar.iter().for_each(|&v| flag[v] = 1.0);
        let colors = flag
            .iter()
            .map(|&f| if f > 0.0 { [33, 102, 172, 255] } else { [200, 200, 200, 255] })
            .collect();
        let fields = vec![
            ScalarField { name: "distance".into(), values: distances.clone() },
            ScalarField { name: "similar".into(), values: flag },
        ];
        write_fields(out, &mesh, fields, colors)?;
    }
    let report = DistanceOutput {
        from: args.from,
        t1,
        t2,
        samples: args.samples,
        k: info.values.len(),
        threshold,
        similar,
        distances,
        seconds: start.elapsed().as_secs_f64(),
    };
    let json = args.json.then_some(JsonStyle::Compact);
    print_report(&report, json, |out| {
        writeln!(
            out,
            "{} similar vertices within {:.6e} of vertex {} (t in [{:.3e}, {:.3e}])",
            report.similar.len(),
            threshold,
            args.from,
            t1,
            t2
        )?;
        Ok(())
    })
}

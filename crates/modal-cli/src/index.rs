//! `modal index MESH [--method …] [--t T] [--json] [-o OUT]`: the stability index and nullity of a
//! minimal or cmc surface (crate `cmc`).

use crate::error::{CliError, Result};
use crate::output::{IndexOutput, JsonStyle, MethodCount, print_report};
use crate::spectral_common::write_fields;
use cmc::{
    IndexOptions, JACOBI_T, Method, Normals, StabilityIndex, jacobi_operator,
    mean_curvature_spread, stability_index_checked,
};
use mesh_core::curvature::NormalWeighting;
use mesh_core::io::AnyMesh;
use mesh_core::{ScalarField, TriMesh};
use std::path::PathBuf;
use std::time::Instant;

/// Below this many interior vertices `--method all` includes the dense spectrum.
const ALL_DENSE_MAX: usize = 1000;

/// How to count (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum MethodArg {
    /// Inertia and eigen (and dense below 1000 interior vertices); they must agree.
    #[default]
    All,
    /// Negative pivots of sparse LDLᵀ factors (fastest; no eigenvalues).
    Inertia,
    /// Shift-and-invert Lanczos eigenpairs.
    Eigen,
    /// The full dense spectrum (the thesis's method; O(n³)).
    Dense,
}

/// Which vertex normals enter A (`--normals`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum IndexNormalsArg {
    /// Unweighted average of the incident triangle normals (the thesis's choice).
    #[default]
    Averaged,
    /// Area-weighted average.
    Area,
    /// The normals stored in the mesh file (PLY nx/ny/nz, OBJ vn, …; `modal gen` writes exact ones).
    File,
}

/// Arguments of `modal index`.
#[derive(Debug, clap::Args)]
pub struct IndexArgs {
    /// The triangle mesh (boundary vertices are held at zero: Dirichlet).
    pub mesh: PathBuf,
    /// Repair the mesh first (see `modal convert --repair`; summary on stderr).
    #[arg(long)]
    pub repair: bool,
    /// How to count.
    #[arg(long, value_enum, default_value_t = MethodArg::All)]
    pub method: MethodArg,
    /// The family parameter t of B = tA + (1 − t)S (−1: the Jacobi operator 2S − A).
    #[arg(long, allow_hyphen_values = true, default_value_t = JACOBI_T)]
    pub t: f64,
    /// Vertex normals of A.
    #[arg(long, value_enum, default_value_t = IndexNormalsArg::Averaged)]
    pub normals: IndexNormalsArg,
    /// Relative zero tolerance: |λ| ≤ zero_tol · 4π / area counts as zero (nullity).
    #[arg(long, default_value_t = cmc::index::DEFAULT_ZERO_TOL)]
    pub zero_tol: f64,
    /// Print JSON (index, nullity, method, eigenvalues, …; see docs/cli.md).
    #[arg(long)]
    pub json: bool,
    /// Write the negative (then zero) eigenfunctions as scalars `negative_0`, …, `zero_0`, … on
    /// the mesh (.ply or .glb/.gltf), coloured by the one `--color` picks (blue positive, orange negative).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Which written eigenfunction colours the output (0: the lowest).
    #[arg(long, default_value_t = 0)]
    pub color: usize,
}

fn load(args: &IndexArgs) -> Result<(TriMesh, Normals)> {
    let (file, repaired) = crate::load::read(&args.mesh, args.repair)?;
    if let Some(r) = repaired {
        eprintln!("{}", r.line(&args.mesh));
    }
    let AnyMesh::Tri(mesh) = file.mesh else {
        return Err(CliError::Usage(format!(
            "{}: holds a tetrahedral mesh; modal index needs a triangle surface",
            args.mesh.display()
        )));
    };
    let normals = match args.normals {
        IndexNormalsArg::Averaged => Normals::Weighted(NormalWeighting::Uniform),
        IndexNormalsArg::Area => Normals::Weighted(NormalWeighting::Area),
        IndexNormalsArg::File => Normals::Given(file.attributes.normals.ok_or_else(|| {
            CliError::Usage(format!(
                "--normals file: {} stores no vertex normals",
                args.mesh.display()
            ))
        })?),
    };
    Ok((mesh, normals))
}

/// Run `modal index`.
pub fn run(args: &IndexArgs) -> Result<()> {
    let start = Instant::now();
    let (mesh, normals) = load(args)?;
    let op = jacobi_operator(&mesh, &normals, args.t)?;
    let methods: Vec<Method> = match args.method {
        MethodArg::All if op.n() <= ALL_DENSE_MAX => {
            vec![Method::Inertia, Method::Eigen, Method::Dense]
        }
        MethodArg::All => vec![Method::Inertia, Method::Eigen],
        MethodArg::Inertia => vec![Method::Inertia],
        MethodArg::Eigen => vec![Method::Eigen],
        MethodArg::Dense => vec![Method::Dense],
    };
    if args.output.is_some() && methods == [Method::Inertia] {
        return Err(CliError::Usage(
            "-o needs eigenfunctions: use --method eigen, dense or all".into(),
        ));
    }
    let opts = IndexOptions {
        zero_tol: args.zero_tol,
        vectors: args.output.is_some(),
        ..Default::default()
    };
    let counts = stability_index_checked(&op, &methods, &opts)?;
    let spread = mean_curvature_spread(&op);
    let mut warnings = Vec::new();
    if spread.is_large() {
        warnings.push(format!(
            "the mean curvature is not constant (relative spread {:.3}, H from {:.4} to {:.4}): the surface is neither minimal nor cmc, so the count is the index of the form ∫|∇f|² − |A|²f², not a stability index",
            spread.relative_spread, spread.p05, spread.p95
        ));
    }
    if args.t != JACOBI_T {
        warnings.push(format!("t = {} is not the Jacobi operator (t = −1)", args.t));
    }
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    // The values come from the most informative method run (dense, else eigen).
    let best: &StabilityIndex =
        counts.iter().rev().find(|c| c.negative_eigenvalues.is_some()).unwrap_or(&counts[0]);
    if let Some(out) = &args.output {
        write_modes(out, &mesh, &op, best, args.color)?;
    }
    let report = IndexOutput {
        index: best.index,
        nullity: best.nullity,
        method: match args.method {
            MethodArg::All => "all",
            _ => methods[0].name(),
        },
        methods: counts
            .iter()
            .map(|c| MethodCount {
                method: c.method,
                index: c.index,
                nullity: c.nullity,
                seconds: c.seconds,
            })
            .collect(),
        interior_vertices: op.n(),
        vertices: mesh.n_vertices(),
        t: args.t,
        normals: normals.name(),
        zero_tol: args.zero_tol,
        zero_threshold: best.epsilon,
        negative_eigenvalues: best.negative_eigenvalues.clone(),
        zero_eigenvalues: best.zero_eigenvalues.clone(),
        smallest_positive: best.smallest_positive,
        largest_negative: best.largest_negative,
        worst_residual: best.worst_residual,
        mean_curvature: spread,
        warnings,
        seconds: start.elapsed().as_secs_f64(),
    };
    let json = args.json.then_some(JsonStyle::Pretty);
    print_report(&report, json, |out| {
        let names: Vec<&str> = counts.iter().map(|c| c.method.name()).collect();
        writeln!(
            out,
            "index {}, nullity {} ({}; {} interior vertices, t = {}, {} normals, {:.3} s)",
            report.index,
            report.nullity,
            names.join(" = "),
            report.interior_vertices,
            report.t,
            report.normals,
            report.seconds
        )?;
        if let Some(neg) = &report.negative_eigenvalues {
            writeln!(out, "negative eigenvalues: {neg:?}")?;
        }
        if let Some(low) = &best.lowest_eigenvalues {
            let low: Vec<String> = low.iter().map(|v| format!("{v:.6e}")).collect();
            writeln!(out, "lowest eigenvalues: {}", low.join(", "))?;
        }
        let show = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.6e}"));
        writeln!(
            out,
            "largest negative {}, smallest positive {}, zero threshold ±{:.3e}",
            show(report.largest_negative),
            show(report.smallest_positive),
            report.zero_threshold
        )?;
        Ok(())
    })
}

/// Write the negative and zero eigenfunctions on the mesh.
fn write_modes(
    out: &std::path::Path,
    mesh: &TriMesh,
    op: &cmc::JacobiOperator,
    c: &StabilityIndex,
    color: usize,
) -> Result<()> {
    let Some(v) = &c.vectors else {
        return Err(CliError::Usage(
            "-o needs eigenfunctions: use --method eigen, dense or all".into(),
        ));
    };
    let mut fields = Vec::new();
    for j in 0..v.ncols() {
        let col: Vec<f64> = (0..v.nrows()).map(|i| v[(i, j)]).collect();
        let name =
            if j < c.index { format!("negative_{j}") } else { format!("zero_{}", j - c.index) };
        fields.push(ScalarField { name, values: op.scatter(&col) });
    }
    let colors = match fields.get(color) {
        Some(f) => mesh_core::color::diverging(&f.values),
        None if fields.is_empty() && color == 0 => vec![[255, 255, 255, 255]; mesh.n_vertices()],
        None => {
            return Err(CliError::Usage(format!(
                "--color {color}: only {} eigenfunctions (negative and zero) were written",
                fields.len()
            )));
        }
    };
    write_fields(out, mesh, fields, colors)
}

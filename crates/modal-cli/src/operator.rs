//! `modal operator MESH --kind … -o FILE.mtx`: write an operator as MatrixMarket.

use crate::error::Result;
use crate::spectral_common::{NormalsArg, boundary, load_surface};
use mesh_core::mtx::write_mtx;
use mesh_core::sparse::diagonal;
use spectral::boundary::restrict;
use spectral::operator::{OperatorKind, operator_matrix};
use std::path::PathBuf;

/// Which matrix (`--kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum KindArg {
    /// Cotan stiffness S (positive semi-definite).
    Laplace,
    /// Lumped (barycentric) mass, diagonal.
    Mass,
    /// Consistent (Galerkin) mass.
    ConsistentMass,
    /// Modified Dirichlet energy A.
    Modified,
    /// E(t) = tA + (1 − t)S (needs --t).
    Extended,
    /// The Jacobi operator 2S − A = E(−1) (docs/errata.md §1).
    Jacobi,
}

/// Arguments of `modal operator`.
#[derive(Debug, clap::Args)]
pub struct OperatorArgs {
    /// The triangle mesh.
    pub mesh: PathBuf,
    /// Repair the mesh first (see `modal convert --repair`; summary on stderr).
    #[arg(long)]
    pub repair: bool,
    /// Which matrix.
    #[arg(long, value_enum)]
    pub kind: KindArg,
    /// The family parameter t of `--kind extended`.
    #[arg(long, allow_hyphen_values = true)]
    pub t: Option<f64>,
    /// Restrict to interior vertices (Dirichlet boundary).
    #[arg(long)]
    pub dirichlet: bool,
    /// Vertex-normal weighting for A, E(t) and the Jacobi operator.
    #[arg(long, value_enum, default_value_t = NormalsArg::Uniform)]
    pub normals: NormalsArg,
    /// Output MatrixMarket file.
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

/// Run `modal operator`.
pub fn run(args: &OperatorArgs) -> Result<()> {
    let mesh = load_surface(&args.mesh, args.repair)?;
    let w = args.normals.into();
    let mass = mesh_core::mass::lumped_mass(&mesh);
    let k = match args.kind {
        KindArg::Laplace => operator_matrix(&mesh, OperatorKind::Laplace)?,
        KindArg::Mass => diagonal(&mass)?,
        KindArg::ConsistentMass => mesh_core::mass::consistent_mass(&mesh)?,
        KindArg::Modified => operator_matrix(&mesh, OperatorKind::Modified(w))?,
        KindArg::Extended => {
            let t = args.t.ok_or_else(|| {
                crate::error::CliError::Usage("--kind extended needs --t T".into())
            })?;
            operator_matrix(&mesh, OperatorKind::Extended { t, weighting: w })?
        }
        KindArg::Jacobi => {
            operator_matrix(&mesh, OperatorKind::Extended { t: -1.0, weighting: w })?
        }
    };
    let on_boundary = mesh_core::Topology::new(&mesh).vertex_on_boundary();
    let r = restrict(&k, &mass, &on_boundary, boundary(args.dirichlet))?;
    write_mtx(&args.output, &r.k)?;
    Ok(())
}

//! Arguments and helpers shared by the spectral commands (`operator`, `modes`, `signature`,
//! `distance`): which operator, which normals, the boundary condition, mesh loading, the
//! progress bar, and writing per-vertex fields.

use crate::error::{CliError, Result};
use eigen::{EigenInfo, EigenOptions, Mass, lowest_eigenpairs_with_progress};
use mesh_core::curvature::NormalWeighting;
use mesh_core::io::{self, AnyMesh};
use mesh_core::{ScalarField, TriMesh, VertexAttributes};
use spectral::Boundary;
use spectral::boundary::Restricted;
use spectral::operator::OperatorKind;
use std::path::Path;

/// Which operator's modes (`--operator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OperatorArg {
    /// The cotan Laplacian S.
    Laplace,
    /// The modified Dirichlet energy A (thesis §3.3).
    Modified,
    /// The extended family E(t) = tA + (1 − t)S (needs --t).
    Extended,
}

/// Vertex-normal weighting (`--normals`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum NormalsArg {
    /// Unweighted average of incident face normals (the thesis's choice).
    #[default]
    Uniform,
    /// Area-weighted average.
    Area,
}

impl From<NormalsArg> for NormalWeighting {
    fn from(n: NormalsArg) -> Self {
        match n {
            NormalsArg::Uniform => NormalWeighting::Uniform,
            NormalsArg::Area => NormalWeighting::Area,
        }
    }
}

/// The operator kind from the command-line choices.
pub fn operator_kind(op: OperatorArg, t: Option<f64>, normals: NormalsArg) -> Result<OperatorKind> {
    let w = normals.into();
    Ok(match op {
        OperatorArg::Laplace => OperatorKind::Laplace,
        OperatorArg::Modified => OperatorKind::Modified(w),
        OperatorArg::Extended => {
            let t = t.ok_or_else(|| CliError::Usage("--operator extended needs --t T".into()))?;
            OperatorKind::Extended { t, weighting: w }
        }
    })
}

/// Dirichlet when `--dirichlet` was given, else free.
pub fn boundary(dirichlet: bool) -> Boundary {
    if dirichlet { Boundary::Dirichlet } else { Boundary::Free }
}

/// Read a triangle mesh, repaired first with `repair` (a tetrahedral file is a usage error: the
/// spectral commands act on surfaces).
pub fn load_surface(path: &Path, repair: bool) -> Result<TriMesh> {
    let (file, repaired) = crate::load::read(path, repair)?;
    if let Some(r) = repaired {
        eprintln!("{}", r.line(path));
    }
    match file.mesh {
        AnyMesh::Tri(m) => Ok(m),
        AnyMesh::Tet(_) => Err(CliError::Usage(format!(
            "{}: holds a tetrahedral mesh; the spectral commands need a triangle surface (convert it first)",
            path.display()
        ))),
    }
}

/// Write `fields` on `mesh` to `out` (PLY or glTF keep scalars; colours from `colors`).
pub fn write_fields(
    out: &Path,
    mesh: &TriMesh,
    fields: Vec<ScalarField>,
    colors: Vec<[u8; 4]>,
) -> Result<()> {
    let attrs = VertexAttributes { normals: None, colors: Some(colors), scalars: fields };
    io::write_tri(out, mesh, &attrs)?;
    Ok(())
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub struct Bar(indicatif::ProgressBar);

impl Bar {
    /// A bar for `message`.
    pub fn new(message: &'static str) -> Bar {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        b.set_message(message);
        Bar(b)
    }

    /// Remove the bar.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl mesh_core::Progress for Bar {
    fn report(&self, _stage: &str, done: u64, total: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
    }
}

/// The lowest `k` eigenpairs of an assembled problem (default solver options), drawing the
/// progress bar while the solver runs.
pub fn solve_with_bar(p: &Restricted, k: usize) -> Result<EigenInfo> {
    let bar = Bar::new("eigenpairs");
    let info = lowest_eigenpairs_with_progress(
        &p.k,
        Mass::Diagonal(&p.mass),
        k,
        &EigenOptions::default(),
        &bar,
    );
    bar.finish();
    Ok(info?)
}

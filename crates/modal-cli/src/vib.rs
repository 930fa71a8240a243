//! `modal vib`: vibration modes of a discrete shell, a St. Venant–Kirchhoff solid or a planar
//! rod (the `dynamics` crate), as JSON or a table, optionally as a glTF with one morph target
//! per mode and an animation swinging through them.

use crate::error::{CliError, Result};
use crate::output::{JsonStyle, VibOutput, print_report};
use dynamics::chain::Rod;
use dynamics::constraints::{Constraints, Plane};
use dynamics::dense_modes::rod_linear_model;
use dynamics::linear::{LinearModel, LinearOptions, linearise_with_progress};
use dynamics::luxo::{Luxo, luxo_linear_model};
use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use dynamics::stvk::{Material, StvkParams};
use mesh_core::{TriMesh, Vec3};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum VibModel {
    /// Discrete shell on a triangle mesh (flexural + membrane, lumped area mass).
    Shell,
    /// St. Venant–Kirchhoff solid on a tetrahedral mesh (lumped mass).
    Stvk,
    /// Planar rod n-chain (no mesh; --links, --length, --mass, --fix-root).
    Rod,
    /// The Luxo lamp: 6 rigid links of uniform density --density (no mesh; --bending, --gravity).
    Luxo,
}

/// Arguments of `modal vib`.
#[derive(Debug, clap::Args)]
pub struct VibArgs {
    /// The mesh (triangles for shell, tetrahedra for stvk; none for rod).
    pub mesh: Option<PathBuf>,
    /// Repair the mesh first (see `modal convert --repair`; summary on stderr). Refused with
    /// `--fix` when the repair renumbers vertices (the indices would name other vertices).
    #[arg(long)]
    pub repair: bool,
    /// The model.
    #[arg(long, value_enum)]
    pub model: VibModel,
    /// Young's modulus E (stvk).
    #[arg(long, default_value_t = 1000.0)]
    pub young: f64,
    /// Poisson ratio ν (stvk), in (−1, 0.5).
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    pub poisson: f64,
    /// Density ρ (per area for shell, per volume for stvk).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub density: f64,
    /// Flexural weight α (shell) or bending weight ω (rod).
    #[arg(long, default_value_t = 1.0)]
    pub bending: f64,
    /// Membrane weight β (shell).
    #[arg(long, default_value_t = 100.0)]
    pub stretch: f64,
    /// Fixed vertices, comma separated.
    #[arg(long, value_delimiter = ',')]
    pub fix: Vec<usize>,
    /// Fix every vertex on the plane AXIS=VALUE (x, y or z; within 1e-9 of the bounding box).
    #[arg(long, value_name = "AXIS=VALUE", allow_hyphen_values = true)]
    pub fix_plane: Vec<String>,
    /// Let every vertex on the plane AXIS=VALUE slide in that plane.
    #[arg(long, value_name = "AXIS=VALUE", allow_hyphen_values = true)]
    pub slide_plane: Vec<String>,
    /// Gravitational acceleration g (along −y).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub gravity: f64,
    /// Number of modes (whole clusters are returned; all of them for rod).
    #[arg(long, default_value_t = 20)]
    pub k: usize,
    /// Rod: number of links.
    #[arg(long, default_value_t = 4)]
    pub links: usize,
    /// Rod: total length.
    #[arg(long, default_value_t = 4.0)]
    pub length: f64,
    /// Rod: point mass at every joint.
    #[arg(long, default_value_t = 1.0)]
    pub mass: f64,
    /// Rod: fix the root point (otherwise its x, y are coordinates).
    #[arg(long)]
    pub fix_root: bool,
    /// Print JSON (eigenvalues, kernel_dim, dofs, seconds, …; see docs/cli.md).
    #[arg(long)]
    pub json: bool,
    /// Write a .glb with one morph target per mode and an animation through them (shell, stvk).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// The constraints of `--fix`, `--fix-plane` and `--slide-plane` on the base positions `points`.
fn constraints(args: &VibArgs, points: &[Vec3]) -> Result<Constraints> {
    let plane = |spec: &str| -> Result<Plane> {
        spec.parse().map_err(|e: dynamics::Error| CliError::Usage(e.to_string()))
    };
    let mut c = Constraints::new(points.len(), 3);
    for &v in &args.fix {
        c.fix_point(v)?;
    }
    for spec in &args.fix_plane {
        if c.fix_plane(points, plane(spec)?)?.is_empty() {
            return Err(CliError::Usage(format!(
                "--fix-plane {spec}: no vertex lies on that plane"
            )));
        }
    }
    for spec in &args.slide_plane {
        if c.slide_plane(points, plane(spec)?)?.is_empty() {
            return Err(CliError::Usage(format!(
                "--slide-plane {spec}: no vertex lies on that plane"
            )));
        }
    }
    Ok(c)
}

/// Read the model's mesh (`--repair` as the other commands; tetrahedra reoriented on read are
/// said on stderr). A repair that renumbers vertices is refused with `--fix`.
fn read_mesh(args: &VibArgs, path: &Path) -> Result<mesh_core::io::MeshFile> {
    let (file, repaired) = crate::load::read(path, args.repair)?;
    if let Some(r) = &repaired {
        eprintln!("{}", r.line(path));
        if !args.fix.is_empty() && (r.merged_vertices > 0 || r.removed_vertices > 0) {
            return Err(CliError::Usage(format!(
                "--fix names vertices of {}, but --repair renumbered them ({} merged, {} removed): fix by --fix-plane, or repair the file first with modal convert --repair",
                path.display(),
                r.merged_vertices,
                r.removed_vertices
            )));
        }
    }
    Ok(file)
}

fn need_mesh(args: &VibArgs) -> Result<&Path> {
    args.mesh.as_deref().ok_or_else(|| {
        CliError::Usage(format!("--model {:?} needs a MESH", args.model).to_lowercase())
    })
}

/// Write the modes as morph targets, each scaled so its largest vertex displacement is 10% of
/// the bounding-box diagonal.
fn write_glb(path: &Path, surface: &TriMesh, lin: &LinearModel) -> Result<()> {
    let (lo, hi) = surface.bounding_box();
    let diag = (hi - lo).norm();
    let targets: Vec<Vec<Vec3>> = lin
        .modes
        .iter()
        .map(|phi| {
            let d: Vec<Vec3> = phi.chunks(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
            let m = d.iter().map(|v| v.norm()).fold(0.0, f64::max);
            let s = if m > 0.0 { 0.1 * diag / m } else { 0.0 };
            d.into_iter().map(|v| v * s).collect()
        })
        .collect();
    let bytes = mesh_core::io::gltf_morph::morph_glb(surface, &targets, 2.0)?;
    mesh_core::io::write_atomic(path, &bytes)?;
    Ok(())
}

/// Run `modal vib`.
pub fn run(args: &VibArgs) -> Result<()> {
    let start = Instant::now();
    if args.k == 0 {
        return Err(CliError::Usage("--k must be at least 1".into()));
    }
    let opts = LinearOptions { k: args.k, ..Default::default() };
    let mut reoriented_tets = 0;
    let (lin, vertices) = match args.model {
        VibModel::Shell => {
            let path = need_mesh(args)?;
            let (mesh, _) = read_mesh(args, path)?.into_tri(path)?;
            let p =
                ShellParams { bending: args.bending, stretch: args.stretch, density: args.density };
            let model = MeshModel::shell(&mesh, &p, args.gravity)?;
            let sub = constraints(args, mesh.positions())?.subspace()?;
            let lin = modes_with_bar(&model, &sub, &opts)?;
            if let Some(out) = &args.output {
                write_glb(out, &mesh, &lin)?;
            }
            (lin, mesh.n_vertices())
        }
        VibModel::Stvk => {
            let path = need_mesh(args)?;
            let file = read_mesh(args, path)?;
            reoriented_tets = file.reoriented_tets;
            let mesh = file.into_tet(path)?;
            let material = Material::Young { young: args.young, poisson: args.poisson };
            let model = MeshModel::stvk(
                &mesh,
                &StvkParams { material, density: args.density },
                args.gravity,
            )?;
            let sub = constraints(args, mesh.positions())?.subspace()?;
            let lin = modes_with_bar(&model, &sub, &opts)?;
            if let Some(out) = &args.output {
                write_glb(out, &mesh.surface()?, &lin)?;
            }
            (lin, mesh.n_vertices())
        }
        VibModel::Rod => {
            if args.mesh.is_some() || args.output.is_some() {
                return Err(CliError::Usage("--model rod takes no MESH and no -o".into()));
            }
            let rod = Rod::uniform(
                args.links,
                args.length,
                args.mass,
                args.bending,
                args.gravity,
                !args.fix_root,
            )?;
            let mut lin = rod_linear_model(&rod, &rod.rest_state(), &opts.kernel)?;
            lin.truncate(args.k);
            (lin, args.links + 1)
        }
        VibModel::Luxo => {
            if args.mesh.is_some() || args.output.is_some() {
                return Err(CliError::Usage("--model luxo takes no MESH and no -o".into()));
            }
            let lamp = Luxo::standard(args.density, args.bending, args.gravity)?;
            let mut lin = luxo_linear_model(&lamp, &lamp.rest_state(), &opts.kernel)?;
            lin.truncate(args.k);
            (lin, 7)
        }
    };
    let report = VibOutput {
        model: args.model,
        eigenvalues: lin.eigenvalues.clone(),
        kernel_dim: lin.kernel_dim,
        dofs: lin.dofs,
        vertices,
        reoriented_tets,
        residuals: lin.residuals.clone(),
        modal_gradient: lin.modal_gradient.clone(),
        assembly_seconds: lin.timing.assembly,
        eigensolve_seconds: lin.timing.eigensolve,
        seconds: start.elapsed().as_secs_f64(),
    };
    let json = args.json.then_some(JsonStyle::Pretty);
    print_report(&report, json, |out| {
        writeln!(out, "{:>5}  {:>22}", "j", "eigenvalue")?;
        for (j, l) in report.eigenvalues.iter().enumerate() {
            writeln!(out, "{j:>5}  {l:>22.15e}")?;
        }
        writeln!(
            out,
            "{} modes, kernel {}, {} dofs, {:.3} s",
            report.eigenvalues.len(),
            report.kernel_dim,
            report.dofs,
            report.seconds
        )
    })
}

/// The rest-state linearised model, drawing a progress bar on stderr (Hessian, then the
/// converged eigenpairs) while it is computed.
fn modes_with_bar(
    model: &MeshModel,
    sub: &dynamics::constraints::Subspace,
    opts: &LinearOptions,
) -> Result<LinearModel> {
    let bar = crate::spectral_common::Bar::new("modes");
    let lin = linearise_with_progress(model, &model.rest, sub, opts, &bar);
    bar.finish();
    Ok(lin?)
}

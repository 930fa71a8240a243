//! `modal curvature MESH [--per-face] [--json] [-o OUT.ply]`: principal curvatures from the
//! Hildebrandt–Polthier shape operator (`mesh_core::curvature`).

use crate::error::Result;
use crate::output::{CurvatureOutput, JsonStyle, print_report};
use crate::spectral_common::load_surface;
use mesh_core::curvature::{Principal, face_curvature, vertex_curvature};
use mesh_core::trimesh::per_corner;
use mesh_core::{ScalarField, Topology, Vec3, VertexAttributes};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `modal curvature`.
#[derive(Debug, clap::Args)]
pub struct CurvatureArgs {
    /// The triangle mesh.
    pub mesh: PathBuf,
    /// Repair the mesh first (see `modal convert --repair`; summary on stderr).
    #[arg(long)]
    pub repair: bool,
    /// One value per triangle (the average ⅓ Σ S(p)/A(p) of its corners) instead of per vertex.
    #[arg(long)]
    pub per_face: bool,
    /// Print JSON (`kmax`, `kmin`, `dir_min`, …; see docs/cli.md).
    #[arg(long)]
    pub json: bool,
    /// Write the mesh with scalars `kmax`, `kmin` (.ply/.glb), coloured by `kmax` (diverging
    /// map). With `--per-face` every triangle gets its own three vertices.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// Run `modal curvature`.
pub fn run(args: &CurvatureArgs) -> Result<()> {
    let start = Instant::now();
    let mesh = load_surface(&args.mesh, args.repair)?;
    let topo = Topology::new(&mesh);
    let values: Vec<Principal> =
        if args.per_face { face_curvature(&mesh, &topo)? } else { vertex_curvature(&mesh, &topo)? };
    let kmax: Vec<f64> = values.iter().map(|p| p.kmax).collect();
    let kmin: Vec<f64> = values.iter().map(|p| p.kmin).collect();
    if let Some(out) = &args.output {
        let (m, kx, kn) = if args.per_face {
            (mesh.unweld(), per_corner(&kmax), per_corner(&kmin))
        } else {
            (mesh.clone(), kmax.clone(), kmin.clone())
        };
        let attrs = VertexAttributes {
            normals: None,
            colors: Some(mesh_core::color::diverging(&kx)),
            scalars: vec![
                ScalarField { name: "kmax".into(), values: kx },
                ScalarField { name: "kmin".into(), values: kn },
            ],
        };
        mesh_core::io::write_tri(out, &m, &attrs)?;
    }
    let dir = |d: &Vec3| [d.x, d.y, d.z];
    let report = CurvatureOutput {
        per: if args.per_face { "face" } else { "vertex" },
        dir_min: values.iter().map(|p| dir(&p.dir_min)).collect(),
        kmax,
        kmin,
        seconds: start.elapsed().as_secs_f64(),
    };
    let json = args.json.then_some(JsonStyle::Compact);
    print_report(&report, json, |out| {
        let range = |v: &[f64]| {
            v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
        };
        let (a, b) = range(&report.kmax);
        let (c, d) = range(&report.kmin);
        writeln!(out, "{} values per {}", report.kmax.len(), report.per)?;
        writeln!(out, "kmax in [{a:.6e}, {b:.6e}]")?;
        writeln!(out, "kmin in [{c:.6e}, {d:.6e}]")?;
        Ok(())
    })
}

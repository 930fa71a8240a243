//! `modal info MESH [--json]`: counts, topology and geometry of a mesh file.

use crate::error::{CliError, Result};
use crate::output::{Defects, Diagnosis, JsonStyle, RepairSummary, print_report};
use crate::output::{MeshInfo, MeshKind};
use mesh_core::io::{self, AnyMesh, MeshFile};
use mesh_core::repair::RepairOptions;
use mesh_core::{Topology, TriMesh, Vec3, geometry, mass};
use std::path::PathBuf;

/// Arguments of `modal info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// The mesh file (format chosen by its extension).
    pub mesh: PathBuf,
    /// Print one JSON object instead of a table (fields documented in docs/cli.md).
    #[arg(long)]
    pub json: bool,
    /// Repair the mesh first (see `modal convert --repair`); the JSON gains a `repair` object.
    #[arg(long)]
    pub repair: bool,
}

/// How many element indices a diagnosis lists per kind of defect.
const FIRST: usize = 10;

/// Read the file for `info`: as the other commands do, except that a file whose content fails
/// validation (degenerate, collapsed, duplicate or invalid elements) is described anyway,
/// after the explicit repair, with a [`Diagnosis`] saying what the other commands refuse.
fn read_or_diagnose(
    args: &InfoArgs,
) -> Result<(MeshFile, Option<RepairSummary>, Option<Diagnosis>)> {
    match crate::load::read(&args.mesh, args.repair) {
        Ok((file, repaired)) => Ok((file, repaired, None)),
        Err(CliError::Mesh(mesh_core::Error::InvalidMeshInFile { path, source }))
            if !args.repair =>
        {
            let refused = source.to_string();
            let raw = io::read_raw(&args.mesh)?;
            let (as_read_vertices, as_read_elements) = (raw.positions.len(), raw.elements.len());
            // Nothing usable left (every element degenerate, say): the refusal is the answer.
            let Ok((file, r)) = raw.repair(&RepairOptions::default()) else {
                return Err(mesh_core::Error::InvalidMeshInFile { path, source }.into());
            };
            if let Some(line) = crate::load::reoriented_note(&args.mesh, &file) {
                eprintln!("{line}");
            }
            let list = |v: &[usize]| Defects {
                count: v.len(),
                first: v.iter().take(FIRST).copied().collect(),
            };
            let d = Diagnosis {
                refused,
                as_read_vertices,
                as_read_elements,
                invalid_elements: list(&r.invalid_elements),
                collapsed_elements: list(&r.collapsed_elements),
                degenerate_elements: list(&r.degenerate_elements),
                duplicate_elements: list(&r.duplicate_elements),
                merged_vertices: r.merged_vertices,
                removed_vertices: r.removed_vertices,
                reoriented_elements: r.reoriented_elements,
            };
            Ok((file, None, Some(d)))
        }
        Err(e) => Err(e),
    }
}

/// Run `modal info`.
pub fn run(args: &InfoArgs) -> Result<()> {
    let (file, repaired, diagnosis) = read_or_diagnose(args)?;
    let mut info = match &file.mesh {
        AnyMesh::Tri(mesh) => describe(MeshKind::Triangle, mesh, mesh.n_triangles(), None),
        AnyMesh::Tet(mesh) => {
            let volume = mass::tet_volumes(mesh).iter().sum();
            let surface = mesh.surface()?;
            describe(MeshKind::Tetrahedral, &surface, mesh.n_tets(), Some(volume))
        }
    };
    info.repair = repaired.clone();
    if let Some(d) = &diagnosis {
        eprintln!(
            "warning: {}: {}; described below as --repair would leave it (other commands refuse the file without --repair): {}",
            args.mesh.display(),
            d.refused,
            d.summary()
        );
    }
    info.diagnosis = diagnosis;
    info.reoriented_tets = file.reoriented_tets;
    if let Some(r) = &repaired {
        eprintln!("{}", r.line(&args.mesh));
    }
    let json = args.json.then_some(JsonStyle::Pretty);
    print_report(&info, json, |out| {
        out.write_all(table(&info).as_bytes())?;
        Ok(())
    })
}

/// Gather the report for a surface (the mesh itself, or a tet mesh's boundary surface, which
/// shares the tet mesh's vertex array so `vertices` counts every vertex of the file).
fn describe(kind: MeshKind, surface: &TriMesh, faces: usize, volume: Option<f64>) -> MeshInfo {
    let topo = Topology::new(surface);
    let (lo, hi) = surface.bounding_box();
    MeshInfo {
        kind,
        vertices: surface.n_vertices(),
        faces,
        edges: topo.n_edges(),
        boundary_loops: topo.boundary_loops().len(),
        components: topo.n_components(),
        euler_characteristic: topo.euler_characteristic(),
        genus: topo.genus(),
        component_genera: topo.component_genera(),
        manifold: topo.is_manifold(),
        oriented: topo.is_oriented(),
        inconsistent_edges: topo.inconsistent_edges().len(),
        bbox: [xyz(&lo), xyz(&hi)],
        area: geometry::total_area(surface),
        min_angle_deg: geometry::min_angle(surface).to_degrees(),
        volume,
        reoriented_tets: 0,
        repair: None,
        diagnosis: None,
    }
}

fn xyz(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The human-readable form: one `label  value` line per field, labels aligned.
fn table(info: &MeshInfo) -> String {
    let kind = match info.kind {
        MeshKind::Triangle => "triangle",
        MeshKind::Tetrahedral => "tetrahedral",
    };
    let faces = match info.kind {
        MeshKind::Triangle => "triangles",
        MeshKind::Tetrahedral => "tetrahedra",
    };
    let yes_no = |b: bool| if b { "yes" } else { "no" }.to_string();
    let point = |p: &[f64; 3]| format!("({}, {}, {})", p[0], p[1], p[2]);
    let mut rows = vec![
        ("kind", kind.to_string()),
        ("vertices", info.vertices.to_string()),
        (faces, info.faces.to_string()),
        ("edges", info.edges.to_string()),
        ("boundary loops", info.boundary_loops.to_string()),
        ("components", info.components.to_string()),
        ("euler characteristic", info.euler_characteristic.to_string()),
        (
            "genus",
            info.genus.map_or_else(|| "n/a (not oriented and manifold)".into(), |g| g.to_string()),
        ),
        ("manifold", yes_no(info.manifold)),
        ("oriented", yes_no(info.oriented)),
        ("bbox min", point(&info.bbox[0])),
        ("bbox max", point(&info.bbox[1])),
        ("area", format!("{:.6}", info.area)),
        ("min angle", format!("{:.3}°", info.min_angle_deg)),
    ];
    if let Some(v) = info.volume {
        rows.push(("volume", format!("{v:.6}")));
    }
    if info.kind == MeshKind::Tetrahedral {
        rows.push(("note", "topology, area and angles are those of the boundary surface".into()));
    }
    let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    rows.iter().map(|(k, v)| format!("{k:<width$}  {v}\n")).collect()
}

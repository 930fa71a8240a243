//! `modal info MESH [--json]`: counts, topology and geometry of a mesh file.

use crate::error::Result;
use crate::output::{JsonStyle, print_report};
use crate::output::{MeshInfo, MeshKind};
use mesh_core::io::AnyMesh;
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

/// Run `modal info`.
pub fn run(args: &InfoArgs) -> Result<()> {
    let (file, repaired) = crate::load::read(&args.mesh, args.repair)?;
    let mut info = match &file.mesh {
        AnyMesh::Tri(mesh) => describe(MeshKind::Triangle, mesh, mesh.n_triangles(), None),
        AnyMesh::Tet(mesh) => {
            let volume = mass::tet_volumes(mesh).iter().sum();
            let surface = mesh.surface()?;
            describe(MeshKind::Tetrahedral, &surface, mesh.n_tets(), Some(volume))
        }
    };
    info.repair = repaired.clone();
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

//! The JSON documents printed by the CLI. Field names are a public contract, documented in
//! `docs/cli.md`: add fields, never rename or remove one.

use serde::Serialize;

/// What kind of mesh a file held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshKind {
    /// A triangle surface mesh.
    Triangle,
    /// A tetrahedral volume mesh.
    Tetrahedral,
}

/// `modal info MESH --json`.
///
/// For a tetrahedral mesh, `faces` counts tetrahedra, and the topology and surface fields
/// (`edges` … `oriented`, `area`, `min_angle_deg`) describe its boundary surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshInfo {
    /// `"triangle"` or `"tetrahedral"`.
    pub kind: MeshKind,
    /// Number of vertices (all vertices of the file, referenced or not).
    pub vertices: usize,
    /// Number of triangles, or of tetrahedra for a tetrahedral mesh.
    pub faces: usize,
    /// Number of distinct (surface) edges.
    pub edges: usize,
    /// Number of boundary loops of the surface.
    pub boundary_loops: usize,
    /// Number of connected components of the surface.
    pub components: usize,
    /// Euler characteristic V − E + F of the surface.
    pub euler_characteristic: i64,
    /// Genus, or `null` unless the surface is closed and oriented.
    pub genus: Option<i64>,
    /// Every edge has at most two triangles and every vertex a single fan.
    pub manifold: bool,
    /// Neighbouring triangles are consistently oriented.
    pub oriented: bool,
    /// Axis-aligned bounding box `[[xmin, ymin, zmin], [xmax, ymax, zmax]]`.
    pub bbox: [[f64; 3]; 2],
    /// Total surface area.
    pub area: f64,
    /// Smallest interior angle of any surface triangle, in degrees.
    pub min_angle_deg: f64,
    /// Total volume of the tetrahedra; `null` for a triangle mesh.
    pub volume: Option<f64>,
}

//! The JSON documents printed by the CLI. Field names are a public contract, documented in
//! `docs/cli.md`: add fields, never rename or remove one.

use crate::error::{CliError, Result};
use serde::Serialize;
use std::io::Write;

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
    /// With `--repair`: what the repair changed; omitted otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repair: Option<RepairSummary>,
}

/// `modal modes --json`.
#[derive(Debug, Clone, Serialize)]
pub struct ModesOutput {
    /// Eigenvalues, ascending.
    pub eigenvalues: Vec<f64>,
    /// Normwise backward error of each pair, `‖Kφ − λMφ‖ / ((‖K‖_F + |λ|‖M‖_F)‖φ‖)`.
    pub residuals: Vec<f64>,
    /// Number of mesh vertices.
    pub vertices: usize,
    /// Number of unknowns (interior vertices with --dirichlet).
    pub unknowns: usize,
    /// Number of pairs returned (whole clusters: at least the requested k).
    pub k: usize,
    /// The k that was asked for.
    pub requested_k: usize,
    /// `"dense"` or `"lanczos"`.
    pub method: eigen::Method,
    /// The shift σ of shift-and-invert (`null` on the dense path).
    pub shift: Option<f64>,
    /// Thick restarts.
    pub iterations: usize,
    /// True when the last cluster may be incomplete.
    pub cluster_cut: bool,
    /// `max |ΦᵀMΦ − I|`.
    pub orthogonality_error: f64,
    /// Wall time of the command.
    pub seconds: f64,
}

/// `modal signature --json`.
#[derive(Debug, Clone, Serialize)]
pub struct SignatureOutput {
    /// `"hks"` or `"feature"`.
    pub kind: &'static str,
    /// Divided by the heat trace.
    pub scaled: bool,
    /// Eigenpairs used.
    pub k: usize,
    /// Their eigenvalues.
    pub eigenvalues: Vec<f64>,
    /// The times.
    pub times: Vec<f64>,
    /// One array per time, one value per vertex.
    pub values: Vec<Vec<f64>>,
    /// Wall time of the command.
    pub seconds: f64,
}

/// `modal distance --json`.
#[derive(Debug, Clone, Serialize)]
pub struct DistanceOutput {
    /// The picked vertex.
    pub from: usize,
    /// Time range.
    pub t1: f64,
    /// Time range.
    pub t2: f64,
    /// Quadrature samples.
    pub samples: usize,
    /// Eigenpairs used.
    pub k: usize,
    /// The similarity threshold.
    pub threshold: f64,
    /// Vertices within the threshold, ascending.
    pub similar: Vec<usize>,
    /// Feature distance from `from` to every vertex.
    pub distances: Vec<f64>,
    /// Wall time of the command.
    pub seconds: f64,
}

/// What `--repair` changed (counts; see `mesh_core::repair`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RepairSummary {
    /// Elements dropped for an out-of-range index or a non-finite vertex.
    pub invalid_elements: usize,
    /// Vertices merged into a coincident one.
    pub merged_vertices: usize,
    /// Elements dropped because they repeat a vertex (after merging).
    pub collapsed_elements: usize,
    /// Zero-area triangles or zero-volume tetrahedra dropped.
    pub degenerate_elements: usize,
    /// Elements dropped as duplicates of an earlier one.
    pub duplicate_elements: usize,
    /// Unreferenced vertices removed.
    pub removed_vertices: usize,
}

/// The mode parameters of `modal wiggly`, as solved (`delta` is `½(α + βλ)` with `--alpha`,
/// `--beta`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WigglyParams {
    /// Stiffness eigenvalue λ.
    pub lambda: f64,
    /// Damping δ.
    pub delta: f64,
    /// Constant force g.
    pub g: f64,
    /// Rest position `−g/λ` (0 when λ = 0).
    pub rest_position: f64,
}

/// `modal wiggly --json`.
#[derive(Debug, Clone, Serialize)]
pub struct WigglyOutput {
    /// `"velocity"`, `"acceleration"`, `"mixed"` (end conditions), `"periodic"` or `"energy"`.
    pub mode: &'static str,
    /// λ, δ, g and the rest position.
    pub params: WigglyParams,
    /// The knots `t1 < … < tm`.
    pub times: Vec<f64>,
    /// The keyframe values.
    pub values: Vec<f64>,
    /// The thesis case (§2.5.1) of each segment (kebab-case, e.g. `"oscillating"`).
    pub case: Vec<wiggly::Case>,
    /// The numerical basis of each segment (e.g. `"taylor"`, `"split-oscillatory"`).
    pub regime: Vec<wiggly::Regime>,
    /// `E_f2`, `E_L2`, `E_v`, `E_a` (exact segment integrals over `[t1, tm]`).
    pub energy: wiggly::Energies,
    /// The energy-form objective `E_f2 + w_l2 E_L2 + w_v E_v + w_a E_a + Σ soft` (`--energy`
    /// only; omitted otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective: Option<f64>,
    /// The spline at each knot: `{t, value, velocity, acceleration, force}`.
    pub knots: Vec<wiggly::Sample>,
    /// `--samples` uniform samples on `[t1, tm]` (both ends included).
    pub samples: Vec<wiggly::Sample>,
}

/// How a report is printed as JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JsonStyle {
    /// Indented (small reports).
    Pretty,
    /// One line (reports with one value per vertex).
    Compact,
}

/// Print a command's report on stdout: as JSON in `json` style, or else as the text `table`
/// writes; then flush. Every command that has `--json` ends with this.
pub fn print_report<T: Serialize>(
    report: &T,
    json: Option<JsonStyle>,
    table: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    // Serialise first, so that a reader closing the pipe early is reported as `Stdout` (which
    // `main` treats as success), not as a JSON error.
    let text = match json {
        Some(JsonStyle::Pretty) => {
            Some(serde_json::to_string_pretty(report).map_err(CliError::Json)?)
        }
        Some(JsonStyle::Compact) => Some(serde_json::to_string(report).map_err(CliError::Json)?),
        None => None,
    };
    let mut out = std::io::stdout().lock();
    match text {
        Some(t) => writeln!(out, "{t}").map_err(CliError::Stdout)?,
        None => table(&mut out).map_err(CliError::Stdout)?,
    }
    out.flush().map_err(CliError::Stdout)
}

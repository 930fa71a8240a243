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
    /// Genus summed over components, `(2 − χ_c − b_c)/2` each, or `null` unless the surface is
    /// oriented and manifold.
    pub genus: Option<i64>,
    /// The genus of each connected component (in the order of their lowest vertex), or `null`
    /// as `genus`.
    pub component_genera: Option<Vec<i64>>,
    /// Interior edges whose two triangles traverse them in the same direction (0 when
    /// `oriented`; `--repair` reorients orientable components).
    pub inconsistent_edges: usize,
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
    /// Tetrahedra the reader reoriented (vertex order reversed so every rest volume is
    /// positive; also said on stderr); 0 for a triangle mesh.
    pub reoriented_tets: usize,
    /// With `--repair`: what the repair changed; omitted otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repair: Option<RepairSummary>,
    /// Without `--repair`, for a file the other commands refuse: what is wrong with it (the
    /// other fields then describe the mesh `--repair` would leave); omitted otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagnosis: Option<Diagnosis>,
}

/// Elements of one kind of defect: how many, and the first few (0-based, file order).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Defects {
    /// Number of elements.
    pub count: usize,
    /// The first ones (at most 10).
    pub first: Vec<usize>,
}

/// `modal info`'s diagnosis of a file that fails validation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnosis {
    /// The validation error the other commands give.
    pub refused: String,
    /// Vertices in the file.
    pub as_read_vertices: usize,
    /// Elements in the file.
    pub as_read_elements: usize,
    /// Elements with an index out of range or a non-finite vertex.
    pub invalid_elements: Defects,
    /// Elements that repeat a vertex (after merging coincident vertices).
    pub collapsed_elements: Defects,
    /// Zero-area triangles or zero-volume tetrahedra.
    pub degenerate_elements: Defects,
    /// Elements with the vertex set of an earlier one.
    pub duplicate_elements: Defects,
    /// Vertices coincident with an earlier one.
    pub merged_vertices: usize,
    /// Vertices removed: unreferenced ones, merged ones and non-finite ones (as the repair
    /// summary's `removed_vertices`).
    pub removed_vertices: usize,
    /// Triangles that would be reversed to orient their component.
    pub reoriented_elements: usize,
}

impl Diagnosis {
    /// One line: the non-zero counts, with the first indices.
    pub fn summary(&self) -> String {
        let mut parts = Vec::new();
        for (name, d) in [
            ("invalid", &self.invalid_elements),
            ("collapsed", &self.collapsed_elements),
            ("degenerate", &self.degenerate_elements),
            ("duplicate", &self.duplicate_elements),
        ] {
            if d.count > 0 {
                let first: Vec<String> = d.first.iter().map(|i| i.to_string()).collect();
                parts.push(format!("{} {name} element(s) (first: {})", d.count, first.join(", ")));
            }
        }
        if self.merged_vertices > 0 {
            parts.push(format!("{} coincident vertex(es)", self.merged_vertices));
        }
        if self.removed_vertices > 0 {
            parts.push(format!("{} vertex(es) to remove", self.removed_vertices));
        }
        if parts.is_empty() { "nothing to drop".into() } else { parts.join(", ") }
    }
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
    /// Triangles reversed to orient their component consistently.
    pub reoriented_elements: usize,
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

/// One method's count in `modal index --json` (`methods`).
#[derive(Debug, Clone, Serialize)]
pub struct MethodCount {
    /// `"inertia"`, `"eigen"` or `"dense"`.
    pub method: cmc::Method,
    /// #{λ < −ε} by this method.
    pub index: usize,
    /// #{|λ| ≤ ε} by this method.
    pub nullity: usize,
    /// Its wall time.
    pub seconds: f64,
}

/// `modal index --json`. The values come from the most informative method run (dense, else
/// eigen, else inertia).
#[derive(Debug, Clone, Serialize)]
pub struct IndexOutput {
    /// #{λ < −ε}.
    pub index: usize,
    /// #{|λ| ≤ ε}.
    pub nullity: usize,
    /// `"all"` or the single method.
    pub method: &'static str,
    /// Per method run: its counts and time.
    pub methods: Vec<MethodCount>,
    /// Unknowns (interior vertices: the boundary is Dirichlet).
    pub interior_vertices: usize,
    /// Mesh vertices.
    pub vertices: usize,
    /// The family parameter t of B = tA + (1 − t)S.
    pub t: f64,
    /// The vertex normals of A: `"averaged"`, `"area"` or `"given"`.
    pub normals: &'static str,
    /// The relative zero tolerance.
    pub zero_tol: f64,
    /// ε = zero_tol · 4π / area.
    pub zero_threshold: f64,
    /// Eigenvalues below −ε, ascending (`null` with `--method inertia`).
    pub negative_eigenvalues: Option<Vec<f64>>,
    /// Eigenvalues in [−ε, ε], ascending (`null` with `--method inertia`).
    pub zero_eigenvalues: Option<Vec<f64>>,
    /// The smallest eigenvalue above 0 (`null` with inertia).
    pub smallest_positive: Option<f64>,
    /// The largest eigenvalue below 0 (`null` with inertia).
    pub largest_negative: Option<f64>,
    /// Largest backward error of the eigenpairs (`null` with inertia).
    pub worst_residual: Option<f64>,
    /// `mean`, `p05`, `p95`, `relative_spread` of H at the interior vertices.
    pub mean_curvature: cmc::MeanCurvatureSpread,
    /// The warnings printed on stderr.
    pub warnings: Vec<String>,
    /// Wall time of the command.
    pub seconds: f64,
}

/// `modal animate --json`.
#[derive(Debug, Clone, Serialize)]
pub struct AnimateOutput {
    /// Number of sampled times written.
    pub frames: usize,
    /// The space's dimension (the largest over the decoupled models).
    pub dim: usize,
    /// Dimension of every decoupled model (pieces with equal constraints in a full space share one).
    pub dims: Vec<usize>,
    /// Number of pieces (compound splines).
    pub pieces: usize,
    /// Preprocess wall time: linearisation, every eigensolve and decoupling (s).
    pub preprocess_seconds: f64,
    /// The interaction phase alone: all wiggly coefficients for the current parameters with the
    /// keyframes' mode coordinates already projected (what an edit of times, weights, damping
    /// or stiffness costs), no file I/O (s).
    pub update_seconds: f64,
    /// Whether the preprocess was read from `--preprocessed FILE` (then `preprocess_seconds`
    /// is the time to read it).
    pub preprocess_cached: bool,
    /// The first solve, projecting every keyframe pose and velocity as well (s).
    pub solve_seconds: f64,
    /// E_f2 summed over pieces and modes (thesis eq. 2.20).
    pub energy_f2: f64,
    /// E_f2 per piece, per mode.
    pub energy_f2_per_mode: Vec<Vec<f64>>,
    /// Largest distance (model units) of the motion from a hard keyframe at its time.
    pub keyframe_error: f64,
    /// Per piece, per keyframe: the largest per-vertex distance from its pose (soft and partial
    /// keyframes included).
    pub keyframe_errors: Vec<Vec<f64>>,
    /// Rigid-motion (kernel) modes of the first model, decided by spectral gap.
    pub kernel_dim: usize,
    /// glTF morph targets written (0 for other outputs).
    pub morph_targets: usize,
    /// Whether a glTF's frames were baked (full space, rod or lamp, or --bake).
    pub baked: bool,
    /// Files written.
    pub files: usize,
    /// The output name as given.
    pub output: String,
    /// `"one-point"`, `"blend"` or `"couple"` (thesis §2.6, §2.8.1, §2.8.2).
    pub method: spacetime::Method,
    /// Per piece: its method, its linear models and its E_f2.
    pub piece_models: Vec<AnimatePiece>,
}

/// One piece of `modal animate --json`.
#[derive(Debug, Clone, Serialize)]
pub struct AnimatePiece {
    /// How the piece's models are combined (one-point when it has one).
    pub method: spacetime::Method,
    /// Its linear models, one per knot for multi-point (the joint first, then the keyframes
    /// by time; knots with the same state share one).
    pub models: Vec<AnimateModel>,
    /// The smallest eigenvalue over its models (negative: linearised away from a minimum).
    pub smallest_eigenvalue: f64,
    /// E_f2 of the piece (blending: `Σ_j ∫ h_j f_j²`).
    pub energy_f2: f64,
}

/// One linear model of a piece in `modal animate --json`.
#[derive(Debug, Clone, Serialize)]
pub struct AnimateModel {
    /// Index in the animation's models (`dims`).
    pub index: usize,
    /// Where it is linearised: `"rest"`, `"linearise_at"`, a keyframe's field or a file.
    pub linearised_at: String,
    /// Its dimension.
    pub dim: usize,
    /// Its smallest eigenvalue λ₁.
    pub smallest_eigenvalue: f64,
    /// How many of its eigenvalues are below 0 (kept, never clamped).
    pub negative_eigenvalues: usize,
}

/// `modal vib --json`.
#[derive(Debug, Clone, Serialize)]
pub struct VibOutput {
    /// `"shell"`, `"stvk"`, `"rod"` or `"luxo"`.
    pub model: crate::vib::VibModel,
    /// Eigenvalues, ascending.
    pub eigenvalues: Vec<f64>,
    /// Eigenvalues with `|λ| ≤ 1e-9 · max_i K_ii/M_ii` (among those the solve computed).
    pub kernel_dim: usize,
    /// Free coordinates after constraints.
    pub dofs: usize,
    /// Mesh vertices (rod: its points; luxo: 7).
    pub vertices: usize,
    /// Tetrahedra the reader reoriented (vertex order reversed so every rest volume is
    /// positive; also said on stderr); 0 for the other models.
    pub reoriented_tets: usize,
    /// Backward errors of the pairs (empty on the dense path).
    pub residuals: Vec<f64>,
    /// `g = ΦᵀG`.
    pub modal_gradient: Vec<f64>,
    /// Gradient and Hessian assembly time.
    pub assembly_seconds: f64,
    /// Eigensolve time.
    pub eigensolve_seconds: f64,
    /// Wall time of the command.
    pub seconds: f64,
}

/// `modal curvature --json`.
#[derive(Debug, Clone, Serialize)]
pub struct CurvatureOutput {
    /// `"vertex"` or `"face"`.
    pub per: &'static str,
    /// Principal curvature of larger magnitude, one per vertex (or triangle).
    pub kmax: Vec<f64>,
    /// Principal curvature of smaller magnitude.
    pub kmin: Vec<f64>,
    /// Unit direction of `kmin` (a line field: sign by convention, largest component positive).
    pub dir_min: Vec<[f64; 3]>,
    /// Wall time of the command.
    pub seconds: f64,
}

/// Patch counts.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Counts {
    /// Face patches.
    pub face: usize,
    /// Fillet patches.
    pub fillet: usize,
    /// Node patches.
    pub node: usize,
}

/// A node point of the feature graph.
#[derive(Debug, Clone, Serialize)]
pub struct NodeOut {
    /// Mesh vertex.
    pub vertex: usize,
    /// Its position.
    pub position: [f64; 3],
    /// The regions meeting there.
    pub regions: Vec<usize>,
}

/// A feature edge of the feature graph.
#[derive(Debug, Clone, Serialize)]
pub struct FeatureEdgeOut {
    /// The two regions it separates.
    pub regions: [usize; 2],
    /// End nodes (indices into `nodes`); `null` for a closed loop.
    pub nodes: Option<[usize; 2]>,
    /// Its vertex chain.
    pub vertices: Vec<usize>,
}

/// `modal layout --json`.
#[derive(Debug, Clone, Serialize)]
pub struct LayoutOutput {
    /// Number of face, fillet and node patches.
    pub counts: Counts,
    /// Per triangle: `"face"`, `"fillet"` or `"node"`.
    pub labels: Vec<&'static str>,
    /// Per triangle: patch id (faces first, then fillets, then nodes).
    pub patch: Vec<usize>,
    /// Node points.
    pub nodes: Vec<NodeOut>,
    /// Feature edges.
    pub feature_edges: Vec<FeatureEdgeOut>,
    /// Flatness threshold used.
    pub tau: f64,
    /// Stability threshold used.
    pub stability: f64,
    /// Reference curvature the defaults were scaled with.
    pub kappa_ref: f64,
    /// Wall time of the command.
    pub seconds: f64,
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

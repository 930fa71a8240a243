//! The `distance` benchmark: how well the feature distance (thesis eq. 3.19, `modal distance`)
//! separates sharp features from faces on CAD parts, against the same distance built on the
//! cotan Laplacian's modes (the heat kernel signature's distance, isometry-invariant).
//!
//! The parts are built and meshed by gmsh/OpenCASCADE (`xtask/peers/cad_parts.py`, peer
//! environment): boxes and brackets without fillets, frontal-Delaunay meshes with a varying size
//! field, and their B-rep edges as ground truth (crease vertices: the mesh vertices on model
//! curves between two faces). From a crease vertex V (several, spread over the edges, away from
//! corners) the similar set `{q : δ(V, q) ≤ threshold}` is scored by
//! - precision: the share of it within two rings of a crease vertex;
//! - recall: the share of all crease vertices in it;
//!
//! and from a vertex inside a face (at least six rings from any crease) by the share of crease
//! vertices in its similar set, which should be near zero. Rows: one per part and distance, the
//! value the mean precision at the command line's defaults (and `-old-defaults`: the whole
//! signature range, 5 %, k = 100, as before issue 20), the notes the rest.
//!
//! With `MODAL_DISTANCE_SWEEP=1` the feature distance is instead scored at k = 100 on a grid of
//! time ranges (fractions of the signature range `[T1, T2]`) and thresholds (printed, no rows):
//! the sweep that chose the times and the threshold (docs/spectral.md, "The feature distance on
//! CAD parts").

use super::BenchRow;
use super::peer::{PeerEnv, run_json};
use crate::fixtures::BoxError;
use eigen::{EigenOptions, Mass, lowest_eigenpairs};
use mesh_core::curvature::NormalWeighting;
use mesh_core::io::{self, AnyMesh};
use mesh_core::{Topology, TriMesh};
use spectral::Boundary;
use spectral::distance::{
    DistanceDefaults, MIN_DEFAULT_MODES, default_modes, feature_distance, similar_points,
};
use spectral::operator::{OperatorKind, eigenproblem};
use spectral::signature::default_time_range;
use std::collections::VecDeque;
use std::path::Path;

/// The similar-point threshold of `modal distance` before issue 20 (5 % of the largest
/// distance), for the old-defaults rows.
const OLD_THRESHOLD_FRACTION: f64 = 0.05;

/// Picked vertices per part and kind (crease, face).
const PICKS: usize = 6;

struct Part {
    mesh: TriMesh,
    crease: Vec<bool>,
    /// Ring distance of every vertex to the nearest crease vertex.
    rings: Vec<usize>,
    corner_rings: Vec<usize>,
}

/// Breadth-first ring distance from a seed set.
fn ring_distance(topo: &Topology, seeds: &[bool]) -> Vec<usize> {
    let n = seeds.len();
    let mut d = vec![usize::MAX; n];
    let mut q = VecDeque::new();
    for (v, &s) in seeds.iter().enumerate() {
        if s {
            d[v] = 0;
            q.push_back(v);
        }
    }
    while let Some(v) = q.pop_front() {
        for w in topo.one_ring(v) {
            if d[w] == usize::MAX {
                d[w] = d[v] + 1;
                q.push_back(w);
            }
        }
    }
    d
}

fn load(dir: &Path, name: &str) -> Result<Part, BoxError> {
    let file = io::read(&dir.join(format!("{name}.obj")))?;
    let AnyMesh::Tri(mesh) = file.mesh else { return Err(format!("{name}: not a surface").into()) };
    let truth: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join(format!("{name}.json")))?)?;
    let n = mesh.n_vertices();
    if truth["vertices"].as_u64() != Some(n as u64) {
        return Err(format!("{name}.json: {} vertices, the OBJ has {n}", truth["vertices"]).into());
    }
    let mut crease = vec![false; n];
    let mut corner = vec![false; n];
    let ids = |key: &str| -> Result<Vec<usize>, BoxError> {
        truth[key]
            .as_array()
            .ok_or(format!("{name}.json: no {key}"))?
            .iter()
            .map(|v| v.as_u64().map(|x| x as usize).filter(|&x| x < n).ok_or("bad index".into()))
            .collect()
    };
    for v in ids("crease")? {
        crease[v] = true;
    }
    for v in ids("corners")? {
        corner[v] = true;
    }
    let topo = Topology::new(&mesh);
    let rings = ring_distance(&topo, &crease);
    let corner_rings = ring_distance(&topo, &corner);
    Ok(Part { mesh, crease, rings, corner_rings })
}

/// Evenly spread picks among the vertices that pass `ok`.
fn picks(n: usize, ok: impl Fn(usize) -> bool) -> Vec<usize> {
    let cand: Vec<usize> = (0..n).filter(|&v| ok(v)).collect();
    if cand.is_empty() {
        return Vec::new();
    }
    (0..PICKS).map(|i| cand[(2 * i + 1) * cand.len() / (2 * PICKS)]).collect()
}

/// Scores of one distance on one part.
#[derive(Default, Clone, Copy)]
struct Score {
    precision: f64,
    recall: f64,
    face_crease: f64,
    face_size: f64,
}

fn score(
    part: &Part,
    dist: &dyn Fn(usize) -> Result<(Vec<f64>, f64), BoxError>,
) -> Result<Score, BoxError> {
    let n = part.mesh.n_vertices();
    let ncrease = part.crease.iter().filter(|&&c| c).count() as f64;
    let on_edge = picks(n, |v| part.crease[v] && part.corner_rings[v] >= 8);
    let in_face = picks(n, |v| part.rings[v] >= 6);
    if on_edge.is_empty() || in_face.is_empty() {
        return Err(
            "a part without edge vertices away from corners or without face vertices".into()
        );
    }
    let mut s = Score::default();
    for &v in &on_edge {
        let (d, thr) = dist(v)?;
        let sim = similar_points(&d, thr);
        let near = sim.iter().filter(|&&q| part.rings[q] <= 2).count() as f64;
        let hit = sim.iter().filter(|&&q| part.crease[q]).count() as f64;
        s.precision += near / sim.len() as f64 / on_edge.len() as f64;
        s.recall += hit / ncrease / on_edge.len() as f64;
    }
    for &v in &in_face {
        let (d, thr) = dist(v)?;
        let sim = similar_points(&d, thr);
        let hit = sim.iter().filter(|&&q| part.crease[q]).count() as f64;
        s.face_crease += hit / ncrease / in_face.len() as f64;
        s.face_size += sim.len() as f64 / n as f64 / in_face.len() as f64;
    }
    Ok(s)
}

/// Run the benchmark; the parts need gmsh, from the peer environment (`--peer` makes it).
pub fn run(dir: &Path, peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let Some(env) = PeerEnv::get(peer)? else {
        eprintln!("bench distance: skipped (needs the peer environment's gmsh: run with --peer)");
        return Ok(Vec::new());
    };
    let out = dir.join("cad");
    let made = run_json(&env, "cad_parts.py", &[out.as_os_str()])?;
    let gmsh = made["gmsh"].as_str().unwrap_or("?").to_string();
    let mut rows = Vec::new();
    for p in made["parts"].as_array().ok_or("cad_parts.py gave no parts")? {
        let name = p["name"].as_str().ok_or("part without a name")?;
        let part = load(&out, name)?;
        let ncrease = part.crease.iter().filter(|&&c| c).count();
        eprintln!(
            "bench distance: {name}, {} vertices, {ncrease} on B-rep edges",
            part.mesh.n_vertices()
        );
        let sweep = std::env::var("MODAL_DISTANCE_SWEEP").is_ok_and(|v| v == "1");
        for (label, kind) in [
            ("feature", OperatorKind::Modified(NormalWeighting::Uniform)),
            ("hks", OperatorKind::Laplace),
        ] {
            if sweep && label != "feature" {
                continue;
            }
            let pr = eigenproblem(&part.mesh, kind, Boundary::Free)?;
            let kmax = pr.index.len() - 1;
            let solve = |k: usize| {
                lowest_eigenpairs(
                    &pr.k,
                    Mass::Diagonal(&pr.mass),
                    k.min(kmax),
                    &EigenOptions::default(),
                )
            };
            // The command line's defaults, then the old ones (the whole signature range, 5 %,
            // k = 100), or with the sweep the grid around the signature range at k = 100. Each
            // spectrum is solved once (the new k equals the old one on small parts).
            let old = solve(MIN_DEFAULT_MODES)?;
            let (big1, big2) = default_time_range(&old.values)?;
            let mut cases: Vec<(String, &eigen::EigenInfo, f64, f64, f64)> = Vec::new();
            let new_solve;
            if sweep {
                for a in [0.02, 0.04, 0.1, 0.25, 0.5, 1.0] {
                    for b in [1.0 / 300.0, 0.01, 0.03, 0.1, 1.0] {
                        for f in [0.05, 0.1, 0.15, 0.2, 0.3] {
                            let case = format!("T1×{a} T2×{b:.4} {f}");
                            cases.push((case, &old, a * big1, b * big2, f));
                        }
                    }
                }
            } else {
                let k = default_modes(part.mesh.n_vertices());
                let new = if k.min(kmax) == MIN_DEFAULT_MODES.min(kmax) {
                    &old
                } else {
                    new_solve = solve(k)?;
                    &new_solve
                };
                let d = DistanceDefaults::for_values(&new.values)?;
                cases.push(("defaults".into(), new, d.t1, d.t2(), d.threshold_fraction));
                cases.push(("old-defaults".into(), &old, big1, big2, OLD_THRESHOLD_FRACTION));
            }
            for (case, info, t1, t2, f) in cases {
                if t2 <= t1 {
                    continue;
                }
                let dist = |v: usize| -> Result<(Vec<f64>, f64), BoxError> {
                    let d = feature_distance(&info.values, info.vectors.as_ref(), v, t1, t2, 64)?;
                    let dmax = d.iter().copied().fold(0.0, f64::max);
                    Ok((d, f * dmax))
                };
                let s = score(&part, &dist)?;
                eprintln!(
                    "  {label} {case}: precision {:.3} recall {:.3} face→crease {:.3} face set {:.3}",
                    s.precision, s.recall, s.face_crease, s.face_size
                );
                if !sweep {
                    let suffix = if case == "defaults" { "" } else { "-old-defaults" };
                    rows.push(BenchRow {
                        name: format!("distance/{name}/{label}{suffix}"),
                        value: s.precision,
                        unit: "precision".into(),
                        ratio: None,
                        peer_value: None,
                        peer: None,
                        notes: format!(
                            "gmsh {gmsh} part, {} vertices, {ncrease} on B-rep edges; {} eigenpairs of {}; {case}: t ∈ [{t1:.3e}, {t2:.3e}], threshold {f} of the largest distance; from {PICKS} crease vertices: precision {:.3} (within two rings of a crease), recall {:.3} (of crease vertices); from {PICKS} face vertices: {:.3} of crease vertices similar, similar set {:.3} of the mesh",
                            part.mesh.n_vertices(),
                            info.values.len(),
                            if label == "feature" { "A (modified Dirichlet)" } else { "the cotan Laplacian" },
                            s.precision,
                            s.recall,
                            s.face_crease,
                            s.face_size
                        ),
                    });
                }
            }
        }
    }
    Ok(rows)
}

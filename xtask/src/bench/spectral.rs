//! The `spectral` benchmark: the lowest k eigenpairs of the cotan Laplacian (lumped mass)
//! against scipy's `eigsh(K, k, M, sigma=−1e-8)` (ARPACK + SuperLU shift-and-invert,
//! `xtask/peers/eigsh_peer.py`) on the same MatrixMarket files, and operator assembly
//! against libigl's `cotmatrix` (`cotan_peer.py`).
//!
//! Threads are pinned and equal: ours with `faer::Par::Seq` against scipy with one BLAS/OpenMP
//! thread, and beside it ours on two faer threads against scipy with two (the `_mt` rows). Accuracy is compared with the peer's own
//! measure, `max ‖Kφ − λMφ‖ / ‖Kφ‖` over non-zero λ (both rows' notes give it).

use super::BenchRow;
use super::cpu::{best_of, simd_level};
use super::peer::{PeerEnv, run_json, run_json_threads};
use crate::fixtures::BoxError;
use eigen::{EigenInfo, EigenOptions, Mass, lowest_eigenpairs, relative_residuals};
use mesh_core::generate::{
    IcosphereParams, ImplicitParams, TorusParams, icosphere, implicit_surface, torus,
};
use mesh_core::io::{self, AnyMesh};
use mesh_core::mass::lumped_mass;
use mesh_core::mtx::write_mtx;
use mesh_core::sparse::diagonal;
use mesh_core::stiffness::cotan_stiffness;
use mesh_core::{TriMesh, Vec3, VertexAttributes};
use std::path::Path;
use std::time::Instant;

/// Peak resident memory of this process so far (`VmHWM` of /proc/self/status), in MiB.
pub(super) fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

struct Ours {
    seconds: f64,
    info: EigenInfo,
    relres: f64,
}

/// Best of `repeat` runs (the last run's result; every run computes the same pairs).
fn solve(
    k: &mesh_core::sparse::SparseMatrix,
    m: &[f64],
    count: usize,
    par: faer::Par,
    repeat: usize,
) -> Result<Ours, BoxError> {
    faer::set_global_parallelism(par);
    let (t, info) = best_of(repeat, || {
        lowest_eigenpairs(k, Mass::Diagonal(m), count, &EigenOptions::default())
    });
    let seconds = t.wall;
    faer::set_global_parallelism(faer::Par::rayon(0));
    let info = info?;
    let rr = relative_residuals(k, &Mass::Diagonal(m), &info.values, info.vectors.as_ref());
    let relres = rr.iter().copied().fold(0.0, f64::max);
    Ok(Ours { seconds, info, relres })
}

/// Where the eigensolver's time went, from its `stats` (also used by `bench dynamics`).
pub(super) fn breakdown(info: &EigenInfo) -> String {
    let s = &info.stats;
    format!(
        "factorisations {} ({:.3} s), {} solves ({:.3} s), orthogonalisation {:.3} s, Rayleigh–Ritz {:.3} s, restarts {:.3} s, inertia certificate {:.3} s{}; block {}, basis {}, {} restarts",
        s.factorizations,
        s.factor_seconds,
        s.solves,
        s.solve_seconds,
        s.ortho_seconds,
        s.rayleigh_ritz_seconds,
        s.restart_seconds,
        s.certify_seconds,
        if s.certify_concurrent { " (on a second thread)" } else { "" },
        s.block,
        s.max_dim,
        info.iterations
    )
}

/// One factorisation plus `k` single-threaded solves (in blocks of 8): the floor of any
/// shift-and-invert method.
fn lower_bound(
    k: &mesh_core::sparse::SparseMatrix,
    m: &[f64],
    count: usize,
) -> Result<f64, BoxError> {
    use faer::linalg::solvers::SolveCore;
    faer::set_global_parallelism(faer::Par::Seq);
    let t = Instant::now();
    let shifted = eigen::shifted(k, &Mass::Diagonal(m), -1e-4)?;
    let llt = shifted.sp_cholesky(faer::Side::Lower).map_err(|e| format!("{e:?}"))?;
    let mut x = faer::Mat::<f64>::from_fn(k.nrows(), 8, |i, j| ((i * 31 + j * 17) % 97) as f64);
    for _ in 0..count.div_ceil(8) {
        llt.solve_in_place_with_conj(faer::Conj::No, x.as_mut());
    }
    faer::set_global_parallelism(faer::Par::rayon(0));
    Ok(t.elapsed().as_secs_f64())
}

/// Three meshes like users' data (issue 20): no symmetry, so no exact multiplicities in the
/// spectrum; valences from 3 to over 10 (marching tetrahedra, relaxed); sampling density varying
/// 6× across the shape (a warped lattice).
///
/// - `blob`: a sphere displaced by eight seeded plane waves (amplitude 0.08 each), lattice
///   100³ warped along x and y; genus 0, ≈ 39k vertices.
/// - `pretzel`: three tori in a row joined by a smooth minimum; genus 3, ≈ 37k vertices.
/// - `cap`: the blob cut open by the lattice's floor `z = −0.4` (one boundary loop, natural
///   boundary conditions), ≈ 44k vertices.
fn irregular_meshes() -> Result<Vec<(&'static str, TriMesh)>, BoxError> {
    use std::f64::consts::PI;
    let warp = |q: Vec3| {
        Vec3::new(q.x + 0.35 * (PI * q.x / 1.5).sin(), q.y + 0.2 * (PI * q.y / 1.5).sin(), q.z)
    };
    let waves: Vec<(Vec3, f64)> = (0..8)
        .map(|m| {
            let a = m as f64;
            let w = 3.0 * Vec3::new((1.3 * a).sin(), (2.1 * a + 1.0).cos(), (0.7 * a + 2.0).sin());
            (w, a)
        })
        .collect();
    let blob = |p: Vec3| {
        p.norm() - 1.0 - 0.08 * waves.iter().map(|(w, ph)| (w.dot(&p) + ph).sin()).sum::<f64>()
    };
    let smin = |a: f64, b: f64, k: f64| {
        let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
        b + (a - b) * h - k * h * (1.0 - h)
    };
    let torus = |p: Vec3, cx: f64| {
        let (x, y) = (p.x - cx, p.y);
        ((x * x + y * y).sqrt() - 0.62).hypot(p.z) - 0.24
    };
    let pretzel = |p: Vec3| smin(smin(torus(p, -1.1), torus(p, 0.0), 0.1), torus(p, 1.1), 0.1);
    let cube = |lo_z: f64| ImplicitParams {
        cells: [100, 100, 100],
        lo: [-1.6, -1.6, lo_z],
        hi: [1.6; 3],
        relax: 3,
    };
    Ok(vec![
        ("blob", implicit_surface(&cube(-1.6), blob, warp)?.mesh),
        (
            "pretzel",
            implicit_surface(
                &ImplicitParams {
                    cells: [120, 40, 20],
                    lo: [-2.1, -1.0, -0.4],
                    hi: [2.1, 1.0, 0.4],
                    relax: 3,
                },
                pretzel,
                |q| q,
            )?
            .mesh,
        ),
        ("cap", implicit_surface(&cube(-0.4), blob, warp)?.mesh),
    ])
}

/// The smallest relative gap `(λ_{i+1} − λ_i) / λ_{i+1}` between consecutive eigenvalues above
/// the kernel (`λ > 10⁻⁸ λ_max`): near 0 for a (near-)multiple eigenvalue.
fn smallest_relative_gap(values: &[f64]) -> f64 {
    let top = values.last().copied().unwrap_or(0.0).abs();
    values
        .windows(2)
        .filter(|w| w[0] > 1e-8 * top)
        .map(|w| (w[1] - w[0]) / w[1])
        .fold(f64::INFINITY, f64::min)
}

/// One M-orthonormalisation of `k` vectors of length `n` (a Householder QR of an `n × k`
/// block, one thread): the third term of the floor.
fn orthogonalisation_seconds(n: usize, k: usize) -> f64 {
    faer::set_global_parallelism(faer::Par::Seq);
    let x = faer::Mat::<f64>::from_fn(n, k, |i, j| {
        ((i * 31 + j * 17) % 97) as f64 + (i == j) as u8 as f64
    });
    let t = Instant::now();
    let qr = x.qr();
    std::hint::black_box(qr.compute_thin_Q());
    faer::set_global_parallelism(faer::Par::rayon(0));
    t.elapsed().as_secs_f64()
}

/// Run the benchmark.
pub fn run(dir: &Path, peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let env = PeerEnv::get(peer)?;
    let mut rows = Vec::new();
    let mut cases: Vec<(String, TriMesh, &[usize], bool)> = vec![
        (
            "icosphere6".into(),
            icosphere(&IcosphereParams { subdivisions: 6, radius: 1.0 })?.mesh,
            &[100, 300],
            true,
        ),
        (
            "torus252k".into(),
            torus(&TorusParams { nu: 720, nv: 350, ..Default::default() })?.mesh,
            &[300],
            false,
        ),
    ];
    for (name, mesh) in irregular_meshes()? {
        let label = format!("{name}{}k", mesh.n_vertices().div_ceil(1000));
        cases.push((label, mesh, &[100, 300], true));
    }
    for (label, mesh, ks, with_peer) in cases {
        let label = label.as_str();
        let n = mesh.n_vertices();
        eprintln!("bench spectral: {label} ({n} vertices)");
        let (ta, s) = best_of(3, || cotan_stiffness(&mesh));
        let s = s?;
        let m = lumped_mass(&mesh);
        let kfile = dir.join(format!("{label}_S.mtx"));
        let mfile = dir.join(format!("{label}_M.mtx"));
        if with_peer && env.is_some() {
            write_mtx(&kfile, &s)?;
            write_mtx(&mfile, &diagonal(&m)?)?;
            let obj = dir.join(format!("{label}.obj"));
            io::write(
                &obj,
                &AnyMesh::Tri(mesh.clone()),
                &VertexAttributes::default(),
                &Default::default(),
            )?;
            let igl = env.as_ref().and_then(|e| {
                run_json(e, "cotan_peer.py", &[obj.as_os_str(), "--repeat".as_ref(), "3".as_ref()])
                    .ok()
            });
            let igl_s = igl
                .as_ref()
                .and_then(|j| j.get("cotmatrix_seconds"))
                .and_then(serde_json::Value::as_f64);
            rows.push(BenchRow {
                name: format!("assembly_{label}"),
                value: ta.wall,
                unit: "s".into(),
                peer: igl_s.map(|_| "libigl cotmatrix".into()),
                peer_value: igl_s,
                ratio: igl_s.map(|p| p / ta.wall),
                notes: format!("cotan stiffness S, best of 3, rayon default threads; {n} vertices"),
            });
        }
        for &k in ks {
            eprintln!("bench spectral: {label} k={k}, one thread");
            // Best of 3 (k = 100) or 2 (k = 300) for ours and for scipy alike: the machine's
            // speed varies by 10–25 % between runs.
            let repeat = if !with_peer {
                1
            } else if k <= 100 {
                3
            } else {
                2
            };
            let seq = solve(&s, &m, k, faer::Par::Seq, repeat)?;
            let peak = peak_rss_mib();
            eprintln!("bench spectral: {label} k={k}, two threads");
            let mt = solve(&s, &m, k, faer::Par::rayon(2), repeat)?;
            let floor = lower_bound(&s, &m, k)?;
            let ortho = orthogonalisation_seconds(n, k);
            let gap = smallest_relative_gap(&seq.info.values);
            let st = &seq.info.stats;
            let per_pair = st.solves as f64 / seq.info.values.len().max(1) as f64;
            let steps = st.solves / st.block.max(1);
            let mut peer_s = None;
            let mut peer_res = None;
            let mut peer_mt = None;
            if with_peer && let Some(e) = env.as_ref() {
                let ks = k.to_string();
                let reps = repeat.to_string();
                let args = [
                    kfile.as_os_str(),
                    mfile.as_os_str(),
                    "--k".as_ref(),
                    ks.as_ref(),
                    "--repeat".as_ref(),
                    reps.as_ref(),
                ];
                for threads in [1, 2] {
                    eprintln!("bench spectral: {label} k={k}, scipy eigsh ({threads} thread(s))");
                    match run_json_threads(e, "eigsh_peer.py", &args, threads) {
                        Ok(j) if threads == 1 => {
                            peer_s = j.get("seconds").and_then(serde_json::Value::as_f64);
                            peer_res = j.get("max_relres").and_then(serde_json::Value::as_f64);
                        }
                        Ok(j) => peer_mt = j.get("seconds").and_then(serde_json::Value::as_f64),
                        Err(err) => eprintln!("bench spectral: peer failed: {err}"),
                    }
                }
            }
            let peer_note = match (peer_s, peer_res) {
                (Some(_), Some(r)) => format!("scipy max_relres {r:.1e}"),
                _ if with_peer => "peer not run: pass --peer (creates target/peer-venv)".into(),
                _ => "no peer on this size (scipy would take minutes)".into(),
            };
            rows.push(BenchRow {
                name: format!("eigen_{label}_k{k}"),
                value: seq.seconds,
                unit: "s".into(),
                peer: peer_s.map(|_| format!("scipy eigsh sigma=-1e-8 (1 thread, best of {repeat})")),
                peer_value: peer_s,
                ratio: peer_s.map(|p| p / seq.seconds),
                notes: format!(
                    "{n} vertices, smallest relative eigenvalue gap {gap:.1e}; SIMD {}; ours one thread, best of {repeat}, {} pairs, our max_relres {:.1e}, max backward error {:.1e}, orthogonality {:.1e}; {peer_note}; {per_pair:.2} solves per converged pair, {steps} block Lanczos steps; {}; floor (1 factorisation + {k} solves {:.3} s + one orthogonalisation of {k} vectors {ortho:.3} s) {:.3} s; peak RSS {} MiB",
                    simd_level(),
                    seq.info.values.len(),
                    seq.relres,
                    seq.info.residuals.iter().copied().fold(0.0, f64::max),
                    seq.info.orthogonality_error,
                    breakdown(&seq.info),
                    floor,
                    floor + ortho,
                    peak.map_or("?".into(), |p| format!("{p:.0}")),
                ),
            });
            rows.push(BenchRow {
                name: format!("eigen_{label}_k{k}_mt"),
                value: mt.seconds,
                unit: "s".into(),
                peer: peer_mt
                    .map(|_| format!("scipy eigsh sigma=-1e-8 (2 threads, best of {repeat})")),
                peer_value: peer_mt,
                ratio: peer_mt.map(|p| p / mt.seconds),
                notes: format!(
                    "ours two threads (faer rayon), best of {repeat}, max_relres {:.1e}; {}",
                    mt.relres,
                    breakdown(&mt.info)
                ),
            });
        }
    }
    Ok(rows)
}

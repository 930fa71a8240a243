//! The `spectral` benchmark: the lowest k eigenpairs of the cotan Laplacian (lumped mass)
//! against scipy's `eigsh(K, k, M, sigma=−1e-8)` (ARPACK + SuperLU shift-and-invert,
//! `xtask/peers/eigsh_peer.py`) on the same MatrixMarket files, and operator assembly
//! against libigl's `cotmatrix` (`cotan_peer.py`).
//!
//! Threads are pinned and equal: ours with `faer::Par::Seq` against scipy with one BLAS/OpenMP
//! thread, and beside it ours on two faer threads against scipy with two (the `_mt` rows). Accuracy is compared with the peer's own
//! measure, `max ‖Kφ − λMφ‖ / ‖Kφ‖` over non-zero λ (both rows' notes give it).

use super::BenchRow;
use super::cpu::best_of;
use super::peer::{PeerEnv, run_json, run_json_threads};
use crate::fixtures::BoxError;
use eigen::{EigenInfo, EigenOptions, Mass, lowest_eigenpairs, relative_residuals};
use mesh_core::generate::{IcosphereParams, TorusParams, icosphere, torus};
use mesh_core::io::{self, AnyMesh};
use mesh_core::mass::lumped_mass;
use mesh_core::mtx::write_mtx;
use mesh_core::sparse::diagonal;
use mesh_core::stiffness::cotan_stiffness;
use mesh_core::{TriMesh, VertexAttributes};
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

/// Run the benchmark.
pub fn run(dir: &Path, peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let env = PeerEnv::get(peer)?;
    let mut rows = Vec::new();
    let cases: [(&str, TriMesh, &[usize], bool); 2] = [
        (
            "icosphere6",
            icosphere(&IcosphereParams { subdivisions: 6, radius: 1.0 })?.mesh,
            &[100, 300],
            true,
        ),
        (
            "torus252k",
            torus(&TorusParams { nu: 720, nv: 350, ..Default::default() })?.mesh,
            &[300],
            false,
        ),
    ];
    for (label, mesh, ks, with_peer) in cases {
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
                    "ours one thread, best of {repeat}, {} pairs, our max_relres {:.1e}, max backward error {:.1e}, orthogonality {:.1e}; {peer_note}; {}; floor (1 factorisation + {k} solves) {:.3} s; peak RSS {} MiB",
                    seq.info.values.len(),
                    seq.relres,
                    seq.info.residuals.iter().copied().fold(0.0, f64::max),
                    seq.info.orthogonality_error,
                    breakdown(&seq.info),
                    floor,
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

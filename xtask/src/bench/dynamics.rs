//! `cargo xtask bench dynamics`: the shell Hessian plus its 20 lowest vibration modes on a
//! 28k-vertex mesh (goal ≤ 3 s; the thesis needed about 46 s per keyframe), StVK on a 100k-tet
//! box (goal ≤ 5 s), each split into assembly and eigensolve; the StVK eigensolve against scipy
//! `eigsh` (`xtask/peers/eigsh_peer.py`) on the same K, M written as MatrixMarket.

use super::BenchRow;
use super::cpu::best_of;
use super::peer::{PeerEnv, run_json};
use super::spectral::breakdown;
use crate::fixtures::BoxError;
use dynamics::constraints::Subspace;
use dynamics::linear::{LinearOptions, linearise};
use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use dynamics::stvk::{Material, StvkParams};
use eigen::{EigenOptions, Mass, Shift, lowest_eigenpairs, relative_residuals};
use mesh_core::generate::{TetBoxParams, TorusParams, tet_box, torus};
use mesh_core::mtx::write_mtx;
use mesh_core::sparse::diagonal;
use std::path::Path;

const K: usize = 20;

fn case(
    label: &str,
    model: &MeshModel,
    with_peer: Option<&PeerEnv>,
    dir: &Path,
    rows: &mut Vec<BenchRow>,
) -> Result<(), BoxError> {
    let n = model.rest.len();
    let sub = Subspace::full(model.n_vertices(), 3)?;
    let opts = LinearOptions { k: K, ..Default::default() };
    eprintln!("bench dynamics: {label} ({n} dofs), rest Hessian + {K} modes");
    let (t, lin) = best_of(1, || linearise(model, &model.rest, &sub, &opts));
    let lin = lin?;
    let (th, h) = best_of(1, || model.potential.rest_hessian());
    let k = h?;
    let x = model
        .rest
        .iter()
        .enumerate()
        .map(|(i, v)| v + 1e-3 * ((i % 7) as f64 - 3.0))
        .collect::<Vec<_>>();
    let (tf, hf) = best_of(1, || model.potential.hessian(&x));
    hf?;
    let vals = &lin.eigenvalues;
    let vecs = faer::Mat::<f64>::from_fn(n, vals.len(), |i, j| lin.modes[j][i]);
    let rel = relative_residuals(&k, &Mass::Diagonal(&model.mass), vals, vecs.as_ref())
        .into_iter()
        .fold(0.0, f64::max);
    // The same eigenproblem on one thread, for the pinned comparison with scipy (one thread).
    let tr = eigen::diagonal_of(&k).iter().sum::<f64>() / model.mass.iter().sum::<f64>();
    let eig_opts = EigenOptions::default().with_shift(Shift::Below(-1e-8 * tr));
    let (_, two) = best_of(1, || lowest_eigenpairs(&k, Mass::Diagonal(&model.mass), K, &eig_opts));
    let two = two?;
    faer::set_global_parallelism(faer::Par::Seq);
    let (t1, one) = best_of(1, || lowest_eigenpairs(&k, Mass::Diagonal(&model.mass), K, &eig_opts));
    faer::set_global_parallelism(faer::Par::rayon(0));
    let one = one?;
    let mut peer_s = None;
    let mut peer_note = "peer not run: pass --peer (creates target/peer-venv)".to_string();
    if let Some(e) = with_peer {
        let kf = dir.join(format!("{label}_K.mtx"));
        let mf = dir.join(format!("{label}_M.mtx"));
        write_mtx(&kf, &k)?;
        write_mtx(&mf, &diagonal(&model.mass)?)?;
        eprintln!("bench dynamics: {label}, scipy eigsh (one thread)");
        let ks = K.to_string();
        // The same shift as ours, σ = −1e-8 tr K / tr M ("--sigma=…": the value is negative).
        let sigma = format!("--sigma={:e}", -1e-8 * tr);
        let args = [kf.as_os_str(), mf.as_os_str(), "--k".as_ref(), ks.as_ref(), sigma.as_ref()];
        match run_json(e, "eigsh_peer.py", &args) {
            Ok(j) => {
                peer_s = j.get("seconds").and_then(serde_json::Value::as_f64);
                let r = j.get("max_relres").and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN);
                peer_note = format!("scipy eigsh {sigma}, max_relres {r:.1e}");
            }
            Err(err) => peer_note = format!("peer failed: {err}"),
        }
    }
    rows.push(BenchRow {
        name: format!("{label}_hessian_and_modes"),
        value: t.wall,
        unit: "s".into(),
        peer: None,
        peer_value: None,
        ratio: None,
        notes: format!(
            "{n} dofs, {} modes, kernel {}; assembly (G + Lemma 1 rest Hessian) {:.3} s, eigensolve {:.3} s; our max_relres {rel:.1e}; rayon default threads; SIMD {}",
            vals.len(), lin.kernel_dim, lin.timing.assembly, lin.timing.eigensolve, super::cpu::simd_level()
        ),
    });
    rows.push(BenchRow {
        name: format!("{label}_rest_hessian"),
        value: th.wall,
        unit: "s".into(),
        peer: None,
        peer_value: None,
        ratio: None,
        notes: "Lemma 1 path (first-order duals), assembled sparse".into(),
    });
    rows.push(BenchRow {
        name: format!("{label}_full_hessian"),
        value: tf.wall,
        unit: "s".into(),
        peer: None,
        peer_value: None,
        ratio: None,
        notes: "exact second-order duals at a perturbed state".into(),
    });
    rows.push(BenchRow {
        name: format!("{label}_eigensolve_k{K}"),
        value: lin.timing.eigensolve,
        unit: "s".into(),
        peer: None,
        peer_value: None,
        ratio: None,
        notes: format!(
            "ours inside linearise: eigen with the rest shift σ = −1e-8 tr K/tr M and the inertia certificate, faer default threads ({} threads); a repeat outside linearise: {}",
            faer::get_global_parallelism().degree(),
            breakdown(&two)
        ),
    });
    rows.push(BenchRow {
        name: format!("{label}_eigensolve_k{K}_1t"),
        value: t1.wall,
        unit: "s".into(),
        peer: peer_s.map(|_| "scipy eigsh (1 thread)".into()),
        peer_value: peer_s,
        ratio: peer_s.map(|p| p / t1.wall),
        notes: format!(
            "ours on one thread (faer Par::Seq), same K, M and shift; {}; {peer_note}",
            breakdown(&one)
        ),
    });
    Ok(())
}

/// Run the dynamics benchmark.
pub fn run(dir: &Path, peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let env = PeerEnv::get(peer)?;
    let mut rows = Vec::new();
    let t = torus(&TorusParams { nu: 200, nv: 140, ..Default::default() })?.mesh;
    let shell = MeshModel::shell(&t, &ShellParams::default(), 9.81)?;
    case("shell_torus28k", &shell, None, dir, &mut rows)?;
    let b = tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [26, 26, 25] })?.mesh;
    let p = StvkParams { material: Material::Young { young: 1000.0, poisson: 0.3 }, density: 1.0 };
    let solid = MeshModel::stvk(&b, &p, 9.81)?;
    case("stvk_box101k", &solid, env.as_ref(), dir, &mut rows)?;
    Ok(rows)
}

//! The `cmc` benchmark: the stability index of a 250k-vertex catenoid piece by LDLᵀ inertia
//! (issue goal: under 2 s), against the thesis's method, a dense full spectrum, measured with
//! scipy/LAPACK (`xtask/peers/dense_eigh_peer.py`, one thread, eigenvalues only) and with our own
//! dense path at the sizes where it fits, and extrapolated to 250k by its O(n³) law from the
//! largest measured size.

use super::BenchRow;
use super::cpu::best_of;
use super::peer::{PeerEnv, run_json};
use crate::fixtures::BoxError;
use cmc::{IndexOptions, JACOBI_T, Method, Normals, jacobi_operator, stability_index};
use mesh_core::curvature::NormalWeighting;
use mesh_core::generate::{CatenoidParams, catenoid};
use mesh_core::mtx::write_mtx;
use mesh_core::sparse::diagonal;
use std::ffi::OsStr;
use std::path::Path;

/// The 250k piece: |u| < 1.5 (index 1), 354 rings of 708 vertices = 250,632 vertices.
const BIG: (usize, usize) = (353, 708);
/// Dense sizes: (nu, nv) of catenoid pieces with about 500, 1000, 2000 and 4000 unknowns.
const DENSE: [(usize, usize); 4] = [(15, 32), (22, 46), (31, 64), (44, 90)];

fn piece(nu: usize, nv: usize) -> Result<cmc::JacobiOperator, BoxError> {
    let g = catenoid(&CatenoidParams { nu, nv, ..CatenoidParams::symmetric(1.5) })?;
    Ok(jacobi_operator(&g.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T)?)
}

fn row(name: String, value: f64, peer: Option<(String, f64)>, notes: String) -> BenchRow {
    BenchRow {
        name,
        value,
        unit: "s".into(),
        ratio: peer.as_ref().map(|p| p.1 / value),
        peer_value: peer.as_ref().map(|p| p.1),
        peer: peer.map(|p| p.0),
        notes,
    }
}

/// Run the benchmark; `peer` also runs scipy.
pub fn run(dir: &Path, peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let env = PeerEnv::get(peer)?;
    let mut rows = Vec::new();
    let opts = IndexOptions { vectors: false, ..Default::default() };

    eprintln!("bench cmc: catenoid |u| < 1.5, {} × {} grid", BIG.0 + 1, BIG.1);
    let g = catenoid(&CatenoidParams { nu: BIG.0, nv: BIG.1, ..CatenoidParams::symmetric(1.5) })?;
    let nverts = g.mesh.n_vertices();
    let (ta, op) = best_of(3, || {
        jacobi_operator(&g.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T)
    });
    let op = op?;
    let (ti, count) = best_of(3, || stability_index(&op, Method::Inertia, &opts));
    let count = count?;
    let inertia = ta.wall + ti.wall;
    rows.push(row(
        format!("cmc/catenoid{}k/assemble", nverts / 1000),
        ta.wall,
        None,
        format!("B = 2S − A on {} interior of {nverts} vertices, best of 3", op.n()),
    ));
    rows.push(row(
        format!("cmc/catenoid{}k/index-inertia", nverts / 1000),
        ti.wall,
        None,
        format!(
            "two LDLᵀ of B ∓ εM with accuracy checks, best of 3; index {} nullity {} (expected 1, 0); with assembly {inertia:.3} s; goal < 2 s: {}",
            count.index,
            count.nullity,
            if inertia < 2.0 { "met" } else { "not met" }
        ),
    ));
    let (te, ecount) = best_of(1, || stability_index(&op, Method::Eigen, &opts));
    let ecount = ecount?;
    let lowest = ecount.lowest_eigenvalues.clone().unwrap_or_default();
    rows.push(row(
        format!("cmc/catenoid{}k/index-eigen", nverts / 1000),
        te.wall,
        None,
        format!(
            "shift-and-invert Lanczos (block 4, shift doubled from −4π/area), certified by an inertia count; index {} nullity {}, the lowest {} eigenvalues {:.4}…{:.4}; goal (issue 20) ≤ 1.5 s: {}",
            ecount.index,
            ecount.nullity,
            lowest.len(),
            lowest.first().copied().unwrap_or(f64::NAN),
            lowest.last().copied().unwrap_or(f64::NAN),
            if te.wall <= 1.5 { "met" } else { "not met" }
        ),
    ));

    // The thesis's method at sizes where it fits.
    let mut last_peer: Option<(usize, f64)> = None;
    let mut last_ours: Option<(usize, f64)> = None;
    for (nu, nv) in DENSE {
        let op = piece(nu, nv)?;
        let n = op.n();
        let (td, d) = best_of(1, || stability_index(&op, Method::Dense, &opts));
        let d = d?;
        last_ours = Some((n, td.wall));
        let mut peer_value = None;
        if let Some(env) = &env {
            let kf = dir.join(format!("cmc_dense{n}_B.mtx"));
            let mf = dir.join(format!("cmc_dense{n}_M.mtx"));
            write_mtx(&kf, &op.b)?;
            write_mtx(&mf, &diagonal(&op.mass)?)?;
            let eps = format!("{}", d.epsilon);
            let args: Vec<&OsStr> =
                vec![kf.as_os_str(), mf.as_os_str(), OsStr::new("--eps"), OsStr::new(&eps)];
            let j = run_json(env, "dense_eigh_peer.py", &args)?;
            let secs = j["seconds"].as_f64().ok_or("peer gave no seconds")?;
            if j["index"].as_u64() != Some(d.index as u64) {
                return Err(format!(
                    "scipy eigh counts index {} at n = {n}, we count {}",
                    j["index"], d.index
                )
                .into());
            }
            last_peer = Some((n, secs));
            peer_value = Some(("scipy.linalg.eigh (eigenvalues only)".to_string(), secs));
        }
        rows.push(row(
            format!("cmc/dense-n{n}"),
            td.wall,
            peer_value,
            format!("our dense full spectrum (faer, with vectors) vs LAPACK; index {}", d.index),
        ));
    }
    let big_n = op.n() as f64;
    if let Some((n, t)) = last_ours {
        let extrapolated = t * (big_n / n as f64).powi(3);
        rows.push(row(
            format!("cmc/dense-extrapolated-{}k", op.n() / 1000),
            inertia,
            Some(("our dense, O(n³) from n = ".to_string() + &n.to_string(), extrapolated)),
            format!(
                "ours: assembly + inertia at n = {}; peer: {t:.3} s × ({}/{n})³",
                op.n(),
                op.n()
            ),
        ));
    }
    if let Some((n, t)) = last_peer {
        let extrapolated = t * (big_n / n as f64).powi(3);
        rows.push(row(
            format!("cmc/thesis-method-extrapolated-{}k", op.n() / 1000),
            inertia,
            Some(("scipy.linalg.eigh, O(n³) from n = ".to_string() + &n.to_string(), extrapolated)),
            format!("ours: assembly + inertia; peer: {t:.3} s × ({}/{n})³ (memory alone would be {:.0} GB)", op.n(), big_n * big_n * 8.0 / 1e9),
        ));
    } else {
        eprintln!("bench cmc: run with --peer for the LAPACK rows");
    }
    Ok(rows)
}

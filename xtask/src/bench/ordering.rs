//! `cargo xtask bench ordering`: the fill-reducing orderings of `eigen::factor`
//! (faer's AMD against our nested dissection) on the four matrices the other benchmarks factor:
//! the StVK box and the discrete shell of `bench dynamics`, the 41k icosphere and 252k torus
//! cotan Laplacians of `bench spectral`. Per ordering: the symbolic analysis, the stored factor
//! entries (exact), one numeric LLᵀ of `K − σM` and one solve with 8 right-hand sides, all on one
//! thread, in the same run, so the ND row's ratio is AMD time / ND time.

use super::BenchRow;
use super::cpu::best_of;
use crate::fixtures::BoxError;
use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use dynamics::stvk::{Material, StvkParams};
use eigen::ordering::Ordering;
use eigen::{Analysis, Factor, Mass, diagonal_of, shifted};
use mesh_core::generate::{IcosphereParams, TetBoxParams, TorusParams, icosphere, tet_box, torus};
use mesh_core::mass::lumped_mass;
use mesh_core::sparse::SparseMatrix;
use mesh_core::stiffness::cotan_stiffness;
use std::path::Path;

struct Measured {
    analysis: f64,
    entries: usize,
    factor: f64,
    solve: f64,
    /// Whether the analysis has a top split (`Analysis::has_split`), whichever was measured.
    splits: bool,
}

/// Whole-matrix factorisations (`split = false`: the ordering alone) or, for nested
/// dissection, the split factorisation where the analysis has one.
fn measure(a: &SparseMatrix, ordering: Ordering, split: bool) -> Result<Measured, BoxError> {
    // The whole-matrix analysis is deferred beside a split (to the split factorisation's idle
    // thread); it is forced here so that the analysis time includes it, as it did when it ran
    // beside the split's.
    let (ta, an) = best_of(1, || {
        Analysis::with_ordering(a, ordering).and_then(|an| an.factor_entries().map(|_| an))
    });
    let an = an?;
    let splits = an.has_split();
    let an = if split { an } else { an.without_split() };
    let (tf, f) = best_of(1, || Factor::cholesky_analysed(a, &an));
    let f = f?.ok_or("K − σM is not positive definite")?;
    let mut x = faer::Mat::<f64>::from_fn(a.nrows(), 8, |i, j| ((i * 31 + j * 17) % 97) as f64);
    let (ts, ()) = best_of(3, || f.solve_in_place(x.as_mut()));
    Ok(Measured {
        analysis: ta.wall,
        entries: an.factor_entries()?,
        factor: tf.wall,
        solve: ts.wall,
        splits,
    })
}

/// `K − σM` with σ = −10⁻⁸ tr K / tr M (positive definite for these PSD `K`).
fn shifted_operator(k: &SparseMatrix, m: &[f64]) -> Result<SparseMatrix, BoxError> {
    let tr = diagonal_of(k).iter().sum::<f64>() / m.iter().sum::<f64>();
    Ok(shifted(k, &Mass::Diagonal(m), -1e-8 * tr)?)
}

/// Run the benchmark.
pub fn run(_dir: &Path, _peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let mut cases: Vec<(&str, SparseMatrix)> = Vec::new();
    let b = tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [26, 26, 25] })?.mesh;
    let p = StvkParams { material: Material::Young { young: 1000.0, poisson: 0.3 }, density: 1.0 };
    let solid = MeshModel::stvk(&b, &p, 9.81)?;
    cases.push(("stvk_box101k", shifted_operator(&solid.potential.rest_hessian()?, &solid.mass)?));
    let t = torus(&TorusParams { nu: 200, nv: 140, ..Default::default() })?.mesh;
    let shell = MeshModel::shell(&t, &ShellParams::default(), 9.81)?;
    cases
        .push(("shell_torus28k", shifted_operator(&shell.potential.rest_hessian()?, &shell.mass)?));
    let ico = icosphere(&IcosphereParams { subdivisions: 6, radius: 1.0 })?.mesh;
    cases.push(("icosphere6", shifted_operator(&cotan_stiffness(&ico)?, &lumped_mass(&ico))?));
    let big = torus(&TorusParams { nu: 720, nv: 350, ..Default::default() })?.mesh;
    cases.push(("torus252k", shifted_operator(&cotan_stiffness(&big)?, &lumped_mass(&big))?));

    faer::set_global_parallelism(faer::Par::Seq);
    let mut rows = Vec::new();
    let mut splits = Vec::with_capacity(cases.len());
    for (label, a) in &cases {
        eprintln!("bench ordering: {label} ({} unknowns)", a.nrows());
        let amd = measure(a, Ordering::Amd, false)?;
        let nd = measure(a, Ordering::NestedDissection, false)?;
        splits.push(nd.splits);
        let note = |m: &Measured| {
            format!(
                "{} unknowns; factor entries {} ; analysis {:.3} s; 8-rhs solve {:.4} s; one thread",
                a.nrows(),
                m.entries,
                m.analysis,
                m.solve
            )
        };
        rows.push(BenchRow {
            name: format!("ordering_{label}_amd_llt"),
            value: amd.factor,
            unit: "s".into(),
            peer: None,
            peer_value: None,
            ratio: None,
            notes: format!("numeric LLᵀ with faer's AMD; {}", note(&amd)),
        });
        rows.push(BenchRow {
            name: format!("ordering_{label}_nd_llt"),
            value: nd.factor,
            unit: "s".into(),
            peer: Some("faer AMD ordering (same run)".into()),
            peer_value: Some(amd.factor),
            ratio: Some(amd.factor / nd.factor),
            notes: format!(
                "numeric LLᵀ with nested dissection; {}; entries ND/AMD {:.3}, solve AMD/ND {:.2}",
                note(&nd),
                nd.entries as f64 / amd.entries as f64,
                amd.solve / nd.solve
            ),
        });
    }
    // The split factorisation (where the analysis has one) on two threads against the whole
    // nested-dissection factor on two threads, same run.
    faer::set_global_parallelism(faer::Par::rayon(0));
    for ((label, a), _) in cases.iter().zip(&splits).filter(|(_, s)| **s) {
        eprintln!("bench ordering: {label}, split against whole, two threads");
        let whole = measure(a, Ordering::NestedDissection, false)?;
        let split = measure(a, Ordering::NestedDissection, true)?;
        rows.push(BenchRow {
            name: format!("ordering_{label}_nd_split_llt_mt"),
            value: split.factor,
            unit: "s".into(),
            peer: Some("whole nested-dissection factor, two threads (same run)".into()),
            peer_value: Some(whole.factor),
            ratio: Some(whole.factor / split.factor),
            notes: format!(
                "numeric LLᵀ split at the top separator, halves side by side; analysis {:.3} s (whole {:.3} s); 8-rhs solve {:.4} s (whole {:.4} s); two threads",
                split.analysis, whole.analysis, split.solve, whole.solve
            ),
        });
    }
    Ok(rows)
}

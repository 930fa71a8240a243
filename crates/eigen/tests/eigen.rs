//! Eigensolver against exact discrete spectra and the dense path.

use eigen::sparse::{SparseMatrix, from_triplets};
use eigen::{EigenOptions, Mass, Method, lowest_eigenpairs};
use faer::sparse::Triplet;
use std::f64::consts::PI;

/// 5-point Dirichlet Laplacian on the (N−1)² interior of the unit square grid (h = 1/N), as the
/// cotan stiffness of the regular split plate (docs/oracles.md §1), with lumped mass h².
fn grid(nn: usize) -> (SparseMatrix, Vec<f64>) {
    let m = nn - 1;
    let id = |i: usize, j: usize| i + j * m;
    let mut t = Vec::new();
    for j in 0..m {
        for i in 0..m {
            t.push(Triplet::new(id(i, j), id(i, j), 4.0));
            if i + 1 < m {
                t.push(Triplet::new(id(i, j), id(i + 1, j), -1.0));
                t.push(Triplet::new(id(i + 1, j), id(i, j), -1.0));
            }
            if j + 1 < m {
                t.push(Triplet::new(id(i, j), id(i, j + 1), -1.0));
                t.push(Triplet::new(id(i, j + 1), id(i, j), -1.0));
            }
        }
    }
    let h = 1.0 / nn as f64;
    (from_triplets(m * m, m * m, &t).unwrap(), vec![h * h; m * m])
}

/// The grid of [`grid`] with `K − shift·M`.
fn shifted_grid(nn: usize, shift: f64) -> (SparseMatrix, Vec<f64>) {
    let (k, m) = grid(nn);
    let t: Vec<_> =
        eigen::sparse::to_triplets(&k)
            .into_iter()
            .map(|x| {
                if x.row == x.col {
                    Triplet::new(x.row, x.col, x.val - shift * m[x.row])
                } else {
                    x
                }
            })
            .collect();
    (from_triplets(k.nrows(), k.ncols(), &t).unwrap(), m)
}

fn exact_grid(nn: usize, k: usize) -> Vec<f64> {
    let h = 1.0 / nn as f64;
    let mut v = Vec::new();
    for a in 1..nn {
        for b in 1..nn {
            let s = |q: usize| (q as f64 * PI * h / 2.0).sin().powi(2);
            v.push(4.0 / (h * h) * (s(a) + s(b)));
        }
    }
    v.sort_by(f64::total_cmp);
    v.truncate(k);
    v
}

#[test]
fn lanczos_matches_exact_plate_spectrum() {
    let nn = 41;
    let (k, m) = grid(nn);
    let opts = EigenOptions::default().with_method(Method::Lanczos);
    let info = lowest_eigenpairs(&k, Mass::Diagonal(&m), 20, &opts).unwrap();
    let exact = exact_grid(nn, info.values.len());
    for (i, (a, b)) in info.values.iter().zip(&exact).enumerate() {
        // docs/oracles.md §1: exact discrete values, relative agreement ~1e-10 expected.
        assert!(((a - b) / b).abs() < 1e-10, "pair {i}: {a} vs {b}");
    }
    assert!(info.residuals.iter().all(|&r| r < 1e-12), "{:?}", info.residuals);
    assert!(info.orthogonality_error < 1e-10, "{}", info.orthogonality_error);
    let (tau, count) = info.stats.inertia.unwrap();
    assert_eq!(count, info.values.len(), "inertia at {tau}");
    // k = 20 cuts the pair (m,n) = (3,4)/(4,3)? whole clusters are returned.
    assert!(info.values.len() >= 20);
}

#[test]
fn lanczos_agrees_with_dense_as_a_multiset() {
    let nn = 30;
    let (k, m) = grid(nn);
    let dense = lowest_eigenpairs(
        &k,
        Mass::Diagonal(&m),
        40,
        &EigenOptions::default().with_method(Method::Dense),
    )
    .unwrap();
    let lan = lowest_eigenpairs(
        &k,
        Mass::Diagonal(&m),
        40,
        &EigenOptions::default().with_method(Method::Lanczos),
    )
    .unwrap();
    assert_eq!(dense.values.len(), lan.values.len());
    for (a, b) in dense.values.iter().zip(&lan.values) {
        assert!((a - b).abs() < 1e-9 * a.abs(), "{a} vs {b}");
    }
    // Same sign convention on simple eigenvalues: compare the first vector.
    let d0 = dense.vectors.col(0);
    let l0 = lan.vectors.col(0);
    let diff: f64 = (0..d0.nrows()).map(|i| (d0[i] - l0[i]).abs()).fold(0.0, f64::max);
    assert!(diff < 1e-8, "{diff}");
}

#[test]
fn kernel_of_free_problem_is_found() {
    // Free (Neumann) path graph Laplacian ⊕ itself: a two-component problem has a 2-dim kernel.
    let n = 900;
    let mut t = Vec::new();
    for c in 0..2 {
        let o = c * n;
        for i in 0..n - 1 {
            t.push(Triplet::new(o + i, o + i, 1.0));
            t.push(Triplet::new(o + i + 1, o + i + 1, 1.0));
            t.push(Triplet::new(o + i, o + i + 1, -1.0));
            t.push(Triplet::new(o + i + 1, o + i, -1.0));
        }
    }
    let k = from_triplets(2 * n, 2 * n, &t).unwrap();
    let m = vec![1.0; 2 * n];
    let info = lowest_eigenpairs(
        &k,
        Mass::Diagonal(&m),
        4,
        &EigenOptions::default().with_method(Method::Lanczos),
    )
    .unwrap();
    assert!(info.values[0].abs() < 1e-10 && info.values[1].abs() < 1e-10, "{:?}", info.values);
    assert!(info.values[2] > 1e-6);
    assert!(info.shift < 0.0);
}

#[test]
fn indefinite_matrix_gets_a_shift_below_the_spectrum() {
    // K − 60 M: eigenvalues shift down by 60, so the lowest are negative.
    let (ks, m) = shifted_grid(40, 60.0);
    let info = lowest_eigenpairs(
        &ks,
        Mass::Diagonal(&m),
        6,
        &EigenOptions::default().with_method(Method::Lanczos),
    )
    .unwrap();
    let exact = exact_grid(40, info.values.len());
    for (a, b) in info.values.iter().zip(&exact) {
        assert!((a - (b - 60.0)).abs() < 1e-9 * b, "{a} vs {}", b - 60.0);
    }
    assert!(info.values[0] < 0.0);
}

#[test]
fn the_doubling_shift_search_stops_at_the_first_shift_below_the_spectrum() {
    use eigen::{Error, Shift};
    // K − 60 M: λ_min = 2·(4/h²) sin²(π/80) − 60 ≈ −40.3, so −1, −2, …, −32 fail and −64 is
    // the first shift below the spectrum.
    let (ks, m) = shifted_grid(40, 60.0);
    let opts = EigenOptions::default().with_method(Method::Lanczos);
    let info = lowest_eigenpairs(
        &ks,
        Mass::Diagonal(&m),
        6,
        &opts.clone().with_shift(Shift::Doubling(-1.0)),
    )
    .unwrap();
    assert_eq!(info.shift, -64.0);
    assert_eq!(info.stats.factorizations, 7);
    let exact = exact_grid(40, info.values.len());
    for (a, b) in info.values.iter().zip(&exact) {
        // The same accuracy as from the automatic shift (the test above).
        assert!((a - (b - 60.0)).abs() < 1e-9 * b, "{a} vs {}", b - 60.0);
    }
    for bad in [0.0, 1.0, f64::NAN, f64::NEG_INFINITY] {
        let r = lowest_eigenpairs(
            &ks,
            Mass::Diagonal(&m),
            6,
            &opts.clone().with_shift(Shift::Doubling(bad)),
        );
        assert!(
            matches!(r, Err(Error::InvalidParameter { name: "shift", .. })),
            "σ₀ = {bad}: {r:?}"
        );
    }
}

#[test]
fn bad_requests_are_typed_errors() {
    let (k, m) = grid(10);
    let n = m.len();
    assert!(matches!(
        lowest_eigenpairs(&k, Mass::Diagonal(&m), n + 1, &EigenOptions::default()),
        Err(eigen::Error::TooManyPairs { .. })
    ));
    let lanczos = EigenOptions::default().with_method(Method::Lanczos);
    assert!(matches!(
        lowest_eigenpairs(&k, Mass::Diagonal(&m), n, &lanczos),
        Err(eigen::Error::TooManyPairs { .. })
    ));
    // The dense path gives the whole spectrum.
    let all = lowest_eigenpairs(&k, Mass::Diagonal(&m), n, &EigenOptions::default()).unwrap();
    assert_eq!(all.values.len(), n);
    let mut bad = m.clone();
    bad[3] = 0.0;
    assert!(matches!(
        lowest_eigenpairs(&k, Mass::Diagonal(&bad), 3, &EigenOptions::default()),
        Err(eigen::Error::SingularMass { row: 3, .. })
    ));
}

#[test]
fn spectrum_slicing_matches_exact_and_single_run() {
    let nn = 45;
    let (k, m) = grid(nn);
    let sliced = EigenOptions::default().with_method(Method::Lanczos).with_slice(30);
    let info = lowest_eigenpairs(&k, Mass::Diagonal(&m), 120, &sliced).unwrap();
    let exact = exact_grid(nn, info.values.len());
    assert!(info.values.len() >= 120);
    for (i, (a, b)) in info.values.iter().zip(&exact).enumerate() {
        // docs/oracles.md §1, as above; slices are certified by inertia, so no pair may be missing.
        assert!(((a - b) / b).abs() < 1e-10, "pair {i}: {a} vs {b}");
    }
    assert!(info.residuals.iter().all(|&r| r < 1e-12), "{:?}", info.residuals);
    // Eigenvectors from different slices are M-orthogonal (distinct eigenvalues).
    assert!(info.orthogonality_error < 1e-8, "{}", info.orthogonality_error);
    assert!(info.stats.factorizations >= 3);
}

#[test]
fn two_threads_give_the_same_bits_and_valid_certificates() {
    // The concurrent count runs only with at least two faer threads; the answer must not change.
    // 91² = 8281 unknowns (`grid(nn)` has (nn − 1)²): above the 8192 rows at which
    // Gram–Schmidt splits over two threads.
    let nn = 92;
    let (k, m) = grid(nn);
    let opts = EigenOptions::default().with_method(Method::Lanczos);
    faer::set_global_parallelism(faer::Par::Seq);
    let seq = lowest_eigenpairs(&k, Mass::Diagonal(&m), 40, &opts);
    faer::set_global_parallelism(faer::Par::rayon(2));
    let two = lowest_eigenpairs(&k, Mass::Diagonal(&m), 40, &opts);
    faer::set_global_parallelism(faer::Par::rayon(0));
    let (seq, two) = (seq.unwrap(), two.unwrap());
    assert!(!seq.stats.certify_concurrent);
    assert!(two.stats.certify_concurrent, "the Ritz values settle before convergence");
    let exact = exact_grid(nn, seq.values.len() + 1);
    for info in [&seq, &two] {
        let (tau, count) = info.stats.inertia.unwrap();
        // Sylvester: the count is the number of exact eigenvalues below τ, and it covers every
        // returned value.
        assert_eq!(count, exact.iter().filter(|&&l| l < tau).count(), "τ = {tau}");
        assert!(count >= info.values.len() && *info.values.last().unwrap() < tau);
    }
    // Results do not depend on the thread count: the same bits.
    let bits = |i: &eigen::EigenInfo| -> Vec<u64> {
        let v = &i.vectors;
        let vals = i.values.iter().map(|x| x.to_bits());
        vals.chain((0..v.ncols()).flat_map(|j| (0..v.nrows()).map(move |r| v[(r, j)].to_bits())))
            .collect()
    };
    assert_eq!(seq.values.len(), two.values.len());
    assert!(bits(&seq) == bits(&two), "values or vectors differ between one and two threads");
    // The dense path too (a 30-grid, interior 29² = 841 unknowns, the full spectrum).
    let (kd, md) = grid(30);
    let dense = EigenOptions::default().with_method(Method::Dense);
    faer::set_global_parallelism(faer::Par::Seq);
    let seq = lowest_eigenpairs(&kd, Mass::Diagonal(&md), 841, &dense).unwrap();
    faer::set_global_parallelism(faer::Par::rayon(2));
    let two = lowest_eigenpairs(&kd, Mass::Diagonal(&md), 841, &dense).unwrap();
    faer::set_global_parallelism(faer::Par::rayon(0));
    assert!(bits(&seq) == bits(&two), "the dense path differs between one and two threads");
}

#[test]
fn a_small_user_set_space_still_converges() {
    // A Ritz space well below 2k′ (spare space smaller than the wanted set) keeps a third of it
    // at restarts (keeping a sixth stalled on the 41k icosphere: 43 restarts for 100 pairs in a
    // space of 168). Here 44 wanted pairs in a space of 72.
    let nn = 61;
    let (k, m) = grid(nn);
    let opts = EigenOptions::default().with_method(Method::Lanczos).with_max_dim(72);
    let info = lowest_eigenpairs(&k, Mass::Diagonal(&m), 40, &opts).unwrap();
    let exact = exact_grid(nn, info.values.len());
    for (a, b) in info.values.iter().zip(&exact) {
        // docs/oracles.md §1: exact discrete values, relative agreement ~1e-10 expected.
        assert!(((a - b) / b).abs() < 1e-10, "{a} vs {b}");
    }
    // Measured 19 restarts; the bound leaves room for rounding-level changes of the iteration.
    assert!(info.iterations < 40, "{} restarts", info.iterations);
}

/// A sparse (non-diagonal) SPD mass on the plate, 80 pairs by Lanczos against the dense path:
/// exercises the sparse-mass branch of the Gram–Schmidt (one `MW` product per pass) and the
/// grouped output checks (80 > 64 columns), whose orthogonality error must equal the maximum
/// over the full Gram matrix.
#[test]
fn sparse_mass_lanczos_matches_dense_and_reports_the_full_gram_error() {
    let nn = 30;
    let (k, lumped) = grid(nn);
    let m = nn - 1;
    let id = |i: usize, j: usize| i + j * m;
    let h2 = lumped[0];
    // h²(I + 0.1 × neighbours): at most 0.4 off the diagonal per row, so SPD.
    let mut t = Vec::new();
    for j in 0..m {
        for i in 0..m {
            t.push(Triplet::new(id(i, j), id(i, j), h2));
            if i + 1 < m {
                t.push(Triplet::new(id(i, j), id(i + 1, j), 0.1 * h2));
                t.push(Triplet::new(id(i + 1, j), id(i, j), 0.1 * h2));
            }
            if j + 1 < m {
                t.push(Triplet::new(id(i, j), id(i, j + 1), 0.1 * h2));
                t.push(Triplet::new(id(i, j + 1), id(i, j), 0.1 * h2));
            }
        }
    }
    let ms = from_triplets(m * m, m * m, &t).unwrap();
    let run = |method| {
        let opts = EigenOptions::default().with_method(method);
        lowest_eigenpairs(&k, Mass::Sparse(&ms), 80, &opts).unwrap()
    };
    let (dense, lan) = (run(Method::Dense), run(Method::Lanczos));
    assert_eq!(dense.values.len(), lan.values.len());
    // Both are converged to backward errors near 1e-15 (checked below); 1e-9 relative leaves
    // room for the plate's clustered pairs, as in `lanczos_agrees_with_dense_as_a_multiset`.
    for (a, b) in dense.values.iter().zip(&lan.values) {
        assert!((a - b).abs() < 1e-9 * a.abs(), "{a} vs {b}");
    }
    assert!(lan.residuals.iter().all(|&r| r < 1e-12), "{:?}", lan.residuals);
    let phi = lan.vectors.as_ref();
    let mut mphi = faer::Mat::<f64>::zeros(phi.nrows(), phi.ncols());
    eigen::sparse_apply(&ms, phi, mphi.as_mut());
    let g = phi.transpose() * &mphi;
    let mut full = 0.0f64;
    for j in 0..g.ncols() {
        for i in 0..g.nrows() {
            full = full.max((g[(i, j)] - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    // The reported value is the maximum over the upper triangle; G is symmetric up to the
    // rounding of its 841-term sums (about 1e-14 here), so the two agree to that.
    assert!(
        (lan.orthogonality_error - full).abs() < 1e-13,
        "{} vs {full}",
        lan.orthogonality_error
    );
    assert!(full < 1e-12, "{full}");
}

#[test]
fn an_analysis_cache_gives_the_same_bits_and_follows_the_pattern() {
    use eigen::AnalysisCache;
    use std::sync::Arc;
    let (k, m) = grid(24);
    let plain = lowest_eigenpairs(&k, Mass::Diagonal(&m), 6, &EigenOptions::default()).unwrap();
    let cache = Arc::new(AnalysisCache::new());
    let opts = EigenOptions::default().with_analysis_cache(Arc::clone(&cache));
    // The first solve fills the cache, the second (a scaled matrix: same pattern) reuses it.
    let first = lowest_eigenpairs(&k, Mass::Diagonal(&m), 6, &opts).unwrap();
    let k2 = from_triplets(
        k.nrows(),
        k.ncols(),
        &eigen::sparse::to_triplets(&k)
            .iter()
            .map(|t| Triplet::new(t.row, t.col, 2.0 * t.val))
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let second = lowest_eigenpairs(&k2, Mass::Diagonal(&m), 6, &opts).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&first.values), bits(&plain.values), "the cache changes nothing");
    let doubled: Vec<f64> = plain.values.iter().map(|l| 2.0 * l).collect();
    for (a, b) in second.values.iter().zip(&doubled) {
        // 2K has eigenvalues 2λ: rounding of the solve, tol 3e-13 relative.
        assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
    }
    // Another pattern (a larger grid) gets its own analysis, not the remembered one.
    let (k3, m3) = grid(20);
    let other = lowest_eigenpairs(&k3, Mass::Diagonal(&m3), 4, &opts).unwrap();
    let exact = exact_grid(20, 4);
    for (a, b) in other.values.iter().zip(&exact) {
        assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
    }
}

//! Nested dissection: permutation validity on random patterns, supervariable compression, and
//! fill against AMD on 3-D grids (the case it exists for).

use super::supervariables::{Graph, compress, structurally_symmetric};
use super::*;
use crate::Analysis;
use crate::sparse::{SparseMatrix, from_triplets};
use faer::sparse::Triplet;
use proptest::prelude::*;

/// The symmetric matrix with pattern `edges` (both triangles), `block × block` dense blocks
/// per node (the `block` dofs of an FEM vertex) and a dominant diagonal, so it is SPD.
fn matrix(n: usize, edges: &[(usize, usize)], block: usize) -> SparseMatrix {
    let mut t = Vec::new();
    let mut deg = vec![0usize; n];
    for &(a, b) in edges {
        if a != b {
            deg[a] += 1;
            deg[b] += 1;
        }
    }
    for (v, &dv) in deg.iter().enumerate() {
        for p in 0..block {
            for q in 0..block {
                let d = if p == q { (2 * block * (dv + 1)) as f64 } else { 0.5 };
                t.push(Triplet::new(block * v + p, block * v + q, d));
            }
        }
    }
    for &(a, b) in edges {
        if a == b {
            continue;
        }
        for p in 0..block {
            for q in 0..block {
                t.push(Triplet::new(block * a + p, block * b + q, -1.0));
                t.push(Triplet::new(block * b + q, block * a + p, -1.0));
            }
        }
    }
    from_triplets(block * n, block * n, &t).unwrap()
}

/// The 7-point grid graph on `g³` nodes.
fn grid3(g: usize) -> (usize, Vec<(usize, usize)>) {
    let id = |i: usize, j: usize, k: usize| i + g * (j + g * k);
    let mut e = Vec::new();
    for k in 0..g {
        for j in 0..g {
            for i in 0..g {
                if i + 1 < g {
                    e.push((id(i, j, k), id(i + 1, j, k)));
                }
                if j + 1 < g {
                    e.push((id(i, j, k), id(i, j + 1, k)));
                }
                if k + 1 < g {
                    e.push((id(i, j, k), id(i, j, k + 1)));
                }
            }
        }
    }
    (g * g * g, e)
}

fn is_permutation(p: &[usize], n: usize) -> bool {
    let mut s = p.to_vec();
    s.sort_unstable();
    s.len() == n && s.iter().enumerate().all(|(k, &v)| k == v)
}

/// `(AMD, nested dissection, Auto)` factor entries and Auto's choice.
fn fills(a: &SparseMatrix) -> (usize, usize, usize, Ordering) {
    let amd = Analysis::with_ordering(a, Ordering::Amd).unwrap();
    let nd = Analysis::with_ordering(a, Ordering::NestedDissection).unwrap();
    let auto = Analysis::new(a).unwrap();
    assert_eq!(amd.ordering(), Ordering::Amd);
    assert_eq!(nd.ordering(), Ordering::NestedDissection);
    let entries = |an: &Analysis| an.factor_entries().unwrap();
    (entries(&amd), entries(&nd), entries(&auto), auto.ordering())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random graphs up to 700 nodes (above `LEAF_WEIGHT`, so they are dissected), made of
    /// several components plus isolated nodes, with 1–3 dofs per node and only one triangle
    /// stored half the time: the order is a permutation, deterministic, and Auto's factor is
    /// never larger than AMD's.
    #[test]
    fn order_is_a_deterministic_permutation(
        n in 1usize..700,
        parts in 1usize..5,
        density in 1usize..6,
        block in 1usize..4,
        lower_only in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let mut s = seed | 1;
        let mut next = move || { s ^= s << 13; s ^= s >> 7; s ^= s << 17; s };
        // Nodes v with v % (parts + 1) == parts stay isolated; the others link within their
        // residue class (one component or more each).
        let cls = |v: usize| v % (parts + 1);
        let mut edges = Vec::new();
        for v in 0..n {
            if cls(v) == parts {
                continue;
            }
            for _ in 0..density {
                let u = (next() as usize) % n;
                if cls(u) == cls(v) && u != v {
                    edges.push((v.min(u), v.max(u)));
                }
            }
        }
        let a = matrix(n, &edges, block);
        let a = if lower_only {
            let t: Vec<_> = crate::sparse::to_triplets(&a).into_iter().filter(|t| t.row >= t.col).collect();
            from_triplets(a.nrows(), a.ncols(), &t).unwrap()
        } else { a };
        let p = nested_dissection(a.symbolic()).unwrap();
        prop_assert!(is_permutation(&p, block * n));
        prop_assert_eq!(&p, &nested_dissection(a.symbolic()).unwrap());
        let inv = inverse(&p);
        prop_assert!(p.iter().enumerate().all(|(k, &v)| inv[v] == k));
        let (amd, _, auto, _) = fills(&a);
        prop_assert!(auto <= amd);
    }
}

/// One triangle or both give the same graph; the symmetry shortcut fires only for both, and
/// rejects a pattern missing a single mirrored entry.
#[test]
fn graph_of_one_triangle_equals_graph_of_both() {
    let (n, e) = grid3(5);
    let full = matrix(n, &e, 2);
    let t = crate::sparse::to_triplets(&full);
    let lower: Vec<_> = t.iter().copied().filter(|t| t.row >= t.col).collect();
    let lower = from_triplets(full.nrows(), full.ncols(), &lower).unwrap();
    let (gf, gl) = (Graph::symmetric(full.symbolic()), Graph::symmetric(lower.symbolic()));
    assert!(
        (0..gf.len()).all(|v| gf.neighbours(v) == gl.neighbours(v) && !gf.neighbours(v).is_empty())
    );
    let sym = |a: &SparseMatrix| {
        let (mut col, mut row) = (vec![0], Vec::new());
        for j in 0..a.ncols() {
            row.extend(a.row_idx_of_col_raw(j).iter().filter(|&&i| i != j));
            col.push(row.len());
        }
        structurally_symmetric(&col, &row)
    };
    assert!(sym(&full));
    assert!(!sym(&lower));
    // Drop the single entry (0, 1) (row 0, column 1) of the full pattern.
    let missing: Vec<_> = t.iter().copied().filter(|t| (t.row, t.col) != (0, 1)).collect();
    assert!(!sym(&from_triplets(full.nrows(), full.ncols(), &missing).unwrap()));
}

#[test]
fn non_square_pattern_is_a_shape_error() {
    let a = from_triplets(3, 2, &[Triplet::new(0, 0, 1.0)]).unwrap();
    assert!(matches!(nested_dissection(a.symbolic()), Err(Error::Shape { got: 3, .. })));
}

#[test]
fn three_dofs_per_node_compress_to_the_node_graph() {
    let (n, e) = grid3(6);
    let a = matrix(n, &e, 3);
    let (cg, members) = compress(Graph::symmetric(a.symbolic()));
    assert_eq!(cg.len(), n);
    for (s, m) in members.iter().enumerate() {
        assert_eq!(m, &vec![3 * s, 3 * s + 1, 3 * s + 2]);
        assert_eq!(cg.weight[s], 3);
    }
    // The compressed graph is the grid graph itself.
    let plain = Graph::symmetric(matrix(n, &e, 1).symbolic());
    assert!((0..n).all(|v| cg.neighbours(v) == plain.neighbours(v)));
    // A path's interior nodes have distinct closed adjacencies: nothing merges.
    let path: Vec<_> = (0..9).map(|v| (v, v + 1)).collect();
    assert_eq!(compress(Graph::symmetric(matrix(10, &path, 1).symbolic())).0.len(), 10);
}

/// The 24³ 7-point grid (13 824 unknowns) and its 3-dof-per-node version (41 472): measured
/// factor entries AMD 2 587 047 / ND 1 697 515 (0.66×) and AMD 22 834 998 / ND 15 103 953
/// (0.66×). The bound 0.75 leaves room for tuning changes while still failing if ND stops
/// beating AMD clearly (the swapped permutation convention gave 7–40× AMD's fill on the four
/// matrices of the `Analysis` docs).
#[test]
fn nested_dissection_beats_amd_on_3d_grids() {
    let (n, e) = grid3(24);
    for block in [1, 3] {
        let a = matrix(n, &e, block);
        let (amd, nd, auto, won) = fills(&a);
        assert!((nd as f64) < 0.75 * amd as f64, "block {block}: AMD {amd}, ND {nd}");
        assert_eq!((auto, won), (nd, Ordering::NestedDissection), "block {block}");
    }
}

/// The top halves ordered side by side give the order of one thread (`dissect_halves`), on a
/// grid large enough to be bisected several levels deep, and its top split lists part 1, part
/// 2 and the separator with no edge between the parts.
#[test]
fn top_halves_side_by_side_give_the_one_thread_order() {
    let (n, e) = grid3(14);
    let a = matrix(n, &e, 3);
    let (one, split1) = nested_dissection_on(a.symbolic(), false).unwrap();
    let (two, split2) = nested_dissection_on(a.symbolic(), true).unwrap();
    assert_eq!(one, two);
    assert_eq!(split1, split2);
    let [n1, n2, ns] = split1.expect("the grid is bisected");
    assert_eq!(n1 + n2 + ns, a.nrows());
    assert!(is_permutation(&one, a.nrows()));
    let mut part = vec![0u8; a.nrows()];
    for (k, &v) in one.iter().enumerate() {
        part[v] = if k < n1 {
            1
        } else if k < n1 + n2 {
            2
        } else {
            3
        };
    }
    for j in 0..a.ncols() {
        for i in a.symbolic().row_idx_of_col(j) {
            assert!(part[i] * part[j] != 2, "edge ({i}, {j}) joins the two parts");
        }
    }
}

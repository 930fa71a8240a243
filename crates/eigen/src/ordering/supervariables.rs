//! The adjacency graph of a symmetric sparsity pattern and its supervariable compression:
//! nodes with identical closed adjacency `adj(v) ∪ {v}` (indistinguishable nodes, George & Liu
//! 1981, §5.3) merge into one node whose weight is their number.

use faer::sparse::SymbolicSparseColMatRef;

/// An undirected graph in compressed adjacency form with node weights.
pub(super) struct Graph {
    xadj: Vec<usize>,
    adj: Vec<usize>,
    /// Number of original unknowns each node stands for.
    pub(super) weight: Vec<usize>,
}

impl Graph {
    /// The graph of `pattern + patternᵀ` without self loops, unit weights, sorted neighbour
    /// lists.
    pub(super) fn symmetric(pattern: SymbolicSparseColMatRef<'_, usize>) -> Graph {
        let n = pattern.ncols();
        // The columns without their diagonal, each sorted (a copy; sorted input is not sorted
        // again).
        let mut col = vec![0usize; n + 1];
        let mut row = Vec::with_capacity(pattern.compute_nnz());
        for j in 0..n {
            let first = row.len();
            row.extend(pattern.row_idx_of_col_raw(j).iter().copied().filter(|&i| i != j));
            if !row[first..].is_sorted() {
                row[first..].sort_unstable();
            }
            col[j + 1] = row.len();
        }
        // A structurally symmetric pattern (every assembled stiffness) is its own graph.
        if structurally_symmetric(&col, &row) {
            return Graph { xadj: col, adj: row, weight: vec![1; n] };
        }
        // The transpose by counting sort: scanning the columns in order leaves its columns
        // sorted.
        let mut tcol = vec![0usize; n + 1];
        for &i in &row {
            tcol[i + 1] += 1;
        }
        for v in 0..n {
            tcol[v + 1] += tcol[v];
        }
        let mut fill = tcol[..n].to_vec();
        let mut trow = vec![0usize; row.len()];
        for j in 0..n {
            for &i in &row[col[j]..col[j + 1]] {
                trow[fill[i]] = j;
                fill[i] += 1;
            }
        }
        // Column v of A + Aᵀ: the sorted union of the two sorted lists.
        let mut xadj = Vec::with_capacity(n + 1);
        let mut adj = Vec::with_capacity(row.len());
        xadj.push(0);
        for v in 0..n {
            let (a, b) = (&row[col[v]..col[v + 1]], &trow[tcol[v]..tcol[v + 1]]);
            let (mut p, mut q) = (0, 0);
            let mut last = usize::MAX;
            while p < a.len() || q < b.len() {
                let x = if q == b.len() || (p < a.len() && a[p] <= b[q]) {
                    p += 1;
                    a[p - 1]
                } else {
                    q += 1;
                    b[q - 1]
                };
                if x != last {
                    adj.push(x);
                    last = x;
                }
            }
            xadj.push(adj.len());
        }
        Graph { xadj, adj, weight: vec![1; n] }
    }

    /// Number of nodes.
    pub(super) fn len(&self) -> usize {
        self.weight.len()
    }

    /// The sorted neighbours of `v`.
    pub(super) fn neighbours(&self, v: usize) -> &[usize] {
        &self.adj[self.xadj[v]..self.xadj[v + 1]]
    }

    /// Does `u` neighbour `v`?
    fn adjacent(&self, v: usize, u: usize) -> bool {
        self.neighbours(v).binary_search(&u).is_ok()
    }
}

/// Is the pattern with sorted, diagonal-free columns `row[col[j]..col[j + 1]]` symmetric?
/// Scanning the columns `j` in ascending order, the entries `(i, j)` with `i > j` must meet the
/// entries `(j, i)` of column `i` in that column's ascending order: one cursor per column, one
/// read per entry, no transpose.
pub(super) fn structurally_symmetric(col: &[usize], row: &[usize]) -> bool {
    let n = col.len() - 1;
    let mut cursor = col[..n].to_vec();
    for j in 0..n {
        for &i in row[col[j]..col[j + 1]].iter().filter(|&&i| i > j) {
            if cursor[i] >= col[i + 1] || row[cursor[i]] != j {
                return false;
            }
            cursor[i] += 1;
        }
    }
    // Every entry above the diagonal was met.
    (0..n).all(|i| cursor[i] == col[i] + row[col[i]..col[i + 1]].partition_point(|&r| r < i))
}

/// SplitMix64 finaliser: a fixed, well-mixed hash of a node index.
fn mix(x: usize) -> u64 {
    let mut z = (x as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `adj(v) ∪ {v} == adj(u) ∪ {u}` for adjacent `u ≠ v` of equal degree: the lists agree
/// once `u` is skipped in `adj(v)` and `v` in `adj(u)`.
fn same_closed(g: &Graph, v: usize, u: usize) -> bool {
    let a = g.neighbours(v).iter().filter(|&&x| x != u);
    let b = g.neighbours(u).iter().filter(|&&x| x != v);
    a.eq(b)
}

/// Merge indistinguishable nodes: the compressed graph (weights = group sizes, nodes numbered
/// by their smallest member) and each compressed node's members in ascending order. A graph
/// without indistinguishable nodes (a scalar Laplacian) is returned as it is.
pub(super) fn compress(g: Graph) -> (Graph, Vec<Vec<usize>>) {
    let n = g.len();
    // Sort key (degree, closed-adjacency hash, index): equal closed adjacency ⇒ equal key
    // prefix; ties keep the natural order, so the result does not depend on hash collisions.
    let mixed: Vec<u64> = (0..n).map(mix).collect();
    let hash: Vec<u64> = (0..n)
        .map(|v| g.neighbours(v).iter().fold(mixed[v], |h, &u| h.wrapping_add(mixed[u])))
        .collect();
    let deg = |v: usize| g.neighbours(v).len();
    let mut keyed: Vec<(usize, u64, usize)> = (0..n).map(|v| (deg(v), hash[v], v)).collect();
    keyed.sort_unstable();
    let by_key: Vec<usize> = keyed.into_iter().map(|k| k.2).collect();
    let mut rep: Vec<usize> = (0..n).collect();
    let mut k = 0;
    while k < n {
        let v0 = by_key[k];
        let mut e = k + 1;
        while e < n && deg(by_key[e]) == deg(v0) && hash[by_key[e]] == hash[v0] {
            e += 1;
        }
        // Within a run, members come in ascending index, so a group's first node is its
        // smallest member.
        for a in k..e {
            let v = by_key[a];
            if rep[v] != v {
                continue;
            }
            for &u in &by_key[a + 1..e] {
                if rep[u] == u && g.adjacent(v, u) && same_closed(&g, v, u) {
                    rep[u] = v;
                }
            }
        }
        k = e;
    }
    let mut id = vec![usize::MAX; n];
    let mut members: Vec<Vec<usize>> = Vec::new();
    for v in 0..n {
        if rep[v] == v {
            id[v] = members.len();
            members.push(Vec::new());
        }
        members[id[rep[v]]].push(v);
    }
    let nc = members.len();
    if nc == n {
        return (g, members);
    }
    let mut xadj = Vec::with_capacity(nc + 1);
    let mut adj = Vec::new();
    xadj.push(0);
    for group in &members {
        let s = id[group[0]];
        let first = adj.len();
        adj.extend(g.neighbours(group[0]).iter().map(|&u| id[rep[u]]).filter(|&t| t != s));
        // Already sorted when groups are consecutive indices (the dofs of a vertex).
        if !adj[first..].is_sorted() {
            adj[first..].sort_unstable();
        }
        let mut w = first;
        for r in first..adj.len() {
            if r == first || adj[r] != adj[w - 1] {
                adj[w] = adj[r];
                w += 1;
            }
        }
        adj.truncate(w);
        xadj.push(adj.len());
    }
    let weight = members.iter().map(Vec::len).collect();
    (Graph { xadj, adj, weight }, members)
}

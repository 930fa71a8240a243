//! Fill-reducing orderings for the sparse factorisations of `K − σM`: faer's approximate
//! minimum degree (AMD) and a graph nested dissection ([`nested_dissection`]).
//!
//! Nested dissection (George 1973; George & Liu, *Computer Solution of Large Sparse Positive
//! Definite Systems*, 1981, ch. 8): split the graph of `A` by a small vertex separator `S` into
//! two parts `P₁`, `P₂` with no edge between them, order `P₁`, then `P₂` (recursively), then
//! `S` last. Eliminating `P₁` creates fill only inside `P₁ ∪ S`, so the factor is block-arrow
//! shaped and, on a 3-D mesh of `n` vertices with `O(n^{2/3})` separators, holds `O(n^{4/3})`
//! entries; minimum degree, a local greedy rule, has no such bound and does worse on 3-D meshes
//! (measured in docs/spectral.md, "Fill-reducing ordering").
//!
//! Steps, all on the symmetrised pattern of `A` without its diagonal:
//! 1. **Supervariables.** Columns with identical closed adjacency (`adj(v) ∪ {v}`) are merged
//!    into one weighted node (the 3 displacement dofs of an FEM vertex), found by sorting on
//!    (degree, hash of the closed adjacency) and comparing the lists exactly.
//! 2. **Level-structure bisection** of each connected component: a pseudo-peripheral node by
//!    repeated breadth-first search (George & Liu's algorithm), its level structure
//!    `L₀, …, L_h`, and as separator the level `L_s` minimising the ratio cut
//!    `w(L_s) / (w(A) · w(B))`, `A = L₀ ∪ … ∪ L_{s−1}`, `B = L_{s+1} ∪ … ∪ L_h`.
//! 3. **No trimming or refinement** of the level separator. Measured on the four matrices of
//!    the fill table in docs/spectral.md: moving separator nodes that touch only one side
//!    to that side changed the factor by −0.02…0 %, except on the 252k torus Laplacian
//!    (+2.1 %); greedy Fiduccia–Mattheyses-style moves (`v` to a side when its neighbours on
//!    the other side, which then join the separator, weigh less than `v`, keeping a 35/65
//!    balance) changed nothing on top.
//! 4. **Leaves** (at most `LEAF_WEIGHT` = 16 unknowns) are ordered by faer's AMD on the induced
//!    subgraph; separators last in ascending index order.
//!
//! Deterministic: no hashing of iteration order; ties go to the lowest index. The two halves
//! below the top separator are ordered side by side when faer may use two threads, with the
//! same result (`Dissection::dissect_halves`).

mod supervariables;

use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::amd;
use supervariables::{Graph, compress};

/// Which fill-reducing ordering a symbolic analysis uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ordering {
    /// Analyse with both [`Ordering::Amd`] and [`Ordering::NestedDissection`] and keep the one
    /// with the smaller factor (fewer stored entries).
    #[default]
    Auto,
    /// faer's approximate minimum degree.
    Amd,
    /// [`nested_dissection`] (module docs).
    NestedDissection,
}

/// Subgraphs of at most this many unknowns (total supervariable weight) are not dissected
/// further but ordered by minimum degree. Measured on the four matrices of the fill table in
/// docs/spectral.md: the factor shrinks as leaves shrink (against 16, leaves of 256 gave 1–6 %
/// larger factors, 64 0.3–5 % larger, 8 up to 2.5 % smaller) while the ordering time grows; 16
/// is the compromise.
pub(crate) const LEAF_WEIGHT: usize = 16;

/// The top-level separator's weight midpoint must lie within `[TOP_BALANCE, 1 − TOP_BALANCE]`
/// of the level structure (when some level does): the two halves below it are factored side
/// by side (the split factorisation; see [`MIN_ENTRIES`](super::MIN_ENTRIES)), so the larger
/// half sets the time. On the 84k-dof torus shell the unconstrained ratio cut split 28k : 54k;
/// 0.4 gives 33k : 49k and a faster factorisation, 0.45 (37k : 45k) no faster, because the
/// separator grows (measurements: docs/spectral.md).
pub(crate) const TOP_BALANCE: f64 = 0.4;

/// A nested-dissection elimination order of the symmetric pattern `pattern` (its upper,
/// lower or both triangles; the diagonal is ignored): `perm[k]` is the original index of the
/// `k`-th unknown eliminated, the forward array of faer's
/// `SymmetricOrdering::Custom(PermRef::new_checked(&perm, &inverse, n))`.
pub fn nested_dissection(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Vec<usize>> {
    Ok(nested_dissection_split(pattern)?.0)
}

/// [`nested_dissection`] with the sizes `[n₁, n₂, n_s]` (in unknowns) of its top-level split,
/// when the whole graph is connected and was bisected: the order lists part `P₁` (positions
/// `0..n₁`), then `P₂`, then the separator `S` (the last `n_s`), with no edge between `P₁` and
/// `P₂`. `None` for a graph ordered as one leaf or split into components first.
pub fn nested_dissection_split(
    pattern: SymbolicSparseColMatRef<'_, usize>,
) -> Result<(Vec<usize>, Option<[usize; 3]>)> {
    let n = pattern.ncols();
    if pattern.nrows() != n {
        return Err(Error::Shape {
            what: "rows of the pattern to order (must be square)",
            expected: n,
            got: pattern.nrows(),
        });
    }
    let threads = faer::get_global_parallelism().degree() >= 2;
    nested_dissection_on(pattern, threads)
}

/// [`nested_dissection_split`] with the top halves ordered side by side when `threads`.
fn nested_dissection_on(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    threads: bool,
) -> Result<(Vec<usize>, Option<[usize; 3]>)> {
    let n = pattern.ncols();
    let g = Graph::symmetric(pattern);
    let (cg, members) = compress(g);
    let mut nd = Dissection::new(&cg, threads);
    nd.dissect((0..cg.len()).collect(), 0);
    let unknowns = |nodes: &[usize]| nodes.iter().map(|&s| members[s].len()).sum::<usize>();
    let split = nd.top.map(|(a, b)| {
        let (n1, n2) = (unknowns(&nd.out[..a]), unknowns(&nd.out[a..b]));
        [n1, n2, n - n1 - n2]
    });
    Ok((nd.out.iter().flat_map(|&s| members[s].iter().copied()).collect(), split))
}

/// The inverse of a permutation: `inv[perm[k]] = k`.
pub fn inverse(perm: &[usize]) -> Vec<usize> {
    let mut inv = vec![0; perm.len()];
    for (k, &p) in perm.iter().enumerate() {
        inv[p] = k;
    }
    inv
}

/// Recursive-dissection state over a compressed graph.
struct Dissection<'a> {
    g: &'a Graph,
    /// Region label of every node; the nodes of one recursive call share a label.
    region: Vec<u32>,
    next_region: u32,
    /// Breadth-first-search visit stamps (`seen[v] == epoch` ⇔ visited in the current search).
    seen: Vec<u32>,
    epoch: u32,
    /// Local index of a node inside a leaf.
    local: Vec<usize>,
    out: Vec<usize>,
    /// Ends of `P₁` and `P₂` in `out` for the top-level bisection (module docs).
    top: Option<(usize, usize)>,
    /// Order the top halves side by side ([`Dissection::dissect_halves`]).
    threads: bool,
}

/// A breadth-first level structure: `order` lists the nodes by level, level `k` is
/// `order[start[k]..start[k + 1]]`.
struct Levels {
    order: Vec<usize>,
    start: Vec<usize>,
}

impl Levels {
    fn height(&self) -> usize {
        self.start.len() - 1
    }

    fn level(&self, k: usize) -> &[usize] {
        &self.order[self.start[k]..self.start[k + 1]]
    }
}

impl<'a> Dissection<'a> {
    fn new(g: &'a Graph, threads: bool) -> Self {
        let n = g.len();
        Dissection {
            g,
            region: vec![0; n],
            next_region: 1,
            seen: vec![0; n],
            epoch: 0,
            local: vec![0; n],
            out: Vec::with_capacity(n),
            top: None,
            threads,
        }
    }

    fn new_region(&mut self, nodes: &[usize]) -> u32 {
        let r = self.next_region;
        self.next_region += 1;
        for &v in nodes {
            self.region[v] = r;
        }
        r
    }

    /// Order `nodes` (all labelled `r`, a subgraph of the remaining graph) recursively.
    fn dissect(&mut self, nodes: Vec<usize>, r: u32) {
        let weight: usize = nodes.iter().map(|&v| self.g.weight[v]).sum();
        if weight <= LEAF_WEIGHT || nodes.len() <= 2 {
            self.leaf(&nodes, r);
            return;
        }
        let components = self.components(&nodes, r);
        if components.len() > 1 {
            for c in components {
                let rc = self.new_region(&c);
                self.dissect(c, rc);
            }
            return;
        }
        let nodes = components.into_iter().next().unwrap_or_default();
        match self.bisect(&nodes, r) {
            None => self.leaf(&nodes, r),
            Some((a, b, mut s)) => {
                let ra = self.new_region(&a);
                let rb = self.new_region(&b);
                // Separator nodes leave every region.
                for &v in &s {
                    self.region[v] = u32::MAX;
                }
                if r == 0 {
                    self.dissect_halves(a, ra, b, rb);
                } else {
                    self.dissect(a, ra);
                    self.dissect(b, rb);
                }
                s.sort_unstable();
                self.out.extend(s);
            }
        }
    }

    /// The two halves below the top-level separator, the second on a scoped thread beside the
    /// first when `threads` (faer may use two threads). The second runs on its own state (a copy
    /// of the region labels, fresh search stamps and leaf indices, its own output): a recursion
    /// reads and writes the labels of its own nodes only and reads the separator's, it compares
    /// labels and stamps only for equality, and no edge joins the halves, so each half's order
    /// is the same as in one shared state, whatever the thread count.
    fn dissect_halves(&mut self, a: Vec<usize>, ra: u32, b: Vec<usize>, rb: u32) {
        let n = self.g.len();
        let mut other = Dissection {
            g: self.g,
            region: self.region.clone(),
            next_region: self.next_region,
            seen: vec![0; n],
            epoch: 0,
            local: vec![0; n],
            out: Vec::with_capacity(b.len()),
            top: None,
            threads: false,
        };
        super::side_by_side(self.threads, || self.dissect(a, ra), || other.dissect(b, rb));
        let end_a = self.out.len();
        self.out.extend_from_slice(&other.out);
        self.top = Some((end_a, self.out.len()));
    }

    fn start_search(&mut self) {
        self.epoch += 1;
    }

    /// Breadth-first level structure from `root` inside region `r`.
    fn levels(&mut self, root: usize, r: u32) -> Levels {
        self.start_search();
        let mut order = vec![root];
        let mut start = vec![0];
        self.seen[root] = self.epoch;
        let mut head = 0;
        while head < order.len() {
            let end = order.len();
            for k in head..end {
                let v = order[k];
                for &u in self.g.neighbours(v) {
                    if self.region[u] == r && self.seen[u] != self.epoch {
                        self.seen[u] = self.epoch;
                        order.push(u);
                    }
                }
            }
            start.push(end);
            head = end;
        }
        Levels { order, start }
    }

    /// Connected components of `nodes` (region `r`), each in breadth-first order.
    fn components(&mut self, nodes: &[usize], r: u32) -> Vec<Vec<usize>> {
        self.start_search();
        let mut out = Vec::new();
        for &s in nodes {
            if self.seen[s] == self.epoch {
                continue;
            }
            self.seen[s] = self.epoch;
            let mut comp = vec![s];
            let mut head = 0;
            while head < comp.len() {
                let v = comp[head];
                head += 1;
                for &u in self.g.neighbours(v) {
                    if self.region[u] == r && self.seen[u] != self.epoch {
                        self.seen[u] = self.epoch;
                        comp.push(u);
                    }
                }
            }
            out.push(comp);
        }
        out
    }

    /// The degree of `v` inside region `r`.
    fn degree(&self, v: usize, r: u32) -> usize {
        self.g.neighbours(v).iter().filter(|&&u| self.region[u] == r).count()
    }

    /// Pseudo-peripheral level structure (George & Liu): from `root` (a minimum-degree node:
    /// measured 0.2–3 % less fill than the last node of the component search), restart from a
    /// minimum-degree node of the last level while the height grows.
    fn peripheral_levels(&mut self, root: usize, r: u32) -> Levels {
        let mut best = self.levels(root, r);
        for _ in 0..8 {
            let last = best.level(best.height() - 1);
            let cand = *last.iter().min_by_key(|&&v| (self.degree(v, r), v)).unwrap_or(&last[0]);
            let next = self.levels(cand, r);
            if next.height() <= best.height() {
                break;
            }
            best = next;
        }
        best
    }

    /// Split a connected subgraph into `(A, B, S)`; `None` when no level separates it.
    fn bisect(&mut self, nodes: &[usize], r: u32) -> Option<(Vec<usize>, Vec<usize>, Vec<usize>)> {
        let root = *nodes.iter().min_by_key(|&&v| (self.degree(v, r), v))?;
        let lv = self.peripheral_levels(root, r);
        let h = lv.height();
        if h < 3 {
            return None;
        }
        let w = |l: &[usize]| l.iter().map(|&v| self.g.weight[v]).sum::<usize>();
        let lw: Vec<usize> = (0..h).map(|k| w(lv.level(k))).collect();
        let total: usize = lw.iter().sum();
        // Minimise the ratio cut w(L_s) / (w(A) · w(B)) over s = 1..h−2 (A: the levels before
        // s, B: after; both weigh ≥ 1). Measured against the lightest level whose weight
        // midpoint lies within 40–60 % (leaves of 256, trimmed separators): factors 1.5–9.5 %
        // smaller on the four matrices of the `Analysis` docs (windows 30–70 %, 35–65 %,
        // 45–55 % and the cost w(S) / min(w(A), w(B)) were in between or worse).
        // At the top level (`r == 0`) only balanced levels ([`TOP_BALANCE`]) compete, unless
        // none is.
        let choose = |balance: bool| {
            let mut best: Option<(f64, usize)> = None;
            let mut before = 0usize;
            for (k, &wk) in lw.iter().enumerate() {
                let mid = (before as f64 + 0.5 * wk as f64) / total as f64;
                let balanced = !balance || (TOP_BALANCE..=1.0 - TOP_BALANCE).contains(&mid);
                if (1..h - 1).contains(&k) && balanced {
                    let (wa, wb) = (before as f64, (total - before - wk) as f64);
                    let cost = wk as f64 / (wa * wb);
                    if best.is_none_or(|b| cost < b.0) {
                        best = Some((cost, k));
                    }
                }
                before += wk;
            }
            best
        };
        let best = if r == 0 { choose(true).or_else(|| choose(false)) } else { choose(false) };
        let s_level = best?.1;
        // Levels 1..h−2 leave both sides non-empty.
        let a = lv.order[..lv.start[s_level]].to_vec();
        let b = lv.order[lv.start[s_level + 1]..].to_vec();
        Some((a, b, lv.level(s_level).to_vec()))
    }

    /// Minimum-degree order of a leaf subgraph (faer's AMD on the induced pattern).
    fn leaf(&mut self, nodes: &[usize], r: u32) {
        if nodes.len() <= 2 {
            self.out.extend_from_slice(nodes);
            return;
        }
        let mut sorted = nodes.to_vec();
        sorted.sort_unstable();
        for (k, &v) in sorted.iter().enumerate() {
            self.local[v] = k;
        }
        let m = sorted.len();
        let mut col_ptr = Vec::with_capacity(m + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for &v in &sorted {
            let j = self.local[v];
            let mut col: Vec<usize> = (self.g.neighbours(v).iter())
                .filter(|&&u| self.region[u] == r && self.local[u] < j)
                .map(|&u| self.local[u])
                .collect();
            col.sort_unstable();
            row_idx.extend(col);
            col_ptr.push(row_idx.len());
        }
        let pattern = SymbolicSparseColMatRef::new_checked(m, m, &col_ptr, None, &row_idx);
        let (mut perm, mut inv) = (vec![0usize; m], vec![0usize; m]);
        let mut mem = MemBuffer::new(amd::order_scratch::<usize>(m, row_idx.len()));
        let ok =
            amd::order(&mut perm, &mut inv, pattern, Default::default(), MemStack::new(&mut mem));
        match ok {
            Ok(_) => self.out.extend(perm.iter().map(|&k| sorted[k])),
            // AMD fails only on index overflow, impossible below `usize::MAX` entries; keep
            // the natural order rather than panic.
            Err(_) => self.out.extend(sorted),
        }
    }
}

#[cfg(test)]
mod tests;

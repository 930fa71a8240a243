//! Assembly of a symmetric Hessian from cell-local Hessians, by 3 × 3 vertex blocks.
//!
//! Every mesh energy here acts on whole vertices: a cell's coordinates come in groups
//! `(3v, 3v+1, 3v+2)`. Collecting one 3 × 3 block per pair of cell vertices instead of one
//! scalar pair per pair of coordinates gives 6 block pairs per 12-coordinate hinge instead of 66
//! scalar pairs, so the bucket sort that turns contributions into compressed columns handles
//! about nine times fewer entries (that sort and its page faults were most of the scalar path's
//! time; docs/dynamics.md).
//!
//! Determinism: contributions are summed in input order (cell order, energy by energy) for every
//! entry, exactly as the scalar path of [`mesh_core::sparse::symmetric_from_pairs`] does, so the
//! result does not depend on the number of threads that evaluated the cells. A cell whose
//! coordinates are not vertex groups (or repeat a vertex) switches the whole assembly to scalar
//! pairs.

use crate::error::Result;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use mesh_core::sparse::{SparseMatrix, sort_columns_by_row, symmetric_from_pairs};

/// Accumulates `Σ_cells Pᵀ H_cell P` for symmetric cell Hessians `H_cell`.
#[derive(Debug, Clone)]
pub struct HessianAssembler {
    n: usize,
    mode: Mode,
}

#[derive(Debug, Clone)]
enum Mode {
    /// `(u, v, B)` with `u < v` and `B[3a + b] = K[3u + a, 3v + b]`; diagonal blocks summed per
    /// vertex (row-major, symmetric).
    Blocks { pairs: Vec<(usize, usize, [f64; 9])>, diag: Vec<[f64; 9]> },
    /// Upper-triangle scalar pairs and the diagonal.
    Scalar { pairs: Vec<(usize, usize, f64)>, diag: Vec<f64> },
}

/// The vertex of each 3-coordinate group of `idx`, when `idx` is made of whole, distinct vertex
/// groups.
fn vertex_groups(idx: &[usize]) -> Option<Vec<usize>> {
    if !idx.len().is_multiple_of(3) {
        return None;
    }
    let mut v = Vec::with_capacity(idx.len() / 3);
    for g in idx.chunks_exact(3) {
        if !g[0].is_multiple_of(3) || g[1] != g[0] + 1 || g[2] != g[0] + 2 {
            return None;
        }
        let p = g[0] / 3;
        if v.contains(&p) {
            return None;
        }
        v.push(p);
    }
    Some(v)
}

impl HessianAssembler {
    /// An empty `n × n` Hessian (blocked when `n` is a multiple of 3).
    pub fn new(n: usize) -> Self {
        let mode = if n.is_multiple_of(3) {
            Mode::Blocks { pairs: Vec::new(), diag: vec![[0.0; 9]; n / 3] }
        } else {
            Mode::Scalar { pairs: Vec::new(), diag: vec![0.0; n] }
        };
        HessianAssembler { n, mode }
    }

    /// Reserve room for `cells` more cells of `coords` coordinates each.
    pub fn reserve(&mut self, cells: usize, coords: usize) {
        match &mut self.mode {
            Mode::Blocks { pairs, .. } => {
                let s = coords / 3;
                pairs.reserve(cells * s * s.saturating_sub(1) / 2);
            }
            Mode::Scalar { pairs, .. } => {
                pairs.reserve(cells * coords * coords.saturating_sub(1) / 2)
            }
        }
    }

    /// Add one cell: `idx` its global coordinates, `h` its `N × N` Hessian in column-major order
    /// (`N = idx.len()`); the symmetric part `½(h_ab + h_ba)` is used, and entries that land on
    /// the same global coordinate are summed as `PᵀHP` requires.
    pub fn add_cell(&mut self, idx: &[usize], h: &[f64]) {
        let nn = idx.len();
        let at = |a: usize, b: usize| h[a + b * nn];
        if let Mode::Blocks { pairs, diag } = &mut self.mode {
            if let Some(vs) = vertex_groups(idx) {
                for (g, &u) in vs.iter().enumerate() {
                    let d = &mut diag[u];
                    for a in 0..3 {
                        for b in 0..3 {
                            d[3 * a + b] +=
                                0.5 * (at(3 * g + a, 3 * g + b) + at(3 * g + b, 3 * g + a));
                        }
                    }
                    for (l, &v) in vs.iter().enumerate().skip(g + 1) {
                        let (r, c, lo, hi) = if u < v { (g, l, u, v) } else { (l, g, v, u) };
                        let blk: [f64; 9] = std::array::from_fn(|e| {
                            let (a, b) = (e / 3, e % 3);
                            0.5 * (at(3 * r + a, 3 * c + b) + at(3 * c + b, 3 * r + a))
                        });
                        pairs.push((lo, hi, blk));
                    }
                }
                return;
            }
            self.switch_to_scalar();
        }
        if let Mode::Scalar { pairs, diag } = &mut self.mode {
            for a in 0..nn {
                diag[idx[a]] += at(a, a);
                for b in a + 1..nn {
                    let v = 0.5 * (at(a, b) + at(b, a));
                    if idx[a] == idx[b] {
                        diag[idx[a]] += 2.0 * v;
                    } else {
                        pairs.push((idx[a], idx[b], v));
                    }
                }
            }
        }
    }

    /// Switch to scalar pairs, carrying over what the blocks hold.
    fn switch_to_scalar(&mut self) {
        let Mode::Blocks { pairs, diag } = &self.mode else { return };
        let mut sp = Vec::with_capacity(9 * pairs.len() + 3 * diag.len());
        let mut sd = vec![0.0; self.n];
        for (v, d) in diag.iter().enumerate() {
            for a in 0..3 {
                sd[3 * v + a] += d[4 * a];
                for b in a + 1..3 {
                    sp.push((3 * v + a, 3 * v + b, d[3 * a + b]));
                }
            }
        }
        for &(u, v, ref blk) in pairs {
            for (e, &x) in blk.iter().enumerate() {
                sp.push((3 * u + e / 3, 3 * v + e % 3, x));
            }
        }
        self.mode = Mode::Scalar { pairs: sp, diag: sd };
    }

    /// The assembled sparse symmetric matrix (whole blocks are stored, zeros included).
    pub fn finish(self) -> Result<SparseMatrix> {
        let (pairs, diag) = match self.mode {
            Mode::Scalar { pairs, diag } => {
                return Ok(symmetric_from_pairs(self.n, &pairs, &diag)?);
            }
            Mode::Blocks { pairs, diag } => (pairs, diag),
        };
        let nb = diag.len();
        // Block columns: the diagonal block first, then every pair in input order, each pair
        // (u, v) in column v at row u and, transposed, in column u at row v.
        const DIAG: usize = usize::MAX;
        let mut start = vec![0usize; nb + 1];
        for &(u, v, _) in &pairs {
            start[u + 1] += 1;
            start[v + 1] += 1;
        }
        for c in 0..nb {
            start[c + 1] += start[c] + 1;
        }
        let mut fill = start.clone();
        let mut slots = vec![(0usize, 0usize); start[nb]];
        for c in 0..nb {
            slots[fill[c]] = (c, DIAG);
            fill[c] += 1;
        }
        for (p, &(u, v, _)) in pairs.iter().enumerate() {
            slots[fill[v]] = (u, 2 * p);
            fill[v] += 1;
            slots[fill[u]] = (v, 2 * p + 1);
            fill[u] += 1;
        }
        sort_columns_by_row(&mut slots, &start);
        // Merge duplicates (in order) into one block per (row, column) block position.
        let mut bcol_ptr = Vec::with_capacity(nb + 1);
        let (mut brows, mut bvals): (Vec<usize>, Vec<[f64; 9]>) = (Vec::new(), Vec::new());
        bcol_ptr.push(0);
        for c in 0..nb {
            for &(r, src) in &slots[start[c]..start[c + 1]] {
                let blk: [f64; 9] = if src == DIAG {
                    diag[c]
                } else {
                    let b = &pairs[src / 2].2;
                    if src % 2 == 0 { *b } else { std::array::from_fn(|e| b[3 * (e % 3) + e / 3]) }
                };
                if brows.len() > bcol_ptr[c] && brows.last() == Some(&r) {
                    let last = bvals.last_mut().expect("a block was pushed");
                    for e in 0..9 {
                        last[e] += blk[e];
                    }
                } else {
                    brows.push(r);
                    bvals.push(blk);
                }
            }
            bcol_ptr.push(brows.len());
        }
        // Expand: scalar column 3c + b holds rows 3r + a of every block (r, c) in row order.
        let nnz = 9 * brows.len();
        let mut col_ptr = Vec::with_capacity(3 * nb + 1);
        let (mut rows, mut vals) = (Vec::with_capacity(nnz), Vec::with_capacity(nnz));
        col_ptr.push(0);
        for c in 0..nb {
            for b in 0..3 {
                for q in bcol_ptr[c]..bcol_ptr[c + 1] {
                    for a in 0..3 {
                        rows.push(3 * brows[q] + a);
                        vals.push(bvals[q][3 * a + b]);
                    }
                }
                col_ptr.push(rows.len());
            }
        }
        let symbolic = SymbolicSparseColMat::new_checked(self.n, self.n, col_ptr, None, rows);
        Ok(SparseColMat::new(symbolic, vals))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::sparse::to_triplets;

    /// Deterministic pseudo-random values in [−1, 1).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut g = mesh_core::rng::SplitMix64::new(seed);
        move || g.next_signed()
    }

    /// Random cells of `s` distinct vertices among `nv`, each with a random (non-symmetric)
    /// `3s × 3s` local matrix.
    fn cells(nv: usize, s: usize, count: usize, seed: u64) -> Vec<(Vec<usize>, Vec<f64>)> {
        let mut r = stream(seed);
        (0..count)
            .map(|_| {
                let mut vs: Vec<usize> = Vec::new();
                while vs.len() < s {
                    let v = ((r() + 1.0) * 0.5 * nv as f64) as usize % nv;
                    if !vs.contains(&v) {
                        vs.push(v);
                    }
                }
                let idx: Vec<usize> =
                    vs.iter().flat_map(|&v| [3 * v, 3 * v + 1, 3 * v + 2]).collect();
                let h: Vec<f64> = (0..9 * s * s).map(|_| r()).collect();
                (idx, h)
            })
            .collect()
    }

    /// The same cells through scalar pairs (the reference path).
    fn scalar(n: usize, cs: &[(Vec<usize>, Vec<f64>)]) -> SparseMatrix {
        let mut acc =
            HessianAssembler { n, mode: Mode::Scalar { pairs: Vec::new(), diag: vec![0.0; n] } };
        for (idx, h) in cs {
            acc.add_cell(idx, h);
        }
        acc.finish().unwrap()
    }

    fn entries(m: &SparseMatrix) -> Vec<(usize, usize, f64)> {
        to_triplets(m).into_iter().map(|t| (t.row, t.col, t.val)).collect()
    }

    #[test]
    fn blocks_equal_scalar_pairs() {
        for (s, seed) in [(2usize, 1u64), (3, 2), (4, 3)] {
            let nv = 40;
            let cs = cells(nv, s, 300, seed);
            let mut acc = HessianAssembler::new(3 * nv);
            for (idx, h) in &cs {
                acc.add_cell(idx, h);
            }
            assert!(matches!(acc.mode, Mode::Blocks { .. }));
            let (b, r) = (acc.finish().unwrap(), scalar(3 * nv, &cs));
            assert_eq!(b.col_ptr(), r.col_ptr(), "s = {s}");
            assert_eq!(b.row_idx(), r.row_idx());
            for (x, y) in entries(&b).iter().zip(entries(&r)) {
                // Both sum every entry's contributions in cell order, from the same
                // ½(h_ab + h_ba) values: identical bits.
                assert_eq!(x.2.to_bits(), y.2.to_bits(), "{x:?} vs {y:?}");
            }
            assert_eq!(mesh_core::sparse::symmetry_error(&b), 0.0);
        }
    }

    #[test]
    fn a_cell_that_is_not_vertex_grouped_switches_to_scalar_pairs() {
        let nv = 20;
        let mut cs = cells(nv, 3, 50, 9);
        // A cell on coordinates 1, 2, 3 (straddling two vertices) and one repeating a vertex.
        cs.insert(20, (vec![1, 2, 3], (0..9).map(|i| i as f64 * 0.125).collect()));
        cs.push((vec![0, 1, 2, 0, 1, 2], (0..36).map(|i| 1.0 - i as f64 * 0.0625).collect()));
        let mut acc = HessianAssembler::new(3 * nv);
        for (idx, h) in &cs {
            acc.add_cell(idx, h);
        }
        assert!(matches!(acc.mode, Mode::Scalar { .. }));
        let (b, r) = (acc.finish().unwrap(), scalar(3 * nv, &cs));
        assert_eq!(b.row_idx(), r.row_idx());
        for (x, y) in entries(&b).iter().zip(entries(&r)) {
            // Summation order differs after the switch (blocks first): agreement to rounding.
            assert!((x.2 - y.2).abs() <= 1e-14 * (1.0 + y.2.abs()), "{x:?} vs {y:?}");
        }
    }
}

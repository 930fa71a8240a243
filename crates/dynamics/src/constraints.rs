//! Constraints as a constrained subspace (thesis §2.2.1, §2.7.3): `x = x_b + P y` with `P` a
//! sparse, block-diagonal basis whose columns are orthonormal per point.
//!
//! Every point (a vertex for meshes, `block = 3`; a single coordinate for chains, `block = 1`)
//! collects constraint normals: fixing a vertex adds all axes, fixing a coordinate adds one axis,
//! sliding on a plane adds the plane normal. The point keeps the orthonormal complement of its
//! normals (Gram–Schmidt, normals within `10⁻¹⁰` of the span already found are dropped), so the
//! models themselves never change: the constrained operators are `PᵀKP`, `PᵀMP`, `PᵀG`.

use crate::error::{Error, Result};
use faer::sparse::Triplet;
use mesh_core::sparse::{SparseMatrix, from_triplets, principal_submatrix, to_triplets};

/// A set of equality and sliding constraints on points of `block` coordinates.
#[derive(Debug, Clone)]
pub struct Constraints {
    block: usize,
    n_points: usize,
    normals: Vec<Vec<Vec<f64>>>,
}

/// The constrained subspace basis `P` (see the module docs).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Subspace {
    /// Coordinates per point.
    pub block: usize,
    /// Number of full coordinates.
    pub n_full: usize,
    /// Per column: its point and the unit direction (length `block`).
    pub columns: Vec<(usize, Vec<f64>)>,
    /// Per point: the range of its columns.
    pub first_column: Vec<usize>,
}

impl Constraints {
    /// No constraints on `n_points` points of `block` coordinates each.
    pub fn new(n_points: usize, block: usize) -> Self {
        Constraints { block, n_points, normals: vec![Vec::new(); n_points] }
    }

    fn check_point(&self, p: usize) -> Result<()> {
        if p >= self.n_points {
            return Err(Error::IndexOutOfRange { what: "vertex", index: p, count: self.n_points });
        }
        Ok(())
    }

    /// Fix point `p` entirely.
    pub fn fix_point(&mut self, p: usize) -> Result<()> {
        self.check_point(p)?;
        for d in 0..self.block {
            self.normals[p].push((0..self.block).map(|i| if i == d { 1.0 } else { 0.0 }).collect());
        }
        Ok(())
    }

    /// Fix the global coordinate `i` (`block · point + axis`).
    pub fn fix_coordinate(&mut self, i: usize) -> Result<()> {
        let n = self.n_points * self.block;
        if i >= n {
            return Err(Error::IndexOutOfRange { what: "coordinate", index: i, count: n });
        }
        let (p, d) = (i / self.block, i % self.block);
        self.normals[p].push((0..self.block).map(|k| if k == d { 1.0 } else { 0.0 }).collect());
        Ok(())
    }

    /// Keep point `p` on the plane through its base position with the given normal (sliding).
    pub fn slide(&mut self, p: usize, normal: &[f64]) -> Result<()> {
        self.check_point(p)?;
        let len = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
        if normal.len() != self.block || !(len > 0.0 && len.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "plane normal",
                reason: format!("need a finite non-zero {}-vector, got {normal:?}", self.block),
            });
        }
        self.normals[p].push(normal.iter().map(|v| v / len).collect());
        Ok(())
    }

    /// Build the subspace; fails with [`Error::OverConstrained`] when nothing is left free.
    pub fn subspace(&self) -> Result<Subspace> {
        let b = self.block;
        let mut columns = Vec::new();
        let mut first_column = Vec::with_capacity(self.n_points + 1);
        for p in 0..self.n_points {
            first_column.push(columns.len());
            let mut span: Vec<Vec<f64>> = Vec::new();
            let axes = (0..b).map(|d| (0..b).map(|i| if i == d { 1.0 } else { 0.0 }).collect());
            let cands: Vec<Vec<f64>> = self.normals[p].iter().cloned().chain(axes).collect();
            let n_normals = self.normals[p].len();
            for (k, mut v) in cands.into_iter().enumerate() {
                for s in &span {
                    let d: f64 = v.iter().zip(s).map(|(a, b)| a * b).sum();
                    v.iter_mut().zip(s).for_each(|(a, b)| *a -= d * b);
                }
                let l = v.iter().map(|a| a * a).sum::<f64>().sqrt();
                if l > 1e-10 {
                    v.iter_mut().for_each(|a| *a /= l);
                    if k >= n_normals {
                        columns.push((p, v.clone()));
                    }
                    span.push(v);
                }
            }
        }
        first_column.push(columns.len());
        if columns.is_empty() {
            return Err(Error::OverConstrained {
                reason: format!("the constraints fix all {} coordinates", self.n_points * b),
            });
        }
        Ok(Subspace { block: b, n_full: self.n_points * b, columns, first_column })
    }
}

impl Subspace {
    /// The unconstrained subspace (`P = I`); [`Error::OverConstrained`] when there are no
    /// coordinates at all.
    pub fn full(n_points: usize, block: usize) -> Result<Self> {
        Constraints::new(n_points, block).subspace()
    }

    /// Number of free coordinates `r` (columns of `P`).
    pub fn dim(&self) -> usize {
        self.columns.len()
    }

    fn check_len(&self, what: &str, expected: usize, got: usize) -> Result<()> {
        if expected != got {
            return Err(Error::Shape { what: what.into(), expected, got });
        }
        Ok(())
    }

    /// Whether `P = I` (no constraint: every full coordinate is a column, in order).
    pub fn is_identity(&self) -> bool {
        self.dim() == self.n_full && self.selection().is_some()
    }

    /// `P y` (length `n_full`).
    pub fn expand(&self, y: &[f64]) -> Result<Vec<f64>> {
        self.check_len("reduced vector", self.dim(), y.len())?;
        let mut x = vec![0.0; self.n_full];
        for ((p, t), &yc) in self.columns.iter().zip(y) {
            for d in 0..self.block {
                x[p * self.block + d] += t[d] * yc;
            }
        }
        Ok(x)
    }

    /// `Pᵀ x` (length `r`).
    pub fn restrict(&self, x: &[f64]) -> Result<Vec<f64>> {
        self.check_len("full vector", self.n_full, x.len())?;
        Ok(self
            .columns
            .iter()
            .map(|(p, t)| (0..self.block).map(|d| t[d] * x[p * self.block + d]).sum())
            .collect())
    }

    /// `PᵀAP` for a sparse `n_full × n_full` matrix.
    pub fn project(&self, a: &SparseMatrix) -> Result<SparseMatrix> {
        self.check_len("matrix rows", self.n_full, a.nrows())?;
        self.check_len("matrix columns", self.n_full, a.ncols())?;
        if let Some(keep) = self.selection() {
            // P selects coordinates (no sliding constraint): PᵀAP is a principal submatrix,
            // entry for entry the same values, extracted in O(nnz).
            return Ok(principal_submatrix(a, &keep)?.0);
        }
        self.project_by_triplets(a)
    }

    /// `PᵀAP` entry by entry through triplets (any `P`).
    fn project_by_triplets(&self, a: &SparseMatrix) -> Result<SparseMatrix> {
        let b = self.block;
        let mut t = Vec::new();
        for e in to_triplets(a) {
            let (pa, da, pb, db) = (e.row / b, e.row % b, e.col / b, e.col % b);
            for ca in self.first_column[pa]..self.first_column[pa + 1] {
                let u = self.columns[ca].1[da];
                if u == 0.0 {
                    continue;
                }
                for cb in self.first_column[pb]..self.first_column[pb + 1] {
                    let w = self.columns[cb].1[db];
                    if w != 0.0 {
                        t.push(Triplet::new(ca, cb, e.val * u * w));
                    }
                }
            }
        }
        Ok(from_triplets(self.dim(), self.dim(), &t)?)
    }

    /// When every column of `P` is a coordinate unit vector, in increasing coordinate order (only
    /// fixed coordinates, no sliding constraint), the mask of the kept full coordinates.
    fn selection(&self) -> Option<Vec<bool>> {
        let mut keep = vec![false; self.n_full];
        let mut last = None;
        for (p, t) in &self.columns {
            let mut ones = t.iter().enumerate().filter(|(_, x)| **x != 0.0);
            let (d, &x) = ones.next()?;
            if x != 1.0 || ones.next().is_some() {
                return None;
            }
            let full = p * self.block + d;
            if last.is_some_and(|l| l >= full) {
                return None;
            }
            last = Some(full);
            keep[full] = true;
        }
        Some(keep)
    }

    /// The diagonal of `PᵀMP` for a diagonal `M` (exact when `M` is isotropic per point, as for
    /// lumped vertex masses: then `PᵀMP` is diagonal because each point's columns are orthonormal).
    pub fn project_diagonal(&self, m: &[f64]) -> Result<Vec<f64>> {
        self.check_len("mass diagonal", self.n_full, m.len())?;
        Ok(self
            .columns
            .iter()
            .map(|(p, t)| (0..self.block).map(|d| t[d] * t[d] * m[p * self.block + d]).sum())
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric 36 × 36 test matrix with a varied pattern (12 points of 3 coordinates).
    fn matrix() -> SparseMatrix {
        let n = 36;
        let mut t = Vec::new();
        for i in 0..n {
            t.push(Triplet::new(i, i, 4.0 + i as f64 * 0.125));
            for d in [1usize, 5, 11] {
                let j = (i + d) % n;
                let v = ((i * 7 + d) % 13) as f64 * 0.25 - 1.5;
                t.push(Triplet::new(i, j, v));
                t.push(Triplet::new(j, i, v));
            }
        }
        from_triplets(n, n, &t).unwrap()
    }

    #[test]
    fn selection_fast_path_equals_the_general_projection() {
        let a = matrix();
        let mut c = Constraints::new(12, 3);
        c.fix_point(3).unwrap();
        c.fix_coordinate(20).unwrap();
        c.slide(7, &[0.0, 0.0, 2.0]).unwrap();
        let s = c.subspace().unwrap();
        assert!(s.selection().is_some(), "axis-aligned constraints select coordinates");
        let (fast, general) = (s.project(&a).unwrap(), s.project_by_triplets(&a).unwrap());
        assert_eq!(fast.col_ptr(), general.col_ptr());
        assert_eq!(fast.row_idx(), general.row_idx());
        // Unit columns: every value is copied, not recomputed.
        assert_eq!(fast.val(), general.val());
        // An oblique sliding plane has non-unit tangents: the general path.
        let mut c = Constraints::new(12, 3);
        c.slide(2, &[1.0, 1.0, 0.0]).unwrap();
        assert!(c.subspace().unwrap().selection().is_none());
        assert!(!c.subspace().unwrap().is_identity());
        // No constraint: P = I, and PᵀAP is A entry for entry (what `linearise` skips).
        assert!(!s.is_identity());
        let id = Subspace::full(12, 3).unwrap();
        assert!(id.is_identity());
        let p = id.project(&a).unwrap();
        assert_eq!((p.col_ptr(), p.row_idx(), p.val()), (a.col_ptr(), a.row_idx(), a.val()));
    }
}

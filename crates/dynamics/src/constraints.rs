//! Constraints as a constrained subspace (thesis §2.2.1, §2.7.3): `x = x_b + P y` with `P` a
//! sparse, block-diagonal basis whose columns are orthonormal per point.
//!
//! Every point (a vertex for meshes, `block = 3`; a single coordinate for chains, `block = 1`)
//! collects constraint normals: fixing a vertex adds all axes, fixing a coordinate adds one axis,
//! sliding on a plane adds the plane normal. The point keeps the orthonormal complement of its
//! normals (Gram–Schmidt, normals within `10⁻¹⁰` of the span already found are dropped), so the
//! models themselves never change: the constrained operators are `PᵀKP`, `PᵀMP`, `PᵀG`.
//!
//! Meshes are often clamped or supported along a face of their bounding box: an axis-aligned
//! [`Plane`] (parsed from `AXIS=VALUE`, e.g. `x=0`) selects the vertices on it, which
//! [`Constraints::fix_plane`] fixes and [`Constraints::slide_plane`] lets slide in the plane.

use crate::error::{Error, Result};
use faer::sparse::Triplet;
use mesh_core::Vec3;
use mesh_core::sparse::{SparseMatrix, from_triplets, principal_submatrix, to_triplets};
use std::fmt;
use std::str::FromStr;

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

/// A coordinate axis of space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// The first coordinate.
    X,
    /// The second coordinate.
    Y,
    /// The third coordinate.
    Z,
}

impl Axis {
    /// The coordinate index: 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The lower-case name `x`, `y` or `z`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// The axis-aligned plane `p[axis] = value`: written `AXIS=VALUE` (e.g. `x=0`, `Z = -1.5`), the
/// syntax of `modal vib --fix-plane` and `--slide-plane`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// The axis the plane is normal to.
    pub axis: Axis,
    /// Its coordinate on that axis (finite).
    pub value: f64,
}

impl Plane {
    /// Relative tolerance of [`Plane::vertices_on`]: a point lies on the plane when its
    /// coordinate is within `TOLERANCE · d` of the value, `d` the bounding-box diagonal of
    /// the points (a vertex meant to be on a face of the box has it up to rounding of the
    /// generator or file, far below this; the next layer of a mesh is a cell width away).
    pub const TOLERANCE: f64 = 1e-9;

    /// The unit normal `e_axis`.
    pub fn normal(&self) -> [f64; 3] {
        let mut n = [0.0; 3];
        n[self.axis.index()] = 1.0;
        n
    }

    /// The indices (ascending) of the points within [`Plane::TOLERANCE`]` · d` of the plane,
    /// `d` the diagonal of the points' bounding box (at least `10⁻³⁰⁰`, so coincident points
    /// need an exact match). Empty when no point is on the plane.
    pub fn vertices_on(&self, points: &[Vec3]) -> Vec<usize> {
        let lo = points.iter().fold(Vec3::repeat(f64::INFINITY), |a, p| a.inf(p));
        let hi = points.iter().fold(Vec3::repeat(f64::NEG_INFINITY), |a, p| a.sup(p));
        let tol = Self::TOLERANCE * (hi - lo).norm().max(1e-300);
        let axis = self.axis.index();
        (0..points.len()).filter(|&v| (points[v][axis] - self.value).abs() <= tol).collect()
    }
}

impl FromStr for Plane {
    type Err = Error;

    /// Parses `AXIS=VALUE`: `AXIS` one of `x`, `y`, `z` (either case), `VALUE` a finite number,
    /// blanks around either allowed. Errors ([`Error::PlaneSyntax`]) name the text.
    fn from_str(text: &str) -> Result<Plane> {
        let bad = |reason: &'static str| Error::PlaneSyntax { text: text.to_string(), reason };
        let syntax = "expected AXIS=VALUE with AXIS one of x, y, z";
        let (a, v) = text.split_once('=').ok_or_else(|| bad(syntax))?;
        let axis = match a.trim() {
            "x" | "X" => Axis::X,
            "y" | "Y" => Axis::Y,
            "z" | "Z" => Axis::Z,
            _ => return Err(bad(syntax)),
        };
        let value: f64 = v.trim().parse().map_err(|_| bad(syntax))?;
        if !value.is_finite() {
            return Err(bad("the value must be finite"));
        }
        Ok(Plane { axis, value })
    }
}

impl fmt::Display for Plane {
    /// `AXIS=VALUE` (shortest round-trip decimal), which [`FromStr`] reads back exactly.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.axis.name(), self.value)
    }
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

    /// Fix every point on `plane` ([`Plane::vertices_on`] of `points`, the base positions of
    /// the `n_points` points, `block = 3`), in ascending order, as [`Constraints::fix_point`]
    /// would. Returns the points fixed (empty when none lies on the plane: not an error here,
    /// callers decide). Errors: [`Error::InvalidParameter`] unless `block = 3`,
    /// [`Error::Shape`] unless `points` has `n_points` entries.
    pub fn fix_plane(&mut self, points: &[Vec3], plane: Plane) -> Result<Vec<usize>> {
        let on = self.points_on(points, plane)?;
        for &v in &on {
            self.fix_point(v)?;
        }
        Ok(on)
    }

    /// Let every point on `plane` slide in it: [`Constraints::slide`] with the plane's normal
    /// for each point of [`Plane::vertices_on`], in ascending order. Returns those points;
    /// errors as [`Constraints::fix_plane`].
    pub fn slide_plane(&mut self, points: &[Vec3], plane: Plane) -> Result<Vec<usize>> {
        let on = self.points_on(points, plane)?;
        let n = plane.normal();
        for &v in &on {
            self.slide(v, &n)?;
        }
        Ok(on)
    }

    fn points_on(&self, points: &[Vec3], plane: Plane) -> Result<Vec<usize>> {
        if self.block != 3 {
            return Err(Error::InvalidParameter {
                name: "plane constraint",
                reason: format!("needs points of 3 coordinates, these have {}", self.block),
            });
        }
        if points.len() != self.n_points {
            return Err(Error::Shape {
                what: "plane constraint points".into(),
                expected: self.n_points,
                got: points.len(),
            });
        }
        Ok(plane.vertices_on(points))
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

    #[test]
    fn planes_parse_from_axis_equals_value_and_print_back() {
        let p: Plane = " Y = -1.5 ".parse().unwrap();
        assert_eq!(p, Plane { axis: Axis::Y, value: -1.5 });
        assert_eq!(p.normal(), [0.0, 1.0, 0.0]);
        for text in ["x=0", "z=1e-300", "y=-0.1", "x=123456.789"] {
            let p: Plane = text.parse().unwrap();
            assert_eq!(p.to_string().parse::<Plane>().unwrap(), p, "{text}");
        }
        for (text, reason) in [
            ("w=1", "expected AXIS=VALUE"),
            ("x", "expected AXIS=VALUE"),
            ("x=", "expected AXIS=VALUE"),
            ("x=one", "expected AXIS=VALUE"),
            ("xy=1", "expected AXIS=VALUE"),
            ("x=nan", "finite"),
            ("z=-inf", "finite"),
        ] {
            let e = text.parse::<Plane>().unwrap_err();
            assert!(matches!(&e, Error::PlaneSyntax { text: t, .. } if t == text), "{e:?}");
            let msg = e.to_string();
            assert!(msg.contains(&format!("`{text}`")) && msg.contains(reason), "{msg}");
        }
    }

    #[test]
    fn plane_selection_tolerance_is_relative_to_the_bounding_box() {
        // Diagonal of the box: 2·√3 ≈ 3.46, so the tolerance is ≈ 3.5e-9.
        let pts = vec![
            Vec3::new(0.0, -1.0, -1.0),
            Vec3::new(1e-9, 1.0, 0.0), // inside the tolerance
            Vec3::new(1e-8, 0.0, 1.0), // outside
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(-1e-9, 0.5, 0.5), // inside, from the other side
        ];
        let x0 = Plane { axis: Axis::X, value: 0.0 };
        assert_eq!(x0.vertices_on(&pts), vec![0, 1, 4]);
        assert_eq!(Plane { axis: Axis::Z, value: 1.0 }.vertices_on(&pts), vec![2, 3]);
        assert!(Plane { axis: Axis::Y, value: 3.0 }.vertices_on(&pts).is_empty());
        // Scaling the points by 10⁶ scales the tolerance too: the same selection.
        let big: Vec<Vec3> = pts.iter().map(|p| p * 1e6).collect();
        assert_eq!(x0.vertices_on(&big), vec![0, 1, 4]);
    }

    #[test]
    fn fix_plane_and_slide_plane_equal_the_pointwise_constraints() {
        let pts: Vec<Vec3> =
            (0..12).map(|i| Vec3::new((i % 3) as f64, (i / 3) as f64, 0.5 * i as f64)).collect();
        let x0 = Plane { axis: Axis::X, value: 0.0 };
        let y3 = Plane { axis: Axis::Y, value: 3.0 };
        let mut c = Constraints::new(12, 3);
        assert_eq!(c.fix_plane(&pts, x0).unwrap(), vec![0, 3, 6, 9]);
        assert_eq!(c.slide_plane(&pts, y3).unwrap(), vec![9, 10, 11]);
        let mut d = Constraints::new(12, 3);
        for v in [0, 3, 6, 9] {
            d.fix_point(v).unwrap();
        }
        for v in [9, 10, 11] {
            d.slide(v, &[0.0, 1.0, 0.0]).unwrap();
        }
        let (a, b) = (c.subspace().unwrap(), d.subspace().unwrap());
        assert_eq!(a.columns, b.columns);
        assert_eq!(a.first_column, b.first_column);
        // Vertex 10 slides in y = 3: it keeps x and z.
        let cols = &a.columns[a.first_column[10]..a.first_column[11]];
        assert_eq!(cols.len(), 2);
        assert!(cols.iter().all(|(p, dir)| *p == 10 && dir[1] == 0.0));
        // No vertex on the plane: nothing is constrained, and that is not an error here.
        let mut e = Constraints::new(12, 3);
        assert!(e.fix_plane(&pts, Plane { axis: Axis::Z, value: -1.0 }).unwrap().is_empty());
        assert!(e.subspace().unwrap().is_identity());
    }

    #[test]
    fn plane_constraints_need_one_3d_point_per_constrained_point() {
        let pts = vec![Vec3::zeros(); 4];
        let x0 = Plane { axis: Axis::X, value: 0.0 };
        assert!(matches!(
            Constraints::new(5, 3).fix_plane(&pts, x0),
            Err(Error::Shape { expected: 5, got: 4, .. })
        ));
        assert!(matches!(
            Constraints::new(4, 1).slide_plane(&pts, x0),
            Err(Error::InvalidParameter { .. })
        ));
    }
}

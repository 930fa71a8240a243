//! Validated triangle meshes.

use crate::error::{Error, Result};
use nalgebra::Vector3;

/// A 3-D point or vector (`nalgebra::Vector3<f64>`).
pub type Vec3 = Vector3<f64>;

/// Relative threshold below which an element counts as degenerate.
///
/// A triangle is degenerate when `area <= DEGENERACY_TOLERANCE * l_max²` (its height is below
/// `2·10⁻¹²` of its longest edge); a tetrahedron when `|volume| <= DEGENERACY_TOLERANCE * l_max³`.
/// The value sits a few thousand ulps above rounding noise of `f64` cross products, so only
/// elements that are flat to working precision are rejected.
pub const DEGENERACY_TOLERANCE: f64 = 1e-12;

/// A triangle mesh: vertex positions and triangles (counter-clockwise vertex triples).
///
/// Construction through [`TriMesh::new`] guarantees: at least one triangle, all indices in range,
/// all coordinates finite, no triangle repeating a vertex, no triangle of zero area (see
/// [`DEGENERACY_TOLERANCE`]). Non-manifold and non-oriented meshes are allowed: query them with
/// [`crate::Topology`].
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    positions: Vec<Vec3>,
    triangles: Vec<[usize; 3]>,
}

impl TriMesh {
    /// Build and validate a mesh; the first violation found is returned as a typed error naming
    /// the element.
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[usize; 3]>) -> Result<Self> {
        validate_positions(&positions)?;
        if triangles.is_empty() {
            return Err(Error::Empty { kind: "triangle" });
        }
        let n = positions.len();
        for (t, tri) in triangles.iter().enumerate() {
            check_element("triangle", t, tri, n)?;
            let area = triangle_area(&positions, tri);
            let lmax = max_edge_len2(&positions, tri);
            if area <= DEGENERACY_TOLERANCE * lmax || area == 0.0 {
                return Err(Error::DegenerateTriangle { element: t, area, vertices: *tri });
            }
        }
        Ok(TriMesh { positions, triangles })
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Triangles as vertex-index triples.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn n_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.positions[a], self.positions[b], self.positions[c]]
    }

    /// Axis-aligned bounding box `(min, max)`.
    pub fn bounding_box(&self) -> (Vec3, Vec3) {
        bounding_box(&self.positions)
    }

    /// Replace the positions (same count), re-validating the triangles against them.
    pub fn with_positions(&self, positions: Vec<Vec3>) -> Result<Self> {
        if positions.len() != self.positions.len() {
            return Err(Error::LengthMismatch {
                what: "positions",
                expected: self.positions.len(),
                got: positions.len(),
            });
        }
        TriMesh::new(positions, self.triangles.clone())
    }

    /// A mesh from parts that are known to be in range and finite, without the area check (the
    /// writers' boundary surfaces of deformed frames). Crate-internal.
    pub(crate) fn from_parts_unchecked(positions: Vec<Vec3>, triangles: Vec<[usize; 3]>) -> Self {
        TriMesh { positions, triangles }
    }

    /// The same connectivity on `positions` for writing a deformed frame: only the count and
    /// finiteness are checked, not the triangles' areas (a frame of an animation may flatten
    /// elements; the file holds them as they are). Crate-internal: algorithms get validated meshes.
    pub(crate) fn deformed_unchecked(&self, positions: Vec<Vec3>) -> Result<Self> {
        if positions.len() != self.positions.len() {
            return Err(Error::LengthMismatch {
                what: "positions",
                expected: self.positions.len(),
                got: positions.len(),
            });
        }
        validate_positions(&positions)?;
        Ok(TriMesh { positions, triangles: self.triangles.clone() })
    }

    /// Move the data out.
    pub fn into_parts(self) -> (Vec<Vec3>, Vec<[usize; 3]>) {
        (self.positions, self.triangles)
    }

    /// The same surface with every triangle on its own three vertices (no vertex shared between
    /// triangles), so per-face colours and scalars can be stored as vertex attributes.
    ///
    /// Triangle `t` of the result is `[3t, 3t + 1, 3t + 2]`, and vertex `3t + i` sits at corner
    /// `i` of triangle `t`: it comes from vertex `self.triangles()[t][i]` (so the flattened
    /// triangle list is the map from new to old vertices). Unreferenced vertices are dropped.
    /// [`per_corner`] spreads per-face values onto the new vertices.
    pub fn unweld(&self) -> TriMesh {
        let positions = (0..self.n_triangles()).flat_map(|t| self.corners(t)).collect();
        let triangles = (0..self.n_triangles()).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        // Valid without re-checking: the same finite positions and the same triangle shapes
        // (areas and edge lengths are computed from identical coordinates), distinct indices.
        TriMesh { positions, triangles }
    }
}

/// Per-face values as per-vertex values of [`TriMesh::unweld`]: each value repeated for the
/// three vertices of its triangle (`out[3t + i] = per_face[t]`).
pub fn per_corner<T: Copy>(per_face: &[T]) -> Vec<T> {
    per_face.iter().flat_map(|&v| [v, v, v]).collect()
}

/// Check every coordinate is finite.
pub(crate) fn validate_positions(positions: &[Vec3]) -> Result<()> {
    for (v, p) in positions.iter().enumerate() {
        for axis in 0..3 {
            if !p[axis].is_finite() {
                return Err(Error::NonFiniteCoordinate { vertex: v, axis, value: p[axis] });
            }
        }
    }
    Ok(())
}

/// Check indices of one element are in range and pairwise distinct.
pub(crate) fn check_element(kind: &'static str, e: usize, idx: &[usize], n: usize) -> Result<()> {
    for (i, &a) in idx.iter().enumerate() {
        if a >= n {
            return Err(Error::IndexOutOfRange { kind, element: e, index: a, n_vertices: n });
        }
        if idx[..i].contains(&a) {
            return Err(Error::RepeatedVertex { kind, element: e, vertex: a });
        }
    }
    Ok(())
}

/// Area of a triangle given by indices, ½|(b−a)×(c−a)|.
pub(crate) fn triangle_area(p: &[Vec3], t: &[usize; 3]) -> f64 {
    0.5 * (p[t[1]] - p[t[0]]).cross(&(p[t[2]] - p[t[0]])).norm()
}

/// Squared length of the longest edge of a triangle.
pub(crate) fn max_edge_len2(p: &[Vec3], t: &[usize; 3]) -> f64 {
    let (a, b, c) = (p[t[0]], p[t[1]], p[t[2]]);
    (b - a).norm_squared().max((c - b).norm_squared()).max((a - c).norm_squared())
}

/// Axis-aligned bounding box of a point set (`(0,0,0)` twice when empty).
pub(crate) fn bounding_box(p: &[Vec3]) -> (Vec3, Vec3) {
    if p.is_empty() {
        return (Vec3::zeros(), Vec3::zeros());
    }
    let mut lo = p[0];
    let mut hi = p[0];
    for q in p {
        lo = lo.inf(q);
        hi = hi.sup(q);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> Vec<Vec3> {
        vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]
    }

    #[test]
    fn valid_triangle() {
        let m = TriMesh::new(tri(), vec![[0, 1, 2]]).unwrap();
        assert_eq!(m.n_vertices(), 3);
        assert_eq!(m.n_triangles(), 1);
    }

    #[test]
    fn rejects_each_violation_naming_the_element() {
        let e = TriMesh::new(tri(), vec![[0, 1, 2], [0, 1, 7]]).unwrap_err();
        assert!(matches!(e, Error::IndexOutOfRange { element: 1, index: 7, .. }), "{e}");
        let e = TriMesh::new(tri(), vec![[0, 0, 2]]).unwrap_err();
        assert!(matches!(e, Error::RepeatedVertex { element: 0, vertex: 0, .. }), "{e}");
        let mut p = tri();
        p[2] = Vec3::new(2.0, 0.0, 0.0);
        let e = TriMesh::new(p, vec![[0, 1, 2]]).unwrap_err();
        assert!(matches!(e, Error::DegenerateTriangle { element: 0, .. }), "{e}");
        let mut p = tri();
        p[1].y = f64::NAN;
        let e = TriMesh::new(p, vec![[0, 1, 2]]).unwrap_err();
        assert!(matches!(e, Error::NonFiniteCoordinate { vertex: 1, axis: 1, .. }), "{e}");
        let e = TriMesh::new(tri(), vec![]).unwrap_err();
        assert!(matches!(e, Error::Empty { .. }));
    }

    #[test]
    fn unweld_gives_each_triangle_its_own_vertices() {
        // Two triangles sharing the edge 1–2, and an unreferenced vertex 4.
        let mut p = tri();
        p.push(Vec3::new(1.0, 1.0, 0.5));
        p.push(Vec3::new(9.0, 9.0, 9.0));
        let m = TriMesh::new(p, vec![[0, 1, 2], [1, 3, 2]]).unwrap();
        let u = m.unweld();
        assert_eq!(u.triangles(), &[[0, 1, 2], [3, 4, 5]]);
        assert_eq!(u.n_vertices(), 6);
        // Vertex 3t + i is corner i of triangle t, copied exactly.
        let old: Vec<usize> = m.triangles().iter().flatten().copied().collect();
        assert_eq!(old, [0, 1, 2, 1, 3, 2]);
        for (new, &o) in old.iter().enumerate() {
            assert_eq!(u.positions()[new], m.positions()[o]);
        }
        for t in 0..2 {
            assert_eq!(u.corners(t), m.corners(t));
        }
        // What `new` would accept: the unwelded mesh passes validation unchanged.
        let (pos, tris) = u.clone().into_parts();
        assert_eq!(TriMesh::new(pos, tris).unwrap(), u);
        assert_eq!(per_corner(&['a', 'b']), ['a', 'a', 'a', 'b', 'b', 'b']);
        assert!(per_corner::<f64>(&[]).is_empty());
    }

    #[test]
    fn thin_but_valid_triangle_is_accepted() {
        // height 1e-9 of the base: far above the 2e-12 relative threshold.
        let p = vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.5, 1e-9, 0.0)];
        assert!(TriMesh::new(p, vec![[0, 1, 2]]).is_ok());
    }
}

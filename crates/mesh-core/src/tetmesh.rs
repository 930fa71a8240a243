//! Validated tetrahedral meshes.

use crate::error::{Error, Result};
use crate::trimesh::{
    DEGENERACY_TOLERANCE, TriMesh, Vec3, bounding_box, check_element, validate_positions,
};
use std::collections::HashMap;

/// A tetrahedral mesh: vertex positions and tetrahedra (vertex quadruples).
///
/// A tetrahedron `[a, b, c, d]` is positively oriented when `(b−a)·((c−a)×(d−a)) > 0`. Both
/// orientations are accepted by [`TetMesh::new`]; [`TetMesh::signed_volume`] reports which.
/// Construction guarantees: at least one tetrahedron, indices in range, finite coordinates, no
/// repeated vertex, no zero-volume tetrahedron (see [`DEGENERACY_TOLERANCE`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TetMesh {
    positions: Vec<Vec3>,
    tets: Vec<[usize; 4]>,
}

impl TetMesh {
    /// Build and validate a tetrahedral mesh.
    pub fn new(positions: Vec<Vec3>, tets: Vec<[usize; 4]>) -> Result<Self> {
        validate_positions(&positions)?;
        if tets.is_empty() {
            return Err(Error::Empty { kind: "tetrahedron" });
        }
        let n = positions.len();
        for (e, t) in tets.iter().enumerate() {
            check_element("tetrahedron", e, t, n)?;
            let vol = signed_volume_of(&positions, t);
            let lmax = max_edge_len(&positions, t);
            if vol.abs() <= DEGENERACY_TOLERANCE * lmax * lmax * lmax || vol == 0.0 {
                return Err(Error::DegenerateTetrahedron { element: e, volume: vol, vertices: *t });
            }
        }
        Ok(TetMesh { positions, tets })
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The same connectivity on `positions` for writing a deformed frame (count and finiteness
    /// checked, volumes not: a frame may flatten or invert elements).
    pub(crate) fn deformed_unchecked(&self, positions: Vec<Vec3>) -> Result<Self> {
        if positions.len() != self.positions.len() {
            return Err(Error::LengthMismatch {
                what: "positions",
                expected: self.positions.len(),
                got: positions.len(),
            });
        }
        crate::trimesh::validate_positions(&positions)?;
        Ok(TetMesh { positions, tets: self.tets.clone() })
    }

    /// Tetrahedra as vertex-index quadruples.
    pub fn tets(&self) -> &[[usize; 4]] {
        &self.tets
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of tetrahedra.
    pub fn n_tets(&self) -> usize {
        self.tets.len()
    }

    /// Signed volume of tetrahedron `e`: `(b−a)·((c−a)×(d−a)) / 6`.
    pub fn signed_volume(&self, e: usize) -> f64 {
        signed_volume_of(&self.positions, &self.tets[e])
    }

    /// Axis-aligned bounding box `(min, max)`.
    pub fn bounding_box(&self) -> (Vec3, Vec3) {
        bounding_box(&self.positions)
    }

    /// Move the data out.
    pub fn into_parts(self) -> (Vec<Vec3>, Vec<[usize; 4]>) {
        (self.positions, self.tets)
    }

    /// The boundary faces: triangles that belong to exactly one tetrahedron, oriented with the
    /// normal pointing out of that tetrahedron, in a deterministic order (by owning tet, then
    /// local face).
    pub fn boundary_faces(&self) -> Vec<[usize; 3]> {
        // Local faces of [a,b,c,d] with outward orientation for a positive tet.
        const FACES: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];
        let mut count: HashMap<[usize; 3], u32> = HashMap::with_capacity(self.tets.len() * 2);
        for t in &self.tets {
            for f in FACES {
                let mut key = [t[f[0]], t[f[1]], t[f[2]]];
                key.sort_unstable();
                *count.entry(key).or_insert(0) += 1;
            }
        }
        let mut out = Vec::new();
        for (e, t) in self.tets.iter().enumerate() {
            let positive = self.signed_volume(e) > 0.0;
            for f in FACES {
                let mut tri = [t[f[0]], t[f[1]], t[f[2]]];
                let mut key = tri;
                key.sort_unstable();
                if count[&key] == 1 {
                    if !positive {
                        tri.swap(1, 2);
                    }
                    out.push(tri);
                }
            }
        }
        out
    }

    /// The boundary surface as a triangle mesh over the *same* vertex array (interior vertices are
    /// kept, unreferenced, so vertex indices agree with the tet mesh).
    pub fn surface(&self) -> Result<TriMesh> {
        TriMesh::new(self.positions.clone(), self.boundary_faces())
    }
}

/// Make every tetrahedron positively oriented: the vertex order of each one with a negative
/// signed volume ([`TetMesh::signed_volume`]) is reversed by swapping its last two vertices;
/// returns how many were. Orientation of a rest tetrahedron is a convention of the file, not a
/// defect (a Kuhn split of a cube writes both), and the readers apply this before validation (or
/// after the explicit repair) so
/// that every [`TetMesh`] read from a file has positive volumes and an outward boundary
/// ([`TetMesh::boundary_faces`]). Elements with an index out of range or a non-finite or zero
/// volume are left as they are, for [`TetMesh::new`] to report.
pub fn orient_positive(positions: &[Vec3], tets: &mut [[usize; 4]]) -> usize {
    let n = positions.len();
    let mut flipped = 0;
    for t in tets.iter_mut() {
        if t.iter().all(|&v| v < n) && signed_volume_of(positions, t) < 0.0 {
            t.swap(2, 3);
            flipped += 1;
        }
    }
    flipped
}

/// Signed volume `(b−a)·((c−a)×(d−a)) / 6`.
pub(crate) fn signed_volume_of(p: &[Vec3], t: &[usize; 4]) -> f64 {
    let a = p[t[0]];
    (p[t[1]] - a).dot(&(p[t[2]] - a).cross(&(p[t[3]] - a))) / 6.0
}

fn max_edge_len(p: &[Vec3], t: &[usize; 4]) -> f64 {
    let mut m: f64 = 0.0;
    for i in 0..4 {
        for j in i + 1..4 {
            m = m.max((p[t[i]] - p[t[j]]).norm());
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_tet() -> TetMesh {
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        TetMesh::new(p, vec![[0, 1, 2, 3]]).unwrap()
    }

    #[test]
    fn volume_and_boundary() {
        let m = unit_tet();
        assert!((m.signed_volume(0) - 1.0 / 6.0).abs() < 1e-15);
        let f = m.boundary_faces();
        assert_eq!(f.len(), 4);
        // every boundary face normal points away from the centroid
        let c = Vec3::new(0.25, 0.25, 0.25);
        for t in f {
            let p = m.positions();
            let n = (p[t[1]] - p[t[0]]).cross(&(p[t[2]] - p[t[0]]));
            assert!(n.dot(&(p[t[0]] - c)) > 0.0);
        }
    }

    #[test]
    fn rejects_flat_tet() {
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        let e = TetMesh::new(p, vec![[0, 1, 2, 3]]).unwrap_err();
        assert!(matches!(e, Error::DegenerateTetrahedron { element: 0, .. }));
    }
}

//! The surface written for a mesh by the surface-only formats: a triangle mesh as is, a
//! tetrahedral mesh as its boundary with unreferenced (interior) vertices removed.

use super::MeshRef;
use crate::attributes::{ScalarField, VertexAttributes};
use crate::error::Result;
use crate::trimesh::TriMesh;
use std::borrow::Cow;

/// The triangle mesh to write for `mesh`, with `attributes` following its vertices.
pub(crate) fn as_surface<'a>(
    mesh: MeshRef<'a>,
    attributes: &'a VertexAttributes,
) -> Result<(Cow<'a, TriMesh>, Cow<'a, VertexAttributes>)> {
    match mesh {
        MeshRef::Tri(m) => Ok((Cow::Borrowed(m), Cow::Borrowed(attributes))),
        MeshRef::Tet(t) => {
            let (tri, kept) = compact(t.positions(), t.boundary_faces())?;
            Ok((Cow::Owned(tri), Cow::Owned(select(attributes, &kept))))
        }
    }
}

/// Build a triangle mesh from `triangles` over the vertices they reference, in increasing order
/// of original index; returns the mesh and the original index of each kept vertex.
fn compact(positions: &[crate::Vec3], triangles: Vec<[usize; 3]>) -> Result<(TriMesh, Vec<usize>)> {
    const UNUSED: usize = usize::MAX;
    let mut new_index = vec![UNUSED; positions.len()];
    for t in &triangles {
        for &v in t {
            new_index[v] = 0;
        }
    }
    let mut kept = Vec::new();
    for (v, slot) in new_index.iter_mut().enumerate() {
        if *slot != UNUSED {
            *slot = kept.len();
            kept.push(v);
        }
    }
    let new_positions = kept.iter().map(|&v| positions[v]).collect();
    let new_triangles = triangles.into_iter().map(|t| t.map(|v| new_index[v])).collect();
    // The positions come from a mesh (finite) and the faces are its boundary; for a deformed frame
    // (`io::frame_to_bytes`) they may be flat, and are written as they are.
    Ok((TriMesh::from_parts_unchecked(new_positions, new_triangles), kept))
}

/// The attributes of the vertices `kept`, in that order.
fn select(a: &VertexAttributes, kept: &[usize]) -> VertexAttributes {
    VertexAttributes {
        normals: a.normals.as_ref().map(|n| kept.iter().map(|&v| n[v]).collect()),
        colors: a.colors.as_ref().map(|c| kept.iter().map(|&v| c[v]).collect()),
        scalars: a
            .scalars
            .iter()
            .map(|s| ScalarField {
                name: s.name.clone(),
                values: kept.iter().map(|&v| s.values[v]).collect(),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{TetMesh, Vec3};

    #[test]
    fn tet_boundary_drops_interior_vertex() {
        // Four corners plus an interior vertex (index 2) joined to every face: 4 tets.
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.25, 0.25, 0.25),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        let (a, b, c, d, i) = (0, 1, 3, 4, 2);
        let tets = vec![[i, b, c, d], [a, i, c, d], [a, b, i, d], [a, b, c, i]];
        let t = TetMesh::new(p, tets).unwrap();
        let attrs = VertexAttributes {
            scalars: vec![ScalarField { name: "s".into(), values: vec![0.0, 1.0, 2.0, 3.0, 4.0] }],
            ..Default::default()
        };
        let (tri, at) = as_surface(MeshRef::Tet(&t), &attrs).unwrap();
        assert_eq!(tri.n_vertices(), 4);
        assert_eq!(tri.n_triangles(), 4);
        assert_eq!(at.scalars[0].values, vec![0.0, 1.0, 3.0, 4.0]);
    }
}

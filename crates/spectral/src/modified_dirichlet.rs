//! The modified Dirichlet energy A (thesis §3.3): `a_ij = ⟨N_i, N_j⟩ s_ij`, i.e.
//! `A = Σ_{k=1..3} N̂_k S N̂_k` with `N̂_k = diag(N_1^k, …, N_n^k)` the k-th components of the unit
//! vertex normals.
//!
//! A is symmetric positive semi-definite (a sum of congruences of the PSD S; docs/errata.md §2),
//! with `a_ii = s_ii`. Where the normals of two neighbours differ (a crease, a fold) the coupling
//! `a_ij` shrinks, so low modes of A can vary freely across features: that is what makes the
//! feature signatures feature-aware. `C = A − S` has zero diagonal and is indefinite (the thesis
//! claims PSD; docs/errata.md §2).
//!
//! Non-manifold edges: S is still a sum over all incident triangles, and A multiplies that sum
//! by `⟨N_i, N_j⟩` of the two endpoint normals (the normals average over all incident triangles).

use crate::error::{Error, Result};
use faer::sparse::Triplet;
use mesh_core::curvature::{NormalWeighting, vertex_normals};
use mesh_core::sparse::{SparseMatrix, from_triplets, to_triplets};
use mesh_core::{TriMesh, Vec3};

/// `A` from a stiffness matrix `S` and unit vertex normals.
pub fn modified_dirichlet_from(s: &SparseMatrix, normals: &[Vec3]) -> Result<SparseMatrix> {
    if normals.len() != s.nrows() {
        return Err(Error::Shape {
            what: "vertex normals",
            expected: s.nrows(),
            got: normals.len(),
        });
    }
    let t: Vec<_> = to_triplets(s)
        .into_iter()
        .map(|x| Triplet::new(x.row, x.col, normals[x.row].dot(&normals[x.col]) * x.val))
        .collect();
    Ok(from_triplets(s.nrows(), s.ncols(), &t)?)
}

/// `A` of a mesh: the cotan stiffness with vertex normals of the given weighting (the thesis
/// uses [`NormalWeighting::Uniform`]).
pub fn modified_dirichlet(mesh: &TriMesh, weighting: NormalWeighting) -> Result<SparseMatrix> {
    let s = mesh_core::stiffness::cotan_stiffness(mesh)?;
    modified_dirichlet_from(&s, &vertex_normals(mesh, weighting))
}

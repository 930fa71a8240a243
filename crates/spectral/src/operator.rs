//! Building an eigenproblem `K φ = λ M φ` from a mesh: which operator K (S, A or E(t)), which
//! mass M (lumped), which boundary condition, and the resulting lowest modes on mesh vertices.

use crate::boundary::{Boundary, Restricted, restrict, scatter};
use crate::error::Result;
use crate::extended_dirichlet::extended_dirichlet;
use crate::modified_dirichlet::modified_dirichlet_from;
use eigen::{EigenInfo, EigenOptions, Mass, lowest_eigenpairs};
use faer::Mat;
use mesh_core::curvature::{NormalWeighting, vertex_normals};
use mesh_core::sparse::SparseMatrix;
use mesh_core::{Topology, TriMesh};

/// Which operator's modes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OperatorKind {
    /// The cotan stiffness S (the Laplacian's Dirichlet energy): heat-kernel modes.
    Laplace,
    /// The modified Dirichlet energy A (thesis §3.3): feature modes.
    Modified(NormalWeighting),
    /// The extended family E(t) = tA + (1 − t)S (thesis §3.4).
    Extended {
        /// The family parameter t.
        t: f64,
        /// Vertex-normal weighting of A.
        weighting: NormalWeighting,
    },
}

/// The sparse operator of `kind` on all vertices.
pub fn operator_matrix(mesh: &TriMesh, kind: OperatorKind) -> Result<SparseMatrix> {
    let s = mesh_core::stiffness::cotan_stiffness(mesh)?;
    Ok(match kind {
        OperatorKind::Laplace => s,
        OperatorKind::Modified(w) => modified_dirichlet_from(&s, &vertex_normals(mesh, w))?,
        OperatorKind::Extended { t, weighting } => {
            let a = modified_dirichlet_from(&s, &vertex_normals(mesh, weighting))?;
            extended_dirichlet(&s, &a, t)?
        }
    })
}

/// The eigenproblem of `kind` on `mesh` with the lumped mass, restricted by `boundary`.
pub fn eigenproblem(mesh: &TriMesh, kind: OperatorKind, boundary: Boundary) -> Result<Restricted> {
    let k = operator_matrix(mesh, kind)?;
    let mass = mesh_core::mass::lumped_mass(mesh);
    let on_boundary = Topology::new(mesh).vertex_on_boundary();
    restrict(&k, &mass, &on_boundary, boundary)
}

/// Lowest modes of a mesh operator, as functions on all mesh vertices.
#[derive(Debug, Clone)]
pub struct MeshModes {
    /// Eigenvalues, ascending.
    pub values: Vec<f64>,
    /// `n_vertices × r` eigenfunctions (zero on the boundary for Dirichlet), M-orthonormal.
    pub vectors: Mat<f64>,
    /// The solver's full report (vectors on the unknowns only).
    pub info: EigenInfo,
    /// Mesh vertex of each unknown.
    pub index: Vec<usize>,
}

/// The lowest `k` modes (whole clusters) of `kind` on `mesh`.
pub fn mesh_modes(
    mesh: &TriMesh,
    kind: OperatorKind,
    boundary: Boundary,
    k: usize,
    opts: &EigenOptions,
) -> Result<MeshModes> {
    let p = eigenproblem(mesh, kind, boundary)?;
    let info = lowest_eigenpairs(&p.k, Mass::Diagonal(&p.mass), k, opts)?;
    let n = mesh.n_vertices();
    let r = info.values.len();
    let mut vectors = Mat::<f64>::zeros(n, r);
    for j in 0..r {
        let col: Vec<f64> = (0..p.index.len()).map(|i| info.vectors[(i, j)]).collect();
        for (v, x) in scatter(&col, &p.index, n).into_iter().enumerate() {
            vectors[(v, j)] = x;
        }
    }
    Ok(MeshModes { values: info.values.clone(), vectors, info, index: p.index })
}

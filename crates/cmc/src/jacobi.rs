//! The discrete Jacobi operator `B(t) = E(t) = tA + (1 − t)S` on interior vertices (thesis §3.5,
//! docs/errata.md §1).
//!
//! With the cotan stiffness S (`fᵀSf = ∫|∇f|²` for piecewise-linear f) and the modified Dirichlet
//! energy A (`a_ij = ⟨N_i, N_j⟩ s_ij`, `fᵀAf ≈ ∫|∇(fN)|² = ∫|∇f|² + |A|² f²`), the member
//! `t = −1`, `B = 2S − A`, discretises the Jacobi form `J(f) = ∫|∇f|² − |A|² f²` of the operator
//! `L = −Δ − |A|²`. The thesis prints `t = −2` (`b_ij = s_ij (3 − 2n_ij)`), which is wrong: it
//! reports index 3 on a stable catenoid piece. `t` stays a parameter for study.
//!
//! Functions vanish on the boundary (Dirichlet): the unknowns are the interior vertices, with the
//! lumped (barycentric) mass. A closed surface has no boundary, so every vertex is an unknown.

use crate::error::{Error, Result};
use mesh_core::curvature::{NormalWeighting, vertex_mean_curvature, vertex_normals};
use mesh_core::sparse::SparseMatrix;
use mesh_core::trimesh::Vec3;
use mesh_core::{Topology, TriMesh};
use spectral::boundary::{Boundary, restrict};
use spectral::extended_dirichlet::extended_dirichlet;
use spectral::modified_dirichlet::modified_dirichlet_from;

/// The family member of the Jacobi operator of minimal and cmc surfaces (docs/errata.md §1).
pub const JACOBI_T: f64 = -1.0;

/// Which vertex normals enter A (thesis §3.3): computed from the mesh, or supplied with it.
#[derive(Debug, Clone, PartialEq)]
pub enum Normals {
    /// [`vertex_normals`] of the mesh with this weighting; [`NormalWeighting::Uniform`] (the
    /// unweighted average of the incident triangle normals) is the thesis's choice and the
    /// default.
    Weighted(NormalWeighting),
    /// Normals supplied with the mesh (exact normals of a generator, a PLY `nx ny nz` property);
    /// they are normalised, and must be finite and non-zero.
    Given(Vec<Vec3>),
}

impl Default for Normals {
    fn default() -> Self {
        Normals::Weighted(NormalWeighting::Uniform)
    }
}

impl From<NormalWeighting> for Normals {
    fn from(w: NormalWeighting) -> Self {
        Normals::Weighted(w)
    }
}

impl Normals {
    /// A short name for reports (`averaged`, `area`, `angle`, `given`).
    pub fn name(&self) -> &'static str {
        match self {
            Normals::Weighted(NormalWeighting::Uniform) => "averaged",
            Normals::Weighted(NormalWeighting::Area) => "area",
            Normals::Weighted(NormalWeighting::Angle) => "angle",
            Normals::Given(_) => "given",
        }
    }

    /// The unit normals of `mesh`'s vertices.
    pub fn resolve(&self, mesh: &TriMesh) -> Result<Vec<Vec3>> {
        match self {
            Normals::Weighted(w) => Ok(vertex_normals(mesh, *w)),
            Normals::Given(n) => {
                if n.len() != mesh.n_vertices() {
                    return Err(Error::NormalCount { expected: mesh.n_vertices(), got: n.len() });
                }
                n.iter()
                    .enumerate()
                    .map(|(v, x)| {
                        let len = x.norm();
                        if !(len.is_finite() && len > 0.0) {
                            Err(Error::BadNormal { vertex: v, reason: format!("{x:?}") })
                        } else {
                            Ok(x / len)
                        }
                    })
                    .collect()
            }
        }
    }
}

/// The Jacobi operator of a mesh on its interior vertices.
#[derive(Debug, Clone)]
pub struct JacobiOperator {
    /// `B = E(t)` restricted to the interior vertices (symmetric, indefinite in general).
    pub b: SparseMatrix,
    /// Lumped masses of the interior vertices (the SPD `M` of `B φ = λ M φ`).
    pub mass: Vec<f64>,
    /// Mesh vertex of each unknown.
    pub index: Vec<usize>,
    /// The discrete mean curvature `H_i` of each unknown
    /// ([`vertex_mean_curvature`]).
    pub mean_curvature: Vec<f64>,
    /// The family parameter used.
    pub t: f64,
    /// Vertices of the mesh.
    pub n_vertices: usize,
    /// Total area of the mesh (sets the scale of the zero tolerance).
    pub area: f64,
    /// The unit vertex normals used in A (all vertices).
    pub normals: Vec<Vec3>,
}

/// Reject meshes on which the index is not defined: non-manifold edges or vertices.
pub fn check_manifold(topo: &Topology) -> Result<()> {
    let edges = topo.nonmanifold_edges();
    let vertices = topo.nonmanifold_vertices();
    if edges.is_empty() && vertices.is_empty() {
        return Ok(());
    }
    Err(Error::NonManifold {
        edges: edges.len(),
        vertices: vertices.len(),
        first_edge: edges.first().map(|&e| topo.edges()[e]),
        first_vertex: vertices.first().copied(),
    })
}

/// `B(t) = tA + (1 − t)S` on the interior vertices of `mesh`, with the lumped mass; `t = −1`
/// ([`JACOBI_T`]) is the Jacobi operator `2S − A`.
pub fn jacobi_operator(mesh: &TriMesh, normals: &Normals, t: f64) -> Result<JacobiOperator> {
    if !t.is_finite() {
        return Err(Error::InvalidParameter { name: "t", reason: format!("{t} is not finite") });
    }
    let topo = Topology::new(mesh);
    check_manifold(&topo)?;
    let n = normals.resolve(mesh)?;
    let s = mesh_core::stiffness::cotan_stiffness(mesh)?;
    let a = modified_dirichlet_from(&s, &n).map_err(Error::from)?;
    let e = extended_dirichlet(&s, &a, t)?;
    let mass = mesh_core::mass::lumped_mass(mesh);
    let h = vertex_mean_curvature(&s, mesh.positions(), &mass, &n)?;
    let r = restrict(&e, &mass, &topo.vertex_on_boundary(), Boundary::Dirichlet)?;
    Ok(JacobiOperator {
        b: r.k,
        mass: r.mass,
        mean_curvature: r.index.iter().map(|&i| h[i]).collect(),
        index: r.index,
        t,
        n_vertices: mesh.n_vertices(),
        area: mesh_core::geometry::total_area(mesh),
        normals: n,
    })
}

impl JacobiOperator {
    /// Number of unknowns (interior vertices).
    pub fn n(&self) -> usize {
        self.index.len()
    }

    /// A field on the unknowns scattered to all mesh vertices (0 on the boundary).
    pub fn scatter(&self, values: &[f64]) -> Vec<f64> {
        spectral::boundary::scatter(values, &self.index, self.n_vertices)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::generate::{self, IcosphereParams};
    use mesh_core::sparse::symmetry_error;

    #[test]
    fn jacobi_is_symmetric_and_is_two_s_minus_a() {
        let g = generate::icosphere(&IcosphereParams { subdivisions: 2, radius: 1.0 }).unwrap();
        let op = jacobi_operator(&g.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T)
            .unwrap();
        let s = mesh_core::stiffness::cotan_stiffness(&g.mesh).unwrap();
        let a = spectral::modified_dirichlet::modified_dirichlet(&g.mesh, NormalWeighting::Uniform)
            .unwrap();
        // Entrywise 2S − A; both S and A have entries O(1), so rounding is ~1e-15.
        let mut diff = 0.0f64;
        for t in mesh_core::sparse::to_triplets(&op.b) {
            let want = 2.0 * dense_entry(&s, t.row, t.col) - dense_entry(&a, t.row, t.col);
            diff = diff.max((t.val - want).abs());
        }
        assert!(diff < 1e-13, "max |B − (2S − A)| = {diff:e}");
        assert!(symmetry_error(&op.b) < 1e-14);
        assert_eq!(op.n(), g.mesh.n_vertices());
    }

    fn dense_entry(m: &SparseMatrix, i: usize, j: usize) -> f64 {
        let cp = m.col_ptr();
        let ri = m.row_idx();
        let v = m.val();
        (cp[j]..cp[j + 1]).find(|&p| ri[p] == i).map_or(0.0, |p| v[p])
    }

    #[test]
    fn given_normals_are_checked() {
        let g = generate::icosphere(&IcosphereParams { subdivisions: 1, radius: 1.0 }).unwrap();
        let short = Normals::Given(vec![Vec3::new(0.0, 0.0, 1.0); 3]);
        assert!(matches!(
            jacobi_operator(&g.mesh, &short, JACOBI_T),
            Err(Error::NormalCount { got: 3, .. })
        ));
        let mut bad = g.normals.clone().unwrap();
        bad[5] = Vec3::zeros();
        assert!(matches!(
            jacobi_operator(&g.mesh, &Normals::Given(bad), JACOBI_T),
            Err(Error::BadNormal { vertex: 5, .. })
        ));
        assert!(
            jacobi_operator(&g.mesh, &Normals::Weighted(NormalWeighting::Uniform), f64::NAN)
                .is_err()
        );
    }
}

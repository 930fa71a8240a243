//! Boundary conditions of the operators: natural (free) or Dirichlet (restriction to interior
//! vertices, with the index map back to the mesh).

use crate::error::{Error, Result};
use mesh_core::sparse::{SparseMatrix, principal_submatrix};

/// How the mesh boundary enters an eigenproblem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Boundary {
    /// Natural (Neumann) boundary: all vertices are unknowns.
    #[default]
    Free,
    /// Functions vanish on the boundary: only interior vertices are unknowns.
    Dirichlet,
}

/// A stiffness / mass pair restricted to the unknowns, with `index[k]` = mesh vertex of unknown k.
#[derive(Debug, Clone)]
pub struct Restricted {
    /// The operator on the unknowns.
    pub k: SparseMatrix,
    /// Lumped masses of the unknowns.
    pub mass: Vec<f64>,
    /// Mesh vertex of each unknown.
    pub index: Vec<usize>,
}

/// Restrict `(K, mass)` to the vertices where `free[v]` is true (Dirichlet), or keep all.
pub fn restrict(
    k: &SparseMatrix,
    mass: &[f64],
    on_boundary: &[bool],
    boundary: Boundary,
) -> Result<Restricted> {
    match boundary {
        Boundary::Free => {
            Ok(Restricted { k: k.clone(), mass: mass.to_vec(), index: (0..mass.len()).collect() })
        }
        Boundary::Dirichlet => {
            let keep: Vec<bool> = on_boundary.iter().map(|b| !b).collect();
            if !keep.iter().any(|&x| x) {
                return Err(Error::NoInteriorVertex);
            }
            let (sub, index) = principal_submatrix(k, &keep)?;
            let mass = index.iter().map(|&i| mass[i]).collect();
            Ok(Restricted { k: sub, mass, index })
        }
    }
}

/// Scatter values on the unknowns back to all mesh vertices (boundary vertices get 0).
pub fn scatter(values: &[f64], index: &[usize], n_vertices: usize) -> Vec<f64> {
    let mut out = vec![0.0; n_vertices];
    for (k, &v) in index.iter().enumerate() {
        out[v] = values[k];
    }
    out
}

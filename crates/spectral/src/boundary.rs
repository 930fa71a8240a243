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

/// Restrict `(K, mass)` to the vertices where `on_boundary[v]` is false (Dirichlet), or keep all
/// (free). `K` must be `n × n` with `n = mass.len() = on_boundary.len()`, else [`Error::Shape`].
pub fn restrict(
    k: &SparseMatrix,
    mass: &[f64],
    on_boundary: &[bool],
    boundary: Boundary,
) -> Result<Restricted> {
    let n = mass.len();
    for (what, got) in [
        ("operator rows", k.nrows()),
        ("operator columns", k.ncols()),
        ("boundary flags", on_boundary.len()),
    ] {
        if got != n {
            return Err(Error::Shape { what, expected: n, got });
        }
    }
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

/// Scatter values on the unknowns back to all mesh vertices (boundary vertices get 0):
/// `out[index[k]] = values[k]`, with `index` the map of a [`Restricted`].
///
/// # Panics
/// If `values` and `index` differ in length or an index is not below `n_vertices` (a kernel on
/// the solver's own index map; [`restrict`] is where user data is checked).
#[track_caller]
pub fn scatter(values: &[f64], index: &[usize], n_vertices: usize) -> Vec<f64> {
    assert_eq!(values.len(), index.len(), "scatter: one value per unknown");
    assert!(
        index.iter().all(|&v| v < n_vertices),
        "scatter: an index is not below the vertex count {n_vertices}"
    );
    let mut out = vec![0.0; n_vertices];
    for (k, &v) in index.iter().enumerate() {
        out[v] = values[k];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;
    use mesh_core::sparse::from_triplets;

    fn path3() -> SparseMatrix {
        let t = [(0, 0, 1.0), (0, 1, -1.0), (1, 0, -1.0), (1, 1, 2.0), (1, 2, -1.0), (2, 1, -1.0)];
        let t: Vec<_> = t.iter().map(|&(i, j, v)| Triplet::new(i, j, v)).collect();
        from_triplets(3, 3, &t).unwrap()
    }

    #[test]
    fn restrict_rejects_shapes_that_disagree() {
        let k = path3();
        let bad_mass = restrict(&k, &[1.0; 2], &[false; 2], Boundary::Free);
        assert!(matches!(
            bad_mass,
            Err(Error::Shape { what: "operator rows", expected: 2, got: 3 })
        ));
        let bad_flags = restrict(&k, &[1.0; 3], &[true, false], Boundary::Dirichlet);
        assert!(matches!(
            bad_flags,
            Err(Error::Shape { what: "boundary flags", expected: 3, got: 2 })
        ));
        let ok = restrict(&k, &[1.0, 2.0, 3.0], &[true, false, true], Boundary::Dirichlet).unwrap();
        assert_eq!((ok.index.as_slice(), ok.mass.as_slice()), (&[1usize][..], &[2.0][..]));
        assert_eq!(scatter(&[5.0], &ok.index, 3), vec![0.0, 5.0, 0.0]);
    }

    #[test]
    #[should_panic(expected = "scatter: an index is not below the vertex count 2")]
    fn scatter_panics_on_an_index_out_of_range() {
        scatter(&[1.0], &[2], 2);
    }

    #[test]
    #[should_panic(expected = "scatter: one value per unknown")]
    fn scatter_panics_on_a_length_mismatch() {
        scatter(&[1.0, 2.0], &[0], 2);
    }
}

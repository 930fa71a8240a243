//! The linearised model (thesis §2.2.3, eq. 2.10): at a state `x̂`, the metric `M`, the
//! stiffness `K = ∇²V(x̂)` and the constant force `G = ∇V(x̂)` of a `dynamics` potential, so
//! that the linear dynamics are `M ü + (αM + βK) u̇ + K u + G = 0` with `u = x − x̂`.

use crate::error::{Error, Result, check_finite, check_len};
use dynamics::chain::Rod;
use dynamics::luxo::Luxo;
use dynamics::model::MeshModel;
use faer::sparse::Triplet;
use mesh_core::sparse::{SparseMatrix, from_triplets};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// The metric `M`: lumped (diagonal, mesh models: a vertex mass per coordinate) or dense
/// (generalized coordinates of chains, `M = DᵀND`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassMatrix {
    /// Diagonal entries, one per coordinate.
    Lumped(#[serde(with = "crate::bits::vec")] Vec<f64>),
    /// A dense symmetric positive definite `n × n` matrix, row-major.
    Dense {
        /// Size `n`.
        n: usize,
        /// Entries, row-major.
        #[serde(with = "crate::bits::vec")]
        values: Vec<f64>,
    },
}

impl MassMatrix {
    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        match self {
            MassMatrix::Lumped(d) => d.len(),
            MassMatrix::Dense { n, .. } => *n,
        }
    }

    /// `M x` (`x` of length [`MassMatrix::dim`]).
    pub(crate) fn apply(&self, x: &[f64]) -> Vec<f64> {
        match self {
            MassMatrix::Lumped(d) => d.iter().zip(x).map(|(m, v)| m * v).collect(),
            MassMatrix::Dense { n, values } => (0..*n)
                .map(|i| values[i * n..(i + 1) * n].iter().zip(x).map(|(a, b)| a * b).sum())
                .collect(),
        }
    }

    pub(crate) fn lumped(&self) -> Option<&[f64]> {
        match self {
            MassMatrix::Lumped(d) => Some(d),
            MassMatrix::Dense { .. } => None,
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            MassMatrix::Lumped(d) => {
                if let Some(i) = d.iter().position(|m| !(m.is_finite() && *m > 0.0)) {
                    return Err(Error::InvalidParameter {
                        name: format!("mass of coordinate {i}"),
                        value: d[i],
                        reason: "lumped masses must be finite and > 0",
                    });
                }
                Ok(())
            }
            MassMatrix::Dense { n, values } => {
                check_len(|| "dense mass matrix".into(), n * n, values.len())?;
                check_finite(|| "dense mass matrix".into(), values)?;
                for i in 0..*n {
                    for j in 0..i {
                        let (a, b) = (values[i * n + j], values[j * n + i]);
                        if (a - b).abs() > 1e-12 * (a.abs() + b.abs()) {
                            return Err(Error::InvalidParameter {
                                name: format!("dense mass entry ({i}, {j})"),
                                value: a - b,
                                reason: "the mass matrix must be symmetric",
                            });
                        }
                    }
                }
                Ok(())
            }
        }
    }
}

/// A linearised model: what the preprocess needs from a `dynamics` potential.
///
/// * `linearisation` — the state `x̂` the model is linearised at (default: the rest state);
/// * `mass` — `M` (lumped for meshes);
/// * `stiffness` — `K = ∇²V(x̂)` (sparse, symmetric);
/// * `gradient` — `G = ∇V(x̂)` (the constant force: gravity at a rest state, plus the elastic
///   force away from it);
/// * `point_dim` — coordinates per point (3 for meshes, 1 for generalized coordinates), the
///   unit in which vertices are named (fixed vertices, partial keyframes, uniform velocities).
///
/// Gravity is part of the potential (`dynamics::model::MeshModel::stvk_with_gravity`,
/// `shell_with_gravity` take an acceleration vector; the zero vector is no gravity), so it
/// enters `G`, and the stiffness scale `s` scales it with the rest of the potential (§2.6).
#[derive(Debug, Clone)]
pub struct LinearisedModel {
    point_dim: usize,
    linearisation: Vec<f64>,
    mass: MassMatrix,
    stiffness: SparseMatrix,
    gradient: Vec<f64>,
}

fn dense_to_sparse(k: &DMatrix<f64>) -> Result<SparseMatrix> {
    let n = k.nrows();
    let t: Vec<_> = (0..n)
        .flat_map(|j| (0..n).map(move |i| (i, j)))
        .filter(|&(i, j)| k[(i, j)] != 0.0 || i == j)
        .map(|(i, j)| Triplet::new(i, j, k[(i, j)]))
        .collect();
    Ok(from_triplets(n, n, &t).map_err(dynamics::Error::from)?)
}

fn dense_mass(m: &DMatrix<f64>) -> MassMatrix {
    let n = m.nrows();
    MassMatrix::Dense { n, values: (0..n * n).map(|k| m[(k / n, k % n)]).collect() }
}

impl LinearisedModel {
    /// A model from its parts (validated: shapes, finite values, positive lumped masses,
    /// `point_dim ≥ 1` dividing the dimension).
    pub fn new(
        point_dim: usize,
        linearisation: Vec<f64>,
        mass: MassMatrix,
        stiffness: SparseMatrix,
        gradient: Vec<f64>,
    ) -> Result<Self> {
        let n = linearisation.len();
        if point_dim == 0 || !n.is_multiple_of(point_dim) || n == 0 {
            return Err(Error::InvalidParameter {
                name: "coordinates per point".into(),
                value: point_dim as f64,
                reason: "must be >= 1 and divide the (non-zero) number of coordinates",
            });
        }
        check_finite(|| "linearisation state".into(), &linearisation)?;
        check_len(|| "mass".into(), n, mass.dim())?;
        mass.validate()?;
        check_len(|| "stiffness rows".into(), n, stiffness.nrows())?;
        check_len(|| "stiffness columns".into(), n, stiffness.ncols())?;
        check_finite(|| "stiffness".into(), stiffness.val())?;
        check_len(|| "gradient".into(), n, gradient.len())?;
        check_finite(|| "gradient".into(), &gradient)?;
        Ok(LinearisedModel { point_dim, linearisation, mass, stiffness, gradient })
    }

    /// A mesh model (shell or StVK) linearised at `at` (default: its rest state, through the
    /// Lemma 1 fast path of `dynamics`). Gravity is whatever the model's potential holds.
    pub fn from_mesh_model(model: &MeshModel, at: Option<&[f64]>) -> Result<Self> {
        let (x, g, k) = match at {
            None => {
                let (g, k) = model.potential.rest_gradient_and_hessian(&model.rest)?;
                (model.rest.clone(), g, k)
            }
            Some(x) => {
                check_len(|| "linearisation state".into(), model.rest.len(), x.len())?;
                (x.to_vec(), model.potential.gradient(x)?, model.potential.hessian(x)?)
            }
        };
        Self::new(3, x, MassMatrix::Lumped(model.mass.clone()), k, g)
    }

    /// A planar rod (`dynamics::chain`) linearised at `at` (default: its rest state), with the
    /// dense metric `M(x̂)`; one coordinate per point.
    pub fn from_rod(rod: &Rod, at: Option<&[f64]>) -> Result<Self> {
        rod.validate()?;
        let x = at.map_or_else(|| rod.rest_state(), <[f64]>::to_vec);
        let (g, k, m) = (rod.gradient(&x)?, rod.hessian(&x)?, rod.mass_matrix(&x)?);
        Self::new(1, x, dense_mass(&m), dense_to_sparse(&k)?, g)
    }

    /// The Luxo lamp (`dynamics::luxo`) linearised at `at` (default: its rest state).
    pub fn from_luxo(lamp: &Luxo, at: Option<&[f64]>) -> Result<Self> {
        lamp.validate()?;
        let x = at.map_or_else(|| lamp.rest_state(), <[f64]>::to_vec);
        let (g, k) = lamp.derivatives(&x)?;
        let m = lamp.mass_matrix(&x)?;
        Self::new(1, x, dense_mass(&m), dense_to_sparse(&k)?, g)
    }

    /// Coordinates per point.
    pub fn point_dim(&self) -> usize {
        self.point_dim
    }

    /// Number of coordinates `n`.
    pub fn dim(&self) -> usize {
        self.linearisation.len()
    }

    /// The linearisation state `x̂`.
    pub fn linearisation(&self) -> &[f64] {
        &self.linearisation
    }

    /// The metric `M`.
    pub fn mass(&self) -> &MassMatrix {
        &self.mass
    }

    /// `K = ∇²V(x̂)`.
    pub fn stiffness(&self) -> &SparseMatrix {
        &self.stiffness
    }

    /// `G = ∇V(x̂)`.
    pub fn gradient(&self) -> &[f64] {
        &self.gradient
    }
}

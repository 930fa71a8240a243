//! St. Venant–Kirchhoff tetrahedral solids (thesis §2.3.3, docs/errata.md §8), in the form of
//! eq. (2.13).
//!
//! Per tetrahedron, `F = D_s D_m⁻¹` (`D_s = [x₁−x₀, x₂−x₀, x₃−x₀]`, `D_m` the same at rest),
//! Green strain `E = ½(FᵀF − I)`, energy density `W = μ tr(E²) + (λ/2)(tr E)²`, energy `V̄ W`.
//! As eq. (2.13): components `f = (E₀₀, E₁₁, E₂₂, E₀₁, E₀₂, E₁₂, tr E)` (all 0 at rest) with
//! weights `V̄ (2μ, 2μ, 2μ, 4μ, 4μ, 4μ, λ)`, so `½ Σ ω f² = V̄ W`. At rest its Hessian is the
//! linear-elasticity stiffness ([`linear_elasticity_stiffness`]).

use crate::cell::{CellFunctions, Energy, RestedCells};
use crate::error::{Error, Result};
use crate::shell::flatten;
use mesh_core::TetMesh;
use mesh_core::sparse::SparseMatrix;
use nalgebra::Matrix3;
use num_dual::DualNum;

/// Elastic constants, given either way.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Material {
    /// Lamé parameters λ and μ.
    Lame {
        /// λ.
        lambda: f64,
        /// μ (shear modulus), positive.
        mu: f64,
    },
    /// Young's modulus E > 0 and Poisson ratio ν ∈ (−1, ½).
    Young {
        /// E.
        young: f64,
        /// ν.
        poisson: f64,
    },
}

impl Material {
    /// `(λ, μ)`: for Young/Poisson `λ = Eν / ((1+ν)(1−2ν))`, `μ = E / (2(1+ν))`. Rejects
    /// `ν ≥ ½` or `ν ≤ −1`, `E ≤ 0`, `μ ≤ 0`, and a non-positive bulk modulus `λ + ⅔μ`.
    pub fn lame(&self) -> Result<(f64, f64)> {
        let (l, m) = match *self {
            Material::Lame { lambda, mu } => (lambda, mu),
            Material::Young { young, poisson } => {
                if !(poisson.is_finite() && poisson < 0.5 && poisson > -1.0) {
                    return Err(Error::InvalidParameter {
                        name: "poisson",
                        reason: format!("must lie in (−1, 0.5), got {poisson}"),
                    });
                }
                if !(young.is_finite() && young > 0.0) {
                    return Err(Error::InvalidParameter {
                        name: "young",
                        reason: format!("must be positive, got {young}"),
                    });
                }
                (
                    young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson)),
                    young / (2.0 * (1.0 + poisson)),
                )
            }
        };
        if !(m.is_finite() && m > 0.0 && l.is_finite() && l + 2.0 * m / 3.0 > 0.0) {
            return Err(Error::InvalidParameter {
                name: "lame",
                reason: format!("need μ > 0 and λ + 2μ/3 > 0, got λ = {l}, μ = {m}"),
            });
        }
        Ok((l, m))
    }
}

/// Parameters of a St. Venant–Kirchhoff solid.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StvkParams {
    /// Elastic constants.
    pub material: Material,
    /// Density ρ (mass per unit volume), positive.
    pub density: f64,
}

/// The strain cells: one per tetrahedron, with `D_m⁻¹` precomputed.
#[derive(Debug, Clone)]
pub struct GreenStrain {
    /// Tetrahedra.
    pub tets: Vec<[usize; 4]>,
    /// `D_m⁻¹` per tetrahedron.
    pub dm_inv: Vec<Matrix3<f64>>,
}

impl CellFunctions<12, 7> for GreenStrain {
    fn n_cells(&self) -> usize {
        self.tets.len()
    }
    fn coords(&self, c: usize) -> [usize; 12] {
        let t = self.tets[c];
        std::array::from_fn(|a| 3 * t[a / 3] + a % 3)
    }
    fn components<D: DualNum<Primitive = f64> + Copy>(&self, c: usize, x: &[D; 12]) -> [D; 7] {
        let b = &self.dm_inv[c];
        // D_s[i][j] = x_{j+1,i} − x_{0,i}; F = D_s B.
        let ds = |i: usize, j: usize| x[3 * (j + 1) + i] - x[i];
        let f: [[D; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                ds(i, 0) * b[(0, j)] + ds(i, 1) * b[(1, j)] + ds(i, 2) * b[(2, j)]
            })
        });
        // E = ½ (FᵀF − I)
        let e = |i: usize, j: usize| {
            let s = f[0][i] * f[0][j] + f[1][i] * f[1][j] + f[2][i] * f[2][j];
            (s - if i == j { 1.0 } else { 0.0 }) * 0.5
        };
        let (e00, e11, e22) = (e(0, 0), e(1, 1), e(2, 2));
        [e00, e11, e22, e(0, 1), e(0, 2), e(1, 2), e00 + e11 + e22]
    }
}

/// `D_m` of tetrahedron `e` and its signed volume `det D_m / 6`.
fn rest_shape(mesh: &TetMesh, e: usize) -> (Matrix3<f64>, f64) {
    let p = mesh.positions();
    let t = mesh.tets()[e];
    let dm = Matrix3::from_columns(&[p[t[1]] - p[t[0]], p[t[2]] - p[t[0]], p[t[3]] - p[t[0]]]);
    (dm, dm.determinant() / 6.0)
}

/// `D_m⁻¹` and rest volumes `|det D_m| / 6` of every tetrahedron; one with `|V̄| ≤ 10⁻¹⁴ l³`
/// (or a singular `D_m`) is degenerate. The rest orientation of a tetrahedron is a convention:
/// `F = D_s D_m⁻¹` and so the energy are unchanged when the vertices of one element are
/// permuted (`D_m` and `D_s` change by the same column operations), so meshes whose
/// tetrahedra have both orientations (a Kuhn split of cubes) are accepted as they are.
fn rest_geometry(mesh: &TetMesh) -> Result<(Vec<Matrix3<f64>>, Vec<f64>)> {
    let mut inv = Vec::with_capacity(mesh.n_tets());
    let mut vol = Vec::with_capacity(mesh.n_tets());
    for e in 0..mesh.n_tets() {
        let (dm, v) = rest_shape(mesh, e);
        let l = dm.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
        if !(v.is_finite() && v.abs() > 1e-14 * l * l * l) {
            return Err(Error::DegenerateElement {
                kind: "tetrahedron",
                element: e,
                reason: format!("degenerate (volume {v:e})"),
            });
        }
        let Some(di) = dm.try_inverse() else {
            return Err(Error::DegenerateElement {
                kind: "tetrahedron",
                element: e,
                reason: "degenerate (singular rest shape)".into(),
            });
        };
        inv.push(di);
        vol.push(v.abs());
    }
    Ok((inv, vol))
}

/// The StVK energy of `mesh` with its positions as rest state.
pub fn stvk_energy(mesh: &TetMesh, p: &StvkParams) -> Result<Box<dyn Energy>> {
    let (lambda, mu) = p.material.lame()?;
    let (dm_inv, vol) = rest_geometry(mesh)?;
    let w = vol
        .iter()
        .map(|&v| {
            [
                2.0 * mu * v,
                2.0 * mu * v,
                2.0 * mu * v,
                4.0 * mu * v,
                4.0 * mu * v,
                4.0 * mu * v,
                lambda * v,
            ]
        })
        .collect();
    let cells = GreenStrain { tets: mesh.tets().to_vec(), dm_inv };
    Ok(Box::new(RestedCells::new(cells, w, flatten(mesh.positions()))?))
}

/// Lumped masses per vertex: a quarter of `ρ V̄` of every incident tetrahedron.
pub fn stvk_masses(mesh: &TetMesh, density: f64) -> Result<Vec<f64>> {
    if !(density.is_finite() && density > 0.0) {
        return Err(Error::InvalidParameter {
            name: "density",
            reason: format!("must be positive, got {density}"),
        });
    }
    Ok(mesh_core::mass::lumped_tet_mass(mesh, density)?)
}

/// The linear-elasticity stiffness, assembled directly (no autodiff) from the constant shape
/// gradients `∇N_a` of every tetrahedron:
/// `K_{ab,ij} = V̄ (λ ∂_iN_a ∂_jN_b + μ ∂_jN_a ∂_iN_b + μ δ_ij ∇N_a·∇N_b)`.
pub fn linear_elasticity_stiffness(mesh: &TetMesh, material: &Material) -> Result<SparseMatrix> {
    let (lambda, mu) = material.lame()?;
    let (dm_inv, vol) = rest_geometry(mesh)?;
    let n = 3 * mesh.n_vertices();
    let (mut pairs, mut diag) = (Vec::new(), vec![0.0; n]);
    for (e, t) in mesh.tets().iter().enumerate() {
        // ∇N_{a} for a = 1..3 are the rows of D_m⁻¹; ∇N_0 = −Σ.
        let g: [nalgebra::Vector3<f64>; 4] = {
            let r = |a: usize| dm_inv[e].row(a).transpose();
            [-(r(0) + r(1) + r(2)), r(0), r(1), r(2)]
        };
        for a in 0..4 {
            for b in 0..4 {
                for i in 0..3 {
                    for j in 0..3 {
                        let (r, c) = (3 * t[a] + i, 3 * t[b] + j);
                        if r > c {
                            continue;
                        }
                        let mut v = lambda * g[a][i] * g[b][j] + mu * g[a][j] * g[b][i];
                        if i == j {
                            v += mu * g[a].dot(&g[b]);
                        }
                        v *= vol[e];
                        if r == c { diag[r] += v } else { pairs.push((r, c, v)) }
                    }
                }
            }
        }
    }
    crate::assembly::assemble(n, &pairs, &diag)
}

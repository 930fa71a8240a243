//! The clamped tetrahedral bar against Euler–Bernoulli (docs/oracles.md §7): the lowest bending
//! eigenvalues of a StVK cantilever at its rest state.
//!
//! For a clamped–free beam of length `L`, cross-section `A = w h`, `I = w h³/12` (bending about
//! the width axis; the square section has two equal families), Young's modulus `E` and density
//! `ρ`: `λ_j = (β_j L)⁴ E I / (ρ A L⁴)` with `β₁L = 1.8751`, `β₂L = 4.6941`. Euler–Bernoulli
//! ignores shear and Poisson effects, so the comparison uses `ν = 0`.

use crate::constraints::Constraints;
use crate::error::Result;
use crate::linear::{LinearOptions, linearise};
use crate::model::MeshModel;
use crate::stvk::{Material, StvkParams};
use mesh_core::generate::{TetBarParams, tet_bar};

/// `β_j L` of the first two clamped–free modes.
pub const BETA_L: [f64; 2] = [1.875_104_068_711_961, 4.694_091_132_974_175];

/// The Euler–Bernoulli eigenvalue `λ_j = (β_j L)⁴ E h² / (12 ρ L⁴)` of mode `j ∈ {0, 1}` for a
/// square section of side `h`.
pub fn euler_bernoulli(j: usize, length: f64, side: f64, young: f64, density: f64) -> f64 {
    BETA_L[j].powi(4) * young * side * side / (12.0 * density * length.powi(4))
}

/// Result of one cantilever run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CantileverRun {
    /// Cells along the length and across (the cross-section has `across × across` cells).
    pub cells: [usize; 2],
    /// Number of tetrahedra.
    pub tets: usize,
    /// The first and second bending eigenvalue (the square section gives each twice; the
    /// lower of each pair is reported: eigenvalues 0 and 2).
    pub bending: [f64; 2],
    /// Their Euler–Bernoulli values.
    pub oracle: [f64; 2],
}

/// Clamp the `x = 0` face of a `length × side × side` StVK bar (`n_length × n_side × n_side`
/// cells, `ν = 0`) and compute its lowest bending eigenvalues.
pub fn cantilever(
    length: f64,
    side: f64,
    n_length: usize,
    n_side: usize,
    young: f64,
    density: f64,
) -> Result<CantileverRun> {
    let bar = tet_bar(&TetBarParams {
        length,
        width: side,
        height: side,
        n_length,
        n_width: n_side,
        n_height: n_side,
    })?;
    let p = StvkParams { material: Material::Young { young, poisson: 0.0 }, density };
    let model = MeshModel::stvk(&bar.mesh, &p, 0.0)?;
    let mut c = Constraints::new(model.n_vertices(), 3);
    for (v, &cl) in bar.clamped.iter().enumerate() {
        if cl {
            c.fix_point(v)?;
        }
    }
    let lin = linearise(
        &model,
        &model.rest,
        &c.subspace()?,
        &LinearOptions { k: 4, ..Default::default() },
    )?;
    Ok(CantileverRun {
        cells: [n_length, n_side],
        tets: bar.mesh.n_tets(),
        bending: [lin.eigenvalues[0], lin.eigenvalues[2]],
        oracle: [
            euler_bernoulli(0, length, side, young, density),
            euler_bernoulli(1, length, side, young, density),
        ],
    })
}

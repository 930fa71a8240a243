//! The clamped tetrahedral bar against Euler–Bernoulli (docs/oracles.md §7): the lowest bending
//! eigenvalues of a StVK cantilever at its rest state.
//!
//! For a clamped–free beam of length `L`, cross-section `A = w h`, `I = w h³/12` (bending about
//! the width axis; the square section has two equal families), Young's modulus `E` and density
//! `ρ`: `λ_j = (β_j L)⁴ E I / (ρ A L⁴)` with `β₁L = 1.8751`, `β₂L = 4.6941`. Euler–Bernoulli
//! ignores shear and Poisson effects, so the comparison uses `ν = 0`.
//!
//! Used by the `dynamics/cantilever-*` fixtures of `xtask validate` and the `cantilever` example
//! of `dynamics`.

use dynamics::Result;
use dynamics::constraints::Constraints;
use dynamics::linear::{LinearOptions, linearise};
use dynamics::model::MeshModel;
use dynamics::stvk::{Material, StvkParams};
use mesh_core::generate::{TetBarParams, tet_bar};

/// `β_j L` of the first two clamped–free modes.
pub const BETA_L: [f64; 2] = [1.875_104_068_711_961, 4.694_091_132_974_175];

/// The Euler–Bernoulli eigenvalue `λ_j = (β_j L)⁴ E h² / (12 ρ L⁴)` of mode `j ∈ {0, 1}` for a
/// square section of side `h`.
pub fn euler_bernoulli(j: usize, length: f64, side: f64, young: f64, density: f64) -> f64 {
    BETA_L[j].powi(4) * young * side * side / (12.0 * density * length.powi(4))
}

/// Result of one cantilever run.
#[derive(Debug, Clone, PartialEq)]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_bernoulli_scales_as_the_beam_formula() {
        // λ ∝ E h² / (ρ L⁴): doubling E doubles it, doubling h quadruples it, doubling L
        // divides it by 16 (exact powers of two: equal to the last bit).
        let l = euler_bernoulli(0, 1.0, 0.1, 1000.0, 1.0);
        assert_eq!(euler_bernoulli(0, 1.0, 0.1, 2000.0, 1.0), 2.0 * l);
        assert_eq!(euler_bernoulli(0, 1.0, 0.2, 1000.0, 1.0), 4.0 * l);
        assert_eq!(euler_bernoulli(0, 2.0, 0.1, 1000.0, 1.0), l / 16.0);
        assert_eq!(euler_bernoulli(0, 1.0, 0.1, 1000.0, 2.0), l / 2.0);
        // β₁L = 1.8751: λ₁ = 1.8751⁴ · 1000 · 0.01 / 12 ≈ 10.3 (the 80×8×8 bar gives 10.56).
        assert!((l - 10.30).abs() < 0.01, "{l}");
        let ratio = euler_bernoulli(1, 1.0, 0.1, 1000.0, 1.0) / l;
        assert!((ratio - (BETA_L[1] / BETA_L[0]).powi(4)).abs() < 1e-12 * ratio);
    }

    #[test]
    fn a_coarse_bar_is_stiffer_than_the_beam() {
        // Linear tetrahedra are too stiff: the FEM eigenvalue lies above Euler–Bernoulli's
        // (the fixtures check convergence from above on finer bars).
        let r = cantilever(1.0, 0.1, 10, 1, 1000.0, 1.0).unwrap();
        assert_eq!(r.cells, [10, 1]);
        assert_eq!(r.tets, 10 * 6);
        assert!(r.bending[0] > r.oracle[0], "{r:?}");
    }
}

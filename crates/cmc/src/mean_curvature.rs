//! How far a mesh is from being minimal or of constant mean curvature: the spread of the
//! discrete mean curvature over the interior vertices.
//!
//! The per-vertex `H_i = ⟨(S x)_i, N_i⟩ / (2 m_i)` is the cotan mean curvature
//! ([`mesh_core::curvature::vertex_mean_curvature`]; `S` the cotan stiffness, `m_i` the lumped
//! mass), positive on a sphere with outward normals, stored per unknown in
//! [`JacobiOperator::mean_curvature`]. The index of
//! `B = 2S − A` is the stability index only where H is constant (zero for minimal surfaces); on
//! other surfaces it is still a well-defined count of the quadratic form `∫|∇f|² − |A|² f²`, but
//! it means something else, so callers warn when the spread is large.
//!
//! On irregular meshes the pointwise cotan H has an O(1) error that oscillates from vertex to
//! vertex (valence 5 and 7 vertices of a sphere mesh err in opposite directions), so the spread is
//! measured on the mass-weighted 1-ring average `H̃_i = Σ_{j ∈ {i} ∪ N(i)} m_j H_j / Σ m_j` (over
//! interior vertices), which cancels that oscillation but not a genuine variation of H. Measured
//! (relative spread of H, then of H̃): 150° spherical cap with 16 rings 0.20 → 0.044, sphere of
//! level 2 0.14 → 0.018, torus 1.26 → 1.23, rounded box 3.1 → 2.7.

use crate::jacobi::JacobiOperator;

/// The relative spread above which a surface is reported as neither minimal nor cmc (0.1):
/// every minimal and cmc fixture (catenoid, Enneper, trinoid, spheres and caps, plate, down to
/// 8-ring hemispheres and level-2 icospheres) measures below 0.05, a torus of radii 2 and 0.5
/// about 1.2.
pub const SPREAD_WARNING: f64 = 0.1;

/// Statistics of the interior mean curvature.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MeanCurvatureSpread {
    /// Mass-weighted mean of H over the interior vertices.
    pub mean: f64,
    /// The 5th percentile of the 1-ring averaged H̃ (module docs).
    pub p05: f64,
    /// The 95th percentile of H̃.
    pub p95: f64,
    /// `(p95 − p05) · √(area / 4π)`: the spread in units of the curvature of a sphere of the
    /// same area (scale invariant).
    pub relative_spread: f64,
}

impl MeanCurvatureSpread {
    /// Whether the spread exceeds [`SPREAD_WARNING`].
    pub fn is_large(&self) -> bool {
        self.relative_spread > SPREAD_WARNING
    }
}

/// The mean-curvature spread on the unknowns of `op`, from its per-unknown `mean_curvature`;
/// the 1-rings are the sparsity pattern of `op.b` (S's pattern restricted to the unknowns).
pub fn mean_curvature_spread(op: &JacobiOperator) -> MeanCurvatureSpread {
    let (h, mass) = (&op.mean_curvature, &op.mass);
    let total: f64 = mass.iter().sum();
    let mean = h.iter().zip(mass).map(|(x, m)| x * m).sum::<f64>() / total;
    let mut smooth: Vec<f64> = (0..op.n())
        .map(|i| {
            let (mut num, mut den) = (0.0, 0.0);
            for j in op.b.row_idx_of_col(i) {
                num += mass[j] * h[j];
                den += mass[j];
            }
            num / den
        })
        .collect();
    smooth.sort_by(f64::total_cmp);
    let q = |f: f64| smooth[((smooth.len() - 1) as f64 * f).round() as usize];
    let (p05, p95) = if smooth.is_empty() { (0.0, 0.0) } else { (q(0.05), q(0.95)) };
    let scale = (op.area / (4.0 * std::f64::consts::PI)).sqrt();
    MeanCurvatureSpread { mean, p05, p95, relative_spread: (p95 - p05) * scale }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jacobi::{JACOBI_T, Normals, jacobi_operator};
    use mesh_core::curvature::NormalWeighting;
    use mesh_core::generate::{self, IcosphereParams, TorusParams};

    fn spread_of(g: &generate::Generated) -> MeanCurvatureSpread {
        let op = jacobi_operator(&g.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T)
            .unwrap();
        mean_curvature_spread(&op)
    }

    #[test]
    fn sphere_has_h_one_over_r_and_a_scale_invariant_spread() {
        let unit = generate::icosphere(&IcosphereParams { subdivisions: 3, radius: 1.0 }).unwrap();
        let big = generate::icosphere(&IcosphereParams { subdivisions: 3, radius: 4.0 }).unwrap();
        let (a, b) = (spread_of(&unit), spread_of(&big));
        // Mean H = 1/R up to the O(h²) error of the inscribed mesh (measured 0.9995 at level 3).
        assert!((a.mean - 1.0).abs() < 5e-3, "{a:?}");
        assert!((b.mean - 0.25).abs() < 5e-3 / 4.0, "{b:?}");
        assert!((a.relative_spread - b.relative_spread).abs() < 1e-12);
        assert!(!a.is_large());
    }

    #[test]
    fn a_torus_is_flagged() {
        let t = generate::torus(&TorusParams::default()).unwrap();
        assert!(spread_of(&t).is_large());
    }
}

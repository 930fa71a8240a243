//! How far a mesh is from being minimal or of constant mean curvature: the spread of the
//! discrete mean curvature over the interior vertices.
//!
//! The cotan area gradient `(S x)_i` is the integrated mean-curvature vector `2 H_i N_i m_i`
//! (Meyer et al. 2003; `S` the cotan stiffness, `m_i` the lumped mass), so
//! `H_i = ⟨(S x)_i, N_i⟩ / (2 m_i)`, positive on a sphere with outward normals. The index of
//! `B = 2S − A` is the stability index only where H is constant (zero for minimal surfaces); on
//! other surfaces it is still a well-defined count of the quadratic form `∫|∇f|² − |A|² f²`, but
//! it means something else, so callers warn when the spread is large.

use crate::error::Result;
use crate::jacobi::JacobiOperator;
use mesh_core::TriMesh;

/// The relative spread above which a surface is reported as neither minimal nor cmc (0.1):
/// every minimal and cmc fixture (catenoid, Enneper, trinoid, sphere, caps, plate at their
/// fixture resolutions) measures below 0.05, a torus of radii 2 and 0.5 measures about 1.
pub const SPREAD_WARNING: f64 = 0.1;

/// Statistics of the interior mean curvature.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MeanCurvatureSpread {
    /// Mass-weighted mean of H over the interior vertices.
    pub mean: f64,
    /// The 5th percentile of H (robust minimum: irregular vertices are isolated outliers).
    pub p05: f64,
    /// The 95th percentile of H.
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

/// The mean-curvature spread of `mesh` on the unknowns of `op` (with `op`'s normals).
pub fn mean_curvature_spread(mesh: &TriMesh, op: &JacobiOperator) -> Result<MeanCurvatureSpread> {
    let s = mesh_core::stiffness::cotan_stiffness(mesh)?;
    let mass = mesh_core::mass::lumped_mass(mesh);
    let p = mesh.positions();
    let mut sx = vec![[0.0f64; 3]; p.len()];
    for (j, pj) in p.iter().enumerate() {
        for (i, &v) in s.row_idx_of_col(j).zip(s.val_of_col(j)) {
            for d in 0..3 {
                sx[i][d] += v * pj[d];
            }
        }
    }
    let mut h: Vec<(f64, f64)> = op
        .index
        .iter()
        .map(|&i| {
            let n = &op.normals[i];
            let hn = sx[i][0] * n[0] + sx[i][1] * n[1] + sx[i][2] * n[2];
            (hn / (2.0 * mass[i]), mass[i])
        })
        .collect();
    let total: f64 = h.iter().map(|x| x.1).sum();
    let mean = h.iter().map(|x| x.0 * x.1).sum::<f64>() / total;
    h.sort_by(|a, b| a.0.total_cmp(&b.0));
    let q = |f: f64| h[((h.len() - 1) as f64 * f).round() as usize].0;
    let (p05, p95) = if h.is_empty() { (0.0, 0.0) } else { (q(0.05), q(0.95)) };
    let scale = (op.area / (4.0 * std::f64::consts::PI)).sqrt();
    Ok(MeanCurvatureSpread { mean, p05, p95, relative_spread: (p95 - p05) * scale })
}

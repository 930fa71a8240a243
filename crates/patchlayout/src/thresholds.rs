//! Mesh-scaled defaults for the flatness threshold τ and the stability threshold t of
//! Algorithm 3.
//!
//! Both thresholds are curvatures (units 1/length), so they must follow the size of the part and
//! of its fillets. The reference curvature `κ_ref` is the median per-triangle `|κmax|` over the
//! *curved* triangles, those with `|κmax| > 2/D` (`D` the bounding-box diagonal: a radius of
//! curvature below half the part's size). On a CAD part with fillets `κ_ref ≈ 1/r` of the
//! dominant fillet radius. Then
//! - `τ = ½ κ_ref`: planes give 0 to round-off, the triangles touching a fillet's tangency line
//!   get about ⅓ of `1/r` and fillet triangles touching it about ⅔ to 1 (see
//!   `docs/patchlayout.md`), so ½ sits between them;
//! - `t = ½ κ_ref`: fillets have `|κmax| − |κmin| ≈ 1/r`, spherical and toroidal corners
//!   `≈ 0 … ½/r`.
//!
//! With no curved triangle at all (a plane, or curvature radii above `D/2`), `κ_ref = 2/D`.

use mesh_core::TriMesh;
use mesh_core::curvature::Principal;

/// The reference curvature `κ_ref` of a mesh (see the module documentation).
pub fn reference_curvature(mesh: &TriMesh, faces: &[Principal]) -> f64 {
    let (lo, hi) = mesh.bounding_box();
    let diag = (hi - lo).norm();
    let floor = 2.0 / diag;
    let mut curved: Vec<f64> =
        faces.iter().map(|p| p.kmax.abs()).filter(|&k| k > floor && k.is_finite()).collect();
    if curved.is_empty() {
        return floor;
    }
    curved.sort_by(f64::total_cmp);
    curved[curved.len() / 2]
}

/// Default flatness threshold `τ = ½ κ_ref`.
pub fn default_tau(kappa_ref: f64) -> f64 {
    0.5 * kappa_ref
}

/// Default stability threshold `t = ½ κ_ref`.
pub fn default_stability(kappa_ref: f64) -> f64 {
    0.5 * kappa_ref
}

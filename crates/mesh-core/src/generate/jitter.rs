//! Seeded vertex noise: the noisy variants of the generated meshes used by tests and fixtures.

use super::invalid;
use crate::error::Result;
use crate::rng::SplitMix64;
use crate::trimesh::{TriMesh, Vec3};

/// `mesh` with every vertex moved by an independent uniform offset in the cube
/// `[−amount, amount]³`: three draws `2u − 1` (u uniform in `[0, 1)`, SplitMix64 seeded with
/// `seed`) per vertex, in vertex order. Deterministic: the same seed gives the same mesh. A
/// jitter large enough to collapse a triangle is reported as an invalid `amount`.
///
/// ```
/// use mesh_core::generate::{self, jittered};
/// let g = generate::rounded_box(&Default::default())?;
/// let noisy = jittered(&g.mesh, 1e-3, 7)?;
/// assert_eq!(noisy.triangles(), g.mesh.triangles());
/// # Ok::<(), mesh_core::Error>(())
/// ```
pub fn jittered(mesh: &TriMesh, amount: f64, seed: u64) -> Result<TriMesh> {
    if !(amount.is_finite() && amount >= 0.0) {
        return Err(invalid("amount", format!("{amount} must be finite and ≥ 0")));
    }
    let mut rng = SplitMix64::new(seed);
    let mut sym = || 2.0 * rng.next_f64() - 1.0;
    let q = mesh
        .positions()
        .iter()
        .map(|x| {
            let d = Vec3::new(sym(), sym(), sym());
            x + amount * d
        })
        .collect();
    mesh.with_positions(q)
        .map_err(|e| invalid("amount", format!("the jitter breaks the mesh ({e})")))
}

//! Parametrised surface and solid generators, used as test oracles.
//!
//! Every generator takes a parameter struct (all of them implement [`Default`], so
//! `generate::torus(&TorusParams::default())` just works) and returns a validated mesh together
//! with per-vertex boundary flags and, where the surface has an analytic normal, the exact unit
//! normals. Each function's documentation states the parametrisation it samples, the vertex and
//! triangle (or tetrahedron) counts in closed form, and the vertex numbering.
//!
//! Conventions:
//! - triangles are counter-clockwise with respect to the returned normals (outward for closed
//!   surfaces);
//! - bad parameters (zero counts, negative or non-finite lengths, out-of-range angles, sizes that
//!   would allocate more than [`MAX_ELEMENTS`] elements) are reported as
//!   [`Error::InvalidParameter`] naming the field as spelled in the parameter struct; generators
//!   never panic;
//! - the generators are deterministic: the same parameters (and seed) give bit-identical meshes.
//!
//! Surfaces: [`plate`], [`bent_plate`], [`icosphere`], [`uv_sphere`], [`spherical_cap`], [`torus`],
//! [`catenoid`], [`discrete_catenoid`], [`enneper`], [`trinoid`], [`rounded_box`] (with ground-truth
//! patch labels from [`rounded_box_labels`]), [`block`], and any implicit surface `f = 0` by
//! marching tetrahedra ([`implicit_surface`]: irregular valences and sampling, like real data).
//! Solids: [`tet_box`], [`tet_bar`], [`tet_dumbbell`].
//!
//! ```
//! use mesh_core::generate::{self, CatenoidParams, TorusParams};
//! let torus = generate::torus(&TorusParams::default())?;
//! assert_eq!(torus.mesh.n_vertices(), 48 * 24);
//! assert!(torus.boundary.iter().all(|&b| !b));
//! // The catenoid piece |u| < 1 (Dirichlet index 0; the index jumps to 1 at a = 1.19968…).
//! let piece = generate::catenoid(&CatenoidParams::symmetric(1.0))?;
//! assert_eq!(piece.boundary.iter().filter(|&&b| b).count(), 2 * 64);
//! # Ok::<(), mesh_core::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::tetmesh::TetMesh;
use crate::trimesh::{TriMesh, Vec3};

mod bent_plate;
mod block;
mod catenoid;
mod discrete_catenoid;
mod enneper;
mod implicit;
mod jitter;
mod plate;

mod rounded_box;
mod rounded_box_labels;
mod sphere;
mod spherical_cap;
mod tet;
mod torus;
mod trinoid;

pub use bent_plate::{BentPlateParams, bent_plate};
pub use block::{BlockParams, block};
pub use catenoid::{CatenoidParams, catenoid};
pub use discrete_catenoid::{DiscreteCatenoidParams, discrete_catenoid};
pub use enneper::{EnneperParams, enneper};
pub use implicit::{ImplicitParams, implicit_surface};
pub use jitter::jittered;
pub use plate::{PlateParams, plate};
pub use rounded_box::{RoundedBoxParams, rounded_box};
pub use rounded_box_labels::{
    BoxPatch, BoxPatchKind, rounded_box_labels, rounded_box_tangency_distance,
};
pub use sphere::{IcosphereParams, UvSphereParams, icosphere, uv_sphere};
pub use spherical_cap::{SphericalCapParams, spherical_cap};
pub use tet::{TetBarParams, TetBoxParams, TetDumbbellParams, tet_bar, tet_box, tet_dumbbell};
pub use torus::{TorusParams, torus};
pub use trinoid::{TrinoidParams, trinoid};

/// Largest count accepted for a single resolution parameter (cells along one direction).
pub const MAX_RESOLUTION: usize = 4096;

/// Largest number of elements (triangles or tetrahedra) a generator will allocate (2²⁵, about
/// 33 million; roughly 1 GB of index data). Larger requests are rejected as
/// [`Error::InvalidParameter`] before any allocation.
pub const MAX_ELEMENTS: usize = 1 << 25;

/// A generated triangle mesh with per-vertex metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct Generated {
    /// The validated mesh.
    pub mesh: TriMesh,
    /// Per vertex: `true` when the vertex lies on the mesh boundary (on an edge used by exactly
    /// one triangle). All `false` for closed surfaces.
    pub boundary: Vec<bool>,
    /// Exact unit normals of the sampled smooth surface at the vertices, oriented like the
    /// triangles (counter-clockwise ⇒ the face normal has a positive dot product with them).
    /// `None` where the surface has no analytic normal (sharp creases, edges or corners).
    pub normals: Option<Vec<Vec3>>,
}

/// A generated tetrahedral mesh with per-vertex metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedTet {
    /// The validated mesh; every tetrahedron is positively oriented.
    pub mesh: TetMesh,
    /// Per vertex: `true` when the vertex lies on the outer surface.
    pub boundary: Vec<bool>,
    /// Per vertex: `true` for the vertices of the `x = 0` end face (the face a cantilever is
    /// clamped at). All `false` when not meaningful.
    pub clamped: Vec<bool>,
}

/// Reject a count outside `min..=max`.
pub(crate) fn check_count(name: &'static str, value: usize, min: usize, max: usize) -> Result<()> {
    if value < min || value > max {
        return Err(Error::InvalidParameter {
            name,
            reason: format!("{value} is outside the accepted range {min}..={max}"),
        });
    }
    Ok(())
}

/// Reject a length that is not finite and strictly positive.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0) {
        return Err(Error::InvalidParameter {
            name,
            reason: format!("{value} must be finite and > 0"),
        });
    }
    Ok(())
}

/// Reject a value that is not finite.
pub(crate) fn check_finite(name: &'static str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(Error::InvalidParameter { name, reason: format!("{value} must be finite") });
    }
    Ok(())
}

/// Reject an element count above [`MAX_ELEMENTS`]; `count` is computed in `u128` by the caller
/// so that it cannot overflow.
pub(crate) fn check_elements(name: &'static str, count: u128) -> Result<()> {
    if count > MAX_ELEMENTS as u128 {
        return Err(Error::InvalidParameter {
            name,
            reason: format!(
                "the mesh would have {count} elements, more than the limit of {MAX_ELEMENTS}"
            ),
        });
    }
    Ok(())
}

/// An invalid-parameter error with a free-form reason.
pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> Error {
    Error::InvalidParameter { name, reason: reason.into() }
}

/// Build the mesh, reporting a degenerate triangle as an invalid value of parameter `name`
/// (the parameter combination is too extreme for the mesh to be representable).
pub(crate) fn build_mesh(
    name: &'static str,
    positions: Vec<Vec3>,
    triangles: Vec<[usize; 3]>,
) -> Result<TriMesh> {
    TriMesh::new(positions, triangles).map_err(|e| match e {
        Error::DegenerateTriangle { .. } => {
            invalid(name, format!("the parameters produce a degenerate mesh ({e})"))
        }
        e => e,
    })
}

/// The two counter-clockwise triangles of the quad `a, b, c, d` (counter-clockwise order),
/// split along the diagonal `a–c`.
#[inline]
pub(crate) fn quad(a: usize, b: usize, c: usize, d: usize) -> [[usize; 3]; 2] {
    [[a, b, c], [a, c, d]]
}

/// Unit normal of the Weierstrass Gauss map `g` (inverse stereographic projection):
/// `N = (2 Re g, 2 Im g, |g|² − 1) / (|g|² + 1)`.
pub(crate) fn gauss_map_normal(g_re: f64, g_im: f64) -> Vec3 {
    let g2 = g_re * g_re + g_im * g_im;
    if !g2.is_finite() {
        return Vec3::new(0.0, 0.0, 1.0);
    }
    Vec3::new(2.0 * g_re, 2.0 * g_im, g2 - 1.0) / (g2 + 1.0)
}

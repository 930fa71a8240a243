//! Discrete curvature of triangle meshes, once for the workspace: vertex normals with one
//! [`NormalWeighting`] (uniform, area, angle), the signed [`dihedral_angle`] of a hinge (generic
//! over dual numbers) and per edge, the cotan mean curvature ([`vertex_mean_curvature`]), and
//! the Hildebrandt–Polthier shape operator with its principal curvatures and directions
//! ([`vertex_shape_operators`], [`vertex_curvature`], [`face_curvature`]; thesis §4.3.1).
//!
//! Users: `spectral` and `cmc` (normals, mean curvature), `dynamics` (the hinge angle of the
//! discrete shells, thesis §2.3.2), `patchlayout` (principal curvatures, thesis chapter 4).

mod dihedral;
mod mean_curvature;
mod normals;
mod shape_operator;

pub use dihedral::{P3, cross, dihedral_angle, dihedral_angles, dot, sub};
pub use mean_curvature::vertex_mean_curvature;
pub use normals::{NormalWeighting, vertex_normals};
pub use shape_operator::{
    Principal, face_curvature, principal, tangent_basis, vertex_curvature, vertex_shape_operators,
};

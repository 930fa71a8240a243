//! # cmc
//!
//! The stability of minimal and constant-mean-curvature surfaces (thesis §3.5): the discrete
//! Jacobi operator `B = 2S − A` (the member `t = −1` of the extended Dirichlet family; the thesis
//! prints `t = −2`, which is wrong — docs/errata.md §1) on the interior vertices, and its index
//! (the number of negative eigenvalues of `B φ = λ M φ`) and nullity.
//!
//! - [`jacobi`]: the operator, with vertex normals of any [`mesh_core::curvature::NormalWeighting`]
//!   (averaged by default) or supplied ones.
//! - [`index`]: three independent counts — LDLᵀ inertia, shift-and-invert Lanczos, dense spectrum —
//!   and a checked variant that fails when they disagree.
//! - [`mean_curvature`]: how far the surface is from minimal or cmc (so a caller can warn).
//! - [`threshold`]: the zero crossing of λ₁ over a generator parameter (Brent's method).
//!
//! ```
//! use cmc::{IndexOptions, Method, Normals, jacobi_operator, stability_index, JACOBI_T};
//! use mesh_core::curvature::NormalWeighting;
//! use mesh_core::generate::{self, CatenoidParams};
//! // The catenoid piece |u| < 1.5 is past the threshold t₀ = 1.19968: index 1.
//! let piece = generate::catenoid(&CatenoidParams { nu: 16, nv: 32, ..CatenoidParams::symmetric(1.5) })?;
//! let op = jacobi_operator(&piece.mesh, &Normals::Weighted(NormalWeighting::Uniform), JACOBI_T)?;
//! let count = stability_index(&op, Method::Inertia, &IndexOptions::default())?;
//! assert_eq!((count.index, count.nullity), (1, 0));
//! # Ok::<(), cmc::Error>(())
//! ```

pub mod error;
pub mod index;
pub mod jacobi;
pub mod mean_curvature;
pub mod threshold;

pub use error::{Error, Result};
pub use index::{
    INDEX_EIGENVALUES, IndexOptions, Method, StabilityIndex, stability_index,
    stability_index_checked,
};
pub use jacobi::{JACOBI_T, JacobiOperator, Normals, jacobi_operator};
pub use mean_curvature::{MeanCurvatureSpread, mean_curvature_spread};
pub use threshold::{Crossing, lowest_eigenvalue, zero_crossing};

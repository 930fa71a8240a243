//! # spectral
//!
//! Geometry-aware operators on triangle meshes and their lower spectra (thesis chapter 3).
//!
//! - Operators: the cotan stiffness S (from `mesh_core::stiffness`), lumped and consistent masses
//!   (`mesh_core::mass`), the [`modified_dirichlet`] energy A, the [`extended_dirichlet`] family
//!   E(t) = tA + (1 − t)S, and [`boundary`] restriction (Dirichlet or free).
//! - The eigenproblems `K φ = λ M φ` they define are solved by the `eigen` crate (shift-and-invert
//!   block thick-restart Lanczos with an inertia certificate, and a dense path), which knows no
//!   mesh types.
//! - [`operator`]: mesh → eigenproblem (S, A or E(t); lumped mass; boundary) → [`operator::mesh_modes`].
//! - [`signature`]: heat-kernel and feature signatures (eq. 3.18), with default time ranges.
//! - [`distance`]: the feature distance (eq. 3.19) and similar points.

pub mod boundary;
pub mod distance;
pub mod error;
pub mod extended_dirichlet;
pub mod modified_dirichlet;
pub mod operator;
pub mod signature;

pub use boundary::Boundary;
pub use error::{Error, Result};

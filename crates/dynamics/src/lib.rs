//! # dynamics
//!
//! Deformation energies and vibration modes (thesis §2.2–2.3, §2.7, Appendix):
//!
//! - [`cell`]: the cell-based deformation energy of eq. (2.13) with num-dual derivatives per cell,
//!   the Lemma 1 rest-state Hessian, [`assembly`] in parallel and deterministically;
//! - [`potential`]: sums of energies plus gravity;
//! - models: [`shell`] (discrete shells), [`stvk`] (St. Venant–Kirchhoff tetrahedra),
//!   [`chain`] (the planar rod), [`luxo`] (the Luxo lamp); mesh models in [`model`];
//! - [`constraints`]: fixed points/coordinates and sliding planes as a subspace basis;
//! - [`kernel`]: the kernel dimension (rigid motions) decided from a computed spectrum by a
//!   relative gap;
//! - [`linear`]: the linearised model `G, K, M` and its decoupled modes (serde);
//! - [`reduction`]: Algorithm 2 (reduced spaces from poses and modes).

pub mod assembly;
pub mod block_assembly;
pub mod cell;
pub mod chain;
pub mod constraints;
pub mod dense_modes;
pub mod error;
pub mod kernel;
pub mod linear;
pub mod luxo;
pub mod model;
pub mod potential;
pub mod reduction;
pub mod shell;
pub mod stvk;

pub use error::{Error, Result};

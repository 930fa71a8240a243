//! # spacetime
//!
//! Keyframe animation of deformable objects by linearised spacetime constraints (thesis
//! chapter 2: §2.4 the problem, §2.5 wiggly splines, §2.6 one-point dynamics and Algorithm 1,
//! §2.7 reduction and Algorithm 2). Design, formulas and the tests' oracles are in
//! `docs/spacetime.md` in the workspace.
//!
//! The two phases of Algorithm 1:
//!
//! 1. **Preprocess** ([`preprocess()`]): from a [`LinearisedModel`] (`M`, `K = ∇²V(x̂)`,
//!    `G = ∇V(x̂)` of any `dynamics` potential), a constraint subspace (fixed vertices and
//!    sliding planes, `dynamics::constraints`) and a [`Space`] (full, or Algorithm 2), compute
//!    the decoupled model `(Λ, Φ, g)` — a [`DecoupledModel`], which can be saved and reloaded
//!    exactly ([`DecoupledModel::to_json`]). The kernel (rigid motions) is decided by a
//!    relative spectral gap (`dynamics::kernel`).
//! 2. **Interaction** ([`Animation::solve`]): keyframes (hard, soft, partial), velocities,
//!    damping and stiffness scale become one wiggly spline per mode (`wiggly::BatchSolver`),
//!    in one or several [`Piece`]s (compound splines with C¹ or C⁰ joints). The [`Motion`]
//!    evaluates `x(t) = x_b + Φ ω(t)` lazily ([`Motion::frame`]) or in batch
//!    ([`Motion::frames`]) and reports energies and keyframe residuals ([`Motion::report`]).
//!
//! ```
//! use std::sync::Arc;
//! use dynamics::chain::Rod;
//! use dynamics::constraints::Subspace;
//! use spacetime::{Animation, Keyframe, LinearisedModel, PreprocessOptions, Space, preprocess};
//!
//! // A 4-link rod hanging from a fixed root (Fig. 2.10), linearised at rest.
//! let rod = Rod::uniform(4, 1.0, 1.0, 2.0, 9.81, false)?;
//! let model = LinearisedModel::from_rod(&rod, None)?;
//! let sub = Subspace::full(model.dim(), 1)?;
//! let opts = PreprocessOptions::default();
//! let dec = preprocess(&model, &sub, &Space::Full, None, &opts, &eigen::NoProgress)?;
//! let straight = rod.rest_state();
//! let bent: Vec<f64> = straight.iter().enumerate().map(|(i, a)| a + 0.2 * i as f64).collect();
//! let anim = Animation::new(
//!     Arc::new(dec),
//!     vec![Keyframe::hard(0.0, straight.clone()), Keyframe::hard(2.0, bent.clone())],
//! );
//! let motion = anim.solve()?;
//! let frames = motion.frames(&[0.0, 0.5, 1.0, 1.5, 2.0])?;
//! assert_eq!(frames.len(), 5 * 4);
//! let report = motion.report(&anim)?;
//! assert!(report.keyframe_error < 1e-12);
//! # Ok::<(), spacetime::Error>(())
//! ```

#![allow(clippy::needless_range_loop)] // index loops read like the formulas they implement

pub mod animation;
mod bits;
pub mod body;
mod coupling;
pub mod error;
pub mod export;
pub mod model;
pub mod motion;
pub mod multipoint;
pub mod preprocess;
pub mod projection;
pub mod scene;

pub use animation::{Acceleration, Animation, Damping, Joint, Keyframe, Piece, Pose, Velocity};
pub use body::{Body, Elements};
pub use error::{Error, Result};
pub use model::{LinearisedModel, MassMatrix};
pub use motion::{Motion, Report, RunSplines, SolvedPiece};
pub use multipoint::{Jet, Method, Side};
pub use preprocess::{
    DecoupledModel, FORMAT_VERSION, FULL_MAX_DIM, KernelInfo, LuxoPoseModes, PoseModes,
    PreprocessOptions, ReducedSpec, RodPoseModes, ShellPoseModes, Space, SpaceInfo, StvkPoseModes,
    pose_mode_options, preprocess, preprocess_many,
};
pub use projection::Projection;
pub use scene::{Prepared, Scene, ScenePiece, SceneSpace};

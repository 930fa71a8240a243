//! # editor
//!
//! The interactive spacetime editor behind `modal serve` (thesis §2.6: after the preprocess,
//! every edit of times, soft weights, boundary velocities, damping or stiffness re-solves only
//! the wiggly splines — Algorithm 1's interaction phase). [`Server::start`] runs the
//! preprocess once on its own thread and serves a three.js page (embedded, offline) that
//! draws `x(t) = x_b + Σ w_k(t) T_k` with the reduced basis as morph targets; each edit sends
//! only the changed numbers and gets the new weights back as binary. Routes, messages and the
//! safety rules are in `docs/editor.md` of the workspace.
//!
//! [`Session`] is the same editing without HTTP: a scene's [`spacetime::Animation`], its
//! projections and motion, [`Session::apply`] for an [`Edit`] (all or nothing), the frames, a
//! glTF of what is shown and the scene file with the edits ([`Session::scene_json`]).
//!
//! ```no_run
//! let server = editor::Server::start(editor::ServeOptions::new("examples/scenes/block_jump.json"))?;
//! println!("open {}", server.url());
//! server.wait()?;
//! # Ok::<(), editor::Error>(())
//! ```

pub mod assets;
pub mod edit;
pub mod error;
pub mod server;
pub mod session;
pub mod wire;

pub use edit::{Edit, KeyframeEdit};
pub use error::{Error, Result};
pub use server::{BODY_LIMIT, ServeOptions, Server};
pub use session::{Frames, Representation, SceneInfo, Session};

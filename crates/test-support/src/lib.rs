//! # test_support
//!
//! Ground truth the workspace's tests, examples and `xtask validate` fixtures compare against,
//! kept out of the library crates' public APIs (this crate is `publish = false` and only ever a
//! dev-dependency of a library crate):
//!
//! - [`cantilever`]: the clamped StVK bar of `dynamics` against the Euler–Bernoulli beam;
//! - [`cubic`]: the clamped cubic spline (the zero-stiffness limit of wiggly and spacetime);
//! - [`free_vibration`]: an exact damped free vibration of a linear model (spacetime oracles);
//! - [`rounded_box`]: `patchlayout`'s patch kinds against the rounded-box generator's labels.

pub mod cantilever;
pub mod cubic;
pub mod free_vibration;
pub mod rounded_box;

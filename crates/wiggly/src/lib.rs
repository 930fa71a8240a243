//! # wiggly
//!
//! One-dimensional *wiggly splines* (thesis §2.4–2.5): the curves in which the linearised,
//! decoupled spacetime-constraint problem is solved, one per vibration mode. This crate knows
//! nothing of meshes; it solves many 1-D problems at once.
//!
//! ## The model
//!
//! Linearising the dynamics `M ẍ + (αM + βK) ẋ + ∇V(x) = F_art` at a state `x̂` and decoupling
//! with the generalised eigenvectors `K φ_i = λ_i M φ_i` gives, for each mode coordinate `ω`
//! (thesis eq. 2.19–2.20), the *artificial force*
//!
//! ```text
//! f(t) = ω̈ + 2δ ω̇ + λ ω + g,      δ = ½(α + β λ),
//! ```
//!
//! where `g` is the mode's share of the constant force. Free damped vibrations have `f ≡ 0`.
//! **Problem 2** (eq. 2.21): among C² curves with `ω(t_k) = κ_k` at the knots `t1 < … < tm`,
//! minimise `E_f2 = ∫ f² dt`. **Lemma 2** (eq. 2.22): in every segment the minimiser solves the
//! Euler–Lagrange equation
//!
//! ```text
//! ω'''' + 2(λ − 2δ²) ω'' + λ² ω + λ g = 0,
//! ```
//!
//! i.e. `L*L ω = −λ g` with `L = D² + 2δD + λ`, `L* = D² − 2δD + λ`. Its characteristic roots
//! are `±δ ± √(δ² − λ)` (eq. 2.24), and the particular solution is the rest position
//! `ω = −g/λ` — so the thesis' constant is `c = g/λ`, not `g/|λ|` (docs/errata.md §4). Two
//! conditions are left after interpolation and C² (4m − 4 coefficients, 4m − 6 conditions); they
//! are fixed by end conditions (eq. 2.33), by periodicity, or by minimising a regularised energy.
//!
//! ## The cases and how continuity is achieved
//!
//! §2.5.1 lists six closed forms, separated by the exact equalities `δ = 0`, `δ² = λ`, `λ = 0`
//! (oscillating `e^{∓δt}{cos, sin} ηt`; exponential `e^{(±δ±η)t}`; `δ = 0`; `δ² = λ`; `λ = 0`;
//! `λ = δ = 0`, the cubic spline) — see [`Case`]. A switch on those equalities is discontinuous
//! in floating point (docs/errata.md §6), and global time overflows (docs/errata.md §5). This crate
//! instead:
//!
//! 1. works in **local centred time** per segment, `s = t − (t_k + t_{k+1})/2 ∈ [−h/2, h/2]`;
//! 2. uses bases made of **entire functions** (`sinh(x)/x`, `sin(x)/x`, `(cosh x − 1)/x²`,
//!    power series), so one formula covers both sides of every case boundary — e.g.
//!    `sinh(δs)/δ → s` as `δ → 0`, `sin(ηs)/η → s` as `η → 0`;
//! 3. picks among five **regimes** ([`Regime`]) by the dimensionless rates `|root|·h/2` —
//!    never by an equality — with decaying exponentials anchored at the segment end they decay
//!    from, so all basis functions are bounded by 1 (no overflow for `t` up to 10³ and `δ` up
//!    to 50, or far beyond);
//! 4. defines the spline through **basis-independent conditions** (values and slopes at the
//!    segment ends, a two-point problem that is uniquely solvable for all real `(λ, δ)`), so a
//!    change of regime changes only rounding. The particular solution is `−λg·Q` with
//!    `L*L Q = 1` chosen entire in `λ` (e.g. `−(cosh ρ₂s − 1)/(ρ₁ρ₂)²` near `λ = 0`), so the
//!    spline is continuous in `g` across `λ = 0` too (where `g/λ` blows up).
//!
//! ## Solves
//!
//! * [`WigglyProblem::solve_bc`] — interpolation with velocity (eq. 2.33) or acceleration end
//!   conditions. The thesis' banded `4(m−1)` system condenses (unknowns = knot velocities) to a
//!   tridiagonal system, solved by a banded LU with partial pivoting in `O(m)`.
//! * [`WigglyProblem::solve_energy`] — the minimiser of (eq. 2.31–2.32)
//!   `E_f2 + α E_L2 + β E_v + γ E_a + Σ_j w_j (ω^{(o_j)}(t̄_j) − target_j)²` with hard
//!   interpolation and C² (null-space reduction to the two end velocities, `O(m)`), where
//!   `E_L2 = ∫ω²`, `E_v = ∫ω'²`, `E_a = ∫ω''²`, `E_f2 = ∫(ω'' + 2δω' + λω + g)²`, all over
//!   `[t1, tm]` and computed exactly per segment (closed forms, or Gauss–Legendre where it is
//!   exact to rounding). The thesis' `E_L2` per segment is `ωᵀB⁰⁰ω − 2c B⁰ω + c² (t_{k+1} − t_k)`
//!   (docs/errata.md §7: the constant term has the factor `h`); we integrate `ω²` itself,
//!   particular solution included.
//! * [`WigglyProblem::solve_periodic`] — looping splines with C² closure.
//! * [`CoupledProblem::solve`] — multi-point coupling (thesis §2.8.2): `n` linear models, one
//!   per keyframe, switched at times between the keyframes with a change of basis
//!   `ω_{j+1} = T_j ω_j + b_j` that couples the modes; interpolation, C² and end conditions, the
//!   remaining freedom minimising `E_f2`, solved as one banded KKT system in `O(n d³)`; one
//!   [`SplineBatch`] per model.
//! * [`BatchSolver`] — `d` splines on shared knots, allocation-free per spline, rayon-parallel
//!   and bit-identical for any thread count.
//!
//! Stiffness scaling ([`ModeParams::scaled`]): `(λ, g) → (sλ, sg)` keeps the rest position; the
//! exact law is that `(σ²λ, σδ, σ²g)` on knots `t_k/σ` with end velocities `σv` gives
//! `t ↦ ω(σt)`. See `docs/wiggly.md` in the workspace for the derivations.
//!
//! ```
//! use wiggly::{EndCondition, ModeParams, WigglyProblem};
//! let p = ModeParams::new(25.0, 0.5, 0.0).unwrap(); // λ = 25 (ω₀ = 5 rad/s), δ = 0.5
//! let prob = WigglyProblem::new(p, &[0.0, 1.0, 2.5], &[0.0, 1.0, 0.0]).unwrap();
//! let s = prob.solve_bc(EndCondition::Velocity(0.0), EndCondition::Velocity(0.0)).unwrap();
//! assert!((s.eval(1.0).unwrap().value - 1.0).abs() < 1e-12);
//! let frames = s.sample(11);
//! assert_eq!(frames.len(), 11);
//! assert!(s.energy().f2 > 0.0);
//! ```

#![allow(clippy::needless_range_loop)] // index loops read like the formulas they implement

mod banded;
mod basis;
mod batch;
mod coupled;
mod coupled_kkt;
mod energy;
mod error;
mod gram;
mod params;
mod periodic;
mod segment;
mod solve_bc;
mod solve_energy;
mod special;
mod spline;

pub use basis::Regime;
pub use batch::{BatchEnergy, BatchSolver, CHUNK, Ends, EvalPlan, Parallelism, SplineBatch};
pub use coupled::{CoupledProblem, CoupledSolution, CoupledSolver, KKT_TOLERANCE, Transition};
pub use error::{Error, Result};
pub use params::{Case, MAX_DELTA, MAX_LAMBDA, ModeParams};
pub use solve_bc::EndCondition;
pub use solve_energy::{EnergySpec, Order, Regularization, SoftConstraint};
pub use spline::{Energies, Sample, Spline, WigglyProblem};

//! Coupling (thesis §2.8.2, `crate::multipoint`): the models of a piece switched at the
//! midpoints between knots, the curves joined C² through the change of basis
//! `ω_{j+1} = T_j ω_j + b_j`, `T_j = Φ_{j+1}ᵀ M Φ_j`, `b_j = Φ_{j+1}ᵀ M (z_j − z_{j+1})` (exact
//! when both models span the same space), solved by `wiggly::coupled`.

use crate::animation::{Damping, Knot};
use crate::error::{Error, Result};
use crate::motion::SolvedPiece;
use crate::preprocess::DecoupledModel;
use crate::projection::Projection;
use std::sync::Arc;

/// Solve piece `p` by coupling its `members` (model index, model, the piece's knots in that
/// model's coordinates), one per knot: one [`SolvedPiece`] per model interval, in time order.
pub(crate) fn solve_coupled(
    p: usize,
    members: &[(usize, &Arc<DecoupledModel>, Vec<Knot>)],
    _damping: Damping,
    _s: f64,
    _cache: &mut Projection,
) -> Result<Vec<SolvedPiece>> {
    let _ = members;
    Err(Error::MultiPoint { piece: p, reason: "coupling is being wired".into() })
}

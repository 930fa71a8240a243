//! Coupling (thesis §2.8.2, `crate::multipoint`): the models of a piece switched at the
//! midpoints between knots, the curves joined C² through the change of basis
//! `ω_{j+1} = T_j ω_j + b_j`, `T_j = Φ_{j+1}ᵀ M Φ_j`, `b_j = Φ_{j+1}ᵀ M (z_j − z_{j+1})` (exact
//! when both models span the same space: one reduced space per piece, or the full constrained
//! space), the free parameters fixed by the total `E_f2`, solved banded by
//! `wiggly::CoupledProblem`.

use crate::animation::{Damping, Knot, KnotKind};
use crate::error::{Error, Result};
use crate::motion::{RunSplines, SolvedPiece};
use crate::preprocess::DecoupledModel;
use crate::projection::Projection;
use std::sync::Arc;
use wiggly::{CoupledProblem, EndCondition, ModeParams, Transition};

/// The mode parameters `(sλ, δ, sg)` of a model.
pub(crate) fn mode_params(
    p: usize,
    model: &DecoupledModel,
    damping: Damping,
    s: f64,
) -> Result<Vec<ModeParams>> {
    model
        .eigenvalues()
        .iter()
        .zip(model.modal_gradient())
        .enumerate()
        .map(|(i, (&l, &g))| {
            ModeParams::from_rayleigh(s * l, damping.alpha, damping.beta, s * g)
                .map_err(|e| wiggly::Error::Batch { spline: i, source: Box::new(e) })
        })
        .collect::<Result<_, _>>()
        .map_err(|source| Error::Spline { piece: p, source })
}

/// The end condition of every mode at an end knot (an acceleration, or the velocity, 0 when
/// none is given).
fn end_conditions(k: &Knot, d: usize) -> Vec<EndCondition> {
    (0..d)
        .map(|i| match &k.acceleration {
            Some(a) => EndCondition::Acceleration(a[i]),
            None => EndCondition::Velocity(k.velocity.as_deref().map_or(0.0, |v| v[i])),
        })
        .collect()
}

/// Solve piece `p` by coupling its `members` (model index, model, the piece's knots in that
/// model's coordinates), one per knot: one [`SolvedPiece`] per model interval, in time order
/// (knots `[s_{j−1}, t_j, s_j]`; the first and last model one segment).
pub(crate) fn solve_coupled(
    p: usize,
    members: &[(usize, &Arc<DecoupledModel>, Vec<Knot>)],
    damping: Damping,
    s: f64,
    cache: &mut Projection,
) -> Result<Vec<SolvedPiece>> {
    let n = members.len();
    let bad = |reason: String| Error::MultiPoint { piece: p, reason };
    if n < 2 {
        return Err(bad(format!("{n} knot(s); coupling needs at least two")));
    }
    let d = members[0].1.dim();
    if let Some((j, _)) = members.iter().enumerate().find(|(_, m)| m.1.dim() != d) {
        return Err(bad(format!(
            "model of knot {j} has dimension {}, knot 0's {d}: coupled models share one space",
            members[j].1.dim()
        )));
    }
    let times: Vec<f64> = members[0].2.iter().map(|k| k.time).collect();
    let mut params = Vec::with_capacity(n);
    let mut values = Vec::with_capacity(n);
    let mut velocities = vec![None; n];
    for (j, (_, model, knots)) in members.iter().enumerate() {
        params.push(mode_params(p, model, damping, s)?);
        match &knots[j].kind {
            KnotKind::Hard(kappa) => values.push(kappa.clone()),
            _ => {
                return Err(bad(format!(
                    "knot {j} is soft or partial; coupling interpolates hard full keyframes"
                )));
            }
        }
        if j > 0 && j + 1 < n {
            velocities[j] = knots[j].velocity.clone();
        }
    }
    let mut transitions = Vec::with_capacity(n - 1);
    for w in members.windows(2) {
        let ((a, ma, _), (b, mb, _)) = (&w[0], &w[1]);
        let (matrix, offset) = cache.transition(*a, *b, || mb.change_of_basis(ma))?;
        transitions.push(Transition { matrix, offset });
    }
    let start = end_conditions(&members[0].2[0], d);
    let end = end_conditions(&members[n - 1].2[n - 1], d);
    let werr = |source| Error::Spline { piece: p, source };
    let solution = CoupledProblem::new(&times, params.clone(), values, transitions, start, end)
        .and_then(|q| q.with_velocities(velocities))
        .and_then(|q| q.solve())
        .map_err(werr)?;
    let mut out = Vec::with_capacity(n);
    for (j, batch) in solution.into_models().into_iter().enumerate() {
        let (mi, model, knots) = &members[j];
        let kn = batch.knots().to_vec();
        let m = kn.len();
        // Knot values, mode-major, from the splines themselves (the switch values are solved).
        let mut vals = vec![0.0; d * m];
        for i in 0..d {
            let spline = batch.spline(i).ok_or_else(|| bad(format!("model {j} lost mode {i}")))?;
            vals[i * m..(i + 1) * m].copy_from_slice(spline.values());
        }
        // The keyframe knot is hard; a switch knot is not a keyframe.
        let kinds = kn
            .iter()
            .map(|&t| {
                if t == times[j] {
                    (knots[j].keyframe, knots[j].kind.clone())
                } else {
                    (None, KnotKind::Hard(Vec::new()))
                }
            })
            .collect();
        out.push(SolvedPiece::new(
            Arc::clone(model),
            *mi,
            kn,
            params[j].clone(),
            vals,
            vec![RunSplines { first: 0, last: m - 1, batch }],
            kinds,
            0.0,
        ));
    }
    Ok(out)
}

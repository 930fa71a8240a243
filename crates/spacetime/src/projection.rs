//! The mode coordinates of an animation's keyframes, kept between solves (thesis Algorithm 1:
//! the interaction phase recomputes the wiggly coefficients; the keyframes' coordinates
//! `κ = Φᵀ M (x − x_b)` and `Φᵀ M v` change only when a pose or a velocity does).
//!
//! [`crate::Animation::solve_cached`] looks every projection up in a [`Projection`] and
//! computes only the missing ones — a piece's full poses together, by one product that reads
//! `Φ` once ([`crate::DecoupledModel::coordinates_many`]). Changing times (their order too),
//! soft weights, damping or the stiffness scale needs nothing; after changing a keyframe's pose,
//! velocity or acceleration call [`Projection::forget`] for it (or [`Projection::clear`]). A
//! projection made for a different animation shape (pieces, their models, keyframe counts) is
//! cleared automatically.

use crate::animation::{Keyframe, Pose};
use crate::error::{Result, check_finite, check_len};
use crate::preprocess::DecoupledModel;
use std::collections::HashMap;

/// What was projected, per piece.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Slot {
    /// Keyframe `k`'s pose.
    Pose(usize),
    /// Keyframe `k`'s velocity (0 when it has none).
    Velocity(usize),
    /// Keyframe `k`'s acceleration.
    Acceleration(usize),
    /// The joint pose: keyframe `k` of the previous piece, in this piece's model.
    JointPose(usize),
    /// The joint velocity: keyframe `k`'s of the previous piece (or the jump), in this piece's
    /// model.
    JointVelocity(usize),
}

/// Cached mode coordinates (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct Projection {
    /// (piece, model, keyframe count) per lane — a piece's model, one lane per model of a
    /// multi-point piece — of the animation the entries belong to.
    shape: Vec<(usize, usize, usize)>,
    entries: HashMap<(usize, Slot), Vec<f64>>,
    /// Changes of basis between two models (`crate::multipoint`, coupling), by model pair.
    transitions: HashMap<(usize, usize), (Vec<f64>, Vec<f64>)>,
}

impl Projection {
    /// An empty cache.
    pub fn new() -> Self {
        Projection::default()
    }

    /// Number of cached coordinate vectors.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is cached.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Drop everything.
    pub fn clear(&mut self) {
        self.entries.clear();
        self.transitions.clear();
        self.shape.clear();
    }

    /// Drop what depends on keyframe `keyframe` of piece `piece` (its pose, velocity and
    /// acceleration, and the next piece's joint built from it).
    pub fn forget(&mut self, piece: usize, keyframe: usize) {
        let shape = &self.shape;
        self.entries.retain(|&(lane, slot), _| {
            let p = shape.get(lane).map_or(usize::MAX, |s| s.0);
            match slot {
                Slot::Pose(k) | Slot::Velocity(k) | Slot::Acceleration(k) => {
                    !(p == piece && k == keyframe)
                }
                Slot::JointPose(k) | Slot::JointVelocity(k) => !(p == piece + 1 && k == keyframe),
            }
        });
    }

    /// Clear the cache if it was made for an animation of another shape.
    pub(crate) fn match_shape(&mut self, shape: Vec<(usize, usize, usize)>) {
        if self.shape != shape {
            self.entries.clear();
            self.transitions.clear();
            self.shape = shape;
        }
    }

    /// The cached change of basis from model `a` to model `b`, or `compute`'s (then cached).
    pub(crate) fn transition(
        &mut self,
        a: usize,
        b: usize,
        compute: impl FnOnce() -> Result<(Vec<f64>, Vec<f64>)>,
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        if let Some(t) = self.transitions.get(&(a, b)) {
            return Ok(t.clone());
        }
        let t = compute()?;
        self.transitions.insert((a, b), t.clone());
        Ok(t)
    }

    /// The cached vector, or `compute`'s (then cached).
    pub(crate) fn get(
        &mut self,
        lane: usize,
        slot: Slot,
        compute: impl FnOnce() -> Result<Vec<f64>>,
    ) -> Result<Vec<f64>> {
        if let Some(v) = self.entries.get(&(lane, slot)) {
            return Ok(v.clone());
        }
        let v = compute()?;
        self.entries.insert((lane, slot), v.clone());
        Ok(v)
    }

    /// Project every full pose of piece `p` (cache lane `lane`) not cached yet (the joint
    /// pose `joint = (k, x)` of the previous piece included), validated, by one product.
    pub(crate) fn fill_poses(
        &mut self,
        m: &DecoupledModel,
        lane: usize,
        p: usize,
        joint: Option<(usize, &[f64])>,
        keyframes: &[Keyframe],
    ) -> Result<()> {
        let mut slots = Vec::new();
        let mut poses: Vec<&[f64]> = Vec::new();
        if let Some((k, x)) = joint
            && !self.entries.contains_key(&(lane, Slot::JointPose(k)))
        {
            check_len(|| format!("piece {p} joint pose"), m.n(), x.len())?;
            check_finite(|| format!("piece {p} joint pose"), x)?;
            slots.push(Slot::JointPose(k));
            poses.push(x);
        }
        for (k, kf) in keyframes.iter().enumerate() {
            if let Pose::Full(x) = &kf.pose
                && !self.entries.contains_key(&(lane, Slot::Pose(k)))
            {
                check_len(|| format!("piece {p} keyframe {k} pose"), m.n(), x.len())?;
                check_finite(|| format!("piece {p} keyframe {k} pose"), x)?;
                slots.push(Slot::Pose(k));
                poses.push(x);
            }
        }
        if poses.is_empty() {
            return Ok(());
        }
        for (slot, c) in slots.into_iter().zip(m.coordinates_many(&poses)?) {
            self.entries.insert((lane, slot), c);
        }
        Ok(())
    }
}

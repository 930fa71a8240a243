//! What is drawn: the connectivity shared by all snapshots, and the snapshots themselves.

use crate::error::{Error, Result};

/// The elements drawn in every panel, indexing the points of the snapshots. Planar models
/// (2-D rods) pass `z = 0` in their positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Geometry<'a> {
    /// A triangulated surface (or a solid's boundary), each triangle flat-shaded by Lambert's
    /// law with a fixed light, two-sided, painted back to front.
    Triangles(&'a [[usize; 3]]),
    /// A rod or chain skeleton: each segment a thick round-capped stroke, with a dot at every
    /// point a segment uses.
    Segments(&'a [[usize; 2]]),
}

impl Geometry<'_> {
    /// The number of elements (triangles or segments).
    pub fn len(&self) -> usize {
        match self {
            Geometry::Triangles(t) => t.len(),
            Geometry::Segments(s) => s.len(),
        }
    }

    /// Whether there are no elements (the panels then show only the floor and the marks).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Checks that every index is below `points`, naming the first element that is not.
    pub fn validate(&self, points: usize) -> Result<()> {
        let check = |element: usize, ids: &[usize]| match ids.iter().find(|&&i| i >= points) {
            Some(&index) => Err(Error::IndexOutOfRange { element, index, points }),
            None => Ok(()),
        };
        match self {
            Geometry::Triangles(t) => t.iter().enumerate().try_for_each(|(e, ids)| check(e, ids)),
            Geometry::Segments(s) => s.iter().enumerate().try_for_each(|(e, ids)| check(e, ids)),
        }
    }
}

/// One pose of the model at one time: a panel of the sheet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot<'a> {
    /// World positions of the points, `[x, y, z]`, the same count in every snapshot.
    pub positions: &'a [[f64; 3]],
    /// The time of the pose, placed on the panel's timeline.
    pub time: f64,
    /// Whether the pose is a keyframe: its panel gets a coloured border and corner marker.
    pub keyframe: bool,
}

impl<'a> Snapshot<'a> {
    /// A snapshot of `positions` at `time`, marked as a keyframe if `keyframe`.
    pub fn new(positions: &'a [[f64; 3]], time: f64, keyframe: bool) -> Self {
        Snapshot { positions, time, keyframe }
    }
}

/// Checks that there is at least one snapshot, that all have the length of the first, and
/// that every coordinate and time is finite; returns the number of points.
pub(crate) fn validate_snapshots(snapshots: &[Snapshot]) -> Result<usize> {
    let first = snapshots.first().ok_or(Error::NoSnapshots)?;
    let expected = first.positions.len();
    for (snapshot, s) in snapshots.iter().enumerate() {
        if s.positions.len() != expected {
            return Err(Error::SnapshotLength { snapshot, len: s.positions.len(), expected });
        }
        if let Some(point) = s.positions.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(Error::NonFiniteCoordinate { snapshot, point });
        }
        if !s.time.is_finite() {
            return Err(Error::NonFiniteTime { snapshot, time: s.time });
        }
    }
    Ok(expected)
}

//! Ground-truth patch labels of [`super::rounded_box`], read off its construction.

use super::RoundedBoxParams;
use super::block::box_surface_grid;
use super::rounded_box::grid_layout;
use crate::error::Result;
use crate::trimesh::Vec3;

/// What a triangle of the rounded box lies on, by construction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BoxPatchKind {
    /// One of the six flat faces.
    Face,
    /// One of the twelve quarter-cylinder fillets along the box edges.
    Fillet,
    /// One of the eight sphere-octant corners.
    Corner,
}

/// The ground-truth label of one rounded-box triangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct BoxPatch {
    /// Face, fillet or corner.
    pub kind: BoxPatchKind,
    /// Patch id, unique over all kinds: faces `0..6` (`2·axis + high`), fillets `6..18`
    /// (`6 + 4·axis + 2·side_b + side_c`, the fillet running along `axis`, `b < c` the other
    /// two axes, side 1 = high), corners `18..26` (`18 + 4·side_x + 2·side_y + side_z`).
    pub patch: usize,
}

/// Per triangle of `rounded_box(p)` (same order): which face, fillet or corner it samples.
///
/// The rule follows the grid of [`super::rounded_box`]: a triangle lies on the box face whose
/// normal axis its three grid points share at index 0 or `N_a`; along each of the two in-face
/// axes its cell index `i` is in a fillet zone when `i < segments/2` (low side) or
/// `i ≥ segments/2 + n_a` (high side). No fillet zone: face; one: fillet; two: corner. With
/// `radius = 0` every triangle is a face. Errors: the parameter errors of
/// [`super::rounded_box`].
pub fn rounded_box_labels(p: &RoundedBoxParams) -> Result<Vec<BoxPatch>> {
    let (half, cells) = grid_layout(p)?;
    let n = cells.map(|c| c + 2 * half);
    let (points, tris) = box_surface_grid(n);
    Ok(tris
        .iter()
        .map(|t| {
            let g = t.map(|v| points[v]);
            // The normal axis: all three grid points on the same outer grid plane.
            let normal = (0..3)
                .find(|&a| g.iter().all(|q| q[a] == g[0][a] && (q[a] == 0 || q[a] == n[a])))
                .unwrap_or(0);
            let mut side = [None::<usize>; 3];
            side[normal] = Some(usize::from(g[0][normal] == n[normal]));
            let mut zones = 0;
            for a in (0..3).filter(|&a| a != normal) {
                let cell = g.iter().map(|q| q[a]).min().unwrap_or(0);
                if cell < half {
                    side[a] = Some(0);
                    zones += 1;
                } else if cell >= half + cells[a] {
                    side[a] = Some(1);
                    zones += 1;
                }
            }
            match zones {
                0 => BoxPatch {
                    kind: BoxPatchKind::Face,
                    patch: 2 * normal + side[normal].unwrap_or(0),
                },
                1 => {
                    let axis = (0..3).find(|&a| side[a].is_none()).unwrap_or(0);
                    let others: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
                    let sb = side[others[0]].unwrap_or(0);
                    let sc = side[others[1]].unwrap_or(0);
                    BoxPatch { kind: BoxPatchKind::Fillet, patch: 6 + 4 * axis + 2 * sb + sc }
                }
                _ => {
                    let s = side.map(|s| s.unwrap_or(0));
                    BoxPatch { kind: BoxPatchKind::Corner, patch: 18 + 4 * s[0] + 2 * s[1] + s[2] }
                }
            }
        })
        .collect())
}

/// Ground truth of the rounded box's feature lines: the distance from `x` to the nearest of the
/// 24 tangency lines where a flat face meets a fillet (the line at distance `r` from a box
/// edge, on the face), for points along the straight part of a fillet at least `margin` from
/// the corner zones; `None` elsewhere (near the corners the node patches take over).
pub fn rounded_box_tangency_distance(p: &RoundedBoxParams, x: &Vec3, margin: f64) -> Option<f64> {
    let (size, r) = (p.size, p.radius);
    let mut best = None::<f64>;
    for n in 0..3 {
        for face in [0.0, size[n]] {
            for b in (0..3).filter(|&b| b != n) {
                let a = 3 - n - b;
                if x[a] < r + margin || x[a] > size[a] - r - margin {
                    continue;
                }
                for t in [r, size[b] - r] {
                    let d = ((x[n] - face).powi(2) + (x[b] - t).powi(2)).sqrt();
                    best = Some(best.map_or(d, |v: f64| v.min(d)));
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::rounded_box;
    use std::collections::BTreeSet;

    #[test]
    fn labels_match_the_surface_they_sample() {
        let p = RoundedBoxParams { size: [2.0, 1.5, 1.0], ..Default::default() };
        let g = rounded_box(&p).unwrap();
        let labels = rounded_box_labels(&p).unwrap();
        assert_eq!(labels.len(), g.mesh.n_triangles());
        let r = p.radius;
        let mut ids = [BTreeSet::new(), BTreeSet::new(), BTreeSet::new()];
        for (t, l) in labels.iter().enumerate() {
            ids[l.kind as usize].insert(l.patch);
            let c = g.mesh.corners(t);
            // Count the coordinates of the centroid that lie strictly inside the flat range
            // [r, size − r]: 2 on a face, 1 on a fillet, 0 on a corner (the centroid of a
            // triangle inside a zone stays inside it: zones are unions of whole cells).
            let m = (c[0] + c[1] + c[2]) / 3.0;
            let inside = (0..3).filter(|&a| m[a] > r && m[a] < p.size[a] - r).count();
            let expected = match l.kind {
                BoxPatchKind::Face => 2,
                BoxPatchKind::Fillet => 1,
                BoxPatchKind::Corner => 0,
            };
            assert_eq!(inside, expected, "triangle {t} labelled {l:?}, centroid {m:?}");
        }
        assert_eq!(ids.map(|s| s.len()), [6, 12, 8]);
        // Sharp box: faces only.
        let sharp = RoundedBoxParams { radius: 0.0, ..p };
        let l = rounded_box_labels(&sharp).unwrap();
        assert!(l.iter().all(|l| l.kind == BoxPatchKind::Face));
    }
}

//! A CAD-like box with filleted edges and spherical corners.

use super::block::{box_surface_grid, surface_triangle_count};
use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_finite,
    check_positive, invalid,
};
use crate::error::Result;
use crate::trimesh::Vec3;
use std::f64::consts::FRAC_PI_4;

/// Parameters of [`rounded_box`].
#[derive(Debug, Clone, PartialEq)]
pub struct RoundedBoxParams {
    /// Edge lengths of the bounding box along x, y, z (default `[2.0, 1.0, 1.0]`).
    pub size: [f64; 3],
    /// Fillet radius `r`, `0 ≤ r < min(size) / 2` (default 0.2); 0 gives a sharp box.
    pub radius: f64,
    /// Segments per fillet quarter-circle, even, `2..=4096` (default 4); ignored when
    /// `radius = 0`.
    pub segments: usize,
    /// Cells along the shortest flat side, `1..=4096` (default 8); the other flat sides get
    /// proportionally many.
    pub resolution: usize,
}

impl Default for RoundedBoxParams {
    fn default() -> Self {
        RoundedBoxParams { size: [2.0, 1.0, 1.0], radius: 0.2, segments: 4, resolution: 8 }
    }
}

/// The rounded box: the set of points at distance `r` from the inner box
/// `[r, size₀ − r] × [r, size₁ − r] × [r, size₂ − r]`, i.e. six flat faces, twelve quarter
/// cylinders of radius `r` along the edges and eight sphere octants at the corners (bounding box
/// `[0, size₀] × [0, size₁] × [0, size₂]`).
///
/// Construction: a cube-map of the box surface grid of [`super::block`]. Along axis `a` the
/// flat length `L_a = size_a − 2r` gets `n_a = max(1, round(resolution · L_a / min_b L_b))`
/// uniform cells, and each end gets `segments / 2` fillet knots with equally spaced angles
/// `θ ∈ [0°, 45°]`; a knot is a pair (clamped coordinate `c`, `τ = ±tan θ`, 0 on the flat part,
/// ±1 on the box faces). Grid point `(c, τ)` maps to `c + r · τ/|τ|` (componentwise `c`, vector
/// `τ`), so each face carries half of each adjacent fillet (split at 45°) and a third of each
/// corner octant (an equal-angle gnomonic grid). Every fillet quarter-circle is sampled at
/// `segments` equal angles.
///
/// - With `N_a = n_a + segments` (`N_a = n_a` for `r = 0`): vertices
///   `(N₀+1)(N₁+1)(N₂+1) − (N₀−1)(N₁−1)(N₂−1)`, triangles `4 (N₀N₁ + N₁N₂ + N₂N₀)`,
///   counter-clockwise seen from outside, numbered as in [`super::block`].
/// - Closed, genus 0. Normals: exact, `τ/|τ|`, for `r > 0`; `None` for the sharp box.
pub fn rounded_box(p: &RoundedBoxParams) -> Result<Generated> {
    let (half, cells) = grid_layout(p)?;
    let r = p.radius;
    let flat = p.size.map(|s| s - 2.0 * r);
    let n = cells.map(|c| c + 2 * half);

    // Knots (c, τ) per axis.
    let knots: Vec<Vec<(f64, f64)>> = (0..3)
        .map(|a| {
            let (lo, hi) = (r, p.size[a] - r);
            let mut k = Vec::with_capacity(n[a] + 1);
            let tau = |t: usize| {
                if t == half { 1.0 } else { (t as f64 * FRAC_PI_4 / half as f64).tan() }
            };
            for t in (1..=half).rev() {
                k.push((lo, -tau(t)));
            }
            for t in 0..=cells[a] {
                let c = if t == cells[a] { hi } else { lo + t as f64 * flat[a] / cells[a] as f64 };
                k.push((c, 0.0));
            }
            for t in 1..=half {
                k.push((hi, tau(t)));
            }
            if r == 0.0 {
                // Sharp box: the face knots carry τ = ±1 so that the face direction is defined.
                k[0].1 = -1.0;
                k[cells[a]].1 = 1.0;
            }
            k
        })
        .collect();

    let (points, tris) = box_surface_grid(n);
    let mut positions = Vec::with_capacity(points.len());
    let mut normals = Vec::with_capacity(points.len());
    for g in &points {
        let c = Vec3::from_fn(|a, _| knots[a][g[a]].0);
        let mut tau = Vec3::from_fn(|a, _| knots[a][g[a]].1);
        // On the surface at least one component of τ is ±1, so τ ≠ 0.
        tau.normalize_mut();
        positions.push(c + tau * r);
        normals.push(tau);
    }
    let boundary = vec![false; points.len()];
    let normals = if r > 0.0 { Some(normals) } else { None };
    Ok(Generated {
        mesh: build_mesh(if r > 0.0 { "radius" } else { "size" }, positions, tris)?,
        boundary,
        normals,
    })
}

/// Validate `p` and return `(segments / 2, flat cells per axis)` (0 fillet knots for `r = 0`),
/// the grid layout shared by [`rounded_box`] and [`super::rounded_box_labels`].
pub(crate) fn grid_layout(p: &RoundedBoxParams) -> Result<(usize, [usize; 3])> {
    for a in 0..3 {
        check_positive("size", p.size[a])?;
    }
    check_finite("radius", p.radius)?;
    let r = p.radius;
    let min_size = p.size.iter().copied().fold(f64::INFINITY, f64::min);
    if r < 0.0 || 2.0 * r >= min_size {
        return Err(invalid(
            "radius",
            format!("{r} must lie in [0, min(size) / 2) = [0, {})", 0.5 * min_size),
        ));
    }
    let half = if r > 0.0 {
        check_count("segments", p.segments, 2, MAX_RESOLUTION)?;
        if !p.segments.is_multiple_of(2) {
            return Err(invalid(
                "segments",
                format!("{} must be even (each face carries half of a fillet)", p.segments),
            ));
        }
        p.segments / 2
    } else {
        0
    };
    check_count("resolution", p.resolution, 1, MAX_RESOLUTION)?;
    let flat = p.size.map(|s| s - 2.0 * r);
    let min_flat = flat.iter().copied().fold(f64::INFINITY, f64::min);
    let mut cells = [0usize; 3];
    for a in 0..3 {
        let c = (p.resolution as f64 * flat[a] / min_flat).round().max(1.0);
        if c.is_nan() || c > MAX_RESOLUTION as f64 {
            return Err(invalid(
                "resolution",
                format!("{} gives {c} cells along axis {a}, more than 4096", p.resolution),
            ));
        }
        cells[a] = c as usize;
    }
    let n = cells.map(|c| c + 2 * half);
    check_elements("resolution", surface_triangle_count(n))?;
    Ok((half, cells))
}

//! The triangulated surface of a box (the thesis's "block" shell model), and the shared
//! box-surface grid used by [`super::rounded_box`].

use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_positive, quad,
};
use crate::error::Result;
use crate::trimesh::Vec3;
use std::collections::HashMap;

/// Parameters of [`block`].
#[derive(Debug, Clone, PartialEq)]
pub struct BlockParams {
    /// Edge lengths along x, y, z (default `[1.0, 1.0, 1.0]`).
    pub size: [f64; 3],
    /// Cells along x, y, z, each `1..=4096` (default `[4, 4, 4]`).
    pub n: [usize; 3],
}

impl Default for BlockParams {
    fn default() -> Self {
        BlockParams { size: [1.0, 1.0, 1.0], n: [4, 4, 4] }
    }
}

/// The surface of the box `[0, size₀] × [0, size₁] × [0, size₂]`, each face carrying the
/// conforming regular grid of the `n₀ × n₁ × n₂` cell grid, every grid quad split into two
/// triangles along one diagonal. Vertices on the box edges and corners are shared (welded): the
/// vertex set is exactly the set of grid points `(i h₀, j h₁, k h₂)` on the box surface.
///
/// - Vertices: `(n₀+1)(n₁+1)(n₂+1) − (n₀−1)(n₁−1)(n₂−1)`, numbered face by face
///   (+x, −x, +y, −y, +z, −z), row by row, each shared vertex at its first appearance.
/// - Triangles: `4 (n₀n₁ + n₁n₂ + n₂n₀)`, counter-clockwise seen from outside.
/// - Closed, genus 0. Normals: `None` (the box has no normal at its edges and corners).
pub fn block(p: &BlockParams) -> Result<Generated> {
    for a in 0..3 {
        check_positive("size", p.size[a])?;
        check_count("n", p.n[a], 1, MAX_RESOLUTION)?;
    }
    let n = p.n;
    check_elements("n", surface_triangle_count(n))?;
    let (points, tris) = box_surface_grid(n);
    let positions = points
        .iter()
        .map(|g| {
            Vec3::from_fn(|a, _| {
                if g[a] == n[a] { p.size[a] } else { g[a] as f64 * p.size[a] / n[a] as f64 }
            })
        })
        .collect();
    let boundary = vec![false; points.len()];
    Ok(Generated { mesh: build_mesh("size", positions, tris)?, boundary, normals: None })
}

/// `4 (n₀n₁ + n₁n₂ + n₂n₀)` in `u128`.
pub(crate) fn surface_triangle_count(n: [usize; 3]) -> u128 {
    let [a, b, c] = n.map(|x| x as u128);
    4 * (a * b + b * c + c * a)
}

/// The grid points on the surface of the `n₀ × n₁ × n₂` cell grid (as integer triples) and the
/// triangles over them, counter-clockwise seen from outside; see [`block`] for the numbering.
pub(crate) fn box_surface_grid(n: [usize; 3]) -> (Vec<[usize; 3]>, Vec<[usize; 3]>) {
    // (normal axis, on the high side?, in-face axes u, v) with u × v the outward normal.
    const FACES: [(usize, bool, usize, usize); 6] = [
        (0, true, 1, 2),
        (0, false, 2, 1),
        (1, true, 2, 0),
        (1, false, 0, 2),
        (2, true, 0, 1),
        (2, false, 1, 0),
    ];
    let n_vertices = {
        let [a, b, c] = n;
        (a + 1) * (b + 1) * (c + 1) - (a - 1) * (b - 1) * (c - 1)
    };
    let mut index: HashMap<[usize; 3], usize> = HashMap::with_capacity(n_vertices);
    let mut points: Vec<[usize; 3]> = Vec::with_capacity(n_vertices);
    let mut tris = Vec::new();
    for (axis, high, u, v) in FACES {
        let (nu, nv) = (n[u], n[v]);
        let mut ids = Vec::with_capacity((nu + 1) * (nv + 1));
        for q in 0..=nv {
            for p in 0..=nu {
                let mut g = [0; 3];
                g[axis] = if high { n[axis] } else { 0 };
                g[u] = p;
                g[v] = q;
                let id = *index.entry(g).or_insert_with(|| {
                    points.push(g);
                    points.len() - 1
                });
                ids.push(id);
            }
        }
        let id = |p: usize, q: usize| ids[p + q * (nu + 1)];
        for q in 0..nv {
            for p in 0..nu {
                tris.extend(quad(id(p, q), id(p + 1, q), id(p + 1, q + 1), id(p, q + 1)));
            }
        }
    }
    (points, tris)
}

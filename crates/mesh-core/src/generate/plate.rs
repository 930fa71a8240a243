//! The regular plate: a square grid with every cell split by the same diagonal.

use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_positive, invalid,
};
use crate::error::Result;
use crate::rng::SplitMix64;
use crate::trimesh::Vec3;

/// Parameters of [`plate`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlateParams {
    /// Cells per side, `1..=4096` (default 16). The spacing is `h = size / n`.
    pub n: usize,
    /// Side length of the square (default 1.0).
    pub size: f64,
    /// Random in-plane displacement of the interior vertices as a fraction of `h`, in `[0, 0.5)`
    /// (default 0.0): each interior vertex moves by a vector drawn uniformly from the disc of
    /// radius `jitter · h / √2`. That radius stays below half the smallest altitude (`h / √2`) of
    /// the grid triangles, which guarantees that no triangle flips or degenerates.
    pub jitter: f64,
    /// Seed of the SplitMix64 generator used for the jitter (default 0).
    pub seed: u64,
}

impl Default for PlateParams {
    fn default() -> Self {
        PlateParams { n: 16, size: 1.0, jitter: 0.0, seed: 0 }
    }
}

/// The square `[0, size]²` in the plane `z = 0`, triangulated on the regular `n × n` grid.
///
/// - Vertices: `(n + 1)²`; vertex `i + j (n + 1)` sits at `(i h, j h, 0)`, `h = size / n`
///   (before jitter).
/// - Triangles: `2 n²`; cell `(i, j)` is split by the diagonal from `(i, j)` to `(i + 1, j + 1)`
///   into `[(i,j), (i+1,j), (i+1,j+1)]` and `[(i,j), (i+1,j+1), (i,j+1)]`, counter-clockwise
///   (face normal `+z`); cell `(i, j)` owns triangles `2 (i + j n)` and `2 (i + j n) + 1`.
/// - Boundary: the vertices with `i ∈ {0, n}` or `j ∈ {0, n}`. Normals: `+z` everywhere.
///
/// With `jitter = 0` the cotan stiffness is exactly the 5-point stencil (diagonal edges get
/// weight 0, axis edges weight 1) and the lumped mass of an interior vertex is `h²`
/// (docs/oracles.md §1). Jitter moves interior vertices only, within the plane (see
/// [`PlateParams::jitter`]); the vertices are visited in index order with one generator seeded
/// by `seed`, so the result is reproducible.
pub fn plate(p: &PlateParams) -> Result<Generated> {
    check_count("n", p.n, 1, MAX_RESOLUTION)?;
    check_positive("size", p.size)?;
    if !(p.jitter.is_finite() && (0.0..0.5).contains(&p.jitter)) {
        return Err(invalid("jitter", format!("{} must lie in [0, 0.5)", p.jitter)));
    }
    let n = p.n;
    check_elements("n", 2 * (n as u128) * (n as u128))?;
    let h = p.size / n as f64;
    let m = n + 1;
    let mut rng = SplitMix64::new(p.seed);
    let radius = p.jitter * h * std::f64::consts::FRAC_1_SQRT_2;
    let mut positions = Vec::with_capacity(m * m);
    let mut boundary = Vec::with_capacity(m * m);
    for j in 0..m {
        for i in 0..m {
            let on_boundary = i == 0 || j == 0 || i == n || j == n;
            let (mut x, mut y) = (coord(i, n, h, p.size), coord(j, n, h, p.size));
            if !on_boundary && p.jitter > 0.0 {
                let (dx, dy) = rng.in_disc(radius);
                x += dx;
                y += dy;
            }
            positions.push(Vec3::new(x, y, 0.0));
            boundary.push(on_boundary);
        }
    }
    let triangles = grid_triangles(n, n);
    let normals = vec![Vec3::z(); positions.len()];
    Ok(Generated {
        mesh: build_mesh("size", positions, triangles)?,
        boundary,
        normals: Some(normals),
    })
}

/// Grid coordinate `i h`, exactly `size` for `i = n`.
pub(crate) fn coord(i: usize, n: usize, h: f64, size: f64) -> f64 {
    if i == n { size } else { i as f64 * h }
}

/// Triangles of an `nx × ny` grid whose vertex `(i, j)` has index `i + j (nx + 1)`, every cell
/// split by the diagonal `(i, j)–(i + 1, j + 1)`, counter-clockwise in the `(i, j)` plane.
pub(crate) fn grid_triangles(nx: usize, ny: usize) -> Vec<[usize; 3]> {
    let m = nx + 1;
    let mut tris = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let a = i + j * m;
            tris.extend(super::quad(a, a + 1, a + 1 + m, a + m));
        }
    }
    tris
}

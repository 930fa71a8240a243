//! Tetrahedral solids: a box, a bar (cantilever) and a dumbbell, all from the Kuhn
//! (Freudenthal) split of a hexahedral grid.

use super::{GeneratedTet, MAX_RESOLUTION, check_count, check_elements, check_positive, invalid};
use crate::error::Result;
use crate::tetmesh::TetMesh;
use crate::trimesh::Vec3;

/// Parameters of [`tet_box`].
#[derive(Debug, Clone, PartialEq)]
pub struct TetBoxParams {
    /// Edge lengths along x, y, z (default `[1.0, 1.0, 1.0]`).
    pub size: [f64; 3],
    /// Cells along x, y, z, each `1..=4096` (default `[4, 4, 4]`).
    pub n: [usize; 3],
}

impl Default for TetBoxParams {
    fn default() -> Self {
        TetBoxParams { size: [1.0, 1.0, 1.0], n: [4, 4, 4] }
    }
}

/// Parameters of [`tet_bar`].
#[derive(Debug, Clone, PartialEq)]
pub struct TetBarParams {
    /// Length along x (default 1.0).
    pub length: f64,
    /// Extent along y (default 0.1).
    pub width: f64,
    /// Extent along z (default 0.1).
    pub height: f64,
    /// Cells along x, `1..=4096` (default 40).
    pub n_length: usize,
    /// Cells along y, `1..=4096` (default 4).
    pub n_width: usize,
    /// Cells along z, `1..=4096` (default 4).
    pub n_height: usize,
}

impl Default for TetBarParams {
    fn default() -> Self {
        TetBarParams { length: 1.0, width: 0.1, height: 0.1, n_length: 40, n_width: 4, n_height: 4 }
    }
}

/// Parameters of [`tet_dumbbell`].
#[derive(Debug, Clone, PartialEq)]
pub struct TetDumbbellParams {
    /// Edge length `c` of each of the two cubes (default 1.0).
    pub cube_size: f64,
    /// Length `ℓ` of the bar between the cubes (default 1.0).
    pub bar_length: f64,
    /// Side `b` of the bar's square cross-section, `0 < b ≤ c` (default 0.25).
    pub bar_width: f64,
    /// Cells along a cube edge, `1..=4096` (default 8); the cell size is `h = c / resolution`.
    pub resolution: usize,
}

impl Default for TetDumbbellParams {
    fn default() -> Self {
        TetDumbbellParams { cube_size: 1.0, bar_length: 1.0, bar_width: 0.25, resolution: 8 }
    }
}

/// The box `[0, size₀] × [0, size₁] × [0, size₂]` on the regular `n₀ × n₁ × n₂` hexahedral
/// grid, each cell split into the 6 tetrahedra of the Kuhn (Freudenthal) triangulation.
///
/// Cell corner `v(δ)`, `δ ∈ {0,1}³`; for each permutation `π` of the axes, the tetrahedron is
/// the monotone path `v(000) → +e_π₀ → +e_π₁ → v(111)` (vertices swapped for odd `π` so that all
/// are positively oriented). The split is the same in every cell, so faces of neighbouring cells
/// are split by the same diagonal (conforming).
///
/// - Vertices: `(n₀+1)(n₁+1)(n₂+1)`, vertex `(i, j, k)` is `i + (n₀+1)(j + (n₁+1) k)` at
///   `(i h₀, j h₁, k h₂)`. Tetrahedra: `6 n₀ n₁ n₂`, cell by cell (x fastest).
/// - `boundary`: vertices on the box surface; `clamped`: the vertices with `x = 0` (`i = 0`).
pub fn tet_box(p: &TetBoxParams) -> Result<GeneratedTet> {
    for a in 0..3 {
        check_positive("size", p.size[a])?;
        check_count("n", p.n[a], 1, MAX_RESOLUTION)?;
    }
    check_elements("n", 6 * p.n.iter().map(|&x| x as u128).product::<u128>())?;
    let axes: [Vec<f64>; 3] = std::array::from_fn(|a| uniform(0.0, p.size[a], p.n[a]));
    let keep = vec![true; p.n.iter().product()];
    voxel_tets(&axes, &keep)
}

/// The bar `[0, length] × [−width/2, width/2] × [−height/2, height/2]` (a cantilever along x,
/// cross-section centred on the x axis), meshed exactly like [`tet_box`] with
/// `n = [n_length, n_width, n_height]` (same numbering and counts).
///
/// `clamped` marks the `(n_width + 1)(n_height + 1)` vertices of the end face `x = 0`.
pub fn tet_bar(p: &TetBarParams) -> Result<GeneratedTet> {
    check_positive("length", p.length)?;
    check_positive("width", p.width)?;
    check_positive("height", p.height)?;
    check_count("n_length", p.n_length, 1, MAX_RESOLUTION)?;
    check_count("n_width", p.n_width, 1, MAX_RESOLUTION)?;
    check_count("n_height", p.n_height, 1, MAX_RESOLUTION)?;
    let n = [p.n_length, p.n_width, p.n_height];
    check_elements("n_length", 6 * n.iter().map(|&x| x as u128).product::<u128>())?;
    let axes = [
        uniform(0.0, p.length, n[0]),
        uniform(-0.5 * p.width, 0.5 * p.width, n[1]),
        uniform(-0.5 * p.height, 0.5 * p.height, n[2]),
    ];
    let keep = vec![true; n.iter().product()];
    voxel_tets(&axes, &keep)
}

/// Two cubes of edge `c` joined by a bar of length `ℓ` and square cross-section `b × b`, built
/// from a voxel grid of the union.
///
/// The bounding box `[0, 2c + ℓ] × [−c/2, c/2]²` is cut into `n_x × r × r` cells, `r =
/// resolution`, `h = c / r`, `n_x = max(1, round((2c + ℓ) / h))` (x spacing `(2c + ℓ) / n_x`). A
/// cell is kept when its centre lies in the closed union (left cube `x ≤ c`, right cube
/// `x ≥ c + ℓ`, bar `|y|, |z| ≤ b/2`; a tolerance of `10⁻⁹ h` counts ties as inside). Kept cells
/// are split as in [`tet_box`] (conforming); the vertices of kept cells are numbered in grid
/// order (x fastest). The union of kept cells must be one face-connected component, otherwise
/// `bar_width` is rejected (a bar thinner than a cell vanishes).
///
/// With the defaults (`c = ℓ = 1`, `b = 1/4`, `r = 8`): `n_x = 24`, the bar is 8 × 2 × 2 cells,
/// `2 · 512 + 32 = 1056` cells, `6336` tetrahedra.
/// `boundary`: vertices not surrounded by 8 kept cells; `clamped`: vertices with `x = 0`.
pub fn tet_dumbbell(p: &TetDumbbellParams) -> Result<GeneratedTet> {
    check_positive("cube_size", p.cube_size)?;
    check_positive("bar_length", p.bar_length)?;
    check_positive("bar_width", p.bar_width)?;
    if p.bar_width > p.cube_size {
        return Err(invalid(
            "bar_width",
            format!("{} must not exceed cube_size = {}", p.bar_width, p.cube_size),
        ));
    }
    check_count("resolution", p.resolution, 1, MAX_RESOLUTION)?;
    let (c, l, b, r) = (p.cube_size, p.bar_length, p.bar_width, p.resolution);
    let h = c / r as f64;
    let total = 2.0 * c + l;
    let nx_f = (total / h).round().max(1.0);
    if nx_f.is_nan() || nx_f > MAX_RESOLUTION as f64 {
        return Err(invalid(
            "resolution",
            format!(
                "{r} gives {nx_f} cells along x (resolution · (2 + bar_length / cube_size)), \
                 more than {MAX_RESOLUTION}"
            ),
        ));
    }
    let nx = nx_f as usize;
    check_elements("resolution", 6 * nx as u128 * r as u128 * r as u128)?;
    let axes =
        [uniform(0.0, total, nx), uniform(-0.5 * c, 0.5 * c, r), uniform(-0.5 * c, 0.5 * c, r)];
    let tol = 1e-9 * h;
    let centre = |a: usize, i: usize| 0.5 * (axes[a][i] + axes[a][i + 1]);
    let mut keep = vec![false; nx * r * r];
    for k in 0..r {
        for j in 0..r {
            for i in 0..nx {
                let (x, y, z) = (centre(0, i), centre(1, j), centre(2, k));
                let in_bar = y.abs() <= 0.5 * b + tol && z.abs() <= 0.5 * b + tol;
                keep[i + nx * (j + r * k)] = x <= c + tol || x >= c + l - tol || in_bar;
            }
        }
    }
    if !connected(&keep, [nx, r, r]) {
        return Err(invalid(
            "bar_width",
            format!("{b} is too thin for cells of size {h}: the bar vanishes from the voxel grid"),
        ));
    }
    voxel_tets(&axes, &keep)
}

/// `n + 1` equally spaced values from `lo` to `hi` (the last one exactly `hi`).
fn uniform(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| if i == n { hi } else { lo + i as f64 * (hi - lo) / n as f64 }).collect()
}

/// Whether the kept cells of an `n₀ × n₁ × n₂` grid form one face-connected component.
fn connected(keep: &[bool], n: [usize; 3]) -> bool {
    let id = |i: usize, j: usize, k: usize| i + n[0] * (j + n[1] * k);
    let Some(start) = keep.iter().position(|&k| k) else { return false };
    let mut seen = vec![false; keep.len()];
    let mut stack = vec![start];
    seen[start] = true;
    let mut count = 1;
    while let Some(c) = stack.pop() {
        let (i, j, k) = (c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1]));
        let mut visit = |d: usize| {
            if keep[d] && !seen[d] {
                seen[d] = true;
                count += 1;
                stack.push(d);
            }
        };
        if i > 0 {
            visit(id(i - 1, j, k));
        }
        if i + 1 < n[0] {
            visit(id(i + 1, j, k));
        }
        if j > 0 {
            visit(id(i, j - 1, k));
        }
        if j + 1 < n[1] {
            visit(id(i, j + 1, k));
        }
        if k > 0 {
            visit(id(i, j, k - 1));
        }
        if k + 1 < n[2] {
            visit(id(i, j, k + 1));
        }
    }
    count == keep.iter().filter(|&&k| k).count()
}

/// Kuhn-split tetrahedra of the kept cells of the grid with coordinate lines `axes`.
fn voxel_tets(axes: &[Vec<f64>; 3], keep: &[bool]) -> Result<GeneratedTet> {
    // The 6 axis permutations and their signs.
    const PERMS: [([usize; 3], bool); 6] = [
        ([0, 1, 2], true),
        ([1, 2, 0], true),
        ([2, 0, 1], true),
        ([0, 2, 1], false),
        ([2, 1, 0], false),
        ([1, 0, 2], false),
    ];
    let n = [axes[0].len() - 1, axes[1].len() - 1, axes[2].len() - 1];
    let m = [n[0] + 1, n[1] + 1, n[2] + 1];
    let cell = |i: usize, j: usize, k: usize| i + n[0] * (j + n[1] * k);
    let node = |g: [usize; 3]| g[0] + m[0] * (g[1] + m[1] * g[2]);
    let n_nodes = m[0] * m[1] * m[2];
    // A node is interior when all 8 cells around it exist and are kept.
    let mut kept_around = vec![0u8; n_nodes];
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                if keep[cell(i, j, k)] {
                    for d in 0..8 {
                        kept_around[node([i + (d & 1), j + ((d >> 1) & 1), k + (d >> 2)])] += 1;
                    }
                }
            }
        }
    }
    let mut index = vec![usize::MAX; n_nodes];
    let mut positions = Vec::new();
    let mut boundary = Vec::new();
    let mut clamped = Vec::new();
    for k in 0..m[2] {
        for j in 0..m[1] {
            for i in 0..m[0] {
                let g = node([i, j, k]);
                if kept_around[g] > 0 {
                    index[g] = positions.len();
                    positions.push(Vec3::new(axes[0][i], axes[1][j], axes[2][k]));
                    boundary.push(kept_around[g] < 8);
                    clamped.push(i == 0);
                }
            }
        }
    }
    let n_cells = keep.iter().filter(|&&k| k).count();
    let mut tets = Vec::with_capacity(6 * n_cells);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                if !keep[cell(i, j, k)] {
                    continue;
                }
                for (perm, even) in PERMS {
                    let mut g = [i, j, k];
                    let mut path = [0usize; 4];
                    path[0] = index[node(g)];
                    for (s, &axis) in perm.iter().enumerate() {
                        g[axis] += 1;
                        path[s + 1] = index[node(g)];
                    }
                    if !even {
                        path.swap(1, 2);
                    }
                    tets.push(path);
                }
            }
        }
    }
    Ok(GeneratedTet { mesh: TetMesh::new(positions, tets)?, boundary, clamped })
}

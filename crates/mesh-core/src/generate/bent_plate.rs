//! The plate folded isometrically along a mesh line, with a sharp crease or a rolled fillet.

use super::plate::{coord, grid_triangles};
use super::{
    Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_finite,
    check_positive, invalid,
};
use crate::error::Result;
use crate::trimesh::Vec3;

/// Parameters of [`bent_plate`].
#[derive(Debug, Clone, PartialEq)]
pub struct BentPlateParams {
    /// Cells per side of the flat plate, `2..=4096` (default 16); `h = size / n`.
    pub n: usize,
    /// Side length of the flat square (default 1.0).
    pub size: f64,
    /// Fold angle in degrees, in `(−180, 180)` (default 90): the angle between the normals of the
    /// two flat parts. Positive angles fold the part `x > x_fold` towards `+z`.
    pub angle_deg: f64,
    /// Column of the fold line `x_fold = fold_index · h`, in `1..=n−1`; `None` (the default)
    /// means `n / 2`.
    pub fold_index: Option<usize>,
    /// Fillet radius (default 0.0 = sharp crease). See [`bent_plate`] for the exact construction.
    pub fillet_radius: f64,
    /// Number of mesh columns on the fillet, `1..=4096` (default 4). Ignored for a sharp fold.
    pub fillet_segments: usize,
}

impl Default for BentPlateParams {
    fn default() -> Self {
        BentPlateParams {
            n: 16,
            size: 1.0,
            angle_deg: 90.0,
            fold_index: None,
            fillet_radius: 0.0,
            fillet_segments: 4,
        }
    }
}

/// The plate `[0, size]²` of [`super::plate`] folded along the mesh line `x_fold = fold_index · h`
/// by `angle_deg` (θ below), as an exact discrete isometry of a flat triangulated plate.
///
/// **Sharp fold** (`fillet_radius = 0`, or `angle_deg = 0`): the vertices and triangles are
/// exactly those of [`super::plate`] with the same `n` and `size` (vertex `i + j (n + 1)`,
/// `(n + 1)²` vertices, `2 n²` triangles, same diagonal), and the vertices with `x > x_fold`
/// are rotated about the fold line: `(x, y, 0) ↦ (x_fold + s cos θ, y, s sin θ)`, `s = x − x_fold`.
/// Since the fold line is a line of mesh edges, every triangle is moved rigidly: all edge
/// lengths, angles, cotan weights and masses are those of the flat plate (docs/oracles.md §1).
/// `normals` is `None` (the crease has no normal) unless `angle_deg = 0`, where it is `+z`.
///
/// **Filleted fold** (`fillet_radius = R > 0`, `fillet_segments = m`): the crease is replaced by
/// `m` folds of `θ/m` each, whose vertices lie on the cylinder of radius `R` tangent to both flat
/// parts. Exactly:
/// - the unrolled plate carries `m + 1` inserted mesh lines `x = x₀ + k c`, `k = 0..=m`, with
///   chord `c = 2R sin(|θ| / (2m))`, band width `b = m c` and `x₀ = x_fold − b/2`,
///   `x₁ = x_fold + b/2`; the regular lines `x = i h` closer than `h/2` to the band are dropped
///   (the band with this margin must fit in the plate, else `fillet_radius` is rejected);
/// - lines with `x ≤ x₀` stay at `(x, y, 0)`; band line `k` goes to
///   `(x₀ + R sin φ_k, y, σ R (1 − cos φ_k))` with `φ_k = k |θ| / m` and `σ = sign θ` (a point of
///   the arc of radius `R` from angle 0 to θ); lines with `x ≥ x₁` go to
///   `E + (x − x₁)(cos θ, 0, sin θ)` with `E` the arc's end point;
/// - consecutive band lines are exactly `c` apart in space, so every column is moved rigidly and
///   the mesh is again an exact discrete isometry of its unrolled (flat) triangulation. The
///   continuous surface it samples (flat, circular arc of length `|θ| R`, flat) is developable;
///   its developed width is `size − b + |θ| R`, slightly more than `size` since `b < |θ| R`;
/// - `normals` are exact for that C¹ surface: `(−sin ψ, 0, cos ψ)` with `ψ = 0` before the
///   band, `ψ = σ φ_k` on band line `k` and `ψ = θ` after it.
///
/// Vertex `(i, j)` is `i + j L` with `L` the number of mesh lines `x = const` (`L = n + 1` for the
/// sharp fold), `(n + 1) L` vertices and `2 n (L − 1)` triangles, counter-clockwise with respect
/// to the normals (`+z` on the part that stays flat). Boundary: the outer rectangle.
pub fn bent_plate(p: &BentPlateParams) -> Result<Generated> {
    check_count("n", p.n, 2, MAX_RESOLUTION)?;
    check_positive("size", p.size)?;
    check_finite("angle_deg", p.angle_deg)?;
    if p.angle_deg.abs() >= 180.0 {
        return Err(invalid("angle_deg", format!("{} must lie in (-180, 180)", p.angle_deg)));
    }
    let n = p.n;
    let fold = p.fold_index.unwrap_or(n / 2);
    if fold == 0 || fold >= n {
        return Err(invalid("fold_index", format!("{fold} must lie in 1..={}", n - 1)));
    }
    check_finite("fillet_radius", p.fillet_radius)?;
    if p.fillet_radius < 0.0 {
        return Err(invalid("fillet_radius", format!("{} must be >= 0", p.fillet_radius)));
    }
    check_count("fillet_segments", p.fillet_segments, 1, MAX_RESOLUTION)?;
    let h = p.size / n as f64;
    let theta = p.angle_deg.to_radians();
    let x_fold = fold as f64 * h;
    let sharp = p.fillet_radius == 0.0 || theta == 0.0;

    // Position (x, z) in the xz-plane and normal angle ψ of every mesh line `x = const`.
    let (ct, st) = (theta.cos(), theta.sin());
    let mut profile: Vec<(f64, f64, f64)> = Vec::with_capacity(n + 2 + p.fillet_segments);
    if sharp {
        for i in 0..=n {
            let x = coord(i, n, h, p.size);
            if i <= fold {
                profile.push((x, 0.0, 0.0));
            } else {
                let s = x - x_fold;
                profile.push((x_fold + s * ct, s * st, theta));
            }
        }
    } else {
        let m = p.fillet_segments;
        let r = p.fillet_radius;
        let c = 2.0 * r * (theta.abs() / (2.0 * m as f64)).sin();
        let b = m as f64 * c;
        let (x0, x1) = (x_fold - 0.5 * b, x_fold + 0.5 * b);
        let margin = 0.5 * h * (1.0 - 1e-9);
        if x0 < margin || p.size - x1 < margin {
            return Err(invalid(
                "fillet_radius",
                format!(
                    "{r}: the fillet band of width {b} around x = {x_fold} must stay h/2 = {} \
                     inside the plate",
                    0.5 * h
                ),
            ));
        }
        if c.is_nan() || c <= 0.0 {
            return Err(invalid("fillet_radius", format!("{r} gives fillet columns of width 0")));
        }
        let sigma = theta.signum();
        for i in 0..=n {
            let x = coord(i, n, h, p.size);
            if x0 - x >= margin {
                profile.push((x, 0.0, 0.0));
            }
        }
        for k in 0..=m {
            let phi = k as f64 * theta.abs() / m as f64;
            profile.push((x0 + r * phi.sin(), sigma * r * (1.0 - phi.cos()), sigma * phi));
        }
        let (ex, ez) = (x0 + r * theta.abs().sin(), sigma * r * (1.0 - theta.cos()));
        for i in 0..=n {
            let s = coord(i, n, h, p.size) - x1;
            if s >= margin {
                profile.push((ex + s * ct, ez + s * st, theta));
            }
        }
    }
    let nl = profile.len();
    check_elements("n", 2 * (n as u128) * (nl as u128))?;

    let mut positions = Vec::with_capacity(nl * (n + 1));
    let mut boundary = Vec::with_capacity(nl * (n + 1));
    let mut normals = Vec::with_capacity(nl * (n + 1));
    for j in 0..=n {
        let y = coord(j, n, h, p.size);
        for (i, &(x, z, psi)) in profile.iter().enumerate() {
            positions.push(Vec3::new(x, y, z));
            boundary.push(i == 0 || i + 1 == nl || j == 0 || j == n);
            normals.push(Vec3::new(-psi.sin(), 0.0, psi.cos()));
        }
    }
    let triangles = grid_triangles(nl - 1, n);
    let normals = if sharp && theta != 0.0 { None } else { Some(normals) };
    Ok(Generated {
        mesh: build_mesh(if sharp { "size" } else { "fillet_radius" }, positions, triangles)?,
        boundary,
        normals,
    })
}

//! Spheres: the subdivided icosahedron and the latitude–longitude sphere.

use super::{Generated, MAX_RESOLUTION, build_mesh, check_count, check_elements, check_positive};
use crate::error::Result;
use crate::trimesh::Vec3;
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// Parameters of [`icosphere`].
#[derive(Debug, Clone, PartialEq)]
pub struct IcosphereParams {
    /// Number of midpoint subdivision steps, `0..=9` (default 3).
    pub subdivisions: usize,
    /// Sphere radius (default 1.0).
    pub radius: f64,
}

impl Default for IcosphereParams {
    fn default() -> Self {
        IcosphereParams { subdivisions: 3, radius: 1.0 }
    }
}

/// Parameters of [`uv_sphere`].
#[derive(Debug, Clone, PartialEq)]
pub struct UvSphereParams {
    /// Number of latitude bands from pole to pole, `2..=4096` (default 16).
    pub n_lat: usize,
    /// Number of meridians, `3..=4096` (default 32).
    pub n_lon: usize,
    /// Sphere radius (default 1.0).
    pub radius: f64,
}

impl Default for UvSphereParams {
    fn default() -> Self {
        UvSphereParams { n_lat: 16, n_lon: 32, radius: 1.0 }
    }
}

/// The 12 vertices of the icosahedron, `(0, ±1, ±φ)` and its cyclic permutations (unnormalised).
const ICO_VERTICES: [[f64; 3]; 12] = {
    const T: f64 = 1.618_033_988_749_895; // (1 + √5) / 2
    [
        [-1.0, T, 0.0],
        [1.0, T, 0.0],
        [-1.0, -T, 0.0],
        [1.0, -T, 0.0],
        [0.0, -1.0, T],
        [0.0, 1.0, T],
        [0.0, -1.0, -T],
        [0.0, 1.0, -T],
        [T, 0.0, -1.0],
        [T, 0.0, 1.0],
        [-T, 0.0, -1.0],
        [-T, 0.0, 1.0],
    ]
};

/// The 20 faces of the icosahedron, counter-clockwise seen from outside.
const ICO_FACES: [[usize; 3]; 20] = [
    [0, 11, 5],
    [0, 5, 1],
    [0, 1, 7],
    [0, 7, 10],
    [0, 10, 11],
    [1, 5, 9],
    [5, 11, 4],
    [11, 10, 2],
    [10, 7, 6],
    [7, 1, 8],
    [3, 9, 4],
    [3, 4, 2],
    [3, 2, 6],
    [3, 6, 8],
    [3, 8, 9],
    [4, 9, 5],
    [2, 4, 11],
    [6, 2, 10],
    [8, 6, 7],
    [9, 8, 1],
];

/// The icosphere: the regular icosahedron inscribed in the sphere of radius `radius`, refined
/// `subdivisions` times by plain midpoint subdivision (each triangle into four, no smoothing),
/// every new edge midpoint projected radially onto the sphere.
///
/// - Vertices: `10 · 4^s + 2`; the 12 icosahedron vertices come first, then the midpoints of
///   each level in order of creation. Triangles: `20 · 4^s`, counter-clockwise seen from outside.
/// - Closed (all boundary flags `false`), genus 0. Normals: exact, `x / radius`.
pub fn icosphere(p: &IcosphereParams) -> Result<Generated> {
    check_count("subdivisions", p.subdivisions, 0, 9)?;
    check_positive("radius", p.radius)?;
    let s = p.subdivisions;
    let n_vertices = 10 * (1usize << (2 * s)) + 2;
    let mut unit: Vec<Vec3> = Vec::with_capacity(n_vertices);
    unit.extend(ICO_VERTICES.iter().map(|v| Vec3::new(v[0], v[1], v[2]).normalize()));
    let mut faces: Vec<[usize; 3]> = ICO_FACES.to_vec();
    for _ in 0..s {
        let mut midpoint: HashMap<(usize, usize), usize> = HashMap::with_capacity(faces.len() * 2);
        let mut next = Vec::with_capacity(faces.len() * 4);
        let mut mid = |a: usize, b: usize, unit: &mut Vec<Vec3>| -> usize {
            let key = (a.min(b), a.max(b));
            *midpoint.entry(key).or_insert_with(|| {
                unit.push((unit[a] + unit[b]).normalize());
                unit.len() - 1
            })
        };
        for &[a, b, c] in &faces {
            let ab = mid(a, b, &mut unit);
            let bc = mid(b, c, &mut unit);
            let ca = mid(c, a, &mut unit);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let positions = unit.iter().map(|u| u * p.radius).collect();
    let boundary = vec![false; unit.len()];
    Ok(Generated { mesh: build_mesh("radius", positions, faces)?, boundary, normals: Some(unit) })
}

/// The latitude–longitude sphere of radius `r`:
/// `x(θ, φ) = r (sin θ cos φ, sin θ sin φ, cos θ)` sampled at `θ_i = i π / n_lat`,
/// `φ_j = 2π j / n_lon`, with the poles as single vertices.
///
/// - Vertices: `(n_lat − 1) n_lon + 2`: vertex 0 is the north pole `(0, 0, r)`, ring vertex
///   `(i, j)` (`i = 1..n_lat−1`) is `1 + (i − 1) n_lon + j`, the last vertex is the south pole.
/// - Triangles: `2 n_lon (n_lat − 1)`: a fan at each pole and two per quad (diagonal from
///   `(i, j)` to `(i + 1, j + 1)`), counter-clockwise seen from outside.
/// - Closed, genus 0. Normals: exact, `x / r`.
pub fn uv_sphere(p: &UvSphereParams) -> Result<Generated> {
    check_count("n_lat", p.n_lat, 2, MAX_RESOLUTION)?;
    check_count("n_lon", p.n_lon, 3, MAX_RESOLUTION)?;
    check_positive("radius", p.radius)?;
    let (nlat, nlon) = (p.n_lat, p.n_lon);
    check_elements("n_lat", 2 * (nlon as u128) * (nlat as u128 - 1))?;
    let mut unit = Vec::with_capacity((nlat - 1) * nlon + 2);
    unit.push(Vec3::z());
    for i in 1..nlat {
        let theta = i as f64 * PI / nlat as f64;
        let (st, ct) = theta.sin_cos();
        for j in 0..nlon {
            let phi = j as f64 * TAU / nlon as f64;
            unit.push(Vec3::new(st * phi.cos(), st * phi.sin(), ct));
        }
    }
    unit.push(-Vec3::z());
    let south = unit.len() - 1;
    let ring = |i: usize, j: usize| 1 + (i - 1) * nlon + j % nlon;
    let mut tris = Vec::with_capacity(2 * nlon * (nlat - 1));
    for j in 0..nlon {
        tris.push([0, ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..nlat - 1 {
        for j in 0..nlon {
            // (i, j) → (i + 1, j) is southwards, (i, j) → (i, j + 1) eastwards: south × east
            // points outwards.
            tris.extend(super::quad(
                ring(i, j),
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
            ));
        }
    }
    for j in 0..nlon {
        tris.push([ring(nlat - 1, j), south, ring(nlat - 1, j + 1)]);
    }
    let positions = unit.iter().map(|u| u * p.radius).collect();
    let boundary = vec![false; unit.len()];
    Ok(Generated { mesh: build_mesh("radius", positions, tris)?, boundary, normals: Some(unit) })
}

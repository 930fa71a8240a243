//! Implicit surfaces `f(x) = 0` triangulated by marching tetrahedra, then relaxed: meshes with
//! the irregular valences and uneven sampling of scanned or remeshed data (benchmarks must not
//! only see the symmetric generators, whose spectra have exact multiplicities).

use super::{Generated, check_count, check_elements, invalid};
use crate::error::Result;
use crate::trimesh::{TriMesh, Vec3};
use std::collections::HashMap;

/// Parameters of [`implicit_surface`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitParams {
    /// Lattice cells along x, y, z (each in `1..=MAX_RESOLUTION`).
    pub cells: [usize; 3],
    /// Corner of the lattice with the smallest coordinates.
    pub lo: [f64; 3],
    /// Corner with the largest coordinates.
    pub hi: [f64; 3],
    /// Relaxation sweeps after the triangulation: each moves every vertex halfway to the mean
    /// of its neighbours and back onto `f = 0` by one Newton step (0: the raw marching-tets
    /// mesh, with its slivers).
    pub relax: usize,
}

impl Default for ImplicitParams {
    fn default() -> Self {
        ImplicitParams { cells: [48, 48, 48], lo: [-1.5; 3], hi: [1.5; 3], relax: 3 }
    }
}

/// The six tetrahedra of the unit cube along its main diagonal (Kuhn / Freudenthal: one per
/// permutation of the axes), as cube-corner bit masks `x + 2y + 4z`. Neighbouring cubes split
/// their shared faces the same way, so the tetrahedra form one conforming lattice.
const KUHN: [[usize; 4]; 6] =
    [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]];

/// Points of the lattice are interpolated at `t ∈ [T_MIN, 1 − T_MIN]` along an edge, so no
/// surface vertex sits on a lattice vertex (that would make zero-area triangles).
const T_MIN: f64 = 0.02;

/// The surface `f = 0` (inside: `f < 0`) in the box `lo..hi`, sampled on a lattice whose point
/// `(i, j, k)` is `warp(lo + (i, j, k) ⊙ (hi − lo) / cells)` — `warp` a smooth monotone map per
/// axis for uneven sampling (the identity for a uniform lattice). Marching tetrahedra on the
/// Kuhn split (one triangle or a quad per cut tetrahedron, vertices shared along lattice edges),
/// triangles oriented with `∇f` (outward), then `relax` sweeps of tangential smoothing with a
/// Newton projection `x ← x − f ∇f / |∇f|²` (central differences). The result is validated
/// (`TriMesh::new`); a surface that leaves the box is cut open there (a boundary).
///
/// Valences vary from 3 to over 10 and triangle sizes follow the lattice and its warp: the
/// irregular meshes `cargo xtask bench spectral` needs. Deterministic.
///
/// ```
/// use mesh_core::generate::{ImplicitParams, implicit_surface};
/// use mesh_core::topology::Topology;
/// let sphere = implicit_surface(&ImplicitParams::default(), |p| p.norm() - 1.0, |p| p)?;
/// let t = Topology::new(&sphere.mesh);
/// assert!(t.is_closed());
/// assert_eq!(t.euler_characteristic(), 2);
/// # Ok::<(), mesh_core::Error>(())
/// ```
pub fn implicit_surface(
    p: &ImplicitParams,
    f: impl Fn(Vec3) -> f64,
    warp: impl Fn(Vec3) -> Vec3,
) -> Result<Generated> {
    for (c, name) in p.cells.iter().zip(["cells[0]", "cells[1]", "cells[2]"]) {
        check_count(name, *c, 1, super::MAX_RESOLUTION)?;
    }
    check_elements("cells", 12 * p.cells.iter().map(|&c| c as u128).product::<u128>())?;
    for c in 0..3 {
        if !(p.lo[c].is_finite() && p.hi[c].is_finite() && p.lo[c] < p.hi[c]) {
            return Err(invalid("lo", format!("lo {:?} must be below hi {:?}", p.lo, p.hi)));
        }
    }
    check_count("relax", p.relax, 0, 100)?;
    let [nx, ny, nz] = p.cells;
    let id = |i: usize, j: usize, k: usize| (k * (ny + 1) + j) * (nx + 1) + i;
    let mut points = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                let u = [i as f64 / nx as f64, j as f64 / ny as f64, k as f64 / nz as f64];
                let q = Vec3::new(
                    p.lo[0] + u[0] * (p.hi[0] - p.lo[0]),
                    p.lo[1] + u[1] * (p.hi[1] - p.lo[1]),
                    p.lo[2] + u[2] * (p.hi[2] - p.lo[2]),
                );
                points.push(warp(q));
            }
        }
    }
    let values: Vec<f64> = points.iter().map(|&x| f(x)).collect();
    if let Some(v) = values.iter().position(|v| !v.is_finite()) {
        return Err(invalid("f", format!("not finite at lattice point {v}")));
    }
    let mut positions: Vec<Vec3> = Vec::new();
    let mut on_edge: HashMap<(usize, usize), usize> = HashMap::new();
    let mut vertex = |a: usize, b: usize, positions: &mut Vec<Vec3>| -> usize {
        let key = (a.min(b), a.max(b));
        *on_edge.entry(key).or_insert_with(|| {
            let (fa, fb) = (values[key.0], values[key.1]);
            let t = (fa / (fa - fb)).clamp(T_MIN, 1.0 - T_MIN);
            positions.push(points[key.0] + t * (points[key.1] - points[key.0]));
            positions.len() - 1
        })
    };
    let mut triangles: Vec<[usize; 3]> = Vec::new();
    // Orient (a, b, c) so its normal points from the inside corner `lo` to the outside `hi`.
    let oriented = |t: [usize; 3], inside: Vec3, outside: Vec3, positions: &[Vec3]| {
        let n = (positions[t[1]] - positions[t[0]]).cross(&(positions[t[2]] - positions[t[0]]));
        if n.dot(&(outside - inside)) >= 0.0 { t } else { [t[0], t[2], t[1]] }
    };
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let corner = |m: usize| id(i + (m & 1), j + ((m >> 1) & 1), k + (m >> 2));
                for tet in KUHN {
                    let v = tet.map(corner);
                    let inside: Vec<usize> =
                        v.iter().copied().filter(|&a| values[a] < 0.0).collect();
                    let outside: Vec<usize> =
                        v.iter().copied().filter(|&a| values[a] >= 0.0).collect();
                    let mean = |s: &[usize]| {
                        s.iter().fold(Vec3::zeros(), |acc, &a| acc + points[a]) / s.len() as f64
                    };
                    match inside.len() {
                        1 | 3 => {
                            let (lone, others) = if inside.len() == 1 {
                                (inside[0], &outside)
                            } else {
                                (outside[0], &inside)
                            };
                            let t = [
                                vertex(lone, others[0], &mut positions),
                                vertex(lone, others[1], &mut positions),
                                vertex(lone, others[2], &mut positions),
                            ];
                            triangles.push(oriented(t, mean(&inside), mean(&outside), &positions));
                        }
                        2 => {
                            // The quad a0b0, a0b1, a1b1, a1b0 (a inside, b outside), in order
                            // around the cut, split along one diagonal.
                            let (a, b) = (&inside, &outside);
                            let q = [
                                vertex(a[0], b[0], &mut positions),
                                vertex(a[0], b[1], &mut positions),
                                vertex(a[1], b[1], &mut positions),
                                vertex(a[1], b[0], &mut positions),
                            ];
                            let (lo, hi) = (mean(a), mean(b));
                            triangles.push(oriented([q[0], q[1], q[2]], lo, hi, &positions));
                            triangles.push(oriented([q[0], q[2], q[3]], lo, hi, &positions));
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    if triangles.is_empty() {
        return Err(invalid("f", "the surface f = 0 does not cross the box"));
    }
    relax_onto(&mut positions, &triangles, &f, p.relax, &p.lo, &p.hi);
    let mesh = TriMesh::new(positions, triangles)
        .map_err(|e| invalid("relax", format!("the surface is degenerate ({e})")))?;
    let boundary = crate::topology::Topology::new(&mesh).vertex_on_boundary();
    Ok(Generated { mesh, boundary, normals: None })
}

/// `sweeps` of: every vertex halfway to its neighbours' mean, then one Newton step back onto
/// `f = 0` (gradient by central differences with a step of 10⁻⁶ of the box). Boundary
/// vertices (on an edge of one triangle) stay.
fn relax_onto(
    x: &mut [Vec3],
    triangles: &[[usize; 3]],
    f: &impl Fn(Vec3) -> f64,
    sweeps: usize,
    lo: &[f64; 3],
    hi: &[f64; 3],
) {
    let n = x.len();
    let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut edge_use: HashMap<(usize, usize), u8> = HashMap::new();
    for t in triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            neighbours[a].push(b);
            *edge_use.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let mut fixed = vec![false; n];
    for (&(a, b), &c) in &edge_use {
        if c == 1 {
            fixed[a] = true;
            fixed[b] = true;
        }
    }
    for list in &mut neighbours {
        list.sort_unstable();
        list.dedup();
    }
    let h = 1e-6 * (0..3).map(|c| hi[c] - lo[c]).fold(0.0, f64::max);
    let grad = |p: Vec3| {
        let d = |e: Vec3| (f(p + h * e) - f(p - h * e)) / (2.0 * h);
        Vec3::new(d(Vec3::x()), d(Vec3::y()), d(Vec3::z()))
    };
    for _ in 0..sweeps {
        let moved: Vec<Vec3> = (0..n)
            .map(|v| {
                if fixed[v] || neighbours[v].is_empty() {
                    return x[v];
                }
                let mean = neighbours[v].iter().fold(Vec3::zeros(), |acc, &w| acc + x[w])
                    / neighbours[v].len() as f64;
                let q = x[v] + 0.5 * (mean - x[v]);
                let g = grad(q);
                let g2 = g.norm_squared();
                if g2 > 0.0 && g2.is_finite() { q - f(q) / g2 * g } else { q }
            })
            .collect();
        x.copy_from_slice(&moved);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::Topology;

    #[test]
    fn a_sphere_is_closed_genus_0_outward_and_on_the_surface() {
        let g = implicit_surface(&ImplicitParams::default(), |p| p.norm() - 1.0, |p| p).unwrap();
        let t = Topology::new(&g.mesh);
        assert!(t.is_closed());
        assert_eq!(t.genus(), Some(0));
        // Outward: the signed volume ∑ x_a · (x_b × x_c) / 6 is the ball's, 4π/3, to the
        // discretisation (cells of 1/16: a few per cent).
        let x = g.mesh.positions();
        let vol: f64 =
            g.mesh.triangles().iter().map(|t| x[t[0]].dot(&x[t[1]].cross(&x[t[2]])) / 6.0).sum();
        assert!((vol / (4.0 * std::f64::consts::PI / 3.0) - 1.0).abs() < 0.03, "volume {vol}");
        // Relaxed vertices lie on the sphere to one Newton step's error (quadratic in the move).
        let worst = x.iter().map(|p| (p.norm() - 1.0).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-3, "off the surface by {worst}");
        // Valences vary (marching tets: from 3 to over 10).
        let mut valence = vec![0usize; x.len()];
        for t in g.mesh.triangles() {
            for &v in t {
                valence[v] += 1;
            }
        }
        let (lo, hi) = (valence.iter().min().unwrap(), valence.iter().max().unwrap());
        assert!(*lo <= 4 && *hi >= 9, "valences {lo}..{hi}");
    }

    #[test]
    fn two_linked_holes_give_genus_2_and_a_cut_box_gives_a_boundary() {
        // Two overlapping tori side by side, smoothly united: genus 2.
        let torus = |p: Vec3, cx: f64| {
            let q = Vec3::new(p.x - cx, p.y, p.z);
            ((q.x * q.x + q.y * q.y).sqrt() - 0.6).hypot(q.z) - 0.25
        };
        let f = |p: Vec3| torus(p, -0.55).min(torus(p, 0.55));
        let params = ImplicitParams {
            cells: [72, 40, 20],
            lo: [-1.5, -1.0, -0.5],
            hi: [1.5, 1.0, 0.5],
            relax: 2,
        };
        let g = implicit_surface(&params, f, |p| p).unwrap();
        assert_eq!(Topology::new(&g.mesh).genus(), Some(2));
        // A sphere bigger than the box: cut open at the box's faces.
        let cut = ImplicitParams { lo: [-1.5, -1.5, -0.5], ..ImplicitParams::default() };
        let g = implicit_surface(&cut, |p| p.norm() - 1.0, |p| p).unwrap();
        assert!(!Topology::new(&g.mesh).is_closed());
        assert!(g.boundary.iter().any(|&b| b));
    }

    #[test]
    fn bad_parameters_are_errors() {
        let p = ImplicitParams { cells: [0, 4, 4], ..ImplicitParams::default() };
        assert!(implicit_surface(&p, |q| q.norm() - 1.0, |q| q).is_err());
        let p = ImplicitParams { lo: [2.0; 3], ..ImplicitParams::default() };
        assert!(implicit_surface(&p, |q| q.norm() - 1.0, |q| q).is_err());
        assert!(implicit_surface(&ImplicitParams::default(), |q| q.norm() + 5.0, |q| q).is_err());
        assert!(implicit_surface(&ImplicitParams::default(), |_| f64::NAN, |q| q).is_err());
    }
}

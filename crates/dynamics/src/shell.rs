//! Discrete shells (Grinspun et al. 2003; thesis §2.3.2), in the form of eq. (2.13):
//!
//! - flexural cells: interior edges with their two triangles (4 points), `f = θ_e` the signed
//!   dihedral angle ([`mesh_core::curvature::dihedral_angle`]), `ω = α · 3 l̄_e² / Ā_e` (`Ā_e`
//!   the area of the two triangles at the edge; docs/errata.md §10: Grinspun's `‖ē‖/h̄_e` with `h̄_e` a
//!   third of the mean height);
//! - membrane cells: edges (2 points), `f = l_e`, `ω = β / l̄_e`, and triangles (3 points),
//!   `f = A_t`, `ω = β / Ā_t`.
//!
//! All weights are evaluated at the rest state `x̄` (the mesh positions). Lumped masses are the
//! barycentric vertex areas times an areal density.

use crate::cell::{CellFunctions, Energy, RestedCells};
use crate::error::{Error, Result};
use mesh_core::curvature::{P3, cross, dihedral_angle, dot, sub};
use mesh_core::{Topology, TriMesh};
use num_dual::DualNum;

/// Material parameters of a discrete shell.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShellParams {
    /// Flexural weight α (bending).
    pub bending: f64,
    /// Membrane weight β (stretching of edges and triangles).
    pub stretch: f64,
    /// Areal density ρ (mass per unit area), positive.
    pub density: f64,
}

impl Default for ShellParams {
    fn default() -> Self {
        ShellParams { bending: 1.0, stretch: 100.0, density: 1.0 }
    }
}

fn point<D: Copy, const N: usize>(x: &[D; N], i: usize) -> P3<D> {
    [x[3 * i], x[3 * i + 1], x[3 * i + 2]]
}
fn vertex_coords<const S: usize, const N: usize>(v: [usize; S]) -> [usize; N] {
    std::array::from_fn(|a| 3 * v[a / 3] + a % 3)
}

/// Flexural cells: one per interior edge, points `(a, b, c, d)` as in [`dihedral_angle`] (the
/// triangles `(a, b, c)` and `(b, a, d)`).
#[derive(Debug, Clone)]
pub struct Hinges {
    /// The four vertices of every hinge.
    pub hinges: Vec<[usize; 4]>,
}

impl CellFunctions<12, 1> for Hinges {
    fn n_cells(&self) -> usize {
        self.hinges.len()
    }
    fn coords(&self, c: usize) -> [usize; 12] {
        vertex_coords(self.hinges[c])
    }
    fn components<D: DualNum<Primitive = f64> + Copy>(&self, _: usize, x: &[D; 12]) -> [D; 1] {
        [dihedral_angle([point(x, 0), point(x, 1), point(x, 2), point(x, 3)])]
    }
    fn gradients<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _: usize,
        x: &[D; 12],
    ) -> Option<[[D; 12]; 1]> {
        Some([dihedral_gradient([point(x, 0), point(x, 1), point(x, 2), point(x, 3)])])
    }
}

/// The gradient of [`dihedral_angle`] with respect to its four points `(a, b, c, d)` in closed
/// form (Bridson, Marino and Fedkiw 2003, with their wing tips `c`, `d` and hinge `a → b`):
/// with `e = b − a`, `n₁ = e × (c − a)`, `n₂ = (a − b) × (d − b)`, `u₁ = n₁/|n₁|²`,
/// `u₂ = n₂/|n₂|²`,
/// `∂θ/∂c = |e| u₁`, `∂θ/∂d = |e| u₂`,
/// `∂θ/∂a = ((c − b)·ê) u₁ + ((d − b)·ê) u₂`, `∂θ/∂b = −((c − a)·ê) u₁ − ((d − a)·ê) u₂`,
/// up to the sign of the angle's orientation (fixed against the autodiff gradient in the
/// tests). No `atan2`: smooth wherever both triangles are non-degenerate.
pub fn dihedral_gradient<D: DualNum<Primitive = f64> + Copy>(p: [P3<D>; 4]) -> [D; 12] {
    let [a, b, c, d] = p;
    let e = sub(b, a);
    let n1 = cross(e, sub(c, a));
    let n2 = cross(sub(a, b), sub(d, b));
    let len = dot(e, e).sqrt();
    let (i1, i2) = (dot(n1, n1).recip(), dot(n2, n2).recip());
    let u1 = n1.map(|v| v * i1);
    let u2 = n2.map(|v| v * i2);
    let proj = |q: P3<D>, o: P3<D>| dot(sub(q, o), e) / len;
    let (ca, da) = (proj(c, a), proj(d, a));
    let (cb, db) = (proj(c, b), proj(d, b));
    let s = D::from(DIHEDRAL_SIGN);
    let mut g = [D::from(0.0); 12];
    for k in 0..3 {
        g[k] = s * (u1[k] * cb + u2[k] * db);
        g[3 + k] = -s * (u1[k] * ca + u2[k] * da);
        g[6 + k] = s * u1[k] * len;
        g[9 + k] = s * u2[k] * len;
    }
    g
}

/// The orientation of [`dihedral_gradient`] relative to [`dihedral_angle`].
const DIHEDRAL_SIGN: f64 = -1.0;

/// Membrane length cells: one per edge.
#[derive(Debug, Clone)]
pub struct EdgeLengths {
    /// Edge endpoints.
    pub edges: Vec<[usize; 2]>,
}

impl CellFunctions<6, 1> for EdgeLengths {
    fn n_cells(&self) -> usize {
        self.edges.len()
    }
    fn coords(&self, c: usize) -> [usize; 6] {
        vertex_coords(self.edges[c])
    }
    fn components<D: DualNum<Primitive = f64> + Copy>(&self, _: usize, x: &[D; 6]) -> [D; 1] {
        let d = sub(point(x, 1), point(x, 0));
        [dot(d, d).sqrt()]
    }
    /// `∇_b l = (b − a)/l = −∇_a l`.
    fn gradients<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _: usize,
        x: &[D; 6],
    ) -> Option<[[D; 6]; 1]> {
        let d = sub(point(x, 1), point(x, 0));
        let il = dot(d, d).sqrt().recip();
        Some([std::array::from_fn(|i| if i < 3 { -d[i] * il } else { d[i - 3] * il })])
    }
}

/// Membrane area cells: one per triangle, `A = ½ |(b − a) × (c − a)|`.
#[derive(Debug, Clone)]
pub struct TriangleAreas {
    /// Triangles.
    pub triangles: Vec<[usize; 3]>,
}

impl CellFunctions<9, 1> for TriangleAreas {
    fn n_cells(&self) -> usize {
        self.triangles.len()
    }
    fn coords(&self, c: usize) -> [usize; 9] {
        vertex_coords(self.triangles[c])
    }
    fn components<D: DualNum<Primitive = f64> + Copy>(&self, _: usize, x: &[D; 9]) -> [D; 1] {
        let n = cross(sub(point(x, 1), point(x, 0)), sub(point(x, 2), point(x, 0)));
        [dot(n, n).sqrt() * 0.5]
    }
    /// `∇_a A = ½ (b − c) × n̂`, `∇_b A = ½ (c − a) × n̂`, `∇_c A = ½ (a − b) × n̂`
    /// (`dA = ½ n̂ · dn`, `n = (b − a) × (c − a)`).
    fn gradients<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _: usize,
        x: &[D; 9],
    ) -> Option<[[D; 9]; 1]> {
        let (a, b, c) = (point(x, 0), point(x, 1), point(x, 2));
        let n = cross(sub(b, a), sub(c, a));
        let h = dot(n, n).sqrt().recip() * 0.5;
        let nh = n.map(|v| v * h);
        let (ga, gb, gc) = (cross(sub(b, c), nh), cross(sub(c, a), nh), cross(sub(a, b), nh));
        Some([std::array::from_fn(|i| match i / 3 {
            0 => ga[i % 3],
            1 => gb[i % 3],
            _ => gc[i % 3],
        })])
    }
}

/// The mesh positions as a state vector `(x₀, y₀, z₀, x₁, …)`.
pub fn flatten(points: &[mesh_core::Vec3]) -> Vec<f64> {
    points.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

/// The hinges of a triangle mesh: for every edge with exactly two triangles, `(a, b, c, d)` with
/// `(a, b, c)` the first triangle in its own winding and `d` the opposite vertex of the second.
pub fn hinges(mesh: &TriMesh, topo: &Topology) -> Vec<[usize; 4]> {
    let tris = mesh.triangles();
    let mut out = Vec::new();
    for e in 0..topo.n_edges() {
        let f = topo.edge_faces(e);
        if f.len() != 2 {
            continue;
        }
        let [u, v] = topo.edges()[e];
        let t = tris[f[0]];
        let i = (0..3).find(|&i| {
            let (p, q) = (t[i], t[(i + 1) % 3]);
            (p == u && q == v) || (p == v && q == u)
        });
        let Some(i) = i else { continue };
        let (a, b, c) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
        let Some(&d) = tris[f[1]].iter().find(|&&w| w != a && w != b) else { continue };
        out.push([a, b, c, d]);
    }
    out
}

/// The discrete-shell energies (flexural, membrane length, membrane area) of `mesh` with its
/// positions as rest state, as [`Energy`] values ready for a [`crate::potential::Potential`].
pub fn shell_energies(mesh: &TriMesh, p: &ShellParams) -> Result<Vec<Box<dyn Energy>>> {
    for (name, v) in [("bending", p.bending), ("stretch", p.stretch)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::InvalidParameter {
                name, reason: format!("must be ≥ 0, got {v}")
            });
        }
    }
    let topo = Topology::new(mesh);
    let x = flatten(mesh.positions());
    let pos = mesh.positions();
    let areas = mesh_core::geometry::triangle_areas(mesh);
    for (t, &a) in areas.iter().enumerate() {
        if !(a.is_finite() && a > 0.0) {
            return Err(Error::DegenerateElement {
                kind: "triangle",
                element: t,
                reason: format!("of area {a}"),
            });
        }
    }
    let edges: Vec<[usize; 2]> = topo.edges().to_vec();
    let mut lengths = Vec::with_capacity(edges.len());
    for (e, &[a, b]) in edges.iter().enumerate() {
        let l = (pos[b] - pos[a]).norm();
        if !(l.is_finite() && l > 0.0) {
            return Err(Error::DegenerateElement {
                kind: "edge",
                element: e,
                reason: format!("of length {l}"),
            });
        }
        lengths.push(l);
    }
    let hinge = hinges(mesh, &topo);
    let hinge_w: Vec<[f64; 1]> = hinge
        .iter()
        .map(|h| {
            let l = (pos[h[1]] - pos[h[0]]).norm();
            let area = |a: usize, b: usize, c: usize| {
                (pos[b] - pos[a]).cross(&(pos[c] - pos[a])).norm() / 2.0
            };
            let abar = area(h[0], h[1], h[2]) + area(h[1], h[0], h[3]);
            [p.bending * 3.0 * l * l / abar]
        })
        .collect();
    let edge_w: Vec<[f64; 1]> = lengths.iter().map(|l| [p.stretch / l]).collect();
    let tri_w: Vec<[f64; 1]> = areas.iter().map(|a| [p.stretch / a]).collect();
    let flex = RestedCells::new(Hinges { hinges: hinge }, hinge_w, x.clone())?;
    let len = RestedCells::new(EdgeLengths { edges }, edge_w, x.clone())?;
    let area = RestedCells::new(TriangleAreas { triangles: mesh.triangles().to_vec() }, tri_w, x)?;
    Ok(vec![Box::new(flex), Box::new(len), Box::new(area)])
}

/// Lumped shell masses per vertex: barycentric area times the areal density.
pub fn shell_masses(mesh: &TriMesh, density: f64) -> Result<Vec<f64>> {
    if !(density.is_finite() && density > 0.0) {
        return Err(Error::InvalidParameter {
            name: "density",
            reason: format!("must be positive, got {density}"),
        });
    }
    Ok(mesh_core::mass::lumped_mass(mesh).into_iter().map(|a| a * density).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::CellEnergy;
    use nalgebra::SVector;
    use num_dual::{DualSVec64, gradient};

    /// Hinges from a fixed pseudo-random sequence: bent, flat, right-angled, nearly folded.
    fn hinge_points(k: usize) -> [f64; 12] {
        let mut s = 0x9e37_79b9_7f4a_7c15u64.wrapping_mul(k as u64 + 1);
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut x = [0.0; 12];
        // a, b on the x axis; c, d on either side with a random fold.
        x[3] = 1.0 + 0.3 * next();
        let fold = std::f64::consts::PI * (0.95 * 2.0 * next());
        x[6..9].copy_from_slice(&[0.4 + next(), 0.8 + 0.3 * next(), 0.1 * next()]);
        let (r, h) = (0.7 + 0.2 * next(), 0.3 + next());
        x[9..12].copy_from_slice(&[h, r * fold.cos(), r * fold.sin()]);
        x.iter_mut().for_each(|v| *v += 1e-3 * next());
        x
    }

    #[test]
    fn the_closed_form_dihedral_gradient_is_the_autodiff_gradient() {
        let mut worst = 0.0f64;
        for k in 0..200 {
            let x = hinge_points(k);
            let (_, g) = gradient(
                |v: SVector<DualSVec64<12>, 12>| {
                    let a: [DualSVec64<12>; 12] = std::array::from_fn(|i| v[i]);
                    dihedral_angle([point(&a, 0), point(&a, 1), point(&a, 2), point(&a, 3)])
                },
                &SVector::from(x),
            );
            let p: [P3<f64>; 4] = std::array::from_fn(|i| point(&x, i));
            let h = dihedral_gradient(p);
            let scale = g.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            for i in 0..12 {
                worst = worst.max((h[i] - g[i]).abs() / scale);
            }
        }
        // Two evaluations of the same derivative: rounding, ~10 ε relative.
        assert!(worst < 1e-13, "{worst}");
    }

    /// The membrane cells' closed-form gradients give the Hessian of second-order duals.
    #[test]
    fn membrane_hessians_from_gradients_equal_second_order_duals() {
        let rest: Vec<f64> = (0..50).flat_map(hinge_points).collect();
        let x: Vec<f64> =
            rest.iter().enumerate().map(|(i, v)| v + 0.07 * ((i * 5) % 13) as f64 / 13.0).collect();
        let worst = |fast: crate::assembly::LocalHessians<6>,
                     slow: crate::assembly::LocalHessians<6>| {
            fast.cells.iter().zip(&slow.cells).fold(0.0f64, |w, ((_, a), (_, b))| {
                w.max((a - b).abs().max() / b.iter().fold(1.0f64, |m, v| m.max(v.abs())))
            })
        };
        let edges: Vec<[usize; 2]> = (0..100).map(|k| [2 * k, 2 * k + 1]).collect();
        let e = CellEnergy::new(EdgeLengths { edges }, vec![[0.8]; 100], &rest).unwrap();
        // Rounding of two autodiff routes.
        assert!(worst(e.hessian(&x), e.hessian_dual2(&x)) < 1e-12);
        let triangles: Vec<[usize; 3]> = (0..66).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
        let t = CellEnergy::new(TriangleAreas { triangles }, vec![[2.1]; 66], &rest).unwrap();
        let (fast, slow) = (t.hessian(&x), t.hessian_dual2(&x));
        let w = fast.cells.iter().zip(&slow.cells).fold(0.0f64, |w, ((_, a), (_, b))| {
            w.max((a - b).abs().max() / b.iter().fold(1.0f64, |m, v| m.max(v.abs())))
        });
        assert!(w < 1e-12, "{w}");
    }

    #[test]
    fn the_hinge_hessian_from_gradients_equals_second_order_duals() {
        let hinges: Vec<[usize; 4]> =
            (0..50).map(|k| [4 * k, 4 * k + 1, 4 * k + 2, 4 * k + 3]).collect();
        let rest: Vec<f64> = (0..50).flat_map(hinge_points).collect();
        let weights = vec![[1.3]; 50];
        let e = CellEnergy::new(Hinges { hinges }, weights, &rest).unwrap();
        // A deformed state: every point moved (the residual term matters).
        let x: Vec<f64> =
            rest.iter().enumerate().map(|(i, v)| v + 0.05 * ((i * 7) % 11) as f64 / 11.0).collect();
        let fast = e.hessian(&x);
        let slow = e.hessian_dual2(&x);
        let mut worst = 0.0f64;
        for ((ia, a), (ib, b)) in fast.cells.iter().zip(&slow.cells) {
            assert_eq!(ia, ib);
            let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            worst = worst.max((a - b).abs().max() / scale);
        }
        // Same second derivatives by two autodiff routes: rounding (~100 ε of the largest
        // entry; the fold angles include nearly flat and nearly closed hinges).
        assert!(worst < 1e-11, "{worst}");
    }
}

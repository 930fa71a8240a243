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
}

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

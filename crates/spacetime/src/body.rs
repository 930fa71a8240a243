//! The animated body: which `dynamics` model a scene animates, how it is linearised, and how a
//! state (the model's coordinates) is drawn and written (points and elements).
//!
//! Mesh models (discrete shells, StVK solids) have one 3-D point per vertex and their state *is*
//! the points, so a frame is linear in the mode coordinates (`x = x_b + Φω`) and the exporters
//! can store the modes themselves as glTF morph targets. Rods and the Luxo lamp have generalised
//! coordinates (a root position and link angles); their points follow by forward kinematics
//! (`dynamics::chain::Rod::points`, `dynamics::luxo::Luxo::frames`), which is not linear, so
//! their frames are baked.

use crate::error::{Error, Result};
use crate::model::LinearisedModel;
use dynamics::chain::Rod;
use dynamics::luxo::Luxo;
use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use dynamics::stvk::StvkParams;
use mesh_core::{TetMesh, TriMesh, Vec3};

/// The model a scene animates, with its mesh or its parameters.
#[derive(Debug, Clone)]
pub enum Body {
    /// A discrete shell (thesis §2.3.1) on a triangle mesh.
    Shell {
        /// The rest mesh.
        mesh: TriMesh,
        /// Material.
        params: ShellParams,
    },
    /// A St. Venant–Kirchhoff solid (thesis §2.3.2) on a tetrahedral mesh.
    Stvk {
        /// The rest mesh.
        mesh: TetMesh,
        /// Material.
        params: StvkParams,
    },
    /// A planar rod n-chain (thesis §2.3.3; coordinates: optional root `(x, y)`, link angles).
    Rod(Rod),
    /// The Luxo lamp (thesis §2.3.4; coordinates: base `(x, y)`, four link angles).
    Luxo(Luxo),
}

/// The elements a body is drawn with.
#[derive(Debug, Clone, PartialEq)]
pub enum Elements {
    /// Triangles over the points (a shell's faces, a solid's boundary faces).
    Triangles(Vec<[usize; 3]>),
    /// Line segments over the points (the links of a rod or lamp).
    Segments(Vec<[usize; 2]>),
}

impl Body {
    /// The model's coordinates at rest (`n` values).
    pub fn rest_state(&self) -> Vec<f64> {
        match self {
            Body::Shell { mesh, .. } => flatten(mesh.positions()),
            Body::Stvk { mesh, .. } => flatten(mesh.positions()),
            Body::Rod(rod) => rod.rest_state(),
            Body::Luxo(lamp) => lamp.rest_state(),
        }
    }

    /// Coordinates per point of the state (3 for meshes, 1 for the generalised coordinates of
    /// rods and the lamp).
    pub fn point_dim(&self) -> usize {
        match self {
            Body::Shell { .. } | Body::Stvk { .. } => 3,
            Body::Rod(_) | Body::Luxo(_) => 1,
        }
    }

    /// Whether drawn points are the state itself (`points(x) = x` per vertex), so frames are
    /// linear in the mode coordinates.
    pub fn is_linear(&self) -> bool {
        matches!(self, Body::Shell { .. } | Body::Stvk { .. })
    }

    /// The mesh model with gravity `g` (an acceleration vector), for shells and solids.
    pub fn mesh_model(&self, gravity: [f64; 3]) -> Result<Option<MeshModel>> {
        Ok(match self {
            Body::Shell { mesh, params } => {
                Some(MeshModel::shell_with_gravity(mesh, params, gravity)?)
            }
            Body::Stvk { mesh, params } => {
                Some(MeshModel::stvk_with_gravity(mesh, params, gravity)?)
            }
            Body::Rod(_) | Body::Luxo(_) => None,
        })
    }

    /// `M`, `K = ∇²V(x̂)`, `G = ∇V(x̂)` at `at` (default: rest), gravity `g` included. Rods and
    /// the lamp carry gravity along −y in their own parameters, so `gravity` must be `[0, −g, 0]`
    /// with their `g` (checked by the scene loader; ignored here).
    pub fn linearise(&self, gravity: [f64; 3], at: Option<&[f64]>) -> Result<LinearisedModel> {
        match self {
            Body::Rod(rod) => LinearisedModel::from_rod(rod, at),
            Body::Luxo(lamp) => LinearisedModel::from_luxo(lamp, at),
            _ => {
                let model = self.mesh_model(gravity)?.ok_or(Error::InvalidParameter {
                    name: "body".into(),
                    value: 0.0,
                    reason: "not a mesh model",
                })?;
                LinearisedModel::from_mesh_model(&model, at)
            }
        }
    }

    /// Number of drawn points.
    pub fn n_points(&self) -> usize {
        match self {
            Body::Shell { mesh, .. } => mesh.n_vertices(),
            Body::Stvk { mesh, .. } => mesh.n_vertices(),
            Body::Rod(rod) => rod.lengths.len() + 1,
            Body::Luxo(_) => 7,
        }
    }

    /// The drawn elements over [`Body::points`]: a shell's triangles, a solid's boundary faces
    /// (over all vertices, interior ones unreferenced), a rod's links, the lamp's four links and
    /// two foot links.
    pub fn elements(&self) -> Elements {
        match self {
            Body::Shell { mesh, .. } => Elements::Triangles(mesh.triangles().to_vec()),
            Body::Stvk { mesh, .. } => Elements::Triangles(mesh.boundary_faces()),
            Body::Rod(rod) => {
                Elements::Segments((0..rod.lengths.len()).map(|i| [i, i + 1]).collect())
            }
            Body::Luxo(_) => {
                Elements::Segments(vec![[0, 1], [1, 2], [2, 3], [3, 4], [0, 5], [0, 6]])
            }
        }
    }

    /// The drawn points of state `x` (length `n`): the vertices of a mesh model; the joints
    /// `p₀ … p_n` of a rod (z = 0); the lamp's joints `R₁ … R₄`, the tip of link 4 and the ends
    /// of the two foot links (z = 0).
    pub fn points(&self, x: &[f64]) -> Result<Vec<Vec3>> {
        let n = self.rest_len();
        if x.len() != n {
            return Err(Error::Shape { what: "state".into(), expected: n, got: x.len() });
        }
        Ok(match self {
            Body::Shell { .. } | Body::Stvk { .. } => {
                x.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
            }
            Body::Rod(rod) => rod.points(x).iter().map(|p| Vec3::new(p[0], p[1], 0.0)).collect(),
            Body::Luxo(lamp) => {
                let frames = lamp.frames(x);
                let tip = |i: usize| {
                    let (r, th) = &frames[i];
                    let l = lamp.lengths[i];
                    Vec3::new(r[0] + l * th.cos(), r[1] + l * th.sin(), 0.0)
                };
                let mut p: Vec<Vec3> =
                    frames[..4].iter().map(|(r, _)| Vec3::new(r[0], r[1], 0.0)).collect();
                p.push(tip(3));
                p.push(tip(4));
                p.push(tip(5));
                p
            }
        })
    }

    fn rest_len(&self) -> usize {
        match self {
            Body::Shell { mesh, .. } => 3 * mesh.n_vertices(),
            Body::Stvk { mesh, .. } => 3 * mesh.n_vertices(),
            Body::Rod(rod) => rod.dim(),
            Body::Luxo(_) => 6,
        }
    }
}

/// `[x₀, y₀, z₀, x₁, …]`.
pub(crate) fn flatten(p: &[Vec3]) -> Vec<f64> {
    p.iter().flat_map(|v| [v.x, v.y, v.z]).collect()
}

//! Mesh models (thesis §2.3.2–2.3.3): a diagonal metric `M` (point masses) and a potential
//! `V(x)` over the vertex positions `x = (p₀, p₁, …) ∈ ℝ³ⁿ`.

use crate::error::{Error, Result};
use crate::potential::Potential;
use crate::shell::{ShellParams, flatten, shell_energies, shell_masses};
use crate::stvk::{StvkParams, stvk_energy, stvk_masses};
use mesh_core::{TetMesh, TriMesh};

/// Direction of gravity: `−y` (the glTF and chain convention, y up).
pub const GRAVITY_DIRECTION: [f64; 3] = [0.0, -1.0, 0.0];

/// A point-mass model: lumped masses, a potential and its rest state.
#[derive(Debug)]
pub struct MeshModel {
    /// The potential (deformation energies plus gravity).
    pub potential: Potential,
    /// Mass per coordinate (each vertex mass repeated three times).
    pub mass: Vec<f64>,
    /// The rest state `x̄` (the input positions).
    pub rest: Vec<f64>,
}

fn per_coordinate(masses: &[f64]) -> Result<Vec<f64>> {
    if let Some(v) = masses.iter().position(|m| !(m.is_finite() && *m > 0.0)) {
        return Err(Error::InvalidParameter {
            name: "mass",
            reason: format!("vertex {v} has mass {} (is it referenced by an element?)", masses[v]),
        });
    }
    Ok(masses.iter().flat_map(|&m| [m, m, m]).collect())
}

/// `gravity · GRAVITY_DIRECTION`, refusing a non-finite magnitude with the scalar's own message.
/// The components are `±gravity` or 0, so `m · a` equals the former `m · g · dir` to the bit.
fn scalar_gravity(gravity: f64) -> Result<[f64; 3]> {
    if !gravity.is_finite() {
        return Err(Error::InvalidParameter { name: "gravity", reason: format!("{gravity}") });
    }
    Ok(GRAVITY_DIRECTION.map(|d| d * gravity))
}

impl MeshModel {
    /// A discrete shell with gravity of magnitude `gravity` along [`GRAVITY_DIRECTION`]
    /// ([`MeshModel::shell_with_gravity`] with `gravity · GRAVITY_DIRECTION`, the same bits).
    pub fn shell(mesh: &TriMesh, p: &ShellParams, gravity: f64) -> Result<Self> {
        Self::shell_with_gravity(mesh, p, scalar_gravity(gravity)?)
    }

    /// A St. Venant–Kirchhoff solid with gravity of magnitude `gravity` along
    /// [`GRAVITY_DIRECTION`] ([`MeshModel::stvk_with_gravity`] with `gravity · GRAVITY_DIRECTION`).
    pub fn stvk(mesh: &TetMesh, p: &StvkParams, gravity: f64) -> Result<Self> {
        Self::stvk_with_gravity(mesh, p, scalar_gravity(gravity)?)
    }

    /// A discrete shell with gravity given as an acceleration vector in the mesh's frame
    /// (`[0, -9.81, 0]` is [`MeshModel::shell`] with `gravity = 9.81`; `[0, 0, 0]` is none).
    pub fn shell_with_gravity(mesh: &TriMesh, p: &ShellParams, gravity: [f64; 3]) -> Result<Self> {
        let masses = shell_masses(mesh, p.density)?;
        let mass = per_coordinate(&masses)?;
        let rest = flatten(mesh.positions());
        let mut potential = Potential::new(rest.len());
        for e in shell_energies(mesh, p)? {
            potential.add(e)?;
        }
        potential.add_gravity_vector(&masses, gravity)?;
        Ok(MeshModel { potential, mass, rest })
    }

    /// A St. Venant–Kirchhoff solid with gravity given as an acceleration vector (see
    /// [`MeshModel::shell_with_gravity`]).
    pub fn stvk_with_gravity(mesh: &TetMesh, p: &StvkParams, gravity: [f64; 3]) -> Result<Self> {
        let masses = stvk_masses(mesh, p.density)?;
        let mass = per_coordinate(&masses)?;
        let rest = flatten(mesh.positions());
        let mut potential = Potential::new(rest.len());
        potential.add(stvk_energy(mesh, p)?)?;
        potential.add_gravity_vector(&masses, gravity)?;
        Ok(MeshModel { potential, mass, rest })
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.rest.len() / 3
    }
}

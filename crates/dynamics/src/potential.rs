//! A potential `V(x) = Σ_i E_i(x̄_i, x) + V_ext(x)`: a sum of deformation energies (§2.3) and a
//! linear external potential (gravity, `V_ext(x) = −Σ_v m_v g·p_v = eᵀx`).

use crate::block_assembly::HessianAssembler;
use crate::cell::Energy;
use crate::error::{Error, Result};
use mesh_core::sparse::SparseMatrix;

/// A sum of energies over one state vector plus a linear external term.
pub struct Potential {
    dim: usize,
    energies: Vec<Box<dyn Energy>>,
    external: Vec<f64>,
}

impl std::fmt::Debug for Potential {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Potential")
            .field("dim", &self.dim)
            .field("energies", &self.energies.len())
            .finish()
    }
}

impl Potential {
    /// An empty potential (`V = 0`) over `dim` coordinates.
    pub fn new(dim: usize) -> Self {
        Potential { dim, energies: Vec::new(), external: vec![0.0; dim] }
    }

    /// Add an energy; its dimension must match.
    pub fn add(&mut self, energy: Box<dyn Energy>) -> Result<()> {
        if energy.dim() != self.dim {
            return Err(Error::Shape {
                what: "energy dimension".into(),
                expected: self.dim,
                got: energy.dim(),
            });
        }
        self.energies.push(energy);
        Ok(())
    }

    /// Add gravity `V_g = Σ_v m_v g h_v`, with `h_v = −(direction · p_v)` the height against the
    /// unit `direction` of the acceleration and `g` its magnitude. `masses` are per vertex,
    /// the state is `(p_0, p_1, …)` in 3-D.
    pub fn add_gravity(&mut self, masses: &[f64], g: f64, direction: [f64; 3]) -> Result<()> {
        if 3 * masses.len() != self.dim {
            return Err(Error::Shape {
                what: "gravity masses (times 3)".into(),
                expected: self.dim,
                got: 3 * masses.len(),
            });
        }
        if !g.is_finite() {
            return Err(Error::InvalidParameter { name: "gravity", reason: format!("{g}") });
        }
        for (v, &m) in masses.iter().enumerate() {
            for (d, &dir) in direction.iter().enumerate() {
                self.external[3 * v + d] -= m * g * dir;
            }
        }
        Ok(())
    }

    /// Add gravity as an acceleration vector `a` in the mesh's frame (any direction; the zero
    /// vector adds nothing): `V_g = −Σ_v m_v ⟨a, p_v⟩`, so `G` gains `−m_v a` per vertex. The
    /// scalar form [`Potential::add_gravity`] is `a = g · direction`.
    pub fn add_gravity_vector(&mut self, masses: &[f64], acceleration: [f64; 3]) -> Result<()> {
        if 3 * masses.len() != self.dim {
            return Err(Error::Shape {
                what: "gravity masses (times 3)".into(),
                expected: self.dim,
                got: 3 * masses.len(),
            });
        }
        if let Some(d) = acceleration.iter().position(|a| !a.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "gravity",
                reason: format!("component {d} of {acceleration:?} is not finite"),
            });
        }
        for (v, &m) in masses.iter().enumerate() {
            for (d, &a) in acceleration.iter().enumerate() {
                self.external[3 * v + d] -= m * a;
            }
        }
        Ok(())
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The linear external term `e` (`V_ext = eᵀx`).
    pub fn external(&self) -> &[f64] {
        &self.external
    }

    fn check(&self, x: &[f64]) -> Result<()> {
        if x.len() != self.dim {
            return Err(Error::Shape { what: "state".into(), expected: self.dim, got: x.len() });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite { what: "state".into(), index: i });
        }
        Ok(())
    }

    /// `V(x)`.
    pub fn value(&self, x: &[f64]) -> Result<f64> {
        self.check(x)?;
        let ext: f64 = self.external.iter().zip(x).map(|(e, x)| e * x).sum();
        Ok(self.energies.iter().map(|e| e.value(x)).sum::<f64>() + ext)
    }

    /// `G = dV(x)`.
    pub fn gradient(&self, x: &[f64]) -> Result<Vec<f64>> {
        self.check(x)?;
        let mut g = self.external.clone();
        for e in &self.energies {
            e.add_gradient(x, &mut g);
        }
        Ok(g)
    }

    /// `K = d²V(x)`, exact second derivatives, sparse symmetric.
    pub fn hessian(&self, x: &[f64]) -> Result<SparseMatrix> {
        self.check(x)?;
        let mut acc = HessianAssembler::new(self.dim);
        for e in &self.energies {
            e.add_hessian(x, &mut acc);
        }
        acc.finish()
    }

    /// `d²V` at the energies' rest state (all energies must share it) by Lemma 1: first
    /// derivatives only. The linear external term has no Hessian.
    pub fn rest_hessian(&self) -> Result<SparseMatrix> {
        let mut acc = HessianAssembler::new(self.dim);
        for e in &self.energies {
            e.add_rest_hessian(&mut acc);
        }
        acc.finish()
    }

    /// `(dV(x̄), d²V(x̄))` at the rest state `rest` shared by the energies, equal bit for bit to
    /// [`Potential::gradient`] at `rest` and [`Potential::rest_hessian`], from one Jacobian
    /// per cell, faster than the gradient and the rest Hessian one after the other
    /// (docs/dynamics.md, Performance).
    pub fn rest_gradient_and_hessian(&self, rest: &[f64]) -> Result<(Vec<f64>, SparseMatrix)> {
        self.check(rest)?;
        let mut g = self.external.clone();
        let mut acc = HessianAssembler::new(self.dim);
        for e in &self.energies {
            e.add_rest_gradient_and_hessian(rest, &mut g, &mut acc);
        }
        Ok((g, acc.finish()?))
    }
}

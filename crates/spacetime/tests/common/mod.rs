//! Shared models and helpers of the spacetime tests (small, so the tests run in seconds at
//! opt-level 1).
#![allow(dead_code)]

use dynamics::constraints::{Constraints, Subspace};
use dynamics::model::MeshModel;
use dynamics::stvk::{Material, StvkParams};
use mesh_core::TetMesh;
use mesh_core::generate::{self, TetBarParams};

pub const STVK: StvkParams =
    StvkParams { material: Material::Young { young: 1e4, poisson: 0.3 }, density: 1.0 };

/// A 1 × 0.2 × 0.2 tet bar, 6 × 2 × 2 cells (63 vertices), and its `x = 0` clamp.
pub fn bar() -> (TetMesh, Vec<bool>) {
    let g = generate::tet_bar(&TetBarParams {
        length: 1.0,
        width: 0.2,
        height: 0.2,
        n_length: 6,
        n_width: 2,
        n_height: 2,
    })
    .unwrap();
    (g.mesh, g.clamped)
}

pub fn clamped_subspace(clamped: &[bool]) -> Subspace {
    let mut c = Constraints::new(clamped.len(), 3);
    for (v, &f) in clamped.iter().enumerate() {
        if f {
            c.fix_point(v).unwrap();
        }
    }
    c.subspace().unwrap()
}

pub fn bar_model(mesh: &TetMesh, gravity: [f64; 3]) -> MeshModel {
    MeshModel::stvk_with_gravity(mesh, &STVK, gravity).unwrap()
}

/// A smooth bend of the bar that keeps the `x = 0` face exactly in place: `y += a x²`,
/// `z += b x³`.
pub fn bend(rest: &[f64], a: f64, b: f64) -> Vec<f64> {
    let mut x = rest.to_vec();
    for c in x.chunks_mut(3) {
        let s = c[0];
        c[1] += a * s * s;
        c[2] += b * s * s * s;
    }
    x
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

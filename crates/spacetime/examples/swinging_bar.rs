//! A clamped St. Venant–Kirchhoff bar under gravity, animated from three bent keyframes in the
//! reduced space of Algorithm 2 (thesis §2.6–2.7): preprocess once, then re-solve the
//! interaction phase at two stiffness scales (Fig. 2.10: one swing against two) and print the
//! tip height over time, the energies and the timings.
//!
//! `cargo run --release -p modal-spacetime --example swinging_bar`

use dynamics::constraints::Constraints;
use dynamics::linear::LinearOptions;
use dynamics::model::MeshModel;
use dynamics::stvk::{Material, StvkParams};
use mesh_core::generate::{self, TetBarParams};
use spacetime::{
    Animation, Damping, Keyframe, LinearisedModel, PreprocessOptions, ReducedSpec, Space,
    StvkPoseModes, preprocess,
};
use std::sync::Arc;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let g = generate::tet_bar(&TetBarParams {
        length: 1.0,
        width: 0.1,
        height: 0.1,
        n_length: 20,
        n_width: 2,
        n_height: 2,
    })?;
    let params =
        StvkParams { material: Material::Young { young: 2e4, poisson: 0.3 }, density: 1.0 };
    let mm = MeshModel::stvk_with_gravity(&g.mesh, &params, [0.0, -9.81, 0.0])?;
    let mut c = Constraints::new(g.mesh.n_vertices(), 3);
    for (v, &f) in g.clamped.iter().enumerate() {
        if f {
            c.fix_point(v)?;
        }
    }
    let sub = c.subspace()?;
    // Keyframes: straight, bent down, bent up (y += a x², the clamped face stays put).
    let bend = |a: f64| -> Vec<f64> {
        let mut x = mm.rest.clone();
        x.chunks_mut(3).for_each(|p| p[1] += a * p[0] * p[0]);
        x
    };
    let poses = vec![mm.rest.clone(), bend(-0.2), bend(0.15)];
    let t0 = Instant::now();
    let model = LinearisedModel::from_mesh_model(&mm, None)?;
    let pm = StvkPoseModes { mesh: &g.mesh, params, options: LinearOptions::default() };
    let dec = preprocess(
        &model,
        &sub,
        &Space::Reduced(ReducedSpec::new(poses.clone(), 6)),
        Some(&pm),
        &PreprocessOptions::default(),
        &eigen::NoProgress,
    )?;
    let tp = t0.elapsed().as_secs_f64();
    println!(
        "{} vertices, reduced dimension {}, kernel {}, preprocess {:.3} s",
        g.mesh.n_vertices(),
        dec.dim(),
        dec.kernel().dim,
        tp
    );
    let dec = Arc::new(dec);
    let tip = (0..g.mesh.n_vertices()).find(|&v| mm.rest[3 * v] == 1.0).unwrap_or(0);
    for s in [0.05, 1.0] {
        let kfs = vec![
            Keyframe::hard(0.0, poses[0].clone()),
            Keyframe::hard(1.0, poses[1].clone()),
            Keyframe::hard(2.0, poses[2].clone()),
        ];
        let mut anim = Animation::new(Arc::clone(&dec), kfs);
        anim.damping = Damping { alpha: 0.1, beta: 0.001 };
        anim.stiffness_scale = s;
        let t1 = Instant::now();
        let motion = anim.solve()?;
        let tu = t1.elapsed().as_secs_f64();
        let times: Vec<f64> = (0..=20).map(|j| j as f64 * 0.1).collect();
        let frames = motion.frames(&times)?;
        let n = mm.rest.len();
        let heights: Vec<String> =
            (0..times.len()).map(|j| format!("{:+.3}", frames[j * n + 3 * tip + 1])).collect();
        let rep = motion.report(&anim)?;
        println!(
            "stiffness scale {s}: update {:.2} ms, E_f2 {:.3e}, keyframe error {:.1e}",
            tu * 1e3,
            rep.energy_f2,
            rep.keyframe_error
        );
        println!("  tip y every 0.1 s: {}", heights.join(" "));
    }
    Ok(())
}

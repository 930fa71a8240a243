//! A strip of triangles clamped at x = 0 curling up into an arc over six snapshots, the first
//! and the last of them keyframes, drawn as a contact sheet.
//!
//! `cargo run -p modal-render --example bending_strip [OUT.png]` (default `bending_strip.png`
//! in the current directory).

use render::{Geometry, SheetOptions, Snapshot, contact_sheet};

/// Points along the strip's length.
const ALONG: usize = 13;
/// Points across its width.
const ACROSS: usize = 3;
/// Strip length.
const LENGTH: f64 = 4.0;
/// Strip width.
const WIDTH: f64 = 1.2;

/// The strip bent into a circular arc of total angle `theta` in the x–y plane (arc length
/// preserved: a point at arc length `s` sits at `(sin(κs)/κ, (1 − cos(κs))/κ)` with
/// `κ = θ/L`), with a slight twist `twist · s/L` about the strip's axis.
fn pose(theta: f64, twist: f64) -> Vec<[f64; 3]> {
    let mut p = Vec::with_capacity(ALONG * ACROSS);
    for i in 0..ALONG {
        let s = LENGTH * i as f64 / (ALONG - 1) as f64;
        let (x, y, tangent) = if theta.abs() < 1e-12 {
            (s, 0.0, 0.0)
        } else {
            let k = theta / LENGTH;
            ((k * s).sin() / k, (1.0 - (k * s).cos()) / k, k * s)
        };
        let phi = twist * s / LENGTH;
        for j in 0..ACROSS {
            let w = WIDTH * (j as f64 / (ACROSS - 1) as f64 - 0.5);
            // Across-direction twisted about the tangent: z-axis rotated towards the normal.
            let (sn, cn) = phi.sin_cos();
            let normal = [-tangent.sin(), tangent.cos()];
            p.push([x + w * sn * normal[0], y + w * sn * normal[1], w * cn]);
        }
    }
    p
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "bending_strip.png".to_string());
    let mut tris = Vec::new();
    for i in 0..ALONG - 1 {
        for j in 0..ACROSS - 1 {
            let a = i * ACROSS + j;
            let (b, c, d) = (a + ACROSS, a + ACROSS + 1, a + 1);
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    let times: Vec<f64> = (0..6).map(|k| k as f64 * 0.2).collect();
    // Smoothstep from straight to a 270° curl, twisting by up to 40°.
    let poses: Vec<Vec<[f64; 3]>> = times
        .iter()
        .map(|&t| {
            let e = t * t * (3.0 - 2.0 * t);
            pose(1.5 * std::f64::consts::PI * e, 0.7 * e)
        })
        .collect();
    let snapshots: Vec<Snapshot> = poses
        .iter()
        .zip(&times)
        .enumerate()
        .map(|(k, (p, &t))| Snapshot::new(p, t, k == 0 || k == 5))
        .collect();
    let png = contact_sheet(Geometry::Triangles(&tris), &snapshots, &SheetOptions::default())?;
    std::fs::write(&out, png)?;
    println!("wrote {out}");
    Ok(())
}

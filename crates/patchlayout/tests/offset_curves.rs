//! Offset curves d̃(t) (§4.4.1): on the rounded box they run along the fillets' tangency lines at
//! the arc distance r π/4 from the feature edge; the hat kernel keeps ends and linear trends.

use mesh_core::NoProgress;
use mesh_core::generate::{RoundedBoxParams, rounded_box, rounded_box_tangency_distance};
use patchlayout::offset_curves::hat_smooth;
use patchlayout::{LayoutOptions, patch_layout};

#[test]
fn hat_kernel_keeps_ends_and_linear_trends() {
    let s: Vec<f64> = (0..20).map(|k| k as f64 * 0.1).collect();
    let line: Vec<f64> = s.iter().map(|x| 0.3 + 2.0 * x).collect();
    let out = hat_smooth(&s, &line, 0.4);
    for (a, b) in out.iter().zip(&line) {
        // Point mirroring reproduces a linear function exactly (round-off of the sums).
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    let noisy: Vec<f64> = (0..20).map(|k| if k % 2 == 0 { 1.0 } else { 0.0 }).collect();
    let out = hat_smooth(&s, &noisy, 0.4);
    assert_eq!((out[0], out[19]), (1.0, 0.0)); // ends kept
    // Interior values are averaged towards 0.5 (the kernel spans ±4 samples).
    assert!(out[5..15].iter().all(|v| (v - 0.5).abs() < 0.1), "{out:?}");
}

#[test]
fn rounded_box_offset_curves_follow_the_tangency_lines() {
    let params = RoundedBoxParams { resolution: 16, segments: 8, ..Default::default() };
    let mesh = rounded_box(&params).unwrap().mesh;
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
    // Two sides of each of the 12 feature edges.
    assert_eq!(layout.offset_curves.len(), 24);
    let r = params.radius;
    // The ray runs from the 45° line over the 4 facets of half the fillet (8 segments of
    // 11.25° per quarter circle), each a chord 2 r sin(π/32): 8 r sin(π/32) ≈ 0.1568.
    let expected = 8.0 * r * (std::f64::consts::PI / 32.0).sin();
    let h = 0.6 / 16.0; // flat grid spacing
    let mut worst: f64 = 0.0;
    for c in &layout.offset_curves {
        let mut tested = 0;
        for x in &c.points {
            // 0.2 (= r) from the corner zones: where the feature curve runs straight (it
            // bends into the node over about one radius).
            let Some(d) = rounded_box_tangency_distance(&params, x, 0.2) else { continue };
            tested += 1;
            worst = worst.max(d / h);
            // Within a tenth of the grid spacing of the tangency line (measured 0.032 h).
            assert!(
                d < 0.1 * h,
                "edge {} region {}: {x:?} is {d} from a tangency line",
                c.feature_edge,
                c.region
            );
        }
        assert!(
            tested >= 5,
            "edge {}: only {tested} points along the straight part",
            c.feature_edge
        );
        let m = c.distances.len();
        let mid = c.distances[m / 2];
        // The smoothed feature curve wanders a little across the fillet (±0.004 ≈ 0.1 h).
        assert!((mid - expected).abs() < 0.15 * h, "offset distance {mid} vs {expected}");
    }
    eprintln!("worst distance to the tangency line: {worst:.3} h");
}

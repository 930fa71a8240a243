//! The oracles of docs/oracles.md §6 and the defining properties of the spline (Lemma 2,
//! interpolation, C²), on random problems.

mod common;

use common::*;
use proptest::prelude::*;
use wiggly::{ModeParams, Regime};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Inside every segment the spline solves ω'''' + 2(λ − 2δ²) ω'' + λ² ω + λ g = 0, with
    /// analytic derivatives; and the analytic 4th derivative matches a central difference of the
    /// analytic 3rd (so the derivative chain is not merely self-consistent).
    #[test]
    fn euler_lagrange_holds_inside_segments((p, t, y, v0, v1) in problem(), u in 0.02f64..0.98) {
        let s = bc(p, &t, &y, v0, v1);
        let a = 2.0 * (p.lambda - 2.0 * p.delta * p.delta);
        for w in t.windows(2) {
            let x = w[0] + u * (w[1] - w[0]);
            let d: Vec<f64> = (0..5).map(|k| s.derivative(x, k).unwrap()).collect();
            let r = d[4] + a * d[2] + p.lambda * p.lambda * d[0] + p.lambda * p.g;
            let sc = d[4].abs() + (a * d[2]).abs() + (p.lambda * p.lambda * d[0]).abs() + (p.lambda * p.g).abs();
            // Rounding of a sum of four terms of size ≤ sc, each from a 4×4 solve with a
            // well-conditioned basis: 1e-9 leaves 6 digits of margin over ~1e-15·cond.
            prop_assert!(r.abs() <= 1e-9 * sc + 1e-300, "residual {r} vs scale {sc}");
            // Richardson-extrapolated central difference of the analytic 3rd derivative.
            let hh = 1e-3 * (w[1] - w[0]);
            let cd = |h: f64| (s.derivative(x + h, 3).unwrap() - s.derivative(x - h, 3).unwrap()) / (2.0 * h);
            let fd = (4.0 * cd(0.5 * hh) - cd(hh)) / 3.0;
            // Truncation ~ hh⁴ R⁶ × (size of the solution's components), R the largest root
            // modulus; the components are bounded by the rate-weighted jet Σ_k R^{4−k}|ω^{(k)}|,
            // and R·hh ≤ 0.1, so truncation ≤ 1e-4 of that; rounding ~ 1e-16 |ω'''| / hh.
            let r = 2.0 * p.delta.abs() + p.lambda.abs().sqrt() + 1.0 / (w[1] - w[0]);
            let jet: f64 = (0..5).map(|k| r.powi(4 - k as i32) * d[k].abs()).sum();
            let tol = 1e-4 * jet + 1e-12 * d[3].abs() / hh;
            prop_assert!((fd - d[4]).abs() <= tol, "fd {fd} vs {}", d[4]);
        }
    }

    /// Interpolation is exact, the spline is C² at interior knots, and the end velocities hold.
    #[test]
    fn interpolates_and_is_c2((p, t, y, v0, v1) in problem()) {
        let s = bc(p, &t, &y, v0, v1);
        let sc = scale_of(&s);
        let h_min = t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        for (k, (&tk, &yk)) in t.iter().zip(&y).enumerate() {
            let v = s.value(tk).unwrap();
            // A value from the basis combination at the segment end: rounding ~1e-15·cond.
            prop_assert!((v - yk).abs() <= 1e-11 * (1.0 + sc), "knot {k}: {v} vs {yk}");
        }
        let vs = s.eval(t[0]).unwrap().velocity;
        let ve = s.eval(*t.last().unwrap()).unwrap().velocity;
        let vsc = 1.0 + sc / h_min + v0.abs() + v1.abs();
        prop_assert!((vs - v0).abs() <= 1e-10 * vsc, "start velocity {vs} vs {v0}");
        prop_assert!((ve - v1).abs() <= 1e-10 * vsc, "end velocity {ve} vs {v1}");
        let acc_sc = 1.0 + s.knot_accelerations().iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for (k, j) in s.jumps().iter().enumerate() {
            // Jumps are differences of two segment evaluations of size ≤ scale: rounding.
            prop_assert!(j[0].abs() <= 1e-11 * (1.0 + sc), "C0 jump at {k}: {j:?}");
            prop_assert!(j[1].abs() <= 1e-10 * vsc, "C1 jump at {k}: {j:?}");
            prop_assert!(j[2].abs() <= 1e-9 * acc_sc, "C2 jump at {k}: {j:?}");
        }
    }
}

/// λ = 0 with g ≠ 0 (a free translation under a constant force): the free motion
/// ω = a + b e^{−2δt} − g t/(2δ) (δ ≠ 0) or a + b t − g t²/2 (δ = 0) is reproduced and f ≡ 0,
/// although the thesis' constant c is 0 here and E_f2 has linear terms in g.
#[test]
fn free_motion_without_stiffness() {
    let t = [0.0, 0.4, 1.1, 1.6, 2.5];
    for &(d, g) in &[(0.7, 9.81), (2.0, -3.0), (0.0, 9.81), (1e-7, 9.81)] {
        let (a, b) = (0.3, -0.8);
        let w = |x: f64| -> (f64, f64) {
            if d == 0.0 {
                (a + b * x - 0.5 * g * x * x, b - g * x)
            } else {
                (
                    a + b * (-2.0 * d * x).exp() - g * x / (2.0 * d),
                    -2.0 * d * b * (-2.0 * d * x).exp() - g / (2.0 * d),
                )
            }
        };
        if d != 0.0 && d < 1e-3 {
            continue; // the closed form above cancels catastrophically; covered by boundaries.rs
        }
        let y: Vec<f64> = t.iter().map(|&x| w(x).0).collect();
        let s = bc(ModeParams::new(0.0, d, g).unwrap(), &t, &y, w(0.0).1, w(2.5).1);
        for x in s.sample(101) {
            // Rounding relative to the force terms |ω''| + |2δω'| + |g| ~ 20.
            assert!(
                (x.value - w(x.t).0).abs() < 1e-11 * 20.0,
                "δ={d} t={}: {} vs {}",
                x.t,
                x.value,
                w(x.t).0
            );
            assert!(x.force.abs() < 1e-10 * 20.0, "δ={d} t={}: f = {}", x.t, x.force);
        }
        // E_f2 = 0 up to (rounding of f)² × span.
        assert!(s.energy().f2 < 1e-16, "δ={d}: {}", s.energy().f2);
    }
}

/// λ = δ = g = 0: the wiggly spline with boundary velocities is the clamped cubic spline.
#[test]
fn cubic_case_is_the_clamped_cubic_spline() {
    let t = [0.0, 0.7, 1.1, 2.6, 3.0, 4.5];
    let y = [0.0, 1.0, -0.5, 0.3, 0.3, 2.0];
    let s = bc(ModeParams::new(0.0, 0.0, 0.0).unwrap(), &t, &y, 0.4, -1.2);
    assert!(s.segment_regimes().iter().all(|r| *r == Regime::Taylor));
    let c = Cubic::clamped(&t, &y, 0.4, -1.2);
    for i in 0..=450 {
        let x = i as f64 * 0.01;
        let (a, b) = (s.value(x).unwrap(), c.eval(x));
        // Two independent O(m) solves of the same tridiagonal problem: rounding only.
        assert!((a - b).abs() < 1e-13, "t={x}: {a} vs {b}");
    }
    // g is irrelevant when λ = 0 and δ = 0 (β = −λg = 0): still the cubic.
    let s2 = bc(ModeParams::new(0.0, 0.0, 3.0).unwrap(), &t, &y, 0.4, -1.2);
    for i in 0..=45 {
        let x = i as f64 * 0.1;
        assert!((s2.value(x).unwrap() - c.eval(x)).abs() < 1e-13);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// Random knots and values with λ = δ = 0 against the independent cubic.
    #[test]
    fn cubic_random((_, t, y, v0, v1) in problem()) {
        let s = bc(ModeParams::new(0.0, 0.0, 0.0).unwrap(), &t, &y, v0, v1);
        let c = Cubic::clamped(&t, &y, v0, v1);
        let sc = scale_of(&s);
        for w in t.windows(2) {
            for k in 0..=10 {
                let x = if k == 10 { w[1] } else { w[0] + (w[1] - w[0]) * k as f64 / 10.0 };
                // Gaps as small as 0.05 next to 3: condition ~ 60, rounding ~1e-14.
                prop_assert!((s.value(x).unwrap() - c.eval(x)).abs() <= 1e-12 * (1.0 + sc));
            }
        }
    }

    /// Keyframes sampled from a free damped vibration, with its own end velocities, reproduce
    /// it: f ≡ 0, E_f2 = 0.
    #[test]
    fn free_vibration_is_reproduced(
        l in 0.5f64..200.0, dfrac in -0.99f64..3.0, g in -5.0f64..5.0,
        c1 in -1.0f64..1.0, c2 in -1.0f64..1.0,
        gaps in prop::collection::vec(0.1f64..1.5, 1..6),
    ) {
        // δ from a fraction of the critical damping √λ (|dfrac| < 1 oscillating, > 1 exponential).
        let d = dfrac * l.sqrt();
        prop_assume!((dfrac.abs() - 1.0).abs() > 1e-3);
        let p = ModeParams::new(l, d, g).unwrap();
        let vib = Vibration { p, c1, c2 };
        let t = knots_from(0.0, &gaps);
        let y: Vec<f64> = t.iter().map(|&x| vib.eval(x).0).collect();
        let (v0, v1) = (vib.eval(t[0]).1, vib.eval(*t.last().unwrap()).1);
        let s = bc(p, &t, &y, v0, v1);
        // Amplitude scale of the force terms: |ω''| + 2|δω'| + |λω| + |g| ≲ (λ + 2|δ|√λ + λ)(|c|+|g/λ|)…
        let amp = (c1.abs() + c2.abs()) * (1.0 + d.abs()).powi(2) * (1.0 + l) + g.abs();
        let mut fmax = 0.0f64;
        let global = y.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for x in s.sample(301) {
            let (v, _) = vib.eval(x.t);
            // The spline equals the vibration: rounding of a well-conditioned solve, relative to
            // the local amplitude (growth e^{|δ|t} of the exponentials), plus rounding of the
            // largest keyframe propagated through the tridiagonal solve (δ < 0 grows by e^{25}).
            let vs = (c1.abs() + c2.abs()) * (2.0 * d.abs() * x.t).exp() + (g / l).abs() + 1.0;
            prop_assert!((x.value - v).abs() <= 1e-9 * vs + 1e-13 * global, "t={} {} vs {}", x.t, x.value, v);
            fmax = fmax.max(x.force.abs());
        }
        // f is a sum of terms of size ≤ amp·growth; its computed value is rounding (1e-9 relative).
        let growth = (2.0 * d.abs() * t.last().unwrap()).exp();
        prop_assert!(fmax <= 1e-9 * amp * growth, "max |f| = {fmax}");
        let e = s.energy();
        let span = t.last().unwrap() - t[0];
        // E_f2 = ∫ f² is a quadratic form evaluated on the vibration's coefficients, which lie
        // in its null space: the result is rounding of size (1e-8 · amp · growth)² · span.
        prop_assert!(e.f2 <= (1e-8 * amp * growth).powi(2) * span + 1e-300, "E_f2 = {}", e.f2);
    }
}

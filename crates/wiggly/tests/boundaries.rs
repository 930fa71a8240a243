//! Continuity across the case boundaries of §2.5.1 and across the numerical regime switches,
//! floating-point range for long animations, and the stiffness (time) scaling law.

mod common;

use common::*;
use wiggly::{
    EndCondition, EnergySpec, ModeParams, Order, Regime, Regularization, SoftConstraint, Spline,
    WigglyProblem,
};

const T: [f64; 5] = [0.0, 0.8, 1.5, 3.1, 4.0];
const Y: [f64; 5] = [0.0, 1.0, -0.4, 0.7, 0.2];

fn bc5(l: f64, d: f64, g: f64) -> Spline {
    bc(ModeParams::new(l, d, g).unwrap(), &T, &Y, 0.3, -1.0)
}

/// An energy-form spline (depends on the sign of δ, unlike the BC form which sees only δ²).
fn energy5(l: f64, d: f64, g: f64) -> Spline {
    let spec = EnergySpec {
        regularization: Regularization { l2: 0.1, velocity: 0.01, acceleration: 0.0 },
        soft: vec![SoftConstraint { time: 2.2, target: 0.5, weight: 3.0, order: Order::Velocity }],
        ..Default::default()
    };
    WigglyProblem::new(ModeParams::new(l, d, g).unwrap(), &T, &Y)
        .unwrap()
        .solve_energy(&spec)
        .unwrap()
}

/// Max |a − b| over 97 samples, relative to max |b|.
fn rel_diff(a: &Spline, b: &Spline) -> f64 {
    let (mut m, mut sc) = (0.0f64, 0.0f64);
    for (x, y) in a.sample(97).iter().zip(b.sample(97)) {
        m = m.max((x.value - y.value).abs());
        sc = sc.max(y.value.abs());
    }
    m / sc
}

/// Checks both sides of a boundary against the boundary itself. The spline is analytic in the
/// parameters, so the difference is first order in the parameter change: measured sensitivities
/// are ≤ 0.5 (relative change per unit ε); the bound 10 ε leaves a factor 20, plus 1e-12 for
/// rounding. A jump at the boundary would show up as an O(1) difference.
fn check_sides(name: &str, eps: f64, at: &Spline, sides: [Spline; 2]) {
    for (k, s) in sides.iter().enumerate() {
        let d = rel_diff(s, at);
        assert!(d <= 10.0 * eps + 1e-12, "{name} side {k}, ε = {eps:e}: relative difference {d:e}");
    }
}

#[test]
fn continuous_across_critical_damping() {
    // λ = δ²(1 ± ε): oscillating ↔ exponential (and, for δ = 0, λ = ±ε).
    for eps in [1e-9, 1e-6] {
        for d in [0.3, 2.0, 8.0, 30.0] {
            let l = d * d;
            for f in [bc5, energy5] {
                check_sides(
                    "λ = δ²(1±ε)",
                    eps,
                    &f(l, d, 1.5),
                    [f(l * (1.0 + eps), d, 1.5), f(l * (1.0 - eps), d, 1.5)],
                );
            }
        }
    }
}

#[test]
fn continuous_across_zero_damping() {
    // δ = ±ε: undamped ↔ damped (for λ > 0 oscillating, for λ < 0 exponential).
    for eps in [1e-9, 1e-6] {
        for l in [-30.0, -1.0, 2.0, 50.0, 400.0] {
            for f in [bc5, energy5] {
                check_sides("δ = ±ε", eps, &f(l, 0.0, 1.5), [f(l, eps, 1.5), f(l, -eps, 1.5)]);
            }
        }
    }
}

#[test]
fn continuous_across_zero_stiffness_with_and_without_g() {
    // λ = ±ε: the particular solution −g/λ diverges, the spline must not.
    for eps in [1e-9, 1e-6] {
        for d in [0.0, 0.5, 3.0, 10.0] {
            for g in [0.0, 2.0, -7.0] {
                for f in [bc5, energy5] {
                    check_sides("λ = ±ε", eps, &f(0.0, d, g), [f(eps, d, g), f(-eps, d, g)]);
                }
            }
        }
        // Near the cubic corner λ = δ = 0 from all four quadrants.
        for (sl, sd) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            check_sides(
                "λ, δ = ±ε",
                eps,
                &bc5(0.0, 0.0, 1.0),
                [bc5(sl * eps, sd * eps, 1.0), bc5(sl * eps, 0.0, 1.0)],
            );
        }
    }
}

/// The regime (basis) switches are not case boundaries: on both sides the spline is the same
/// function, up to rounding of two different bases (1e-10 relative: each side is accurate to
/// ~1e-13·condition, and the parameter moves by 1e-12 relative).
#[test]
fn continuous_across_regime_switches() {
    let h = 1.0; // one segment of length 1 → κ = 0.5, threshold rates 1/κ = 2.
    let t = [0.0, h];
    let y = [0.3, -0.6];
    let one = |l: f64, d: f64| bc(ModeParams::new(l, d, 0.7).unwrap(), &t, &y, 1.0, -2.0);
    let up = 1.0 + 1e-12;
    let dn = 1.0 - 1e-12;
    let cases: Vec<(&str, [(f64, f64); 2])> = vec![
        // ηκ = 1 with δ small: Taylor ↔ symmetric oscillatory.
        ("taylor/osc-sym", [(4.0 * dn + 0.01, 0.1), (4.0 * up + 0.01, 0.1)]),
        // dκ = 1, oscillating: symmetric ↔ split oscillatory.
        ("osc-sym/split", [(100.0, 2.0 * dn), (100.0, 2.0 * up)]),
        // ρ₁κ = 1, real roots: Taylor ↔ split hyperbolic (δ = 0, λ < 0: ρ₁ = √−λ).
        ("taylor/split-hyp", [(-4.0 * dn * dn, 0.0), (-4.0 * up * up, 0.0)]),
        // ρ₂ = ρ₁/3: split hyperbolic ↔ fast–slow (λ = 0.75 δ² gives ρ₂/ρ₁ = 1/3; δ = 2:
        // ρ₁ = 3, ρ₂ = 1, so ρ₂κ = 0.5 is away from the next threshold).
        ("split-hyp/fast-slow", [(3.0 * up, 2.0), (3.0 * dn, 2.0)]),
        // ρ₂κ = 1 with ρ₂ < ρ₁/3: fast–slow ↔ exponential. ρ₂ = 2 → λ = ρ₁ρ₂, δ = (ρ₁+ρ₂)/2.
        ("fast-slow/exp", [(2.0 * 20.0 * dn, 11.0 * dn), (2.0 * 20.0 * up, 11.0 * up)]),
    ];
    for (name, [(l0, d0), (l1, d1)]) in cases {
        let (a, b) = (one(l0, d0), one(l1, d1));
        let (ra, rb) = (a.segment_regimes()[0], b.segment_regimes()[0]);
        assert_ne!(ra, rb, "{name}: both sides in {ra:?}");
        let d = rel_diff(&a, &b);
        assert!(d < 1e-10, "{name}: {ra:?} vs {rb:?}: relative difference {d:e}");
    }
}

/// Long animations (knots up to t = 1000, spans up to 1000) and strong damping (|δ| up to 50):
/// every solve finishes, everything is finite, and the keyframes are hit.
#[test]
fn long_spans_and_large_damping_stay_finite() {
    let knot_sets: Vec<Vec<f64>> = vec![
        vec![0.0, 1000.0],
        vec![0.0, 100.0, 250.0, 600.0, 1000.0],
        (0..=50).map(|k| 20.0 * k as f64).collect(),
        vec![990.0, 990.5, 995.0, 1000.0],
    ];
    for t in &knot_sets {
        let y: Vec<f64> = (0..t.len()).map(|k| ((k * 7) % 5) as f64 - 2.0).collect();
        let mut yp = y.clone();
        *yp.last_mut().unwrap() = y[0];
        for &d in &[-50.0, -10.0, 0.0, 0.01, 10.0, 50.0] {
            for &l in &[-100.0, 0.0, 1.0, 2500.0, 1e4] {
                let p = ModeParams::new(l, d, 3.0).unwrap();
                let prob = WigglyProblem::new(p, t, &y).unwrap();
                let mut splines = vec![
                    prob.solve_bc(EndCondition::Velocity(1.0), EndCondition::Velocity(0.0))
                        .unwrap(),
                    prob.solve_energy(&EnergySpec {
                        regularization: Regularization { l2: 1e-3, ..Default::default() },
                        ..Default::default()
                    })
                    .unwrap(),
                ];
                // Periodic: resonant (singular) combinations are allowed to fail, but cleanly.
                match WigglyProblem::new(p, t, &yp).unwrap().solve_periodic() {
                    Ok(s) => splines.push(s),
                    Err(e) => assert!(matches!(e, wiggly::Error::Singular { .. }), "{e}"),
                }
                for s in &splines {
                    for x in s.sample(2001) {
                        assert!(
                            x.value.is_finite()
                                && x.velocity.is_finite()
                                && x.acceleration.is_finite()
                                && x.force.is_finite(),
                            "non-finite at t = {} (λ = {l}, δ = {d}, knots {t:?})",
                            x.t
                        );
                    }
                    let e = s.energy();
                    assert!(
                        e.f2.is_finite()
                            && e.l2.is_finite()
                            && e.velocity.is_finite()
                            && e.acceleration.is_finite()
                    );
                    for (k, &tk) in t.iter().enumerate() {
                        let v = s.value(tk).unwrap();
                        // Rounding of a combination of basis functions bounded by 1.
                        assert!(
                            (v - s.values()[k]).abs() < 1e-9 * (1.0 + v.abs()),
                            "knot {k}: {v} (λ = {l}, δ = {d})"
                        );
                    }
                }
            }
        }
    }
}

/// Exact time-scaling law: (σ²λ, σδ, σ²g) on knots t/σ with end velocities σv gives t ↦ ω(σt).
/// So stiffness scaling s = σ² with damping scaled by √s plays the motion √s times faster.
#[test]
fn stiffness_scaling_is_time_scaling() {
    let base =
        [(25.0, 0.7, 2.0), (-9.0, 1.0, 0.5), (0.0, 3.0, 1.0), (400.0, 0.0, -3.0), (4.0, 2.0, 0.0)];
    for &(l, d, g) in &base {
        let s0 = bc(ModeParams::new(l, d, g).unwrap(), &T, &Y, 0.3, -1.0);
        for sigma in [0.5, 2.0, 3.7] {
            let p = ModeParams::new(sigma * sigma * l, sigma * d, sigma * sigma * g).unwrap();
            let t: Vec<f64> = T.iter().map(|x| x / sigma).collect();
            let s1 = bc(p, &t, &Y, 0.3 * sigma, -sigma);
            let sc = scale_of(&s0);
            for k in 0..=200 {
                let x = if k == 200 { T[4] } else { T[4] * k as f64 / 200.0 };
                let xs = if k == 200 { t[4] } else { x / sigma };
                let (a, b) = (s0.value(x).unwrap(), s1.value(xs).unwrap());
                // Same problem in scaled units; the regimes may differ (rates × κ are invariant,
                // so they do not): rounding only.
                assert!(
                    (a - b).abs() <= 1e-11 * (1.0 + sc),
                    "λ={l} δ={d} σ={sigma} t={x}: {a} vs {b}"
                );
            }
        }
    }
    // ModeParams::scaled keeps the rest position −g/λ.
    let p = ModeParams::new(25.0, 0.7, 2.0).unwrap();
    let q = p.scaled(9.0).unwrap();
    assert!((q.rest_position() - p.rest_position()).abs() < 1e-15);
    assert_eq!(q.delta, p.delta);
}

/// Softening the stiffness to 0 (δ = 0) tends to the clamped cubic spline, linearly in s.
#[test]
fn zero_stiffness_limit_is_cubic() {
    let c = Cubic::clamped(&T, &Y, 0.3, -1.0);
    let mut prev = f64::INFINITY;
    for s in [1e-2, 1e-4, 1e-6, 1e-8] {
        let sp = bc(ModeParams::new(25.0 * s, 0.0, 2.0 * s).unwrap(), &T, &Y, 0.3, -1.0);
        let err = (0..=80)
            .map(|k| {
                (sp.value(T[4] * k as f64 / 80.0).unwrap() - c.eval(T[4] * k as f64 / 80.0)).abs()
            })
            .fold(0.0, f64::max);
        // O(s) convergence: each factor 100 in s gains a factor ≥ 50 (or reaches rounding).
        assert!(err < prev / 50.0 || err < 1e-13, "s = {s}: {err} (previous {prev})");
        prev = err;
    }
    // At s = 1e-8 the stiffness is λ = 2.5e-7; the sensitivity of the spline to λ is O(1).
    assert!(prev < 1e-6, "{prev}");
}

#[test]
fn every_regime_is_reachable_and_reported() {
    let one = |l: f64, d: f64| {
        bc(ModeParams::new(l, d, 0.0).unwrap(), &[0.0, 1.0], &[0.0, 1.0], 0.0, 0.0)
            .segment_regimes()[0]
    };
    assert_eq!(one(0.0, 0.0), Regime::Taylor);
    assert_eq!(one(100.0, 0.5), Regime::SymmetricOscillatory);
    assert_eq!(one(100.0, 5.0), Regime::SplitOscillatory);
    assert_eq!(one(9.0, 3.0), Regime::SplitHyperbolic);
    assert_eq!(one(0.0, 5.0), Regime::FastSlow);
    assert_eq!(one(200.0, 20.0), Regime::Exponential);
    assert_eq!(Regime::FastSlow.to_string(), "fast-slow");
}

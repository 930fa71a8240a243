//! Periodic splines (C² across the wrap, rotation invariance, resonance) and typed errors.

mod common;

use common::*;
use proptest::prelude::*;
use wiggly::{
    EndCondition, EnergySpec, Error, ModeParams, Order, Regularization, SoftConstraint,
    WigglyProblem,
};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Periodic splines are C² across the wrap and at every interior knot, and interpolate.
    #[test]
    fn periodic_is_c2_across_the_wrap((p, t, mut y, _, _) in problem()) {
        *y.last_mut().unwrap() = y[0];
        let s = match WigglyProblem::new(p, &t, &y).unwrap().solve_periodic() {
            Ok(s) => s,
            // A free periodic vibration through all keyframes exists only on a measure-zero set;
            // random problems may come close to it. Nothing else may fail.
            Err(Error::Singular { .. }) => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        };
        let sc = scale_of(&s);
        let h_min = t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let vsc = 1.0 + sc / h_min + s.knot_velocities().iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let asc = 1.0 + s.knot_accelerations().iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let w = s.wrap_jump();
        // Rounding of two segment evaluations, relative to the value/velocity/acceleration scales.
        prop_assert!(w[0].abs() <= 1e-11 * (1.0 + sc) && w[1].abs() <= 1e-10 * vsc && w[2].abs() <= 1e-9 * asc, "wrap {w:?}");
        for j in s.jumps() {
            prop_assert!(j[0].abs() <= 1e-11 * (1.0 + sc) && j[1].abs() <= 1e-10 * vsc && j[2].abs() <= 1e-9 * asc, "jump {j:?}");
        }
        for (k, &tk) in t.iter().enumerate() {
            prop_assert!((s.value(tk).unwrap() - y[k]).abs() <= 1e-11 * (1.0 + sc));
        }
    }
}

/// Rotating the loop (starting it at the second keyframe) gives the same periodic curve.
#[test]
fn periodic_is_rotation_invariant() {
    let t = [0.0, 0.7, 1.5, 2.1, 3.0];
    let y = [0.2, 1.0, -0.5, 0.4, 0.2];
    let period = 3.0;
    for &(l, d, g) in
        &[(0.0, 0.0, 0.0), (20.0, 0.3, 1.0), (5.0, 3.0, -1.0), (-2.0, 0.5, 0.0), (400.0, 10.0, 2.0)]
    {
        let p = ModeParams::new(l, d, g).unwrap();
        let s = WigglyProblem::new(p, &t, &y).unwrap().solve_periodic().unwrap();
        let t2 = [0.7, 1.5, 2.1, 3.0, 3.7];
        let y2 = [1.0, -0.5, 0.4, 0.2, 1.0];
        let s2 = WigglyProblem::new(p, &t2, &y2).unwrap().solve_periodic().unwrap();
        for k in 0..=300 {
            let x = 0.7 + 3.0 * k as f64 / 300.0;
            let x = x.min(3.7);
            let a = s2.value(x).unwrap();
            let b = s.value(if x > period { x - period } else { x }).unwrap();
            // Two periodic solves of the same loop: rounding only.
            assert!((a - b).abs() < 1e-11, "λ={l} δ={d} t={x}: {a} vs {b}");
        }
    }
    // m = 2 (one segment closing on itself) and m = 3.
    for t in [vec![0.0, 2.0], vec![0.0, 0.5, 2.0]] {
        let mut y: Vec<f64> = (0..t.len()).map(|k| k as f64).collect();
        *y.last_mut().unwrap() = 0.0;
        let s = WigglyProblem::new(ModeParams::new(3.0, 0.2, 0.5).unwrap(), &t, &y)
            .unwrap()
            .solve_periodic()
            .unwrap();
        let w = s.wrap_jump();
        assert!(w.iter().all(|x| x.abs() < 1e-10), "{w:?}");
    }
}

/// Undamped, λ = π², loop of length 2 through keyframes at the zeros of sin(πt): the free
/// vibration sin(πt) is periodic and vanishes at every keyframe, so the loop is not unique.
#[test]
fn periodic_resonance_is_singular() {
    let p = ModeParams::new(std::f64::consts::PI.powi(2), 0.0, 0.0).unwrap();
    let r = WigglyProblem::new(p, &[0.0, 1.0, 2.0], &[0.0, 0.0, 0.0]).unwrap().solve_periodic();
    assert!(matches!(r, Err(Error::Singular { context: "periodic", .. })), "{r:?}");
}

#[test]
fn typed_errors() {
    let p = ModeParams::new(1.0, 0.1, 0.0).unwrap();
    let e = |r: wiggly::Result<WigglyProblem>| r.unwrap_err();
    assert_eq!(e(WigglyProblem::new(p, &[0.0], &[1.0])), Error::TooFewKnots { got: 1 });
    assert!(matches!(
        e(WigglyProblem::new(p, &[0.0, 1.0, 1.0], &[0.0; 3])),
        Error::KnotsNotIncreasing { index: 2, .. }
    ));
    assert!(matches!(
        e(WigglyProblem::new(p, &[0.0, 2.0, 1.0], &[0.0; 3])),
        Error::KnotsNotIncreasing { index: 2, .. }
    ));
    assert!(matches!(
        e(WigglyProblem::new(p, &[0.0, 1.0], &[0.0; 3])),
        Error::LengthMismatch { what: "values", expected: 2, got: 3 }
    ));
    assert!(matches!(
        e(WigglyProblem::new(p, &[0.0, f64::NAN], &[0.0; 2])),
        Error::NonFinite { what: "knots", index: 1, .. }
    ));
    assert!(matches!(
        e(WigglyProblem::new(p, &[0.0, 1.0], &[0.0, f64::INFINITY])),
        Error::NonFinite { what: "values", index: 1, .. }
    ));
    assert!(matches!(
        ModeParams::new(f64::NAN, 0.0, 0.0),
        Err(Error::NonFinite { what: "lambda", .. })
    ));
    assert!(matches!(
        ModeParams::from_rayleigh(1.0, -1.0, 0.0, 0.0),
        Err(Error::OutOfRange { what: "alpha", .. })
    ));
    assert!(matches!(
        ModeParams::from_rayleigh(1.0, 0.0, -1.0, 0.0),
        Err(Error::OutOfRange { what: "beta", .. })
    ));

    let prob = WigglyProblem::new(p, &[0.0, 1.0, 2.0], &[0.0, 1.0, 0.5]).unwrap();
    let soft = |time: f64, weight: f64| EnergySpec {
        soft: vec![SoftConstraint { time, target: 0.0, weight, order: Order::Position }],
        ..Default::default()
    };
    assert!(matches!(
        prob.solve_energy(&soft(2.5, 1.0)),
        Err(Error::SoftConstraintOutOfRange { index: 0, .. })
    ));
    assert!(matches!(
        prob.solve_energy(&soft(-0.1, 1.0)),
        Err(Error::SoftConstraintOutOfRange { index: 0, .. })
    ));
    assert!(matches!(
        prob.solve_energy(&soft(1.0, -1.0)),
        Err(Error::OutOfRange { what: "soft weight", .. })
    ));
    assert!(matches!(
        prob.solve_energy(&soft(f64::NAN, 1.0)),
        Err(Error::NonFinite { what: "soft time", .. })
    ));
    let neg = EnergySpec {
        regularization: Regularization { l2: -1.0, ..Default::default() },
        ..Default::default()
    };
    assert!(matches!(prob.solve_energy(&neg), Err(Error::OutOfRange { .. })));
    assert!(matches!(prob.solve_periodic(), Err(Error::PeriodicMismatch { .. })));
    assert!(matches!(
        prob.solve_bc(EndCondition::Velocity(f64::NAN), EndCondition::Velocity(0.0)),
        Err(Error::NonFinite { what: "start condition", .. })
    ));
    let s = prob.solve_bc(EndCondition::Velocity(0.0), EndCondition::Velocity(0.0)).unwrap();
    assert!(matches!(s.eval(2.5), Err(Error::TimeOutOfRange { .. })));
    assert!(matches!(s.eval(f64::NAN), Err(Error::TimeOutOfRange { .. })));
    assert!(matches!(s.derivative(1.0, 5), Err(Error::OutOfRange { .. })));
    // Messages name the input.
    let msg = e(WigglyProblem::new(p, &[0.0, 1.0, 1.0], &[0.0; 3])).to_string();
    assert!(msg.contains("t[2]") && msg.contains("t[1]"), "{msg}");
}

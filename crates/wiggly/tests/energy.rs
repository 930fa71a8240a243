//! The energy form (eq. 2.31–2.32) against the BC form and against independent computations;
//! the energies against numerical integration; acceleration end conditions.

mod common;

use common::*;
use proptest::prelude::*;
use wiggly::{
    EndCondition, EnergySpec, Error, ModeParams, Order, Regularization, SoftConstraint,
    WigglyProblem,
};

fn reg(l2: f64, v: f64, a: f64) -> Regularization {
    Regularization { l2, velocity: v, acceleration: a }
}

fn soft_strategy(t0: f64, t1: f64) -> impl Strategy<Value = Vec<SoftConstraint>> {
    prop::collection::vec((0.0f64..=1.0, -2.0f64..2.0, 0.0f64..5.0, 0usize..3), 0..4).prop_map(
        move |v| {
            v.into_iter()
                .map(|(u, target, weight, o)| SoftConstraint {
                    time: t0 + u * (t1 - t0),
                    target,
                    weight,
                    order: [Order::Position, Order::Velocity, Order::Acceleration][o],
                })
                .collect()
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    /// The energy-form solution minimises the objective over the two-parameter family of C²
    /// interpolants (the BC splines with free end velocities), with the objective evaluated by
    /// `Spline::objective` (energies from `Spline::energy`, soft terms pointwise: independent of
    /// the solver's KKT assembly). The objective is exactly quadratic in the end velocities, so
    /// central differences give its gradient and Hessian exactly up to rounding; the Newton step
    /// from the energy solution must vanish.
    #[test]
    fn energy_solution_is_the_minimiser(
        (p, t, y, soft) in problem().prop_flat_map(|(p, t, y, _, _)| {
            let (a, b) = (t[0], t[t.len() - 1]);
            (Just(p), Just(t), Just(y), soft_strategy(a, b))
        }),
        l2 in 0.0f64..1.0, wv in 0.0f64..0.1, wa in 0.0f64..0.01,
    ) {
        let r = reg(l2 + 1e-3, wv, wa);
        let prob = WigglyProblem::new(p, &t, &y).unwrap();
        let spec = EnergySpec { regularization: r, soft: soft.clone(), ..Default::default() };
        let s = prob.solve_energy(&spec).unwrap();
        let (a0, b0) = (s.knot_velocities()[0], *s.knot_velocities().last().unwrap());
        let e = |a: f64, b: f64| {
            let sp = prob.solve_bc(EndCondition::Velocity(a), EndCondition::Velocity(b)).unwrap();
            sp.objective(&spec).unwrap()
        };
        let h = 0.25 * (1.0 + a0.abs() + b0.abs());
        let (epp, epm, emp, emm) = (e(a0 + h, b0 + h), e(a0 + h, b0 - h), e(a0 - h, b0 + h), e(a0 - h, b0 - h));
        let (ep0, em0, e0p, e0m, e00) = (e(a0 + h, b0), e(a0 - h, b0), e(a0, b0 + h), e(a0, b0 - h), e(a0, b0));
        let ga = (ep0 - em0) / (2.0 * h);
        let gb = (e0p - e0m) / (2.0 * h);
        let haa = (ep0 - 2.0 * e00 + em0) / (h * h);
        let hbb = (e0p - 2.0 * e00 + e0m) / (h * h);
        let hab = (epp - epm - emp + emm) / (4.0 * h * h);
        let det = haa * hbb - hab * hab;
        prop_assert!(det > 0.0, "not convex? {haa} {hbb} {hab}");
        let da = -(hbb * ga - hab * gb) / det;
        let db = -(-hab * ga + haa * gb) / det;
        // Rounding in the objective (~1e-13 relative, amplified by 1/h² in the differences and by
        // the conditioning of the 2×2 Hessian). Measured: ≤ 1e-12 h; allowed 1e-9 h · cond.
        let cond = (haa + hbb).powi(2) / det;
        prop_assert!(da.abs() + db.abs() <= 1e-9 * h * cond.max(1.0), "Newton step ({da}, {db}), cond {cond}");
    }

    /// With hard end velocities the feasible set is one spline: the energy form returns the BC
    /// spline whatever the weights (here including the limit of vanishing weights).
    #[test]
    fn hard_end_velocities_give_the_bc_spline((p, t, y, v0, v1) in problem(), w in prop::sample::select(vec![0.0, 1e-8, 1e-3, 1.0])) {
        let prob = WigglyProblem::new(p, &t, &y).unwrap();
        let bcs = prob.solve_bc(EndCondition::Velocity(v0), EndCondition::Velocity(v1)).unwrap();
        let spec = EnergySpec {
            regularization: reg(w, w, w),
            soft: vec![SoftConstraint { time: 0.5 * (t[0] + t[t.len() - 1]), target: 1.0, weight: w, order: Order::Position }],
            start: Some(EndCondition::Velocity(v0)),
            end: Some(EndCondition::Velocity(v1)),
        };
        let es = prob.solve_energy(&spec).unwrap();
        let sc = scale_of(&bcs);
        for (a, b) in bcs.sample(101).iter().zip(es.sample(101)) {
            // Same spline from a tridiagonal and a KKT solve: rounding × condition.
            prop_assert!((a.value - b.value).abs() <= 1e-9 * (1.0 + sc), "{} vs {}", a.value, b.value);
        }
    }
}

/// Pure `E_f2` minimisation (no regularisation, no soft terms): the natural boundary conditions
/// `f(t1) = f(tm) = 0` hold (∂E_f2/∂v_1 = −2 f(t1⁺), ∂E_f2/∂v_m = 2 f(tm⁻)); and the solution is
/// the limit of the regularised ones as the weights → 0, linearly.
#[test]
fn natural_boundary_conditions_and_vanishing_weights() {
    let t = [0.0, 0.9, 1.7, 3.0];
    let y = [0.0, 1.0, 0.2, -0.5];
    for &(l, d, g) in
        &[(20.0, 0.5, 1.0), (3.0, 2.0, 0.0), (-4.0, 0.7, 2.0), (0.0, 1.5, 1.0), (0.0, 0.0, 0.0)]
    {
        let prob = WigglyProblem::new(ModeParams::new(l, d, g).unwrap(), &t, &y).unwrap();
        let s0 = prob.solve_energy(&EnergySpec::default()).unwrap();
        let f_scale = s0.sample(200).iter().map(|x| x.force.abs()).fold(0.0, f64::max) + 1.0;
        let f1 = s0.eval(0.0).unwrap().force;
        let fm = s0.eval(3.0).unwrap().force;
        assert!(
            f1.abs() < 1e-9 * f_scale && fm.abs() < 1e-9 * f_scale,
            "λ={l} δ={d}: f(t1) = {f1}, f(tm) = {fm}"
        );
        let mut prev = f64::INFINITY;
        for w in [1e-2, 1e-4, 1e-6] {
            let spec = EnergySpec {
                regularization: reg(w, w, w),
                soft: vec![SoftConstraint {
                    time: 2.0,
                    target: 3.0,
                    weight: w,
                    order: Order::Position,
                }],
                ..Default::default()
            };
            let s = prob.solve_energy(&spec).unwrap();
            let diff = s
                .sample(100)
                .iter()
                .zip(s0.sample(100))
                .map(|(a, b)| (a.value - b.value).abs())
                .fold(0.0, f64::max);
            // O(w): each factor 100 in w gains a factor ≥ 30, until rounding (1e-12).
            assert!(
                diff < prev / 30.0 || diff < 1e-12,
                "λ={l} δ={d} w={w}: {diff} (previous {prev})"
            );
            prev = diff;
        }
    }
}

/// Soft end-velocity constraints with growing weight converge to the BC spline (error ~ 1/W).
#[test]
fn stiff_soft_end_velocities_converge_to_bc() {
    let t = [0.0, 0.6, 2.0, 2.5];
    let y = [1.0, 0.0, 0.5, 0.0];
    for &(l, d) in &[(50.0, 0.3), (4.0, 3.0), (0.0, 0.0)] {
        let prob = WigglyProblem::new(ModeParams::new(l, d, 1.0).unwrap(), &t, &y).unwrap();
        let bcs = prob.solve_bc(EndCondition::Velocity(-1.0), EndCondition::Velocity(2.0)).unwrap();
        let mut prev = f64::INFINITY;
        for w in [1e2, 1e4, 1e6] {
            let soft = vec![
                SoftConstraint { time: 0.0, target: -1.0, weight: w, order: Order::Velocity },
                SoftConstraint { time: 2.5, target: 2.0, weight: w, order: Order::Velocity },
            ];
            let s = prob
                .solve_energy(&EnergySpec {
                    regularization: reg(1e-3, 0.0, 0.0),
                    soft,
                    ..Default::default()
                })
                .unwrap();
            let diff = s
                .sample(100)
                .iter()
                .zip(bcs.sample(100))
                .map(|(a, b)| (a.value - b.value).abs())
                .fold(0.0, f64::max);
            assert!(diff < prev / 30.0, "λ={l} δ={d} W={w}: {diff} (previous {prev})");
            prev = diff;
        }
        assert!(prev < 1e-4);
    }
}

/// `Spline::energy` (exact segment integrals) against composite Gauss–Legendre of the sampled
/// integrands, in every regime — including oscillatory parameters in the Taylor regime, where the
/// Gram matrix itself comes from 12-point Gauss–Legendre.
#[test]
fn energies_match_numerical_integration() {
    let t = [0.0, 0.5, 1.0, 2.2, 2.7];
    let y = [0.0, 1.0, -0.5, 0.4, 0.0];
    let cases = [
        (0.0, 0.0, 0.0),
        (3.9, 0.2, 1.0),   // oscillating, Taylor regime on the short segments
        (15.0, 0.0, -1.0), // undamped
        (100.0, 0.5, 2.0), // symmetric oscillatory
        (100.0, 6.0, 0.0), // split oscillatory
        (9.0, 3.0, 1.0),   // critically damped
        (-20.0, 1.0, 1.0), // unstable
        (0.0, 4.0, 3.0),   // zero stiffness
        (200.0, 20.0, 1.0),
    ];
    for &(l, d, g) in &cases {
        let p = ModeParams::new(l, d, g).unwrap();
        let s = bc(p, &t, &y, 0.5, -0.5);
        let e = s.energy();
        let mut num = [0.0f64; 4];
        for w in t.windows(2) {
            let q = |k: usize| {
                integrate(w[0], w[1], 400, |x| {
                    let v = s.eval(x.clamp(w[0], w[1])).unwrap();
                    [v.force, v.value, v.velocity, v.acceleration][k].powi(2)
                })
            };
            for (k, n) in num.iter_mut().enumerate() {
                *n += q(k);
            }
        }
        for (name, a, b) in [
            ("f2", e.f2, num[0]),
            ("l2", e.l2, num[1]),
            ("v", e.velocity, num[2]),
            ("a", e.acceleration, num[3]),
        ] {
            // 1e-11 relative plus an absolute floor for E_f2 ≈ 0 relative to E_a (rounding of f).
            let tol = 1e-11 * b.abs().max(1e-16 * (num[3] + num[1]));
            assert!(
                (a - b).abs() <= tol.max(1e-11 * b.abs()) + 1e-20,
                "λ={l} δ={d}: E_{name} = {a} vs {b}"
            );
        }
    }
}

#[test]
fn acceleration_end_conditions() {
    let t = [0.0, 1.0, 1.8, 3.0];
    let y = [0.0, 1.0, 0.5, 1.5];
    for &(l, d) in &[(10.0, 0.4), (0.0, 0.0), (-3.0, 2.0)] {
        let prob = WigglyProblem::new(ModeParams::new(l, d, 1.0).unwrap(), &t, &y).unwrap();
        for (st, en) in [
            (EndCondition::Acceleration(2.0), EndCondition::Acceleration(-1.0)),
            (EndCondition::Velocity(0.5), EndCondition::Acceleration(0.0)),
            (EndCondition::Acceleration(0.0), EndCondition::Velocity(0.0)),
        ] {
            let s = prob.solve_bc(st, en).unwrap();
            let (a, b) = (s.eval(0.0).unwrap(), s.eval(3.0).unwrap());
            let check = |c: EndCondition, x: &wiggly::Sample| match c {
                EndCondition::Velocity(v) => (x.velocity - v).abs() < 1e-10,
                EndCondition::Acceleration(v) => (x.acceleration - v).abs() < 1e-9,
            };
            assert!(check(st, &a) && check(en, &b), "{st:?} {en:?}: {a:?} {b:?}");
            for j in s.jumps() {
                assert!(j.iter().all(|x| x.abs() < 1e-9), "{j:?}");
            }
        }
    }
}

/// Undamped, one segment of length h, λ = (π/h)²: sin(π(t − t1)/h) has zero keyframes and zero
/// end accelerations, so the acceleration-end problem has no unique solution.
#[test]
fn acceleration_ends_at_resonance_are_singular() {
    let h = 1.3;
    let l = (std::f64::consts::PI / h).powi(2);
    let prob =
        WigglyProblem::new(ModeParams::new(l, 0.0, 0.0).unwrap(), &[0.0, h], &[0.0, 1.0]).unwrap();
    let r = prob.solve_bc(EndCondition::Acceleration(0.0), EndCondition::Acceleration(0.0));
    assert!(matches!(r, Err(Error::Singular { context: "boundary conditions", .. })), "{r:?}");
    // Velocity ends are always fine (positive definite).
    assert!(prob.solve_bc(EndCondition::Velocity(0.0), EndCondition::Velocity(0.0)).is_ok());
}

/// A heavily weighted soft position constraint between knots is met.
#[test]
fn soft_position_constraint_pulls_the_curve() {
    let prob = WigglyProblem::new(
        ModeParams::new(30.0, 1.0, 0.0).unwrap(),
        &[0.0, 1.0, 2.0],
        &[0.0, 0.0, 0.0],
    )
    .unwrap();
    let spec = EnergySpec {
        regularization: reg(1e-3, 0.0, 0.0),
        soft: vec![SoftConstraint { time: 0.5, target: 1.0, weight: 1e8, order: Order::Position }],
        ..Default::default()
    };
    let s = prob.solve_energy(&spec).unwrap();
    let v = s.value(0.5).unwrap();
    assert!((v - 1.0).abs() < 1e-4, "{v}");
}

/// Unregularised `E_f2` with a free vibration that vanishes at every knot (undamped,
/// λ = (π/h)², equal spacing): the minimiser is not unique and the solve says so; any
/// regularisation makes it unique.
#[test]
fn unregularised_resonance_is_singular() {
    let h = 0.8;
    let p = ModeParams::new((std::f64::consts::PI / h).powi(2), 0.0, 0.0).unwrap();
    let prob = WigglyProblem::new(p, &[0.0, h, 2.0 * h, 3.0 * h], &[0.0, 1.0, -1.0, 0.5]).unwrap();
    let r = prob.solve_energy(&EnergySpec::default());
    assert!(matches!(r, Err(Error::Singular { context: "energy", .. })), "{r:?}");
    let spec = EnergySpec { regularization: reg(1e-3, 0.0, 0.0), ..Default::default() };
    assert!(prob.solve_energy(&spec).is_ok());
}

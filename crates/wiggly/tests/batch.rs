//! The batch API: same results as the single-spline API, bit-identical for any thread count,
//! reused outputs, deterministic errors.

use wiggly::{
    BatchEnergy, BatchSolver, EndCondition, Ends, EnergySpec, Error, EvalPlan, ModeParams, Order,
    Parallelism, Regularization, SoftConstraint, SplineBatch, WigglyProblem,
};

const KNOTS: [f64; 6] = [0.0, 0.4, 1.1, 1.5, 2.6, 3.0];

/// Deterministic pseudo-random batch over all regimes.
fn batch(d: usize) -> (Vec<ModeParams>, Vec<f64>, Vec<EndCondition>, Vec<EndCondition>) {
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let mut r = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let m = KNOTS.len();
    let mut params = Vec::new();
    let mut values = Vec::new();
    let (mut st, mut en) = (Vec::new(), Vec::new());
    for i in 0..d {
        let l = if i % 7 == 0 { 0.0 } else { -20.0 + 420.0 * r() };
        let dl = if i % 5 == 0 { 0.0 } else { -2.0 + 14.0 * r() };
        params.push(ModeParams::new(l, dl, 4.0 * r() - 2.0).unwrap());
        for _ in 0..m {
            values.push(2.0 * r() - 1.0);
        }
        st.push(EndCondition::Velocity(r() - 0.5));
        en.push(if i % 3 == 0 {
            EndCondition::Acceleration(r() - 0.5)
        } else {
            EndCondition::Velocity(r() - 0.5)
        });
    }
    (params, values, st, en)
}

fn soft() -> Vec<SoftConstraint> {
    [(0.2, Order::Position), (1.3, Order::Velocity), (2.9, Order::Acceleration)]
        .iter()
        .map(|&(time, order)| SoftConstraint { time, target: 0.0, weight: 2.0, order })
        .collect()
}

#[test]
fn batch_equals_single_and_is_thread_count_independent() {
    let d = 500;
    let (params, values, st, en) = batch(d);
    let m = KNOTS.len();
    let plan = EvalPlan::uniform(&KNOTS, 57).unwrap();
    let mut results: Vec<(Vec<f64>, Vec<wiggly::Sample>)> = Vec::new();
    for threads in [1usize, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let (vals, samples) = pool.install(|| {
            let solver = BatchSolver::new(&KNOTS).unwrap().with_parallelism(Parallelism::Rayon);
            let mut out = SplineBatch::new();
            solver.solve_bc(&params, &values, Ends::Each(&st), Ends::Each(&en), &mut out).unwrap();
            let mut vals = vec![0.0; d * plan.len()];
            out.values_into(&plan, &mut vals, Parallelism::Rayon).unwrap();
            let mut samples = vec![
                wiggly::Sample {
                    t: 0.0,
                    value: 0.0,
                    velocity: 0.0,
                    acceleration: 0.0,
                    force: 0.0
                };
                d * plan.len()
            ];
            out.samples_into(&plan, &mut samples, Parallelism::Rayon).unwrap();
            (vals, samples)
        });
        results.push((vals, samples));
    }
    for r in &results[1..] {
        // Bit-identical: compare the bit patterns.
        assert!(r.0.iter().zip(&results[0].0).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(r.1 == results[0].1);
    }
    // Sequential batch and the single-spline API give the same bits too.
    let solver = BatchSolver::new(&KNOTS).unwrap().with_parallelism(Parallelism::Sequential);
    let mut out = SplineBatch::new();
    solver.solve_bc(&params, &values, Ends::Each(&st), Ends::Each(&en), &mut out).unwrap();
    for i in (0..d).step_by(37) {
        let single = WigglyProblem::new(params[i], &KNOTS, &values[i * m..(i + 1) * m])
            .unwrap()
            .solve_bc(st[i], en[i])
            .unwrap();
        assert_eq!(single.knot_velocities(), out.knot_velocities(i).unwrap());
        for (j, &t) in plan.times().iter().enumerate() {
            // The batch evaluates uniform runs by exact recurrences (≤ 32 steps from a direct
            // anchor): equal to the direct evaluation up to ~32 ε relative to the basis scale.
            let (a, b) = (single.value(t).unwrap(), results[0].0[i * plan.len() + j]);
            assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "spline {i} t={t}: {a} vs {b}");
            let sa = single.eval(t).unwrap();
            let sb = results[0].1[i * plan.len() + j];
            assert!((sa.velocity - sb.velocity).abs() <= 1e-11 * (1.0 + sa.velocity.abs()));
            assert!(
                (sa.force - sb.force).abs()
                    <= 1e-10 * (1.0 + sa.acceleration.abs() + sa.force.abs())
            );
        }
    }
}

#[test]
fn batch_energy_and_periodic_match_single() {
    let d = 200;
    let (params, mut values, _, _) = batch(d);
    let m = KNOTS.len();
    let sf = soft();
    let targets: Vec<f64> = (0..d * sf.len()).map(|k| ((k * 13) % 7) as f64 * 0.2 - 0.6).collect();
    let regu = Regularization { l2: 0.01, velocity: 0.001, acceleration: 0.0 };
    let solver = BatchSolver::new(&KNOTS).unwrap();
    let mut out = SplineBatch::new();
    let spec =
        BatchEnergy { regularization: regu, soft: &sf, targets: &targets, start: None, end: None };
    solver.solve_energy(&params, &values, &spec, &mut out).unwrap();
    for i in (0..d).step_by(11) {
        let mut s = sf.clone();
        for (j, c) in s.iter_mut().enumerate() {
            c.target = targets[i * sf.len() + j];
        }
        let single = WigglyProblem::new(params[i], &KNOTS, &values[i * m..(i + 1) * m])
            .unwrap()
            .solve_energy(&EnergySpec { regularization: regu, soft: s, ..Default::default() })
            .unwrap();
        assert_eq!(single.knot_velocities(), out.knot_velocities(i).unwrap());
    }
    for i in 0..d {
        values[i * m + m - 1] = values[i * m];
    }
    match solver.solve_periodic(&params, &values, &mut out) {
        Ok(()) => {
            for i in (0..d).step_by(13) {
                let single = WigglyProblem::new(params[i], &KNOTS, &values[i * m..(i + 1) * m])
                    .unwrap()
                    .solve_periodic()
                    .unwrap();
                assert_eq!(single.knot_velocities(), out.knot_velocities(i).unwrap());
                let w = out.spline(i).unwrap().wrap_jump();
                assert!(w.iter().all(|x| x.abs() < 1e-8), "{w:?}");
            }
        }
        Err(e) => panic!("{e}"),
    }
}

/// Re-solving into the same `SplineBatch` reuses its buffers (no reallocation of the outputs).
#[test]
fn outputs_are_reused() {
    let (params, values, st, en) = batch(1000);
    let solver = BatchSolver::new(&KNOTS).unwrap().with_parallelism(Parallelism::Sequential);
    let mut out = SplineBatch::new();
    solver.solve_bc(&params, &values, Ends::Each(&st), Ends::Each(&en), &mut out).unwrap();
    let p0 = out.knot_velocities(0).unwrap().as_ptr();
    solver.solve_bc(&params, &values, Ends::Each(&st), Ends::Each(&en), &mut out).unwrap();
    assert_eq!(p0, out.knot_velocities(0).unwrap().as_ptr());
}

#[test]
fn batch_errors_name_the_lowest_failing_spline() {
    let (mut params, mut values, st, en) = batch(300);
    let m = KNOTS.len();
    // Resonant acceleration-end problems on one segment are singular; put two into the batch.
    let knots = [0.0, 1.0];
    let res = ModeParams::new(std::f64::consts::PI.powi(2), 0.0, 0.0).unwrap();
    params.truncate(300);
    values.truncate(300 * m);
    let mut vals2 = Vec::new();
    for i in 0..300 {
        vals2.extend_from_slice(&values[i * m..i * m + 2]);
    }
    params[250] = res;
    params[170] = res;
    let solver = BatchSolver::new(&knots).unwrap();
    let mut out = SplineBatch::new();
    let r = solver.solve_bc(
        &params,
        &vals2,
        Ends::All(EndCondition::Acceleration(0.0)),
        Ends::All(EndCondition::Acceleration(0.0)),
        &mut out,
    );
    match r {
        Err(Error::Batch { spline, source }) => {
            assert_eq!(spline, 170);
            assert!(matches!(*source, Error::Singular { .. }));
        }
        other => panic!("{other:?}"),
    }
    // A plan for other knots is refused (instead of indexing out of range).
    let plan = EvalPlan::uniform(&KNOTS, 10).unwrap();
    let mut o = vec![0.0; 0];
    assert!(matches!(
        out.values_into(&plan, &mut o, Parallelism::Sequential),
        Err(Error::PlanMismatch)
    ));
    // Input validation errors carry the index too.
    params[3] = ModeParams { lambda: f64::NAN, delta: 0.0, g: 0.0 };
    let r =
        solver.solve_bc(&params, &vals2, Ends::Each(&st[..300]), Ends::Each(&en[..300]), &mut out);
    assert!(matches!(r, Err(Error::Batch { spline: 3, .. })), "{r:?}");
    assert!(matches!(
        solver.solve_bc(
            &params[..2],
            &vals2[..3],
            Ends::All(EndCondition::Velocity(0.0)),
            Ends::All(EndCondition::Velocity(0.0)),
            &mut out
        ),
        Err(Error::LengthMismatch { .. })
    ));
}

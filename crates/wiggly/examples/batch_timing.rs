//! Quick self-timing of the batch API (the performance targets).
//!
//! Input: none (deterministic pseudo-random modes). Output: milliseconds, best of 7 runs, for
//! 10,000 splines with m = 6 knots — BC form, energy form with 3 soft constraints, evaluation
//! at 100 samples (values only, and full samples) — single-threaded and on rayon's pool, for two
//! parameter distributions: "modal" (λ log-uniform in [0.1, 400], Rayleigh δ = ½(0.1 + 0.01λ))
//! and "mixed" (λ uniform in [−20, 400], δ uniform in [−2, 12], every regime), on uniform knots
//! 0, 1, …, 5 (equal segments share their setup) and on non-uniform knots.
//!
//! Run: `cargo run --release -p wiggly --example batch_timing`

use std::time::Instant;
use wiggly::{
    BatchEnergy, BatchSolver, EndCondition, Ends, EvalPlan, ModeParams, Order, Parallelism, Regime,
    Regularization, Sample, SoftConstraint, SplineBatch,
};

const D: usize = 10_000;
const KNOT_SETS: [(&str, [f64; 6]); 2] =
    [("uniform", [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]), ("non-uniform", [0.0, 0.9, 2.1, 2.9, 4.2, 5.0])];

fn rng(mut x: u64) -> impl FnMut() -> f64 {
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A parameter distribution: draws one mode from a uniform random source.
type Distribution = fn(&mut dyn FnMut() -> f64) -> ModeParams;

fn best_of(n: usize, mut f: impl FnMut()) -> f64 {
    (0..n)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let distributions: [(&str, Distribution); 2] = [
        ("modal", |r| {
            let l = 0.1 * (4000.0f64).powf(r());
            ModeParams::from_rayleigh(l, 0.1, 0.01, 2.0 * r() - 1.0).unwrap()
        }),
        ("mixed", |r| {
            ModeParams::new(-20.0 + 420.0 * r(), -2.0 + 14.0 * r(), 2.0 * r() - 1.0).unwrap()
        }),
    ];
    let m = 6;
    let soft: Vec<SoftConstraint> =
        [(0.5, Order::Position), (2.5, Order::Velocity), (4.2, Order::Position)]
            .iter()
            .map(|&(time, order)| SoftConstraint { time, target: 0.0, weight: 10.0, order })
            .collect();
    println!("d = {D} splines, m = {m} knots, {} rayon threads", rayon::current_num_threads());
    for (kname, knots) in KNOT_SETS {
        let plan = EvalPlan::uniform(&knots, 100).unwrap();
        for (name, make) in distributions {
            let mut r = rng(0x9e37_79b9_7f4a_7c15);
            let params: Vec<ModeParams> = (0..D).map(|_| make(&mut r)).collect();
            let values: Vec<f64> = (0..D * m).map(|_| 2.0 * r() - 1.0).collect();
            let v0: Vec<EndCondition> = (0..D).map(|_| EndCondition::Velocity(r() - 0.5)).collect();
            let targets: Vec<f64> = (0..D * soft.len()).map(|_| r() - 0.5).collect();
            let mut regimes = std::collections::BTreeMap::<String, usize>::new();
            for p in &params {
                for w in knots.windows(2) {
                    let prob = wiggly::WigglyProblem::new(*p, w, &[0.0, 0.0]).unwrap();
                    let s = prob
                        .solve_bc(EndCondition::Velocity(0.0), EndCondition::Velocity(0.0))
                        .unwrap();
                    let reg: Regime = s.segment_regimes()[0];
                    *regimes.entry(reg.to_string()).or_default() += 1;
                }
            }
            println!("\n[{name}, {kname} knots] segment regimes: {regimes:?}");
            let spec = BatchEnergy {
                regularization: Regularization { l2: 0.01, velocity: 0.0, acceleration: 0.0 },
                soft: &soft,
                targets: &targets,
                start: None,
                end: None,
            };
            for par in [Parallelism::Sequential, Parallelism::Rayon] {
                let solver = BatchSolver::new(&knots).unwrap().with_parallelism(par);
                let mut out = SplineBatch::new();
                let t_bc = best_of(7, || {
                    solver
                        .solve_bc(
                            &params,
                            &values,
                            Ends::Each(&v0),
                            Ends::All(EndCondition::Velocity(0.0)),
                            &mut out,
                        )
                        .unwrap()
                });
                let mut vals = vec![0.0; D * plan.len()];
                let t_eval = best_of(7, || out.values_into(&plan, &mut vals, par).unwrap());
                let zero =
                    Sample { t: 0.0, value: 0.0, velocity: 0.0, acceleration: 0.0, force: 0.0 };
                let mut samples = vec![zero; D * plan.len()];
                let t_samp = best_of(7, || out.samples_into(&plan, &mut samples, par).unwrap());
                let t_en =
                    best_of(7, || solver.solve_energy(&params, &values, &spec, &mut out).unwrap());
                let checksum: f64 =
                    vals.iter().sum::<f64>() + samples.iter().map(|s| s.force).sum::<f64>();
                println!(
                    "  {par:?}: BC form {t_bc:.2} ms (target 5) | energy form, 3 soft {t_en:.2} ms (target 20) | \
                     eval 100 values {t_eval:.2} ms (target 10) | 100 full samples {t_samp:.2} ms  [checksum {checksum:.3e}]"
                );
            }
        }
    }
}

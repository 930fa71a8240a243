//! The coupled multi-point solver (thesis §2.8.2): reduction to the one-point spline when all
//! models agree, interpolation / switch / end / C² conditions with random transitions,
//! optimality against an independent finite-difference KKT check, and input errors.
#![allow(clippy::needless_range_loop)]

use wiggly::{
    CoupledProblem, CoupledSolution, CoupledSolver, EndCondition, Error, KKT_TOLERANCE, ModeParams,
    Spline, SplineBatch, Transition, WigglyProblem,
};

/// Deterministic xorshift numbers in `[0, 1)`.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sym(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
}

/// A random orthogonal `d × d` matrix (Gram–Schmidt of a random one), row-major.
fn orthogonal(d: usize, r: &mut Rng) -> Vec<f64> {
    let mut q: Vec<Vec<f64>> = Vec::new();
    while q.len() < d {
        let mut v: Vec<f64> = (0..d).map(|_| r.sym()).collect();
        for _ in 0..2 {
            for u in &q {
                let p: f64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
                for k in 0..d {
                    v[k] -= p * u[k];
                }
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-3 {
            q.push(v.iter().map(|x| x / norm).collect());
        }
    }
    q.concat()
}

/// The parameter sets of the reduction test: cubic, λ = 0 with gravity, oscillating, λ < 0,
/// stiff, overdamped, undamped.
const SETS: [(f64, f64, f64); 7] = [
    (0.0, 0.0, 0.0),
    (0.0, 0.7, -9.81),
    (25.0, 0.5, 1.0),
    (-4.0, 0.3, 2.0),
    (1e4, 2.0, 5.0),
    (16.0, 4.5, -1.0),
    (40.0, 0.0, 0.5),
];

const KNOTS: [f64; 5] = [0.0, 0.6, 1.5, 1.9, 3.0];

fn sample(s: &Spline, t: f64) -> [f64; 3] {
    let e = s.eval(t).unwrap();
    [e.value, e.velocity, e.acceleration]
}

/// `(ω, ω', ω'')` of mode `i` of model `j` at its knot `k` (the knot's own segment: the left
/// one at the last knot, the right one otherwise).
fn at_knot(sol: &CoupledSolution, j: usize, i: usize, k: usize) -> [f64; 3] {
    let b = sol.model(j).unwrap();
    sample(&b.spline(i).unwrap(), b.knots()[k])
}

/// Max over times in every model's interval of `|coupled − reference|` per derivative order,
/// relative to the largest magnitude of that order on the reference.
fn max_rel_diff(sol: &CoupledSolution, reference: &dyn Fn(usize, f64) -> [f64; 3]) -> [f64; 3] {
    let (mut diff, mut scale) = ([0.0f64; 3], [0.0f64; 3]);
    for (j, b) in sol.models().iter().enumerate() {
        let kn = b.knots();
        let (a, z) = (kn[0], kn[kn.len() - 1]);
        for i in 0..b.len() {
            let s = b.spline(i).unwrap();
            for q in 0..=40 {
                let t = a + (z - a) * q as f64 / 40.0;
                let (c, r) = (sample(&s, t), reference(i, t));
                for o in 0..3 {
                    diff[o] = diff[o].max((c[o] - r[o]).abs());
                    scale[o] = scale[o].max(r[o].abs());
                }
            }
        }
        assert_eq!(sol.active_model(0.5 * (a + z)), j);
    }
    [0, 1, 2].map(|o| diff[o] / scale[o].max(1e-300))
}

fn same_models(
    n: usize,
    d: usize,
    params: &[ModeParams],
) -> (Vec<Vec<ModeParams>>, Vec<Transition>) {
    (vec![params.to_vec(); n], vec![Transition::identity(d); n - 1])
}

#[test]
fn identity_transitions_give_the_one_point_spline() {
    let (n, d) = (KNOTS.len(), SETS.len());
    let params: Vec<ModeParams> =
        SETS.iter().map(|&(l, dl, g)| ModeParams::new(l, dl, g).unwrap()).collect();
    let mut r = Rng(0x9e37_79b9_7f4a_7c15);
    let kappa: Vec<Vec<f64>> = (0..n).map(|_| (0..d).map(|_| r.sym()).collect()).collect();
    let start: Vec<f64> = (0..d).map(|_| r.sym()).collect();
    let end: Vec<f64> = (0..d).map(|_| r.sym()).collect();
    let one_point: Vec<Spline> = (0..d)
        .map(|i| {
            let y: Vec<f64> = (0..n).map(|j| kappa[j][i]).collect();
            WigglyProblem::new(params[i], &KNOTS, &y)
                .unwrap()
                .solve_bc(EndCondition::Velocity(start[i]), EndCondition::Velocity(end[i]))
                .unwrap()
        })
        .collect();
    let (ps, ts) = same_models(n, d, &params);
    let base = CoupledProblem::new(
        &KNOTS,
        ps,
        kappa.clone(),
        ts,
        start.iter().map(|&v| EndCondition::Velocity(v)).collect(),
        end.iter().map(|&v| EndCondition::Velocity(v)).collect(),
    )
    .unwrap();
    // Midpoint switches and switches off-centre (the family depends on them, the minimiser not).
    let off: Vec<f64> = KNOTS.windows(2).map(|w| w[0] + 0.2 * (w[1] - w[0])).collect();
    for prob in [base.clone(), base.with_switches(&off).unwrap()] {
        let sol = prob.solve().unwrap();
        assert!(sol.residual() <= KKT_TOLERANCE);
        let diff = max_rel_diff(&sol, &|i, t| sample(&one_point[i], t));
        // Two different (exact) representations of the same curve, through a KKT solve whose
        // condition grows with the stiff mode (λ = 1e4: `A` holds λ²h next to 1/h³): observed
        // ≤ 5e-14 relative; 1e-12 leaves a factor 20 for other platforms' libm.
        for o in 0..3 {
            assert!(diff[o] <= 1e-12, "order {o}: {diff:?}");
        }
        let e1: f64 = one_point.iter().map(|s| s.energy().f2).sum();
        // Same curve: same energy to the rounding of the segment integrals (1e-12 relative).
        assert!((sol.energy_f2() - e1).abs() <= 1e-10 * e1, "{} vs {e1}", sol.energy_f2());
    }
}

#[test]
fn prescribed_inner_velocity_gives_the_one_point_runs() {
    let (n, d) = (KNOTS.len(), SETS.len());
    let params: Vec<ModeParams> =
        SETS.iter().map(|&(l, dl, g)| ModeParams::new(l, dl, g).unwrap()).collect();
    let mut r = Rng(0x1234_5678_9abc_def1);
    let kappa: Vec<Vec<f64>> = (0..n).map(|_| (0..d).map(|_| r.sym()).collect()).collect();
    let vmid: Vec<f64> = (0..d).map(|_| r.sym()).collect();
    let (ps, ts) = same_models(n, d, &params);
    let mut vel = vec![None; n];
    vel[2] = Some(vmid.clone());
    let sol = CoupledProblem::new(
        &KNOTS,
        ps,
        kappa.clone(),
        ts,
        vec![EndCondition::Velocity(0.0); d],
        vec![EndCondition::Velocity(0.5); d],
    )
    .unwrap()
    .with_velocities(vel)
    .unwrap()
    .solve()
    .unwrap();
    // One-point runs [t0, t2] and [t2, t4] with the prescribed velocity at t2.
    let runs: Vec<[Spline; 2]> = (0..d)
        .map(|i| {
            let y: Vec<f64> = (0..n).map(|j| kappa[j][i]).collect();
            let run = |a: usize, b: usize, v0: f64, v1: f64| {
                WigglyProblem::new(params[i], &KNOTS[a..=b], &y[a..=b])
                    .unwrap()
                    .solve_bc(EndCondition::Velocity(v0), EndCondition::Velocity(v1))
                    .unwrap()
            };
            [run(0, 2, 0.0, vmid[i]), run(2, 4, vmid[i], 0.5)]
        })
        .collect();
    let diff = max_rel_diff(&sol, &|i, t| sample(&runs[i][usize::from(t >= KNOTS[2])], t));
    // As in the test above.
    for o in 0..3 {
        assert!(diff[o] <= 1e-12, "order {o}: {diff:?}");
    }
}

#[test]
fn acceleration_ends_lower_the_energy_below_the_one_point_spline() {
    // With a prescribed end acceleration the one-point spline is feasible in the coupled
    // family but not its minimiser (module docs): the coupled energy is lower.
    let params: Vec<ModeParams> =
        SETS[..4].iter().map(|&(l, dl, g)| ModeParams::new(l, dl, g).unwrap()).collect();
    let (n, d) = (KNOTS.len(), params.len());
    let mut r = Rng(0x5555_aaaa_1234_4321);
    let kappa: Vec<Vec<f64>> = (0..n).map(|_| (0..d).map(|_| r.sym()).collect()).collect();
    let (ps, ts) = same_models(n, d, &params);
    let (st, en) = (EndCondition::Acceleration(1.0), EndCondition::Velocity(-0.5));
    let sol = CoupledProblem::new(&KNOTS, ps, kappa.clone(), ts, vec![st; d], vec![en; d])
        .unwrap()
        .solve()
        .unwrap();
    let e1: f64 = (0..d)
        .map(|i| {
            let y: Vec<f64> = (0..n).map(|j| kappa[j][i]).collect();
            WigglyProblem::new(params[i], &KNOTS, &y).unwrap().solve_bc(st, en).unwrap().energy().f2
        })
        .sum();
    let e = sol.energy_f2();
    // Strictly lower by a visible margin (observed 23 %), not a rounding effect.
    assert!(e < (1.0 - 1e-3) * e1, "{e} vs {e1}");
    // The acceleration condition itself holds (rounding of ω'' ~ 1e-12).
    for i in 0..d {
        assert!((at_knot(&sol, 0, i, 0)[2] - 1.0).abs() <= 1e-9);
    }
}

/// A random coupled problem: `n` models of `d` modes, random orthogonal transitions and
/// offsets, parameters differing per model (some `λ < 0`), mixed end conditions.
fn random_problem(n: usize, d: usize, seed: u64) -> CoupledProblem {
    let mut r = Rng(seed);
    let knots: Vec<f64> = (0..n)
        .scan(0.0, |t, _| {
            let now = *t;
            *t += 0.4 + r.next();
            Some(now)
        })
        .collect();
    let params: Vec<Vec<ModeParams>> = (0..n)
        .map(|_| {
            (0..d)
                .map(|i| {
                    let lambda = if i % 3 == 1 { -5.0 * r.next() } else { 60.0 * r.next() };
                    ModeParams::new(lambda, 0.6 * r.next(), 3.0 * r.sym()).unwrap()
                })
                .collect()
        })
        .collect();
    let values = (0..n).map(|_| (0..d).map(|_| r.sym()).collect()).collect();
    let transitions = (0..n - 1)
        .map(|_| Transition {
            matrix: orthogonal(d, &mut r),
            offset: (0..d).map(|_| 0.3 * r.sym()).collect(),
        })
        .collect();
    let start = (0..d)
        .map(|i| {
            if i % 2 == 0 {
                EndCondition::Velocity(r.sym())
            } else {
                EndCondition::Acceleration(r.sym())
            }
        })
        .collect();
    let end = (0..d).map(|_| EndCondition::Velocity(r.sym())).collect();
    CoupledProblem::new(&knots, params, values, transitions, start, end).unwrap()
}

/// Checks every hard condition of `prob` on `sol`, each relative to the magnitude of the
/// quantity; returns the largest relative violation.
fn violations(prob: &CoupledProblem, sol: &CoupledSolution) -> f64 {
    let (n, d) = (prob.knots().len(), prob.dim());
    let mut worst = 0.0f64;
    let mut check = |got: f64, want: f64, scale: f64| {
        worst = worst.max((got - want).abs() / scale.max(1.0));
    };
    for j in 0..n {
        let k = usize::from(j > 0); // index of t_j among model j's knots
        for i in 0..d {
            // Interpolation (evaluated through the closed form of the segment after t_j).
            let here = at_knot(sol, j, i, k);
            check(here[0], prob.values()[j][i], prob.values()[j][i].abs());
            // C² at inner keyframes: jumps of (ω, ω', ω'') at model j's middle knot.
            if j > 0 && j + 1 < n {
                let s = sol.model(j).unwrap().spline(i).unwrap();
                let jump = s.jumps()[0];
                let sc = here[2].abs() + here[1].abs();
                for o in 0..3 {
                    check(jump[o], 0.0, sc);
                }
            }
        }
    }
    for i in 0..d {
        let (a, z) = (at_knot(sol, 0, i, 0), at_knot(sol, n - 1, i, 1));
        for (x, c) in [(a, prob.start()[i]), (z, prob.end()[i])] {
            match c {
                EndCondition::Velocity(v) => check(x[1], v, v.abs()),
                EndCondition::Acceleration(acc) => check(x[2], acc, acc.abs()),
            }
        }
    }
    // Switches: ω_{j+1}^{(k)}(s_j) = T_j ω_j^{(k)}(s_j) (+ b_j for k = 0).
    for j in 0..n - 1 {
        let tr = &prob.transitions()[j];
        let last = sol.model(j).unwrap().knots().len() - 1;
        let before: Vec<[f64; 3]> = (0..d).map(|k| at_knot(sol, j, k, last)).collect();
        for i in 0..d {
            let after = at_knot(sol, j + 1, i, 0);
            for o in 0..3 {
                let mut want = if o == 0 { tr.offset[i] } else { 0.0 };
                let mut scale = 0.0f64;
                for k in 0..d {
                    want += tr.matrix[i * d + k] * before[k][o];
                    scale = scale.max(before[k][o].abs());
                }
                check(after[o], want, scale);
            }
        }
    }
    worst
}

#[test]
fn random_transitions_meet_every_condition() {
    for (n, d, seed) in [(2, 1, 1u64), (3, 2, 2), (4, 3, 3), (6, 5, 4), (12, 6, 5)] {
        let prob = random_problem(n, d, seed);
        let sol = prob.solve().unwrap();
        assert!(sol.residual() <= KKT_TOLERANCE, "{}", sol.residual());
        assert_eq!(sol.models().len(), n);
        assert_eq!(sol.switch_jumps().len(), n - 1);
        // Rounding of closed-form evaluation at segment ends and of the KKT solve: observed
        // ≤ 3e-14 relative to the quantity (or 1); 1e-11 is "to rounding" with margin.
        let v = violations(&prob, &sol);
        assert!(v <= 1e-11, "n = {n}, d = {d}: {v}");
        for jumps in sol.switch_jumps() {
            for o in 0..3 {
                // The solver's self-check (same evaluators, quantities of order 1–100):
                // observed ≤ 6e-14 absolute.
                assert!(jumps[o] <= 1e-11, "{jumps:?}");
            }
        }
    }
}

/// Acceleration conditions at the last keyframe and prescribed inner velocities, with random
/// orthogonal transitions: every condition holds, and a factored solver re-solves new velocity
/// values (they change the eliminated slopes' constants only) bit for bit.
#[test]
fn acceleration_ends_and_inner_velocities_with_random_transitions() {
    let base = random_problem(5, 4, 31);
    let d = base.dim();
    let mut r = Rng(77);
    // A velocity at t_0 for every mode (well-posed: docs/wiggly.md §12), accelerations at t_4
    // for the odd modes.
    let start = vec![EndCondition::Velocity(0.2); d];
    let end: Vec<EndCondition> = (0..d)
        .map(|i| {
            if i % 2 == 1 {
                EndCondition::Acceleration(r.sym())
            } else {
                EndCondition::Velocity(r.sym())
            }
        })
        .collect();
    let prob = CoupledProblem::new(
        base.knots(),
        base.params().to_vec(),
        base.values().to_vec(),
        base.transitions().to_vec(),
        start,
        end,
    )
    .unwrap();
    let sol = prob.solve().unwrap();
    assert!(sol.residual() <= KKT_TOLERANCE, "{}", sol.residual());
    // As in random_transitions_meet_every_condition.
    let v = violations(&prob, &sol);
    assert!(v <= 1e-11, "{v}");
    let with = |seed: u64| {
        let mut r = Rng(seed);
        let mut vel = vec![None; 5];
        vel[2] = Some((0..d).map(|_| r.sym()).collect::<Vec<f64>>());
        prob.clone().with_velocities(vel).unwrap()
    };
    let solver = CoupledSolver::new(&with(5)).unwrap();
    for seed in [5u64, 6, 7] {
        let q = with(seed);
        let (reused, fresh) = (solver.solve(&q).unwrap(), q.solve().unwrap());
        for (a, b) in reused.models().iter().zip(fresh.models()) {
            for i in 0..a.len() {
                assert_eq!(a.knot_velocities(i), b.knot_velocities(i));
                assert_eq!(a.knot_values(i), b.knot_values(i));
            }
        }
        // The prescribed velocity at t_2 (model 2's middle knot) and the switch conditions
        // hold (rounding of the closed forms, as above).
        let want = q.velocities()[2].as_ref().unwrap();
        for i in 0..d {
            let got = at_knot(&reused, 2, i, 1)[1];
            assert!((got - want[i]).abs() <= 1e-11 * want[i].abs().max(1.0), "{got} {}", want[i]);
        }
        for jumps in reused.switch_jumps() {
            assert!(jumps.iter().all(|j| *j <= 1e-11), "{jumps:?}");
        }
    }
}

/// A stiff reduced solid (the StVK bar of `cargo xtask validate`'s multipoint fixtures): λ from
/// −4e3 to 5e6 with Rayleigh damping `δ = (α + βλ)/2`, α = 0.5, β = 0.001 (δ to 2500: overdamped
/// far beyond `δh ≈ 500`), keyframe values only in the four lowest modes, orthogonal `T` mixing
/// every mode. The high modes' data are rounding noise near 1e-50 (the uncondensed system failed
/// its backward-error check on their C² rows); the solve must succeed with a small backward error
/// and meet every condition.
#[test]
fn overdamped_modes_with_zero_values_solve_to_rounding() {
    let (n, d) = (4usize, 22usize);
    let mut r = Rng(41);
    let knots = [0.0, 0.4, 0.9, 1.3];
    let params: Vec<Vec<ModeParams>> = (0..n)
        .map(|_| {
            (0..d)
                .map(|i| {
                    let lambda = if i == 0 {
                        -4000.0 * r.next()
                    } else {
                        1000.0
                            * 10f64.powf(3.7 * i as f64 / (d - 1) as f64)
                            * (1.0 + 0.1 * r.next())
                    };
                    ModeParams::new(lambda, 0.5 * (0.5 + 0.001 * lambda), -1.0).unwrap()
                })
                .collect()
        })
        .collect();
    let values =
        (0..n).map(|_| (0..d).map(|i| if i < 4 { r.sym() } else { 0.0 }).collect()).collect();
    let transitions = (0..n - 1)
        .map(|_| Transition {
            matrix: orthogonal(d, &mut r),
            offset: (0..d).map(|i| if i < 4 { 0.1 * r.sym() } else { 0.0 }).collect(),
        })
        .collect();
    let ends = vec![EndCondition::Velocity(0.0); d];
    let prob =
        CoupledProblem::new(&knots, params, values, transitions, ends.clone(), ends).unwrap();
    let sol = prob.solve().unwrap();
    // LU with partial pivoting and one refinement step: O(ε) backward error (Skeel 1980);
    // observed 2e-16, KKT_TOLERANCE is the solver's own acceptance bound.
    assert!(sol.residual() <= KKT_TOLERANCE, "{}", sol.residual());
    // Same bound and reason as random_transitions_meet_every_condition.
    let v = violations(&prob, &sol);
    assert!(v <= 1e-11, "{v}");
}

/// The test's own parametrisation of the family (independent of the solver's assembly): the
/// unknowns `x = (v_0, …, v_{n−1}, y_0, w_0, …, y_{n−2}, w_{n−2})` (keyframe slopes, then left
/// value and slope at each switch), turned into per-model splines with
/// [`SplineBatch::from_hermite`].
fn build(prob: &CoupledProblem, x: &[f64]) -> Vec<SplineBatch> {
    let (n, d) = (prob.knots().len(), prob.dim());
    let (kn, sw) = (prob.knots(), prob.switches());
    let v = |j: usize, i: usize| x[j * d + i];
    let y = |j: usize, i: usize| x[n * d + 2 * j * d + i];
    let w = |j: usize, i: usize| x[n * d + 2 * j * d + d + i];
    (0..n)
        .map(|j| {
            let mut knots = Vec::new();
            if j > 0 {
                knots.push(sw[j - 1]);
            }
            knots.push(kn[j]);
            if j + 1 < n {
                knots.push(sw[j]);
            }
            let (mut vals, mut slopes) = (Vec::new(), Vec::new());
            for i in 0..d {
                if j > 0 {
                    let tr = &prob.transitions()[j - 1];
                    let row = &tr.matrix[i * d..(i + 1) * d];
                    vals.push(tr.offset[i] + (0..d).map(|k| row[k] * y(j - 1, k)).sum::<f64>());
                    slopes.push((0..d).map(|k| row[k] * w(j - 1, k)).sum::<f64>());
                }
                vals.push(prob.values()[j][i]);
                slopes.push(v(j, i));
                if j + 1 < n {
                    vals.push(y(j, i));
                    slopes.push(w(j, i));
                }
            }
            SplineBatch::from_hermite(&knots, &prob.params()[j], &vals, &slopes).unwrap()
        })
        .collect()
}

fn energy(models: &[SplineBatch]) -> f64 {
    models.iter().map(|b| (0..b.len()).map(|i| b.spline(i).unwrap().energy().f2).sum::<f64>()).sum()
}

/// The constraint residuals `C x − c` (keyframe rows, then switch rows).
fn constraints(prob: &CoupledProblem, models: &[SplineBatch]) -> Vec<f64> {
    let (n, d) = (prob.knots().len(), prob.dim());
    let mut out = Vec::new();
    for j in 0..n {
        let b = &models[j];
        for i in 0..d {
            let (vel, acc) = (b.knot_velocities(i).unwrap(), b.knot_accelerations(i).unwrap());
            let last = vel.len() - 1;
            let c = if j == 0 {
                Some(prob.start()[i])
            } else if j == n - 1 {
                Some(prob.end()[i])
            } else {
                None
            };
            out.push(match (c, j) {
                (Some(EndCondition::Velocity(v)), 0) => vel[0] - v,
                (Some(EndCondition::Acceleration(a)), 0) => acc[0] - a,
                (Some(EndCondition::Velocity(v)), _) => vel[last] - v,
                (Some(EndCondition::Acceleration(a)), _) => {
                    let s = b.spline(i).unwrap();
                    s.eval(b.knots()[last]).unwrap().acceleration - a
                }
                (None, _) => b.spline(i).unwrap().jumps()[0][2],
            });
        }
    }
    for j in 0..n - 1 {
        let tr = &prob.transitions()[j];
        let (a, b) = (&models[j], &models[j + 1]);
        let last = a.knots().len() - 1;
        for i in 0..d {
            let before: f64 = (0..d)
                .map(|k| {
                    let s = a.spline(k).unwrap();
                    tr.matrix[i * d + k] * s.eval(a.knots()[last]).unwrap().acceleration
                })
                .sum();
            out.push(b.knot_accelerations(i).unwrap()[0] - before);
        }
    }
    out
}

/// Solves the dense system `a x = rhs` by Gaussian elimination with partial pivoting.
fn dense_solve(mut a: Vec<Vec<f64>>, mut rhs: Vec<f64>) -> Vec<f64> {
    let m = rhs.len();
    for c in 0..m {
        let p = (c..m).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs())).unwrap();
        a.swap(c, p);
        rhs.swap(c, p);
        for r in c + 1..m {
            let f = a[r][c] / a[c][c];
            for k in c..m {
                a[r][k] -= f * a[c][k];
            }
            rhs[r] -= f * rhs[c];
        }
    }
    let mut x = vec![0.0; m];
    for r in (0..m).rev() {
        let s: f64 = (r + 1..m).map(|k| a[r][k] * x[k]).sum();
        x[r] = (rhs[r] - s) / a[r][r];
    }
    x
}

#[test]
fn solution_is_the_constrained_minimiser() {
    for (n, d, seed) in [(3, 2, 11u64), (4, 3, 12)] {
        let prob = random_problem(n, d, seed);
        let sol = prob.solve().unwrap();
        // The solver's unknowns, read back from its splines.
        let mut x = vec![0.0; n * d + 2 * (n - 1) * d];
        for j in 0..n {
            let b = sol.model(j).unwrap();
            let k = usize::from(j > 0);
            for i in 0..d {
                let vel = b.knot_velocities(i).unwrap();
                x[j * d + i] = vel[k];
                if j + 1 < n {
                    x[n * d + 2 * j * d + i] = b.knot_values(i).unwrap()[k + 1];
                    x[n * d + 2 * j * d + d + i] = vel[k + 1];
                }
            }
        }
        let e0 = energy(&build(&prob, &x));
        // Rebuilt through the public Hermite constructor: the same curve and energy.
        assert!((e0 - sol.energy_f2()).abs() <= 1e-12 * e0);
        // Gradient of the quadratic E and Jacobian of the affine C by central differences
        // (exact for polynomials of degree ≤ 2 up to rounding ~ ε·E/h).
        let h = 1e-3;
        let nx = x.len();
        let mut grad = vec![0.0; nx];
        let mut jac: Vec<Vec<f64>> = Vec::new();
        for k in 0..nx {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let (mp, mm) = (build(&prob, &xp), build(&prob, &xm));
            grad[k] = (energy(&mp) - energy(&mm)) / (2.0 * h);
            let (cp, cm) = (constraints(&prob, &mp), constraints(&prob, &mm));
            jac.push(cp.iter().zip(&cm).map(|(p, m)| (p - m) / (2.0 * h)).collect());
        }
        // Feasible: C x = c.
        let c0 = constraints(&prob, &build(&prob, &x));
        assert!(c0.iter().all(|c| c.abs() <= 1e-9), "{c0:?}");
        // Stationary: ∇E + Cᵀμ = 0 for the least-squares multipliers μ (J is nx × nc).
        let nc = c0.len();
        assert_eq!(nx - nc, (n - 1) * d, "d free parameters per switch");
        let jtj: Vec<Vec<f64>> = (0..nc)
            .map(|a| (0..nc).map(|b| (0..nx).map(|k| jac[k][a] * jac[k][b]).sum()).collect())
            .collect();
        let jg: Vec<f64> =
            (0..nc).map(|a| -(0..nx).map(|k| jac[k][a] * grad[k]).sum::<f64>()).collect();
        let mu = dense_solve(jtj, jg);
        let proj: Vec<f64> =
            (0..nx).map(|k| grad[k] + (0..nc).map(|a| jac[k][a] * mu[a]).sum::<f64>()).collect();
        let gnorm = grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        let pnorm = proj.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        // Difference-quotient rounding ε·E/h ≈ 1e-13·E against gradients of order E (observed
        // ≤ 4e-13 relative); 1e-9 leaves a wide margin, while a non-optimal point has a
        // projected gradient of the order of the gradient itself.
        assert!(gnorm > 1e-3 * e0, "constraints are active: {gnorm}");
        assert!(pnorm <= 1e-9 * gnorm, "n = {n}: projected gradient {pnorm} vs {gnorm}");
        // Feasible directions u (C u = 0: a random vector minus its projection onto the rows
        // of C): E(x ± εu) ≥ E(x), and the first-order change ε ∇E·u vanishes, so
        // E(x + εu) − E(x − εu) is rounding only, against the second-order rise.
        let mut r = Rng(seed ^ 0xdead_beef);
        for _ in 0..3 {
            let rnd: Vec<f64> = (0..nx).map(|_| r.sym()).collect();
            let cr: Vec<f64> = (0..nc).map(|a| (0..nx).map(|k| jac[k][a] * rnd[k]).sum()).collect();
            let jtj: Vec<Vec<f64>> = (0..nc)
                .map(|a| (0..nc).map(|b| (0..nx).map(|k| jac[k][a] * jac[k][b]).sum()).collect())
                .collect();
            let z = dense_solve(jtj, cr);
            let u: Vec<f64> =
                (0..nx).map(|k| rnd[k] - (0..nc).map(|a| jac[k][a] * z[a]).sum::<f64>()).collect();
            let eps = 0.05;
            let at = |sgn: f64| {
                let xs: Vec<f64> = x.iter().zip(&u).map(|(xi, ui)| xi + sgn * eps * ui).collect();
                let ms = build(&prob, &xs);
                let viol = constraints(&prob, &ms).iter().fold(0.0f64, |m, c| m.max(c.abs()));
                (energy(&ms), viol)
            };
            let ((ep, vp), (em, vm)) = (at(1.0), at(-1.0));
            // Still feasible (C is affine; rounding ~1e-12).
            assert!(vp <= 1e-9 && vm <= 1e-9, "{vp} {vm}");
            let rise = 0.5 * (ep + em) - e0;
            assert!(rise > 0.0, "second-order rise {rise}");
            // Stationary: the odd part is rounding of E (observed ≤ 3e-13, ~1e-15·E) — far
            // below the rise (observed ≥ 0.05).
            assert!((ep - em).abs() <= 1e-6 * rise.max(1e-9 * e0), "{ep} {em} {rise}");
        }
    }
}

#[test]
fn from_hermite_rebuilds_a_solve_bc_batch_exactly() {
    let params: Vec<ModeParams> =
        SETS.iter().map(|&(l, dl, g)| ModeParams::new(l, dl, g).unwrap()).collect();
    let m = KNOTS.len();
    let values: Vec<f64> = (0..params.len() * m).map(|k| (k as f64 * 0.37).sin()).collect();
    let mut out = SplineBatch::new();
    wiggly::BatchSolver::new(&KNOTS)
        .unwrap()
        .solve_bc(
            &params,
            &values,
            wiggly::Ends::All(EndCondition::Velocity(0.2)),
            wiggly::Ends::All(EndCondition::Acceleration(-1.0)),
            &mut out,
        )
        .unwrap();
    let slopes: Vec<f64> =
        (0..params.len()).flat_map(|i| out.knot_velocities(i).unwrap().to_vec()).collect();
    let again = SplineBatch::from_hermite(&KNOTS, &params, &values, &slopes).unwrap();
    let plan = out.plan(&[0.0, 0.3, 1.2, 2.99, 3.0]).unwrap();
    let (mut a, mut b) = (vec![0.0; params.len() * 5], vec![0.0; params.len() * 5]);
    out.values_into(&plan, &mut a, wiggly::Parallelism::Sequential).unwrap();
    again.values_into(&plan, &mut b, wiggly::Parallelism::Sequential).unwrap();
    // The same segment setups and evaluators from the same Hermite data: bit-identical.
    assert_eq!(a, b);
    for i in 0..params.len() {
        assert_eq!(out.knot_accelerations(i), again.knot_accelerations(i));
    }
    assert!(matches!(
        SplineBatch::from_hermite(&KNOTS, &params, &values, &slopes[1..]),
        Err(Error::LengthMismatch { what: "slopes", .. })
    ));
}

#[test]
fn bad_input_is_a_typed_error() {
    let p = ModeParams::new(4.0, 0.1, 0.0).unwrap();
    let knots = [0.0, 1.0, 2.0];
    let ok = || {
        (
            vec![vec![p; 2]; 3],
            vec![vec![0.0; 2]; 3],
            vec![Transition::identity(2); 2],
            vec![EndCondition::Velocity(0.0); 2],
            vec![EndCondition::Velocity(0.0); 2],
        )
    };
    let mk = |k: &[f64], (ps, vs, ts, st, en): (Vec<Vec<ModeParams>>, _, _, _, _)| {
        CoupledProblem::new(k, ps, vs, ts, st, en)
    };
    assert!(mk(&knots, ok()).unwrap().solve().is_ok());
    assert!(matches!(mk(&[0.0], ok()), Err(Error::TooFewKnots { got: 1 })));
    assert!(matches!(mk(&[0.0, 2.0, 1.0], ok()), Err(Error::KnotsNotIncreasing { index: 2, .. })));
    assert!(matches!(mk(&[0.0, f64::NAN, 2.0], ok()), Err(Error::NonFinite { what: "knots", .. })));
    let mut x = ok();
    x.0.pop();
    assert!(matches!(mk(&knots, x), Err(Error::LengthMismatch { what: "params (models)", .. })));
    let mut x = ok();
    x.0[1].pop();
    assert!(matches!(mk(&knots, x), Err(Error::InModel { model: 1, .. })));
    let mut x = ok();
    x.1[2][1] = f64::INFINITY;
    let e = mk(&knots, x).unwrap_err();
    let Error::InModel { model: 2, source } = &e else { panic!("{e}") };
    assert!(matches!(**source, Error::NonFinite { what: "values", index: 1, .. }), "{e}");
    let mut x = ok();
    x.2[1].matrix.pop();
    assert!(matches!(mk(&knots, x), Err(Error::InTransition { switch: 1, .. })));
    let mut x = ok();
    x.2[0].offset[0] = f64::NAN;
    assert!(matches!(mk(&knots, x), Err(Error::InTransition { switch: 0, .. })));
    let mut x = ok();
    x.2.pop();
    assert!(matches!(mk(&knots, x), Err(Error::LengthMismatch { what: "transitions", .. })));
    let mut x = ok();
    x.3.pop();
    assert!(matches!(mk(&knots, x), Err(Error::LengthMismatch { what: "start conditions", .. })));
    let mut x = ok();
    x.4[0] = EndCondition::Acceleration(f64::NAN);
    assert!(matches!(mk(&knots, x), Err(Error::NonFinite { what: "end condition", .. })));
    let x = (vec![vec![]; 3], vec![vec![]; 3], vec![Transition::identity(0); 2], vec![], vec![]);
    assert!(matches!(mk(&knots, x), Err(Error::OutOfRange { what: "modes per model", .. })));
    // Switches outside their intervals, on a keyframe, wrong count, NaN.
    let prob = mk(&knots, ok()).unwrap();
    for (sw, index) in [([1.2, 1.5], 0), ([0.5, 1.0], 1), ([0.0, 1.5], 0), ([0.5, 2.5], 1)] {
        let e = prob.clone().with_switches(&sw).unwrap_err();
        assert!(matches!(e, Error::SwitchOutOfRange { index: i, .. } if i == index), "{sw:?}");
    }
    assert!(matches!(prob.clone().with_switches(&[0.5]), Err(Error::LengthMismatch { .. })));
    assert!(matches!(prob.clone().with_switches(&[0.5, f64::NAN]), Err(Error::NonFinite { .. })));
    // Prescribed velocities: at an end, wrong length, non-finite.
    for (vel, model) in [
        (vec![Some(vec![0.0; 2]), None, None], 0),
        (vec![None, Some(vec![0.0]), None], 1),
        (vec![None, Some(vec![0.0, f64::NAN]), None], 1),
    ] {
        let e = prob.clone().with_velocities(vel).unwrap_err();
        assert!(matches!(e, Error::InModel { model: m, .. } if m == model), "{e}");
    }
    assert!(matches!(prob.clone().with_velocities(vec![None]), Err(Error::LengthMismatch { .. })));
    // A singular system: with λ = (π/2)², δ = 0 the free vibration sin(πt/2) vanishes at the
    // keyframes 0, 2, 4 and has zero acceleration at both ends, so adding it to any solution
    // changes neither the conditions nor E_f2 = 0 of the vibration (docs/wiggly.md §12).
    let q = ModeParams::new((std::f64::consts::PI / 2.0).powi(2), 0.0, 0.0).unwrap();
    let sing = CoupledProblem::new(
        &[0.0, 2.0, 4.0],
        vec![vec![q]; 3],
        vec![vec![0.0]; 3],
        vec![Transition::identity(1); 2],
        vec![EndCondition::Acceleration(0.0)],
        vec![EndCondition::Acceleration(0.0)],
    )
    .unwrap();
    let e = sing.solve().unwrap_err();
    assert!(
        matches!(
            e,
            Error::Singular { context: "coupled KKT", .. } | Error::ResidualTooLarge { .. }
        ),
        "{e}"
    );
}

/// The same problem with other right-hand-side data: keyframe values, offsets, end values.
fn with_new_data(prob: &CoupledProblem, seed: u64) -> CoupledProblem {
    let mut r = Rng(seed);
    let values = prob.values().iter().map(|v| v.iter().map(|_| r.sym()).collect()).collect();
    let transitions = prob
        .transitions()
        .iter()
        .map(|t| Transition {
            matrix: t.matrix.clone(),
            offset: t.offset.iter().map(|_| r.sym()).collect(),
        })
        .collect();
    let mut redo = |c: &[EndCondition]| -> Vec<EndCondition> {
        c.iter()
            .map(|c| match c {
                EndCondition::Velocity(_) => EndCondition::Velocity(r.sym()),
                EndCondition::Acceleration(_) => EndCondition::Acceleration(r.sym()),
            })
            .collect()
    };
    let (start, end) = (redo(prob.start()), redo(prob.end()));
    CoupledProblem::new(prob.knots(), prob.params().to_vec(), values, transitions, start, end)
        .unwrap()
        .with_switches(prob.switches())
        .unwrap()
}

#[test]
fn a_factored_solver_resolves_new_data_exactly() {
    let prob = random_problem(5, 4, 21);
    let solver = CoupledSolver::new(&prob).unwrap();
    for seed in [1u64, 2, 3] {
        let other = with_new_data(&prob, seed);
        let (reused, fresh) = (solver.solve(&other).unwrap(), other.solve().unwrap());
        // The same matrix entries, factorisation and right-hand side: bit-identical.
        for (a, b) in reused.models().iter().zip(fresh.models()) {
            for i in 0..a.len() {
                assert_eq!(a.knot_velocities(i), b.knot_velocities(i));
                assert_eq!(a.knot_values(i), b.knot_values(i));
            }
        }
        assert!(violations(&other, &reused) <= 1e-11);
    }
    // A different matrix is refused.
    let mut params = prob.params().to_vec();
    params[1][0] = ModeParams::new(1.0, 0.0, 0.0).unwrap();
    let changed = CoupledProblem::new(
        prob.knots(),
        params,
        prob.values().to_vec(),
        prob.transitions().to_vec(),
        prob.start().to_vec(),
        prob.end().to_vec(),
    )
    .unwrap()
    .with_switches(prob.switches())
    .unwrap();
    assert!(matches!(solver.solve(&changed), Err(Error::StructureMismatch { what: "params" })));
    let flipped = CoupledProblem::new(
        prob.knots(),
        prob.params().to_vec(),
        prob.values().to_vec(),
        prob.transitions().to_vec(),
        prob.start().iter().map(|_| EndCondition::Velocity(0.0)).collect(),
        prob.end().to_vec(),
    )
    .unwrap()
    .with_switches(prob.switches())
    .unwrap();
    assert!(matches!(
        solver.solve(&flipped),
        Err(Error::StructureMismatch { what: "start condition kinds" })
    ));
    let moved = prob
        .clone()
        .with_switches(
            &prob.knots().windows(2).map(|w| 0.3 * w[0] + 0.7 * w[1]).collect::<Vec<_>>(),
        )
        .unwrap();
    assert!(matches!(solver.solve(&moved), Err(Error::StructureMismatch { what: "switches" })));
}

//! The `wiggly` benchmark: the batch API of `crates/wiggly` on 10,000 splines with 6 shared
//! knots — end-condition solve, energy form with 3 soft constraints, evaluation at 100 times —
//! single-threaded (`Parallelism::Sequential`) and on rayon's pool (`_mt` rows), on uniform and
//! non-uniform knots; and the λ = δ = g = 0 case against `scipy.interpolate.CubicSpline` with
//! clamped ends (`xtask/peers/cubic_peer.py`, same sizes, one thread).
//!
//! Values are milliseconds, best of 5. The single-thread goals: solve ≤ 5 ms, energy
//! form ≤ 20 ms, evaluation ≤ 10 ms (each row's notes say whether it is met).
//!
//! The coupled multi-point solve (`CoupledProblem`, thesis §2.8.2) on the shapes of the
//! dinosaur's pieces (`n = 3` keyframes, `d = 18` modes, dense orthogonal changes of basis) and
//! of a long piece (`n = 11`): the whole solve, the factorisation (`CoupledSolver::new`) and a
//! re-solve with the factor kept; goal `n = 3`: ≤ 0.5 ms (an update of 5 pieces within 5 ms with
//! room for the projections).

use super::BenchRow;
use super::cpu::best_of;
use super::peer::{PeerEnv, run_json};
use crate::fixtures::BoxError;
use std::ffi::OsStr;
use std::path::Path;
use wiggly::{
    BatchEnergy, BatchSolver, CoupledProblem, CoupledSolver, EndCondition, Ends, EvalPlan,
    ModeParams, Order, Parallelism, Regularization, Sample, SoftConstraint, SplineBatch,
    Transition, WigglyProblem,
};

/// Splines per batch.
const D: usize = 10_000;
/// Samples per spline.
const SAMPLES: usize = 100;
/// Timed repetitions (best is reported).
const REPEAT: usize = 5;
/// Uniform keyframe spacing (equal segments share their per-segment setup).
const UNIFORM: [f64; 6] = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
/// Non-uniform keyframes on the same interval.
const NON_UNIFORM: [f64; 6] = [0.0, 0.9, 2.1, 2.9, 4.2, 5.0];

/// Deterministic uniform numbers in [0, 1) (xorshift64).
fn rng(mut x: u64) -> impl FnMut() -> f64 {
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Realistic modes: λ log-uniform in [0.1, 1e3], Rayleigh damping α = 0.1, β = 0.01
/// (δ = ½(α + βλ) ∈ [0.05, 5.05]), g = the mode's share of gravity, uniform in [−9.81, 9.81].
const MODES: &str = "λ log-uniform in [0.1, 1e3], Rayleigh α = 0.1, β = 0.01 (δ ∈ [0.05, 5.05]), g uniform in [−9.81, 9.81]";

/// The inputs of one batch.
struct Inputs {
    params: Vec<ModeParams>,
    values: Vec<f64>,
    v0: Vec<EndCondition>,
    v1: Vec<EndCondition>,
    targets: Vec<f64>,
}

fn inputs(m: usize, cubic: bool) -> Result<Inputs, BoxError> {
    let mut r = rng(0x9e37_79b9_7f4a_7c15);
    let params = (0..D)
        .map(|_| {
            if cubic {
                ModeParams::new(0.0, 0.0, 0.0)
            } else {
                let l = 0.1 * 1e4f64.powf(r());
                ModeParams::from_rayleigh(l, 0.1, 0.01, 9.81 * (2.0 * r() - 1.0))
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let values = (0..D * m).map(|_| 2.0 * r() - 1.0).collect();
    let v0 = (0..D).map(|_| EndCondition::Velocity(2.0 * r() - 1.0)).collect();
    let v1 = (0..D).map(|_| EndCondition::Velocity(2.0 * r() - 1.0)).collect();
    let targets = (0..D * 3).map(|_| r() - 0.5).collect();
    Ok(Inputs { params, values, v0, v1, targets })
}

/// Best-of-5 wall time of `f` in milliseconds.
fn ms<T>(f: impl FnMut() -> T) -> (f64, T) {
    let (t, r) = best_of(REPEAT, f);
    (t.wall * 1e3, r)
}

/// A row without a peer.
fn row(name: String, value: f64, notes: String) -> BenchRow {
    BenchRow { name, value, unit: "ms".into(), peer: None, peer_value: None, ratio: None, notes }
}

/// Whether a single-thread goal is met; `uniform` says whether the goal's premise (equal
/// segments, whose setups are shared) holds.
fn goal(value: f64, goal: Option<f64>, uniform: bool) -> String {
    let premise = if uniform {
        ""
    } else {
        " (stated for uniform knots; non-uniform ones are known to be ~2× slower)"
    };
    match goal {
        Some(g) if value <= g => format!("goal ≤ {g} ms single thread{premise}: met"),
        Some(g) => format!("goal ≤ {g} ms single thread{premise}: missed"),
        None => "no goal (rayon twin)".into(),
    }
}

fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Milliseconds of one batch BC solve (end velocities) into `out`, then of evaluating `out`
/// on `plan` (the values are returned for checks); shared by the wiggly and the cubic rows.
fn time_bc_and_eval(
    solver: &BatchSolver,
    inp: &Inputs,
    plan: &EvalPlan,
    par: Parallelism,
    out: &mut SplineBatch,
) -> Result<(f64, f64, Vec<f64>), BoxError> {
    let (t_bc, r) = ms(|| {
        solver.solve_bc(&inp.params, &inp.values, Ends::Each(&inp.v0), Ends::Each(&inp.v1), out)
    });
    r?;
    let mut vals = vec![0.0; D * plan.len()];
    let (t_eval, r) = ms(|| out.values_into(plan, &mut vals, par));
    r?;
    Ok((t_bc, t_eval, vals))
}

/// Times the three batch operations on one knot set; returns rows named `wiggly_*{suffix}`.
fn wiggly_rows(knots: &[f64], suffix: &str, label: &str) -> Result<Vec<BenchRow>, BoxError> {
    let m = knots.len();
    let inp = inputs(m, false)?;
    let soft: Vec<SoftConstraint> =
        [(0.5, Order::Position), (2.5, Order::Velocity), (4.2, Order::Position)]
            .iter()
            .map(|&(time, order)| SoftConstraint { time, target: 0.0, weight: 10.0, order })
            .collect();
    let spec = BatchEnergy {
        regularization: Regularization { l2: 0.01, velocity: 0.0, acceleration: 0.0 },
        soft: &soft,
        targets: &inp.targets,
        start: None,
        end: None,
    };
    let plan = EvalPlan::uniform(knots, SAMPLES)?;
    let mut rows = Vec::new();
    for (par, tag) in [(Parallelism::Sequential, ""), (Parallelism::Rayon, "_mt")] {
        let seq = par == Parallelism::Sequential;
        let how = if seq {
            "one thread (Parallelism::Sequential)".to_string()
        } else {
            format!("rayon pool, {} threads (Parallelism::Rayon)", threads())
        };
        let solver = BatchSolver::new(knots)?.with_parallelism(par);
        let mut out = SplineBatch::new();
        let (t_bc, t_eval, vals) = time_bc_and_eval(&solver, &inp, &plan, par, &mut out)?;
        let zero = Sample { t: 0.0, value: 0.0, velocity: 0.0, acceleration: 0.0, force: 0.0 };
        let mut samples = vec![zero; D * plan.len()];
        let (t_samp, r) = ms(|| out.samples_into(&plan, &mut samples, par));
        r?;
        let (t_en, r) = ms(|| solver.solve_energy(&inp.params, &inp.values, &spec, &mut out));
        r?;
        if vals.iter().chain(samples.iter().map(|s| &s.force)).any(|v| !v.is_finite()) {
            return Err("wiggly bench: non-finite sample".into());
        }
        let common =
            format!("{D} splines, knots {label} {knots:?}; {MODES}; {how}; best of {REPEAT}");
        rows.push(row(
            format!("wiggly_bc_10k_m6{suffix}{tag}"),
            t_bc,
            format!(
                "BatchSolver::solve_bc, velocity ends (per-spline); {common}; {}",
                goal(t_bc, seq.then_some(5.0), suffix.is_empty())
            ),
        ));
        rows.push(row(
            format!("wiggly_energy_10k_m6_soft3{suffix}{tag}"),
            t_en,
            format!(
                "BatchSolver::solve_energy, l2 = 0.01, soft: position at 0.5 and 4.2, velocity at 2.5 (weight 10, per-spline targets); {common}; {}",
                goal(t_en, seq.then_some(20.0), suffix.is_empty())
            ),
        ));
        rows.push(row(
            format!("wiggly_eval_10k_x100{suffix}{tag}"),
            t_eval,
            format!(
                "SplineBatch::values_into, ω at {SAMPLES} uniform times (EvalPlan::uniform); {common}; {}",
                goal(t_eval, seq.then_some(10.0), suffix.is_empty())
            ),
        ));
        rows.push(row(
            format!("wiggly_samples_10k_x100{suffix}{tag}"),
            t_samp,
            format!(
                "SplineBatch::samples_into, (ω, ω', ω'', f) at {SAMPLES} uniform times; {common}"
            ),
        ));
    }
    Ok(rows)
}

/// A random orthogonal `d × d` matrix, row-major (Gram–Schmidt of uniform vectors).
fn orthogonal(d: usize, r: &mut impl FnMut() -> f64) -> Vec<f64> {
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(d);
    while q.len() < d {
        let mut v: Vec<f64> = (0..d).map(|_| 2.0 * r() - 1.0).collect();
        for u in &q {
            let dot: f64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(u).for_each(|(x, y)| *x -= dot * y);
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-3 {
            q.push(v.iter().map(|x| x / norm).collect());
        }
    }
    q.concat()
}

/// A coupled problem like a reduced shell piece's: keyframes every 0.5 s, per model `d` modes
/// with λ from 4 to 404 and Rayleigh damping (δ = ½(0.1 + 0.01λ)), gravity shares in ±0.3, random
/// keyframe values and offsets, dense orthogonal transitions, rest at both ends.
fn coupled_problem(n: usize, d: usize) -> Result<CoupledProblem, BoxError> {
    let mut r = rng(0x5eed_0000 + n as u64);
    let knots: Vec<f64> = (0..n).map(|j| 0.5 * j as f64).collect();
    let mut params = Vec::with_capacity(n);
    for _ in 0..n {
        let p = (0..d)
            .map(|i| {
                let l = 4.0 + 400.0 * i as f64 / d as f64 + r();
                ModeParams::new(l, 0.5 * (0.1 + 0.01 * l), 0.3 * (2.0 * r() - 1.0))
            })
            .collect::<Result<Vec<_>, _>>()?;
        params.push(p);
    }
    let values = (0..n).map(|_| (0..d).map(|_| 2.0 * r() - 1.0).collect()).collect();
    let transitions = (0..n - 1)
        .map(|_| Transition {
            matrix: orthogonal(d, &mut r),
            offset: (0..d).map(|_| 0.1 * (2.0 * r() - 1.0)).collect(),
        })
        .collect();
    let ends = vec![EndCondition::Velocity(0.0); d];
    Ok(CoupledProblem::new(&knots, params, values, transitions, ends.clone(), ends)?)
}

/// The coupled-solve rows (module docs), one thread, best of 5 runs of 20 calls.
fn coupled_rows() -> Result<Vec<BenchRow>, BoxError> {
    const CALLS: usize = 20;
    let per_call = |f: &mut dyn FnMut() -> Result<(), BoxError>| -> Result<f64, BoxError> {
        let (t, r) = best_of(REPEAT, || -> Result<(), BoxError> {
            for _ in 0..CALLS {
                f()?;
            }
            Ok(())
        });
        r?;
        Ok(t.wall * 1e3 / CALLS as f64)
    };
    let mut rows = Vec::new();
    for n in [3usize, 11] {
        let d = 18;
        let prob = coupled_problem(n, d)?;
        let solve = per_call(&mut || {
            std::hint::black_box(prob.solve()?);
            Ok(())
        })?;
        let factor = per_call(&mut || {
            std::hint::black_box(CoupledSolver::new(&prob)?);
            Ok(())
        })?;
        let solver = CoupledSolver::new(&prob)?;
        let resolve = per_call(&mut || {
            std::hint::black_box(solver.solve(&prob)?);
            Ok(())
        })?;
        let sol = prob.solve()?;
        let jump = sol.switch_jumps().iter().flatten().fold(0.0f64, |m, j| m.max(*j));
        let goal = if n == 3 {
            if solve <= 0.5 { "goal ≤ 0.5 ms: met" } else { "goal ≤ 0.5 ms: missed" }
        } else {
            "no goal"
        };
        rows.push(row(
            format!("wiggly_coupled_n{n}_d{d}"),
            solve,
            format!(
                "CoupledProblem::solve (thesis §2.8.2; docs/wiggly.md §12: keyframe slopes eliminated per mode, the block-tridiagonal switch system of size {} by banded LU), {n} keyframes, {d} modes per model, dense orthogonal T_j, λ in [4, 404], Rayleigh α = 0.1, β = 0.01, rest at both ends; factorisation alone (CoupledSolver::new) {factor:.3} ms, re-solve with it {resolve:.3} ms; backward error {:.1e}, largest switch jump {jump:.1e}; one thread, best of {REPEAT} runs of {CALLS} calls; {goal}",
                3 * d * (n - 1),
                sol.residual()
            ),
        ));
    }
    Ok(rows)
}

/// What the peer reported.
struct PeerResult {
    solve_ms: f64,
    eval_ms: f64,
    /// Max difference to scipy on its first spline, relative to the largest |value|, |ω'|, |ω''|.
    agreement: Option<f64>,
}

fn run_peer(env: &PeerEnv, dir: &Path) -> Result<PeerResult, BoxError> {
    let dump = dir.join("cubic_peer_dump.json");
    let args: [&OsStr; 9] = [
        "--splines".as_ref(),
        "10000".as_ref(),
        "--knots".as_ref(),
        "6".as_ref(),
        "--samples".as_ref(),
        "100".as_ref(),
        "--seed".as_ref(),
        "1".as_ref(),
        "--dump".as_ref(),
    ];
    let mut all: Vec<&OsStr> = args.to_vec();
    all.push(dump.as_os_str());
    let j = run_json(env, "cubic_peer.py", &all)?;
    let get = |k: &str| {
        j.get(k)
            .and_then(serde_json::Value::as_f64)
            .ok_or(format!("cubic_peer.py output lacks `{k}`"))
    };
    let (solve_ms, eval_ms) = (get("solve_seconds")? * 1e3, get("eval_seconds")? * 1e3);
    let agreement = compare_dump(&dump).ok();
    Ok(PeerResult { solve_ms, eval_ms, agreement })
}

/// Our λ = δ = g = 0 spline on scipy's dumped first spline: max relative difference.
fn compare_dump(path: &Path) -> Result<f64, BoxError> {
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(path)?)?;
    let floats = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
            .unwrap_or_default()
    };
    let (times, values) = (floats(&j["times"]), floats(&j["values"]));
    let (v0, v1) = (j["v0"].as_f64().ok_or("v0")?, j["v1"].as_f64().ok_or("v1")?);
    let s = WigglyProblem::new(ModeParams::new(0.0, 0.0, 0.0)?, &times, &values)?
        .solve_bc(EndCondition::Velocity(v0), EndCondition::Velocity(v1))?;
    let samples = j["samples"].as_array().ok_or("samples")?;
    let mut diff = [0.0f64; 3];
    let mut scale = [0.0f64; 3];
    for x in samples {
        let t = x["t"].as_f64().ok_or("t")?;
        let ours = s.eval(t.clamp(times[0], times[times.len() - 1]))?;
        for (k, (key, mine)) in [
            ("value", ours.value),
            ("velocity", ours.velocity),
            ("acceleration", ours.acceleration),
        ]
        .into_iter()
        .enumerate()
        {
            let theirs = x[key].as_f64().ok_or(key)?;
            diff[k] = diff[k].max((mine - theirs).abs());
            scale[k] = scale[k].max(theirs.abs());
        }
    }
    Ok((0..3).map(|k| diff[k] / scale[k].max(1e-300)).fold(0.0, f64::max))
}

/// The λ = δ = g = 0 rows against scipy (knots linspace(0, 1, 6), as in cubic_peer.py).
fn cubic_rows(env: Option<&PeerEnv>, dir: &Path) -> Result<Vec<BenchRow>, BoxError> {
    let knots: Vec<f64> = (0..6).map(|i| i as f64 / 5.0).collect();
    let inp = inputs(6, true)?;
    let plan = EvalPlan::uniform(&knots, SAMPLES)?;
    let peer = match env {
        Some(e) => {
            eprintln!("bench wiggly: running cubic_peer.py (scipy CubicSpline, one thread)");
            match run_peer(e, dir) {
                Ok(p) => Ok(p),
                Err(err) => Err(format!("peer failed: {err}")),
            }
        }
        None => Err("peer not run: pass --peer (creates target/peer-venv)".to_string()),
    };
    let peer_note = match &peer {
        Ok(p) => format!(
            "peer: cubic_peer.py --splines 10000 --knots 6 --samples 100, perf_counter, one run; max relative difference to scipy on its first spline (ω, ω', ω'' at 100 times): {}",
            p.agreement.map_or("not compared".into(), |a| format!("{a:.1e}"))
        ),
        Err(e) => e.clone(),
    };
    let mut rows = Vec::new();
    for (par, tag) in [(Parallelism::Sequential, ""), (Parallelism::Rayon, "_mt")] {
        let seq = par == Parallelism::Sequential;
        let solver = BatchSolver::new(&knots)?.with_parallelism(par);
        let mut out = SplineBatch::new();
        let (t_bc, t_eval, _) = time_bc_and_eval(&solver, &inp, &plan, par, &mut out)?;
        let how = if seq {
            "one thread (Sequential)".to_string()
        } else {
            format!("rayon, {} threads", threads())
        };
        let with_peer = |name: String, value: f64, peer_value: Option<f64>, what: &str| BenchRow {
            name,
            value,
            unit: "ms".into(),
            peer: peer_value
                .map(|_| "scipy.interpolate.CubicSpline bc_type=((1, v0), (1, v1))".into()),
            peer_value,
            ratio: peer_value.map(|p| p / value),
            notes: format!(
                "{what}; λ = δ = g = 0 (the clamped cubic spline), {D} splines, knots linspace(0, 1, 6), per-spline end velocities (the linspace steps differ in the last bit, so segment setups are not shared as on integer knots); ours {how}, best of {REPEAT}; {peer_note}"
            ),
        };
        let pv = |f: fn(&PeerResult) -> f64| if seq { peer.as_ref().ok().map(f) } else { None };
        rows.push(with_peer(
            format!("cubic_bc_10k_m6{tag}"),
            t_bc,
            pv(|p| p.solve_ms),
            "BatchSolver::solve_bc vs CubicSpline construction",
        ));
        rows.push(with_peer(
            format!("cubic_eval_10k_x100{tag}"),
            t_eval,
            pv(|p| p.eval_ms),
            "SplineBatch::values_into at 100 uniform times vs CubicSpline.__call__ per spline",
        ));
    }
    Ok(rows)
}

/// Run the benchmark.
pub fn run(dir: &Path, peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let env = PeerEnv::get(peer)?;
    let mut rows = Vec::new();
    eprintln!("bench wiggly: uniform knots");
    rows.extend(wiggly_rows(&UNIFORM, "", "uniform")?);
    eprintln!("bench wiggly: non-uniform knots");
    rows.extend(wiggly_rows(&NON_UNIFORM, "_nonuniform", "non-uniform")?);
    eprintln!("bench wiggly: λ = δ = g = 0 against scipy CubicSpline");
    rows.extend(cubic_rows(env.as_ref(), dir)?);
    eprintln!("bench wiggly: coupled multi-point solves");
    rows.extend(coupled_rows()?);
    Ok(rows)
}

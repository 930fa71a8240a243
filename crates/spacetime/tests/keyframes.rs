//! Soft and partial keyframes, compound pieces with C¹ and C⁰ joints, and typed errors.

mod common;

use common::*;
use dynamics::constraints::Subspace;
use eigen::NoProgress;
use spacetime::{
    Acceleration, Animation, Damping, DecoupledModel, Error, Joint, Keyframe, LinearisedModel,
    Piece, PreprocessOptions, Space, Velocity, preprocess,
};
use std::sync::Arc;

fn clamped_bar(gravity: [f64; 3]) -> (Arc<DecoupledModel>, Vec<f64>, Vec<bool>) {
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, gravity);
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let dec = preprocess(
        &model,
        &clamped_subspace(&clamped),
        &Space::Full,
        None,
        &PreprocessOptions::default(),
        &NoProgress,
    )
    .unwrap();
    (Arc::new(dec), mm.rest, clamped)
}

#[test]
fn soft_keyframe_tends_to_the_hard_one() {
    let (dec, rest, _) = clamped_bar([0.0, -9.81, 0.0]);
    let mid = bend(&rest, 0.2, 0.1);
    let hard = vec![
        Keyframe::hard(0.0, rest.clone()),
        Keyframe::hard(0.5, mid.clone()),
        Keyframe::hard(1.0, rest.clone()),
    ];
    let mut a = Animation::new(Arc::clone(&dec), hard);
    a.damping = Damping { alpha: 0.2, beta: 0.001 };
    let mh = a.solve().unwrap();
    let ts: Vec<f64> = (0..=20).map(|j| j as f64 / 20.0).collect();
    let fh = mh.frames(&ts).unwrap();
    let mut prev = f64::INFINITY;
    for w in [1e2, 1e6, 1e10, 1e14, 1e18] {
        let mut b = a.clone();
        b.pieces[0].keyframes[1] = Keyframe::soft(0.5, mid.clone(), w);
        let ms = b.solve().unwrap();
        let rep = ms.report(&b).unwrap();
        let e = rep.keyframe_errors[0][1];
        // The soft keyframe's distance decreases monotonically with the weight…
        assert!(e < prev, "weight {w}: {e:e} !< {prev:e}");
        prev = e;
        assert!(rep.soft_residuals[0] < 1e-10, "linear solve residual {:e}", rep.soft_residuals[0]);
        if w == 1e18 {
            // …and tends to the hard motion as O(H/w), H ~ λ_max² h the energy's Hessian in the
            // knot values (λ_max ~ 1e5 here: the bend has shear components, resisted until
            // w ≫ H). Measured 2.3e-10 at w = 1e18 (1e-6 at 1e14); bound 1e-7 of the
            // displacement.
            let fs = ms.frames(&ts).unwrap();
            let disp = max_abs_diff(&fh, &ts.iter().flat_map(|_| rest.clone()).collect::<Vec<_>>());
            assert!(max_abs_diff(&fs, &fh) <= 1e-7 * disp, "{:e}", max_abs_diff(&fs, &fh));
        }
    }
}

#[test]
fn soft_keyframe_is_the_minimiser_of_the_total_energy() {
    // Perturbing the solved soft knot value along any mode raises E_f2 + w‖x(t) − x_k‖²_M:
    // checks the gradient formulas (docs/spacetime.md §4) against the energies of wiggly.
    let (dec, rest, _) = clamped_bar([0.0, -9.81, 0.0]);
    let mid = bend(&rest, 0.2, 0.1);
    let w = 30.0;
    let kfs = vec![
        Keyframe::hard(0.0, rest.clone()),
        Keyframe::soft(0.45, mid.clone(), w),
        Keyframe::hard(1.0, bend(&rest, -0.1, 0.0)),
    ];
    let mut a = Animation::new(Arc::clone(&dec), kfs);
    a.damping = Damping { alpha: 0.1, beta: 0.0005 };
    let total = |anim: &Animation| {
        let m = anim.solve().unwrap();
        let rep = m.report(anim).unwrap();
        let x = m.frame(0.45).unwrap();
        let dx: Vec<f64> = x.iter().zip(&mid).map(|(a, b)| a - b).collect();
        let mdx = dec.velocity_coordinates(&dx).unwrap();
        // ‖x − x_k‖²_M restricted to the space = Σ (Φᵀ M dx)²; the rest is constant.
        rep.energy_f2 + w * mdx.iter().map(|v| v * v).sum::<f64>()
    };
    let base = total(&a);
    let m = a.solve().unwrap();
    let knot = m.pieces()[0].knot_values().to_vec();
    let mk = 3usize; // knots per mode
    for i in [0usize, 1, 5] {
        for h in [1e-4, -1e-4] {
            // Replace the soft keyframe by a hard one at the solved value + h along mode i.
            let mut omega: Vec<f64> = (0..dec.dim()).map(|j| knot[j * mk + 1]).collect();
            omega[i] += h;
            let mut b = a.clone();
            b.pieces[0].keyframes[1] = Keyframe::hard(0.45, dec.state(&omega).unwrap());
            // The hard variant has no soft term in its report; total() adds it from the frame.
            let e = total(&b);
            assert!(e >= base - 1e-9 * base.abs(), "mode {i}, h {h}: {e} < {base}");
        }
    }
}

#[test]
fn partial_keyframe_on_every_vertex_equals_the_soft_keyframe() {
    // w Σ_v m_v |x_v − p_v|² over all vertices is w ‖x − p‖²_M: the coupled (partial) solve and
    // the decoupled (soft) solve minimise the same energy.
    let (dec, rest, _) = clamped_bar([0.0, -9.81, 0.0]);
    let mid = bend(&rest, 0.2, -0.1);
    let nv = rest.len() / 3;
    let mk = |k: Keyframe| {
        let mut a = Animation::new(
            Arc::clone(&dec),
            vec![Keyframe::hard(0.0, rest.clone()), k, Keyframe::hard(1.0, rest.clone())],
        );
        a.damping = Damping { alpha: 0.3, beta: 0.001 };
        a
    };
    let a = mk(Keyframe::soft(0.4, mid.clone(), 500.0));
    let b = mk(Keyframe::partial(0.4, (0..nv).collect(), mid.clone(), 500.0));
    let ts: Vec<f64> = (0..=20).map(|j| j as f64 / 20.0).collect();
    let (fa, fb) =
        (a.solve().unwrap().frames(&ts).unwrap(), b.solve().unwrap().frames(&ts).unwrap());
    let disp = max_abs_diff(&fa, &ts.iter().flat_map(|_| rest.clone()).collect::<Vec<_>>());
    // Same minimiser from a (d·n_s)-dimensional and d one-dimensional Cholesky solves:
    // rounding amplified by the system's condition (~1e4): 1e-9 of the displacement.
    assert!(max_abs_diff(&fa, &fb) <= 1e-9 * disp, "{:e}", max_abs_diff(&fa, &fb));
}

#[test]
fn partial_keyframe_pins_the_tip_and_couples_the_modes() {
    let (dec, rest, _) = clamped_bar([0.0, 0.0, 0.0]);
    // The tip face x = 1, lifted by 0.1 in y; everything else is free.
    let tip: Vec<usize> = (0..rest.len() / 3).filter(|&v| rest[3 * v] == 1.0).collect();
    let target: Vec<f64> =
        tip.iter().flat_map(|&v| [rest[3 * v], rest[3 * v + 1] + 0.1, rest[3 * v + 2]]).collect();
    let solve = |w: f64| {
        let kfs = vec![
            Keyframe::hard(0.0, rest.clone()),
            Keyframe::partial(0.5, tip.clone(), target.clone(), w),
            Keyframe::hard(1.0, rest.clone()),
        ];
        let anim = Animation::new(Arc::clone(&dec), kfs);
        let m = anim.solve().unwrap();
        let rep = m.report(&anim).unwrap();
        (m, rep)
    };
    let mut prev = f64::INFINITY;
    for w in [1e4, 1e8, 1e12, 1e16] {
        let (_, rep) = solve(w);
        let e = rep.keyframe_errors[0][1];
        // The coupled dense solve (d · n_s = 162 unknowns) is backward stable: ~1e-15.
        assert!(rep.soft_residuals[0] <= 1e-12, "residual {:e}", rep.soft_residuals[0]);
        assert!(e < prev, "weight {w}: {e:e} !< {prev:e}");
        prev = e;
        assert!(rep.keyframe_error <= 1e-12);
    }
    // The distance falls as O(H/w) (H ~ λ_max² h, the knot's energy Hessian): measured 7e-2,
    // 1.3e-3, 1.5e-7, 1.5e-11 for w = 1e4 … 1e16; bound 1e-8 of the lift 0.1 at w = 1e16.
    assert!(prev <= 1e-9, "tip off by {prev:e}");
    let (m, _) = solve(1e8);
    // The modes are coupled: the solved knot values are not the per-mode projections of any
    // single pose restricted to the tip, and many modes take part.
    let values = m.pieces()[0].knot_values();
    let active = (0..dec.dim()).filter(|&i| values[i * 3 + 1].abs() > 1e-6).count();
    assert!(active > 3, "only {active} modes move");
}

#[test]
fn compound_pieces_join_c1_and_c0() {
    // The jumping block's structure (Fig. 2.12) on the bar: clamped, free, clamped.
    let (mesh, clamped) = bar();
    let mm = bar_model(&mesh, [0.0, -9.81, 0.0]);
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let opts = PreprocessOptions::default();
    let fixed = Arc::new(
        preprocess(&model, &clamped_subspace(&clamped), &Space::Full, None, &opts, &NoProgress)
            .unwrap(),
    );
    let free = Arc::new(
        preprocess(
            &model,
            &Subspace::full(clamped.len(), 3).unwrap(),
            &Space::Full,
            None,
            &opts,
            &NoProgress,
        )
        .unwrap(),
    );
    // A free body: its six rigid motions are the kernel, decided by the spectral gap.
    assert_eq!(free.kernel().dim, 6);
    assert_eq!(fixed.kernel().dim, 0);
    let rest = mm.rest.clone();
    let squat = bend(&rest, -0.05, 0.0);
    let nv = clamped.len();
    let unclamped: Vec<usize> = (0..nv).filter(|&v| !clamped[v]).collect();
    let up = Velocity::Uniform { vector: vec![0.0, 1.0, 0.0], vertices: unclamped.clone() };
    let down = Velocity::Uniform { vector: vec![0.0, -1.0, 0.0], vertices: (0..nv).collect() };
    let anim = Animation {
        models: vec![fixed, free],
        pieces: vec![
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![
                    Keyframe::hard(0.0, rest.clone()),
                    Keyframe::hard(0.3, squat.clone()),
                    Keyframe::hard(0.6, rest.clone()).with_velocity(up),
                ],
                joint: Joint::Smooth,
            },
            Piece {
                model: 1,
                models: Vec::new(),
                keyframes: vec![Keyframe::hard(1.0, rest.clone()).with_velocity(down.clone())],
                joint: Joint::Smooth,
            },
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![Keyframe::hard(1.5, rest.clone())],
                joint: Joint::Smooth,
            },
        ],
        damping: Damping { alpha: 0.2, beta: 0.001 },
        stiffness_scale: 1.0,
        method: spacetime::Method::OnePoint,
    };
    let m = anim.solve().unwrap();
    let rep = m.report(&anim).unwrap();
    assert!(rep.keyframe_error <= 1e-12, "{:e}", rep.keyframe_error);
    let eps = 1e-7;
    let tip = (0..nv).find(|&v| rest[3 * v] == 1.0).unwrap();
    let base = (0..nv).find(|&v| clamped[v]).unwrap();
    // Joint 1 (t = 0.6): C¹ — both sides have the prescribed upward velocity at the tip
    // (1e-5: the velocity changes by |ẍ| ε ≲ 1e2 · 1e-7 over the offset).
    let (vl, vr) = (m.velocity(0.6 - eps).unwrap(), m.velocity(0.6 + eps).unwrap());
    assert!((vl[3 * tip + 1] - 1.0).abs() < 1e-5 && (vr[3 * tip + 1] - 1.0).abs() < 1e-5);
    // Joint 2 (t = 1.0): C⁰ — the free piece lands with the base moving down, the clamped
    // piece starts with the base at rest (the constraint removes it): the velocity jumps.
    let (vl, vr) = (m.velocity(1.0 - eps).unwrap(), m.velocity(1.0 + eps).unwrap());
    assert!((vl[3 * base + 1] + 1.0).abs() < 1e-5, "{}", vl[3 * base + 1]);
    assert_eq!(vr[3 * base + 1], 0.0);
    // Positions are continuous at both joints.
    for t in [0.6, 1.0] {
        let (a, b) = (m.frame(t - eps).unwrap(), m.frame(t + eps).unwrap());
        assert!(max_abs_diff(&a, &b) < 1e-5);
    }
    // A C⁰ joint by request: a different start velocity.
    let mut jump = anim.clone();
    jump.pieces[1].joint = Joint::Jump(Velocity::Field(vec![0.0; rest.len()]));
    let mj = jump.solve().unwrap();
    let v = mj.velocity(0.6 + eps).unwrap();
    assert!(v[3 * tip + 1].abs() < 1e-5);
}

#[test]
fn typed_errors_name_the_problem() {
    let (dec, rest, clamped) = clamped_bar([0.0; 3]);
    let base = Animation::new(
        Arc::clone(&dec),
        vec![Keyframe::hard(0.0, rest.clone()), Keyframe::hard(1.0, rest.clone())],
    );
    let mut a = base.clone();
    a.pieces[0].keyframes[1].time = 0.0;
    assert!(matches!(a.solve(), Err(Error::DuplicateTime { piece: 0, first: 0, second: 1, .. })));
    let mut a = base.clone();
    a.pieces[0].keyframes[1] =
        Keyframe { weight: None, ..Keyframe::partial(1.0, vec![1], vec![0.0; 3], 1.0) };
    assert!(matches!(a.solve(), Err(Error::PartialKeyframe { piece: 0, keyframe: 1, .. })));
    let mut a = base.clone();
    a.pieces[0].keyframes[1] = Keyframe::partial(1.0, vec![9999], vec![0.0; 3], 1.0);
    assert!(matches!(a.solve(), Err(Error::VertexOutOfRange { vertex: 9999, .. })));
    let mut a = base.clone();
    a.pieces[0].keyframes[0].pose = spacetime::Pose::Full(vec![0.0; 5]);
    assert!(matches!(a.solve(), Err(Error::Shape { .. })));
    let mut a = base.clone();
    a.damping.alpha = -1.0;
    assert!(matches!(a.solve(), Err(Error::InvalidParameter { .. })));
    let mut a = base.clone();
    a.pieces[0].keyframes.pop();
    assert!(matches!(a.solve(), Err(Error::TooFewKeyframes { piece: 0, got: 1, needed: 2 })));
    let m = base.solve().unwrap();
    assert!(matches!(m.frame(1.5), Err(Error::TimeOutOfRange { .. })));
    assert!(matches!(m.frame(f64::NAN), Err(Error::TimeOutOfRange { .. })));
    // Dense limit of the full space.
    let (mesh, _) = bar();
    let mm = bar_model(&mesh, [0.0; 3]);
    let model = LinearisedModel::from_mesh_model(&mm, None).unwrap();
    let opts = PreprocessOptions { full_max_dim: 10, ..Default::default() };
    let sub = clamped_subspace(&clamped);
    assert!(matches!(
        preprocess(&model, &sub, &Space::Full, None, &opts, &NoProgress),
        Err(Error::FullSpaceTooLarge { dim: 162, limit: 10 })
    ));
    // A reduced space from a pose that moves a clamped vertex.
    let mut bad = rest.clone();
    let v = clamped.iter().position(|c| *c).unwrap();
    bad[3 * v] += 0.01;
    let pm = spacetime::StvkPoseModes {
        mesh: &mesh,
        params: STVK,
        options: dynamics::linear::LinearOptions::default(),
    };
    let spec = spacetime::ReducedSpec::new(vec![rest.clone(), bad], 2);
    let r = preprocess(
        &model,
        &sub,
        &Space::Reduced(spec),
        Some(&pm),
        &PreprocessOptions::default(),
        &NoProgress,
    );
    assert!(matches!(r, Err(Error::PoseOffConstraints { pose: 1, vertex, .. }) if vertex == v));
}

#[test]
fn soft_keyframe_with_acceleration_ends_is_the_minimiser_of_the_total_energy() {
    // As `soft_keyframe_is_the_minimiser_of_the_total_energy`, with accelerations at both ends
    // (the gradient then has the end terms f(t_m)u'(t_m) − f(t_1)u'(t_1) of the variations,
    // docs/spacetime.md §4), and a soft first keyframe too (the end formula of a soft knot).
    let (dec, rest, _) = clamped_bar([0.0, -9.81, 0.0]);
    let mid = bend(&rest, 0.2, 0.1);
    let start = bend(&rest, 0.03, 0.0);
    let w = 30.0;
    let up: Vec<f64> = rest.iter().map(|x| 0.5 * x * x).collect();
    let kfs = vec![
        Keyframe::soft(0.0, start.clone(), w).with_acceleration(Acceleration::Field(up.clone())),
        Keyframe::soft(0.45, mid.clone(), w),
        Keyframe::hard(1.0, bend(&rest, -0.1, 0.0)).with_acceleration(Acceleration::Uniform {
            vector: vec![0.0, -2.0, 0.0],
            vertices: vec![3, 40],
        }),
    ];
    let mut a = Animation::new(Arc::clone(&dec), kfs);
    a.damping = Damping { alpha: 0.1, beta: 0.0005 };
    let total = |anim: &Animation| {
        let m = anim.solve().unwrap();
        let rep = m.report(anim).unwrap();
        let mut e = rep.energy_f2;
        for (t, target) in [(0.0, &start), (0.45, &mid)] {
            let x = m.frame(t).unwrap();
            let dx: Vec<f64> = x.iter().zip(target).map(|(a, b)| a - b).collect();
            let mdx = dec.velocity_coordinates(&dx).unwrap();
            e += w * mdx.iter().map(|v| v * v).sum::<f64>();
        }
        e
    };
    let base = total(&a);
    let m = a.solve().unwrap();
    assert!(m.pieces()[0].soft_residual() < 1e-10);
    let knot = m.pieces()[0].knot_values().to_vec();
    let mk = 3usize; // knots per mode
    for (slot, t) in [(0usize, 0.0), (1, 0.45)] {
        for i in [0usize, 1, 5] {
            for h in [1e-4, -1e-4] {
                // Replace a soft keyframe by a hard one at the solved value + h along mode i.
                let mut omega: Vec<f64> = (0..dec.dim()).map(|j| knot[j * mk + slot]).collect();
                omega[i] += h;
                let mut b = a.clone();
                let kf = &mut b.pieces[0].keyframes[slot];
                *kf = Keyframe {
                    weight: None,
                    pose: spacetime::Pose::Full(dec.state(&omega).unwrap()),
                    time: t,
                    ..kf.clone()
                };
                let e = total(&b);
                // A quadratic minimum: e − base = O(h²) ≥ 0 up to rounding of the energies.
                assert!(e >= base - 1e-9 * base.abs(), "knot {slot} mode {i}, h {h}: {e} < {base}");
            }
        }
    }
}

#[test]
fn acceleration_end_conditions_hold_and_a_smooth_joint_after_one_is_c1() {
    let (dec, rest, clamped) = clamped_bar([0.0, -9.81, 0.0]);
    let nv = clamped.len();
    let free: Vec<usize> = (0..nv).filter(|&v| !clamped[v]).collect();
    let acc = Acceleration::Uniform { vector: vec![0.0, 3.0, 0.0], vertices: free.clone() };
    let anim = Animation {
        models: vec![Arc::clone(&dec)],
        pieces: vec![
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![
                    Keyframe::hard(0.0, rest.clone()),
                    Keyframe::hard(0.5, bend(&rest, 0.1, 0.0)).with_acceleration(acc.clone()),
                ],
                joint: Joint::Smooth,
            },
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![Keyframe::hard(1.0, rest.clone())],
                joint: Joint::Smooth,
            },
        ],
        damping: Damping { alpha: 0.2, beta: 0.001 },
        stiffness_scale: 1.0,
        method: spacetime::Method::OnePoint,
    };
    let m = anim.solve().unwrap();
    let rep = m.report(&anim).unwrap();
    assert!(rep.keyframe_error <= 1e-12, "{:e}", rep.keyframe_error);
    // The end condition of piece 0: ω̈(0.5) = ΦᵀM a for every mode (wiggly's end row, exact up
    // to rounding of the Hermite evaluation: 1e-9 relative to |ω̈| ≲ 10).
    let want = dec
        .velocity_coordinates(&{
            let mut a = vec![0.0; rest.len()];
            for &v in &free {
                a[3 * v + 1] = 3.0;
            }
            a
        })
        .unwrap();
    let p0 = &m.pieces()[0];
    let run = p0.runs().last().unwrap();
    for (i, w) in want.iter().enumerate() {
        let s = run.splines().spline(i).unwrap();
        let got = s.eval(0.5).unwrap().acceleration;
        assert!((got - w).abs() <= 1e-9 * (1.0 + w.abs()), "mode {i}: {got} vs {w}");
    }
    // Smooth joint after an acceleration end: piece 1 starts with the velocity piece 0 reached
    // (same model: equal mode velocities to rounding of Φᵀ M Φ ω̇ = ω̇, 1e-12 relative).
    let p1 = &m.pieces()[1];
    let mut vmax = 0.0f64;
    for i in 0..dec.dim() {
        let v0 = run.splines().spline(i).unwrap().eval(0.5).unwrap().velocity;
        let v1 = p1.runs()[0].splines().spline(i).unwrap().eval(0.5).unwrap().velocity;
        vmax = vmax.max(v0.abs());
        assert!((v0 - v1).abs() <= 1e-12 * (1.0 + v0.abs()), "mode {i}: {v0} vs {v1}");
    }
    assert!(vmax > 1e-3, "the joint is not at rest");
    // A jump joint keeps its own velocity instead.
    let mut jump = anim.clone();
    jump.pieces[1].joint = Joint::Jump(Velocity::Field(vec![0.0; rest.len()]));
    let mj = jump.solve().unwrap();
    let v = mj.pieces()[1].runs()[0].splines().spline(0).unwrap().eval(0.5).unwrap().velocity;
    // Evaluated at the knot: rounding of the Hermite basis (1e-17 measured).
    assert!(v.abs() <= 1e-12, "{v}");
}

#[test]
fn misplaced_accelerations_are_typed_errors() {
    let (dec, rest, _) = clamped_bar([0.0; 3]);
    let acc = Acceleration::Field(vec![0.0; rest.len()]);
    let three = vec![
        Keyframe::hard(0.0, rest.clone()),
        Keyframe::hard(0.5, bend(&rest, 0.1, 0.0)),
        Keyframe::hard(1.0, rest.clone()),
    ];
    // Interior keyframe (keyframes are sorted by time: index 2 at t = 0.5 is interior).
    let mut kfs = three.clone();
    kfs.swap(1, 2);
    kfs[2] = kfs[2].clone().with_acceleration(acc.clone());
    let r = Animation::new(Arc::clone(&dec), kfs).solve();
    assert!(matches!(r, Err(Error::EndCondition { piece: 0, keyframe: 2, .. })), "{r:?}");
    // Velocity and acceleration on one end.
    let mut kfs = three.clone();
    kfs[0] = kfs[0]
        .clone()
        .with_velocity(Velocity::Field(vec![0.0; rest.len()]))
        .with_acceleration(acc.clone());
    let r = Animation::new(Arc::clone(&dec), kfs).solve();
    assert!(matches!(r, Err(Error::EndCondition { piece: 0, keyframe: 0, .. })), "{r:?}");
    // The first keyframe of a later piece follows the joint: it is interior.
    let anim = Animation {
        models: vec![Arc::clone(&dec)],
        pieces: vec![
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: three[..2].to_vec(),
                joint: Joint::Smooth,
            },
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![
                    Keyframe::hard(0.8, rest.clone()).with_acceleration(acc.clone()),
                    Keyframe::hard(1.0, rest.clone()),
                ],
                joint: Joint::Smooth,
            },
        ],
        damping: Damping::default(),
        stiffness_scale: 1.0,
        method: spacetime::Method::OnePoint,
    };
    let r = anim.solve();
    assert!(matches!(r, Err(Error::EndCondition { piece: 1, keyframe: 0, .. })), "{r:?}");
    // A wrong length names the acceleration.
    let mut kfs = three;
    kfs[2] = kfs[2].clone().with_acceleration(Acceleration::Field(vec![0.0; 5]));
    match Animation::new(dec, kfs).solve() {
        Err(Error::Shape { what, .. }) => assert!(what.contains("acceleration"), "{what}"),
        r => panic!("{r:?}"),
    }
}

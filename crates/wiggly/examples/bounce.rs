//! A bouncing mode: one wiggly spline through a few keyframes, solved three ways.
//!
//! Input: none. A lightly damped mode (λ = 40, Rayleigh α = 0.2, β = 0.01, so δ = 0.3) under a
//! constant force g = −20 (rest position −g/λ = 0.5), keyframes "up, down, up, settle" at
//! t = 0, 0.6, 1.2, 1.7, 2.5.
//!
//! Output (stdout): the cases and regimes, a CSV table `t,value,velocity,acceleration,force` of
//! 26 frames of the velocity-boundary spline, and the energies `E_f2, E_L2, E_v, E_a` of
//! (1) interpolation with zero end velocities (eq. 2.33), (2) the energy-minimising spline with
//! a soft velocity constraint (eq. 2.31–2.32), and (3) the looping (periodic) spline.
//!
//! Run: `cargo run -p wiggly --example bounce`

use wiggly::{
    EndCondition, EnergySpec, ModeParams, Order, Regularization, SoftConstraint, WigglyProblem,
};

fn main() -> Result<(), wiggly::Error> {
    let params = ModeParams::from_rayleigh(40.0, 0.2, 0.01, -20.0)?;
    let knots = [0.0, 0.6, 1.2, 1.7, 2.5];
    let values = [0.0, 1.0, 0.2, 0.8, 0.5];
    let problem = WigglyProblem::new(params, &knots, &values)?;

    let bc = problem.solve_bc(EndCondition::Velocity(0.0), EndCondition::Velocity(0.0))?;
    println!("# case: {}, rest position {:.3}", params.case(), params.rest_position());
    println!("# regimes: {:?}", bc.segment_regimes());
    println!("t,value,velocity,acceleration,force");
    for s in bc.sample(26) {
        println!(
            "{:.3},{:.6},{:.6},{:.6},{:.6}",
            s.t, s.value, s.velocity, s.acceleration, s.force
        );
    }

    let spec = EnergySpec {
        regularization: Regularization { l2: 0.01, ..Default::default() },
        soft: vec![SoftConstraint { time: 2.1, target: 0.0, weight: 5.0, order: Order::Velocity }],
        ..Default::default()
    };
    let energy = problem.solve_energy(&spec)?;

    let mut looping = values;
    looping[4] = values[0];
    let periodic = WigglyProblem::new(params, &knots, &looping)?.solve_periodic()?;

    for (name, s) in [("velocity ends", &bc), ("energy form", &energy), ("periodic", &periodic)] {
        let e = s.energy();
        println!(
            "# {name}: E_f2 = {:.5}, E_L2 = {:.5}, E_v = {:.5}, E_a = {:.5}; end velocities {:.4}, {:.4}",
            e.f2,
            e.l2,
            e.velocity,
            e.acceleration,
            s.knot_velocities()[0],
            s.knot_velocities()[knots.len() - 1]
        );
    }
    Ok(())
}

//! `modal wiggly`: one wiggly spline (thesis §2.4–2.5) through keyframes, solved by the `wiggly`
//! crate with end conditions, as a loop, or as the energy minimiser with soft constraints;
//! printed as CSV or JSON, optionally drawn as an SVG plot.

use crate::error::{CliError, Result};
use crate::output::{WigglyOutput, WigglyParams};
use crate::plot::{Plot, Tangent, label};
use ::wiggly::{
    EndCondition, EnergySpec, ModeParams, Order, Regularization, Sample, SoftConstraint, Spline,
    WigglyProblem,
};
use clap::ArgGroup;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `modal wiggly`.
///
/// Exactly one mode: end conditions (one of `--v0`/`--a0` and one of `--v1`/`--a1`),
/// `--periodic` or `--energy`. Damping is `--delta` or the Rayleigh pair `--alpha --beta`.
#[derive(Debug, clap::Args)]
#[command(group(ArgGroup::new("damping").required(true).args(["delta", "alpha"])))]
#[command(group(ArgGroup::new("mode").required(true).args(["v0", "a0", "periodic", "energy"])))]
#[command(group(ArgGroup::new("start").args(["v0", "a0"])))]
#[command(group(ArgGroup::new("end").args(["v1", "a1"])))]
#[command(group(ArgGroup::new("energy-form").args(["energy"])))]
pub struct WigglyArgs {
    /// Stiffness eigenvalue λ of the mode (ω₀ = √λ rad/s when λ > 0).
    #[arg(long, allow_hyphen_values = true)]
    pub lambda: f64,
    /// Damping δ (the equation is ω̈ + 2δω̇ + λω + g = f).
    #[arg(long, allow_hyphen_values = true)]
    pub delta: Option<f64>,
    /// Rayleigh mass coefficient α ≥ 0: δ = ½(α + βλ) (needs --beta).
    #[arg(long, allow_hyphen_values = true, requires = "beta")]
    pub alpha: Option<f64>,
    /// Rayleigh stiffness coefficient β ≥ 0 (needs --alpha).
    #[arg(long, allow_hyphen_values = true, requires = "alpha")]
    pub beta: Option<f64>,
    /// Constant force g of the mode (rest position −g/λ), e.g. its share of gravity.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub g: f64,
    /// Keyframe times t1 < … < tm, comma separated (m ≥ 2).
    #[arg(long, required = true, value_delimiter = ',', allow_hyphen_values = true)]
    pub times: Vec<f64>,
    /// Keyframe values, comma separated, one per time.
    #[arg(long, required = true, value_delimiter = ',', allow_hyphen_values = true)]
    pub values: Vec<f64>,
    /// Velocity ω'(t1) at the start (needs --v1 or --a1).
    #[arg(long, allow_hyphen_values = true, requires = "end")]
    pub v0: Option<f64>,
    /// Velocity ω'(tm) at the end (needs --v0 or --a0).
    #[arg(long, allow_hyphen_values = true, requires = "start")]
    pub v1: Option<f64>,
    /// Acceleration ω''(t1) at the start (needs --v1 or --a1).
    #[arg(long, allow_hyphen_values = true, requires = "end")]
    pub a0: Option<f64>,
    /// Acceleration ω''(tm) at the end (needs --v0 or --a0).
    #[arg(long, allow_hyphen_values = true, requires = "start")]
    pub a1: Option<f64>,
    /// Looping spline: C² closure between tm and t1 (needs equal first and last values).
    #[arg(long)]
    pub periodic: bool,
    /// Minimise E_f2 + w_l2·E_L2 + w_v·E_v + w_a·E_a + soft terms (natural end conditions).
    #[arg(long)]
    pub energy: bool,
    /// Weight of E_L2 = ∫ω² in the energy form (≥ 0).
    #[arg(
        long = "w-l2",
        allow_hyphen_values = true,
        default_value_t = 0.0,
        requires = "energy-form"
    )]
    pub w_l2: f64,
    /// Weight of E_v = ∫ω'² in the energy form (≥ 0).
    #[arg(
        long = "w-v",
        allow_hyphen_values = true,
        default_value_t = 0.0,
        requires = "energy-form"
    )]
    pub w_v: f64,
    /// Weight of E_a = ∫ω''² in the energy form (≥ 0).
    #[arg(
        long = "w-a",
        allow_hyphen_values = true,
        default_value_t = 0.0,
        requires = "energy-form"
    )]
    pub w_a: f64,
    /// Soft constraints `t:value:weight[:order]`, comma separated (order position, velocity or
    /// acceleration; default position): adds weight·(ω^(order)(t) − value)², t in [t1, tm].
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_parser = parse_soft,
        requires = "energy-form"
    )]
    pub soft: Vec<SoftConstraint>,
    /// Number of uniform samples on [t1, tm], both ends included.
    #[arg(long, default_value_t = 101, value_parser = clap::value_parser!(u32).range(2..=10_000_000))]
    pub samples: u32,
    /// Print JSON (mode, params, times, values, case, regime, energy, objective, knots, samples).
    #[arg(long)]
    pub json: bool,
    /// Write an SVG plot: the spline, keyframes, boundary tangents and f² (light grey).
    #[arg(long, value_name = "OUT.svg")]
    pub plot: Option<PathBuf>,
}

/// Parses one soft constraint `t:value:weight[:order]`.
fn parse_soft(s: &str) -> std::result::Result<SoftConstraint, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if !(3..=4).contains(&parts.len()) {
        return Err(format!("`{s}`: expected t:value:weight or t:value:weight:order"));
    }
    let num = |i: usize, what: &str| {
        parts[i].trim().parse::<f64>().map_err(|e| format!("`{s}`: {what} `{}`: {e}", parts[i]))
    };
    let order = match parts.get(3).map(|o| o.trim()) {
        None | Some("position") => Order::Position,
        Some("velocity") => Order::Velocity,
        Some("acceleration") => Order::Acceleration,
        Some(o) => {
            return Err(format!(
                "`{s}`: order `{o}` is not one of position, velocity, acceleration"
            ));
        }
    };
    Ok(SoftConstraint {
        time: num(0, "time")?,
        target: num(1, "value")?,
        weight: num(2, "weight")?,
        order,
    })
}

/// Which solve the flags ask for.
enum Mode {
    Ends(EndCondition, EndCondition),
    Periodic,
    Energy(EnergySpec),
}

impl Mode {
    fn from_args(args: &WigglyArgs) -> Result<Mode> {
        if args.periodic {
            return Ok(Mode::Periodic);
        }
        if args.energy {
            return Ok(Mode::Energy(EnergySpec {
                regularization: Regularization {
                    l2: args.w_l2,
                    velocity: args.w_v,
                    acceleration: args.w_a,
                },
                soft: args.soft.clone(),
                start: None,
                end: None,
            }));
        }
        // clap's groups guarantee one start and one end condition here.
        let start = match (args.v0, args.a0) {
            (Some(v), None) => EndCondition::Velocity(v),
            (None, Some(a)) => EndCondition::Acceleration(a),
            _ => return Err(CliError::Usage("give one of --v0 and --a0".into())),
        };
        let end = match (args.v1, args.a1) {
            (Some(v), None) => EndCondition::Velocity(v),
            (None, Some(a)) => EndCondition::Acceleration(a),
            _ => return Err(CliError::Usage("give one of --v1 and --a1".into())),
        };
        Ok(Mode::Ends(start, end))
    }

    fn name(&self) -> &'static str {
        match self {
            Mode::Ends(EndCondition::Velocity(_), EndCondition::Velocity(_)) => "velocity",
            Mode::Ends(EndCondition::Acceleration(_), EndCondition::Acceleration(_)) => {
                "acceleration"
            }
            Mode::Ends(..) => "mixed",
            Mode::Periodic => "periodic",
            Mode::Energy(_) => "energy",
        }
    }
}

/// The mode parameters from `--lambda`, `--delta` or `--alpha`/`--beta`, and `--g`.
fn params(args: &WigglyArgs) -> Result<ModeParams> {
    Ok(match (args.delta, args.alpha, args.beta) {
        (Some(d), None, None) => ModeParams::new(args.lambda, d, args.g)?,
        (None, Some(a), Some(b)) => ModeParams::from_rayleigh(args.lambda, a, b, args.g)?,
        _ => return Err(CliError::Usage("give --delta, or --alpha and --beta".into())),
    })
}

/// Samples drawn in the plot: at least this many, so the curve is smooth.
const PLOT_SAMPLES: usize = 600;

/// Run `modal wiggly`.
pub fn run(args: &WigglyArgs) -> Result<()> {
    let mode = Mode::from_args(args)?;
    let p = params(args)?;
    let problem = WigglyProblem::new(p, &args.times, &args.values)?;
    let spline = match &mode {
        Mode::Ends(start, end) => problem.solve_bc(*start, *end)?,
        Mode::Periodic => problem.solve_periodic()?,
        Mode::Energy(spec) => problem.solve_energy(spec)?,
    };
    let samples = spline.sample(args.samples as usize);
    let knots = spline.sample_at(&args.times)?;
    if let Some(path) = &args.plot {
        let dense = if samples.len() >= PLOT_SAMPLES {
            samples.clone()
        } else {
            spline.sample(PLOT_SAMPLES)
        };
        let m = args.times.len();
        let vel = spline.knot_velocities();
        let soft_points: Vec<(f64, f64)> = args
            .soft
            .iter()
            .filter(|c| c.order == Order::Position)
            .map(|c| (c.time, c.target))
            .collect();
        let plot = Plot {
            title: format!(
                "wiggly spline ({}): λ = {}, δ = {}, g = {}, E_f2 = {}",
                mode.name(),
                label(p.lambda),
                label(p.delta),
                label(p.g),
                label(spline.energy().f2)
            ),
            t: dense.iter().map(|s| s.t).collect(),
            value: dense.iter().map(|s| s.value).collect(),
            force_sq: dense.iter().map(|s| s.force * s.force).collect(),
            keyframes: args.times.iter().copied().zip(args.values.iter().copied()).collect(),
            soft: soft_points,
            tangents: vec![
                Tangent { t: args.times[0], value: args.values[0], slope: vel[0] },
                Tangent { t: args.times[m - 1], value: args.values[m - 1], slope: vel[m - 1] },
            ],
        };
        mesh_core::io::write_atomic(path, plot.to_svg().as_bytes())?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        let report = WigglyOutput {
            mode: mode.name(),
            params: WigglyParams {
                lambda: p.lambda,
                delta: p.delta,
                g: p.g,
                rest_position: p.rest_position() + 0.0, // no -0
            },
            times: args.times.clone(),
            values: args.values.clone(),
            case: spline.segment_cases(),
            regime: spline.segment_regimes(),
            energy: spline.energy(),
            objective: match &mode {
                Mode::Energy(spec) => Some(spline.objective(spec)?),
                _ => None,
            },
            knots,
            samples,
        };
        serde_json::to_writer(&mut out, &report).map_err(CliError::Json)?;
        writeln!(out).map_err(CliError::Stdout)?;
    } else {
        write_table(&mut out, &mode, &p, &spline, &samples).map_err(CliError::Stdout)?;
    }
    out.flush().map_err(CliError::Stdout)
}

/// The human-readable output: `#` comment lines, then CSV.
fn write_table(
    out: &mut impl Write,
    mode: &Mode,
    p: &ModeParams,
    spline: &Spline,
    samples: &[Sample],
) -> std::io::Result<()> {
    let e = spline.energy();
    writeln!(
        out,
        "# {} spline: lambda = {}, delta = {}, g = {}, rest position {}, case {}",
        mode.name(),
        p.lambda,
        p.delta,
        p.g,
        p.rest_position(),
        p.case()
    )?;
    let regimes: Vec<String> = spline.segment_regimes().iter().map(|r| r.to_string()).collect();
    writeln!(out, "# regimes: {}", regimes.join(", "))?;
    writeln!(
        out,
        "# energy: E_f2 = {:e}, E_L2 = {:e}, E_v = {:e}, E_a = {:e}",
        e.f2, e.l2, e.velocity, e.acceleration
    )?;
    writeln!(out, "t,value,velocity,acceleration,force")?;
    for s in samples {
        writeln!(out, "{},{},{},{},{}", s.t, s.value, s.velocity, s.acceleration, s.force)?;
    }
    Ok(())
}

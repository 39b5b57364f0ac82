//! `sdem simulate robot.toml`: integrates the robot's motion and writes a CSV trajectory
//! (and optionally an SVG plot).
//!
//! The CSV has a header `t, q_<joint>…, qd_<joint>…, tau_<joint>…, kinetic, potential,
//! energy, residual` and one row per output step. Closed chains are solved by
//! augmentation (default) or reduction and projected back onto their loop-closure
//! equations after every step. The dynamics are evaluated by the code generator's
//! optimised programs in process, compiled to native code by the JIT (`--engine
//! compiled`, the default) or run by the IR interpreter (`--engine interp`), or by the
//! numeric reference (`--engine oracle`). Files are written atomically (a temporary file beside the
//! target, then renamed). Errors print a message on stderr and exit with status 1.

mod plot;

use crate::commands::failure::Failure;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use sdem_dynamics::Robot;
use sdem_num::constrained::reduce::{analyse, Basis};
use sdem_num::constrained::Baumgarte;
use sdem_num::integrate::dopri5::Tolerances;
use sdem_num::simulate::{
    simulate_with_progress, LoopMethod, Method, Settings, Torque, TorqueTable, Trajectory,
};
use sdem_num::{DynamicsModel, OracleModel};

use super::progress::ProgressLine;
use sdem_cli::compiled::CompiledModel;
use sdem_cli::engine::Engine;
use sdem_codegen::OptLevel;

/// Integration methods.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MethodArg {
    /// Classical Runge–Kutta, order 4, fixed step.
    Rk4,
    /// Dormand–Prince 5(4), adaptive with error control; output every --dt.
    Dopri5,
    /// Backward Euler with Newton iterations (stiff problems), order 1.
    Implicit,
    /// Semi-implicit (symplectic) Euler, order 1.
    Euler,
}

/// What evaluates the dynamics.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum EngineArg {
    /// The code generator's optimised programs (the arithmetic of `sdem build`'s
    /// output), compiled in process to native code by the JIT (the interpreter
    /// where the JIT has no backend for this machine).
    #[value(alias = "jit")]
    Compiled,
    /// The same programs through the IR interpreter, node by node (the reference).
    Interp,
    /// The numeric reference (spatial-algebra RNEA/CRBA); needs no derivation.
    Oracle,
}

/// Closed-chain solvers.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum LoopsArg {
    /// Lagrange multipliers.
    Augment,
    /// Reduction to independent coordinates (SVD).
    Reduce,
}

/// Arguments of `sdem simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// The robot description (robot.toml or URDF).
    pub path: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
    /// Simulated time, s.
    #[arg(long, default_value_t = 5.0)]
    pub duration: f64,
    /// Step (fixed-step methods) and output interval, s.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// Initial positions, comma-separated, one per coordinate (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q0: Option<Vec<f64>>,
    /// Initial velocities, comma-separated (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qd0: Option<Vec<f64>>,
    /// Joint torques: `zero`, `gravity` (gravity compensation) or a CSV file of rows
    /// `t, τ_0, …` (linearly interpolated).
    #[arg(long, default_value = "zero")]
    pub torque: String,
    /// Integration method.
    #[arg(long, value_enum, default_value = "rk4")]
    pub method: MethodArg,
    /// Relative and absolute tolerance of dopri5.
    #[arg(long, default_value_t = 1e-9)]
    pub tol: f64,
    /// What evaluates the dynamics.
    #[arg(long, value_enum, default_value = "compiled")]
    pub engine: EngineArg,
    /// Include the joint friction of the description in the dynamics (default: the
    /// rigid-body equations, friction left out).
    #[arg(long)]
    pub friction: bool,
    /// How closed chains are solved.
    #[arg(long, value_enum, default_value = "augment")]
    pub loops: LoopsArg,
    /// Independent joints of the reduction, comma-separated (default: the actuated joints
    /// when their number equals the mobility, else an SVD null-space basis).
    #[arg(long, value_delimiter = ',')]
    pub independent: Option<Vec<String>>,
    /// Baumgarte gains `alpha,beta` (1/s) for closed chains.
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [10.0, 10.0])]
    pub baumgarte: Vec<f64>,
    /// Do not project closed chains back onto their constraints after each step.
    #[arg(long)]
    pub no_projection: bool,
    /// Where to write the CSV trajectory.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write an SVG plot here.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: &Args) -> ExitCode {
    match execute(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}

fn vector(
    what: &str,
    given: &Option<Vec<f64>>,
    n: usize,
    names: &[String],
) -> Result<Vec<f64>, String> {
    match given {
        None => Ok(vec![0.0; n]),
        Some(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v.clone()),
        Some(v) if v.len() == n => Err(format!("--{what} holds a non-finite number")),
        Some(v) => Err(format!(
            "--{what} has {} values, but the robot has {n} coordinates ({})",
            v.len(),
            names.join(", ")
        )),
    }
}

fn execute(args: &Args) -> Result<(), Failure> {
    let robot = super::load_robot(&args.path, &args.load)?;
    let mut model: Box<dyn DynamicsModel> = match args.engine {
        EngineArg::Compiled | EngineArg::Interp => {
            let engine = match args.engine {
                EngineArg::Interp => Engine::Interp,
                _ => Engine::Jit,
            };
            Box::new(
                CompiledModel::with_engine(
                    &robot,
                    &sdem_codegen::Options {
                        level: OptLevel::O2,
                        friction: args.friction,
                        ..sdem_codegen::Options::default()
                    },
                    engine,
                )
                .map_err(|e| format!("compiling the dynamics: {e}"))?,
            )
        }
        EngineArg::Oracle => Box::new(OracleModel::with_friction(&robot, args.friction)?),
    };
    let model = model.as_mut();
    let n = model.dof();
    let names: Vec<String> = (0..n)
        .map(|i| model.coordinate_name(i).to_string())
        .collect();
    let q0 = vector("q0", &args.q0, n, &names)?;
    let qd0 = vector("qd0", &args.qd0, n, &names)?;
    let torque = match args.torque.as_str() {
        "zero" => Torque::Zero,
        "gravity" => Torque::Gravity,
        file => {
            let text = std::fs::read_to_string(file)
                .map_err(|e| format!("cannot read torque file `{file}`: {e}"))?;
            Torque::Table(TorqueTable::from_csv(&text, n).map_err(|e| format!("`{file}`: {e}"))?)
        }
    };
    let method = match args.method {
        MethodArg::Rk4 => Method::Rk4,
        MethodArg::Dopri5 => Method::Dopri5,
        MethodArg::Implicit => Method::Implicit,
        MethodArg::Euler => Method::Euler,
    };
    let valid_dt = args.dt > 0.0 && args.dt.is_finite();
    let valid_duration = args.duration >= 0.0 && args.duration.is_finite();
    if !valid_dt || !valid_duration {
        return Err("--dt must be positive and --duration non-negative".into());
    }
    if args.tol.is_nan() || args.tol <= 0.0 {
        return Err("--tol must be positive".into());
    }
    let loops = match args.loops {
        LoopsArg::Augment => LoopMethod::Augmentation,
        LoopsArg::Reduce => {
            LoopMethod::Reduction(reduction_basis(args, &robot, model, &q0, &names)?)
        }
    };
    let settings = Settings {
        method,
        duration: args.duration,
        dt: args.dt,
        tolerances: Tolerances {
            rtol: args.tol,
            atol: args.tol,
            ..Tolerances::default()
        },
        loops,
        baumgarte: Baumgarte {
            alpha: args.baumgarte[0],
            beta: args.baumgarte[1],
        },
        project: !args.no_projection,
    };
    let start = Instant::now();
    let mut line = ProgressLine::on_terminal();
    let trajectory = simulate_with_progress(model, &q0, &qd0, &torque, &settings, &mut |t| {
        line.show(
            "simulating",
            t,
            settings.duration,
            &format!("t = {t:.3} / {} s", settings.duration),
        )
    });
    line.finish();
    let trajectory = trajectory.map_err(|e| failure(&e, &robot, args))?;
    let elapsed = start.elapsed().as_secs_f64();
    if trajectory.initial_correction > 1e-6 {
        eprintln!(
            "warning: q0 did not satisfy the loop closures; projected it (largest change {:.3e})",
            trajectory.initial_correction
        );
    }
    let mut csv = Vec::new();
    trajectory.write_csv(&mut csv)?;
    write_atomically(&args.out, &csv)
        .map_err(|e| format!("cannot write `{}`: {e}", args.out.display()))?;
    if let Some(path) = &args.plot {
        write_atomically(path, plot::svg(&trajectory).as_bytes())
            .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    }
    print!("{}", summary(&robot, &trajectory, args, elapsed));
    Ok(())
}

/// The message of a failed simulation: the error, and for a state that became
/// non-finite what is likely and what to try.
fn failure(e: &sdem_num::SolverError, robot: &Robot, args: &Args) -> String {
    let mut message = e.to_string();
    if !matches!(e, sdem_num::SolverError::NonFinite(_)) {
        return message;
    }
    let mut likely = Vec::new();
    if args.friction && !robot.friction_joints().is_empty() {
        likely.push(
            "stiffness from the joint friction (Coulomb friction at rest on light links, or \
             large damping): try without --friction",
        );
    }
    likely.push(
        "a singular or badly conditioned mass matrix (a joint that moves only massless \
         links; `sdem check` lists them)",
    );
    message.push_str("; likely: ");
    message.push_str(&likely.join("; or "));
    let implicit = if matches!(args.method, MethodArg::Implicit) {
        ""
    } else {
        "--method implicit, or "
    };
    message.push_str(&format!(". Try {implicit}a smaller --dt (now {})", args.dt));
    message
}

/// The independent coordinates of the reduction.
fn reduction_basis(
    args: &Args,
    robot: &Robot,
    model: &mut dyn DynamicsModel,
    q0: &[f64],
    names: &[String],
) -> Result<Basis, Failure> {
    if let Some(chosen) = &args.independent {
        let mut indices = Vec::new();
        for name in chosen {
            let Some(i) = names.iter().position(|n| n == name) else {
                return Err(format!(
                    "--independent: no coordinate named `{name}` (coordinates: {})",
                    names.join(", ")
                )
                .into());
            };
            indices.push(i);
        }
        return Ok(Basis::Joints(indices));
    }
    let mobility = analyse(model, q0)?.mobility;
    let actuated = sdem_num::constrained::inverse::ClosedChainInverse::actuated_coordinates(robot);
    Ok(if actuated.len() == mobility && mobility > 0 {
        Basis::Joints(actuated)
    } else {
        Basis::NullSpace
    })
}

fn summary(robot: &Robot, trajectory: &Trajectory, args: &Args, elapsed: f64) -> String {
    let first = &trajectory.samples[0];
    let last = trajectory.samples.last().unwrap_or(first);
    let e0 = first.energy();
    let drift = trajectory
        .samples
        .iter()
        .map(|s| (s.energy() - e0).abs())
        .fold(0.0, f64::max);
    let residual = trajectory
        .samples
        .iter()
        .map(|s| s.residual)
        .fold(0.0, f64::max);
    let mut text = format!(
        "simulated {} s of `{}` ({} coordinates) with {:?}: {} samples, {} evaluations, {:.3} s\n",
        last.t,
        robot.name,
        trajectory.names.len(),
        args.method,
        trajectory.samples.len(),
        trajectory.evaluations,
        elapsed
    );
    text.push_str(&format!(
        "energy {:.9e} J → {:.9e} J (largest change {:.3e} J)\n",
        e0,
        last.energy(),
        drift
    ));
    if !robot.loops.is_empty() {
        text.push_str(&format!("largest loop-closure residual {residual:.3e}\n"));
    }
    text.push_str(&format!("wrote {}", args.out.display()));
    if let Some(plot) = &args.plot {
        text.push_str(&format!(" and {}", plot.display()));
    }
    text.push('\n');
    text
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |f| f.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

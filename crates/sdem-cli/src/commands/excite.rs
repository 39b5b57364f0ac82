//! `sdem excite robot.toml [-o trajectory.csv]`: an excitation trajectory for
//! identification, with the condition number it gives the base-parameter regressor.
//!
//! The trajectory is a finite Fourier series per joint (`sdem_num::identify::
//! FourierTrajectory`: `--harmonics` harmonics of `--frequency` Hz, velocity amplitudes
//! bounded by `--speed`); of `--candidates` random ones (seeded by `--seed`), the one with
//! the smallest condition number over one period is kept. The CSV holds one period
//! sampled at `--rate` Hz: `t, q_<joint>…, qd_<joint>…, qdd_<joint>…` (the columns
//! `sdem eval` reads), ready to run on the robot; record `tau_<joint>` beside it for
//! `sdem identify`. Each joint's position range is printed beside its limits, with a
//! warning where the trajectory leaves them.

use super::failure::Failure;
use std::fmt::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use sdem_dynamics::Robot;
use sdem_num::identify::{BaseParameters, FourierTrajectory};
use sdem_num::Oracle;

/// Arguments of `sdem excite`.
#[derive(clap::Args)]
pub struct Args {
    /// The robot description (robot.toml or .urdf).
    pub path: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
    /// Harmonics per joint.
    #[arg(long, default_value_t = 5)]
    pub harmonics: usize,
    /// Base frequency, Hz (the period is its inverse).
    #[arg(long, default_value_t = 0.1)]
    pub frequency: f64,
    /// Bound on every joint speed, rad/s (m/s for prismatic joints).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Random trajectories tried.
    #[arg(long, default_value_t = 20)]
    pub candidates: usize,
    /// Seed of the first candidate.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Samples per second in the CSV.
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Write the trajectory (one period) here as CSV.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// The chosen trajectory, its report and its CSV.
pub fn excite(robot: &Robot, args: &Args) -> Result<(String, String), Failure> {
    let positive = |x: f64, what: &str| {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(format!("--{what} must be positive, not {x}"))
        }
    };
    positive(args.frequency, "frequency")?;
    positive(args.speed, "speed")?;
    positive(args.rate, "rate")?;
    if args.harmonics == 0 {
        return Err("--harmonics must be at least 1".into());
    }
    let mut oracle = Oracle::new(robot)?;
    let base = BaseParameters::find(robot)?;
    let period = 1.0 / args.frequency;
    let samples = ((period * args.rate).round() as usize).max(1);
    // The condition number is evaluated on at most 500 points per period.
    let (trajectory, condition) = FourierTrajectory::search(
        &mut oracle,
        &base,
        args.harmonics,
        args.frequency,
        args.speed,
        args.candidates,
        samples.min(500),
        args.seed,
    )?;
    let joints: Vec<usize> = robot.independent_joints();
    let names: Vec<&str> = joints
        .iter()
        .map(|&j| robot.joints[j].name.as_str())
        .collect();
    let mut report = String::new();
    let _ = writeln!(
        report,
        "robot `{}`: {} base parameters; best of {} trajectories ({} harmonics of {} Hz, |q̇| ≤ {})",
        robot.name,
        base.count(),
        args.candidates.max(1),
        args.harmonics,
        args.frequency,
        args.speed
    );
    let _ = writeln!(report, "condition number: {condition:.4e}");
    for ((&j, name), (lo, hi)) in joints.iter().zip(&names).zip(trajectory.position_range()) {
        let limits = &robot.joints[j].limits;
        let outside = limits.lower.is_some_and(|l| lo < l) || limits.upper.is_some_and(|u| hi > u);
        let show = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.4}"));
        let _ = writeln!(
            report,
            "  {name}: q in [{lo:.4}, {hi:.4}], limits [{}, {}]{}",
            show(limits.lower),
            show(limits.upper),
            if outside {
                "  (outside the limits)"
            } else {
                ""
            }
        );
    }
    let mut csv = String::from("t");
    for p in ["q", "qd", "qdd"] {
        for n in &names {
            let _ = write!(csv, ",{p}_{n}");
        }
    }
    csv.push('\n');
    for (t, [q, qd, qdd]) in trajectory.period_samples(samples) {
        let _ = write!(csv, "{t}");
        for x in q.iter().chain(&qd).chain(&qdd) {
            let _ = write!(csv, ",{x}");
        }
        csv.push('\n');
    }
    Ok((report, csv))
}

/// Runs the command.
pub fn run(args: &Args) -> ExitCode {
    let robot = match super::load_robot(&args.path, &args.load) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let (report, csv) = match excite(&robot, args) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    print!("{report}");
    if let Some(path) = &args.output {
        if let Err(e) = super::import::write_atomically(path, csv.as_bytes()) {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return ExitCode::from(1);
        }
        println!("wrote {}", path.display());
    }
    ExitCode::SUCCESS
}

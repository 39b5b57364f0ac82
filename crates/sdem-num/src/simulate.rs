//! Simulation of a robot (tree or closed chain) under a torque input: the driver behind
//! `sdem simulate`.
//!
//! [`simulate`] integrates from `(q₀, q̇₀)` for [`Settings::duration`] seconds and records a
//! [`Sample`] every [`Settings::dt`]: positions, velocities, torques, energies and the
//! loop-closure residual. Trees use [`ForwardDynamics`]; closed chains use
//! [`Augmentation`] or [`Reduction`] (Baumgarte-stabilised), and, unless disabled, the
//! state is [projected](crate::constrained::project) onto the constraints after every step
//! (and once at the start).
//!
//! ```
//! use sdem_num::simulate::{simulate, Method, Settings, Torque};
//! use sdem_num::{fixtures, OracleModel};
//!
//! let pendulum = fixtures::Pendulum { mass: 1.0, com: 0.5, inertia: 0.02 };
//! let mut model = OracleModel::new(&pendulum.robot()).unwrap();
//! let settings = Settings { duration: 0.1, dt: 1e-3, method: Method::Rk4, ..Settings::default() };
//! let trajectory = simulate(&mut model, &[0.0], &[0.0], &Torque::Zero, &settings).unwrap();
//! assert_eq!(trajectory.samples.len(), 101);
//! let (first, last) = (&trajectory.samples[0], trajectory.samples.last().unwrap());
//! assert!((first.energy() - last.energy()).abs() < 1e-9);
//! ```

use std::fmt;
use std::io::{self, Write};
use std::str::FromStr;

use crate::constrained::augment::Augmentation;
use crate::constrained::project::Projection;
use crate::constrained::reduce::{Basis, Reduction};
use crate::constrained::Baumgarte;
use crate::error::{check_len, SolverError, SolverResult};
use crate::forward::ForwardDynamics;
use crate::integrate::dopri5::{Dopri5, Tolerances};
use crate::integrate::euler::SemiImplicitEuler;
use crate::integrate::implicit::BackwardEuler;
use crate::integrate::rk4::Rk4;
use crate::integrate::{FixedStep, SecondOrderSystem, State};
use crate::model_trait::DynamicsModel;

/// The integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Classical Runge–Kutta, order 4, fixed step `dt`.
    Rk4,
    /// Semi-implicit Euler, order 1, fixed step `dt`.
    Euler,
    /// Dormand–Prince 5(4), adaptive, output every `dt` from its dense output.
    Dopri5,
    /// Backward Euler with Newton, order 1, fixed step `dt`.
    Implicit,
}

impl FromStr for Method {
    type Err = SolverError;
    fn from_str(s: &str) -> SolverResult<Method> {
        match s {
            "rk4" => Ok(Method::Rk4),
            "euler" => Ok(Method::Euler),
            "dopri5" => Ok(Method::Dopri5),
            "implicit" => Ok(Method::Implicit),
            other => Err(SolverError::Invalid(format!(
                "unknown method `{other}` (expected rk4, dopri5, implicit or euler)"
            ))),
        }
    }
}

/// How closed chains are solved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LoopMethod {
    /// Lagrange multipliers ([`Augmentation`]).
    Augmentation,
    /// Reduction to independent coordinates ([`Reduction`]) with this basis.
    Reduction(Basis),
}

/// Piecewise-linear torque samples over time; held constant before the first and after
/// the last sample.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueTable {
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
}

impl TorqueTable {
    /// A table from increasing `times` and one torque vector per time.
    pub fn new(times: Vec<f64>, values: Vec<Vec<f64>>) -> SolverResult<TorqueTable> {
        if times.is_empty() || times.len() != values.len() {
            return Err(SolverError::Invalid(
                "a torque table needs at least one row and one torque vector per time".into(),
            ));
        }
        if times.windows(2).any(|w| w[1] <= w[0]) || times.iter().any(|t| !t.is_finite()) {
            return Err(SolverError::Invalid(
                "torque table times must be finite and strictly increasing".into(),
            ));
        }
        let n = values[0].len();
        if values
            .iter()
            .any(|v| v.len() != n || v.iter().any(|x| !x.is_finite()))
        {
            return Err(SolverError::Invalid(
                "every torque table row needs the same number of finite torques".into(),
            ));
        }
        Ok(TorqueTable { times, values })
    }

    /// Parses CSV text: one row per time, `t, τ_0, …, τ_{dof−1}`; a first line that is not
    /// numeric is a header, lines starting with `#` and blank lines are skipped.
    pub fn from_csv(text: &str, dof: usize) -> SolverResult<TorqueTable> {
        let mut times = Vec::new();
        let mut values = Vec::new();
        for (number, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let parsed: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
            let Ok(row) = parsed else {
                if times.is_empty() && values.is_empty() && number == first_content_line(text) {
                    continue;
                }
                return Err(SolverError::Invalid(format!(
                    "torque table line {}: not a list of numbers",
                    number + 1
                )));
            };
            if row.len() != dof + 1 {
                return Err(SolverError::Invalid(format!(
                    "torque table line {}: {} columns, expected {} (t and {} torques)",
                    number + 1,
                    row.len(),
                    dof + 1,
                    dof
                )));
            }
            times.push(row[0]);
            values.push(row[1..].to_vec());
        }
        TorqueTable::new(times, values)
    }

    /// Number of torques per row.
    pub fn dof(&self) -> usize {
        self.values[0].len()
    }

    /// The torques at time `t` into `out`.
    pub fn at(&self, t: f64, out: &mut [f64]) {
        let k = self.times.partition_point(|&s| s <= t);
        if k == 0 {
            out.copy_from_slice(&self.values[0]);
        } else if k == self.times.len() {
            out.copy_from_slice(&self.values[k - 1]);
        } else {
            let (t0, t1) = (self.times[k - 1], self.times[k]);
            let w = (t - t0) / (t1 - t0);
            for (i, o) in out.iter_mut().enumerate() {
                *o = (1.0 - w) * self.values[k - 1][i] + w * self.values[k][i];
            }
        }
    }
}

fn first_content_line(text: &str) -> usize {
    text.lines()
        .position(|l| {
            let l = l.trim();
            !l.is_empty() && !l.starts_with('#')
        })
        .unwrap_or(0)
}

/// The joint torques applied during a simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum Torque {
    /// No torque (a passive robot).
    Zero,
    /// Gravity compensation `τ = g(q)`.
    Gravity,
    /// Samples over time.
    Table(TorqueTable),
}

impl Torque {
    fn evaluate(
        &self,
        model: &mut dyn DynamicsModel,
        t: f64,
        q: &[f64],
        out: &mut [f64],
    ) -> SolverResult<()> {
        match self {
            Torque::Zero => {
                out.iter_mut().for_each(|v| *v = 0.0);
                Ok(())
            }
            Torque::Gravity => model.gravity(q, out),
            Torque::Table(table) => {
                table.at(t, out);
                Ok(())
            }
        }
    }
}

/// Simulation settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The integration method.
    pub method: Method,
    /// Simulated time, s.
    pub duration: f64,
    /// Step (fixed-step methods) and output interval, s.
    pub dt: f64,
    /// Tolerances of [`Method::Dopri5`].
    pub tolerances: Tolerances,
    /// How closed chains are solved.
    pub loops: LoopMethod,
    /// Baumgarte gains for closed chains.
    pub baumgarte: Baumgarte,
    /// Project closed chains onto their constraints after every step.
    pub project: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            method: Method::Rk4,
            duration: 1.0,
            dt: 1e-3,
            tolerances: Tolerances::default(),
            loops: LoopMethod::Augmentation,
            baumgarte: Baumgarte::default(),
            project: true,
        }
    }
}

/// One recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Applied torques.
    pub tau: Vec<f64>,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Potential energy, J.
    pub potential: f64,
    /// Loop-closure residual `‖Φ(q)‖₂` (0 for trees).
    pub residual: f64,
}

impl Sample {
    /// Total energy, J.
    pub fn energy(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// A recorded trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Coordinate (joint) names.
    pub names: Vec<String>,
    /// Samples every `dt`, from `t = 0`.
    pub samples: Vec<Sample>,
    /// Acceleration evaluations used.
    pub evaluations: usize,
    /// `‖Δq‖∞` of the projection of the initial state onto the constraints.
    pub initial_correction: f64,
}

/// A CSV field, quoted when it holds a comma, quote or line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Trajectory {
    /// Writes the CSV: a header `t, q_<joint>…, qd_<joint>…, tau_<joint>…, kinetic,
    /// potential, energy, residual`, then one row per sample (numbers in Rust's shortest
    /// round-trip exponent form).
    pub fn write_csv(&self, out: &mut dyn Write) -> io::Result<()> {
        let mut header = vec!["t".to_string()];
        for prefix in ["q", "qd", "tau"] {
            header.extend(
                self.names
                    .iter()
                    .map(|n| csv_field(&format!("{prefix}_{n}"))),
            );
        }
        header.extend(["kinetic", "potential", "energy", "residual"].map(String::from));
        writeln!(out, "{}", header.join(","))?;
        for s in &self.samples {
            let mut row = String::new();
            write_num(&mut row, s.t);
            for v in s.q.iter().chain(&s.qd).chain(&s.tau) {
                write_num(&mut row, *v);
            }
            for v in [s.kinetic, s.potential, s.energy(), s.residual] {
                write_num(&mut row, v);
            }
            writeln!(out, "{row}")?;
        }
        Ok(())
    }
}

fn write_num(row: &mut String, v: f64) {
    use fmt::Write as _;
    if !row.is_empty() {
        row.push(',');
    }
    let _ = write!(row, "{v:e}");
}

/// The solver of the equations of motion.
enum Solver {
    Tree(ForwardDynamics),
    Augmented(Augmentation),
    Reduced(Reduction),
}

/// The robot under its torque input, as a [`SecondOrderSystem`].
struct Plant<'a> {
    model: &'a mut dyn DynamicsModel,
    torque: &'a Torque,
    solver: Solver,
    tau: Vec<f64>,
}

impl SecondOrderSystem for Plant<'_> {
    fn dof(&self) -> usize {
        self.tau.len()
    }

    fn acceleration(&mut self, t: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]) -> SolverResult<()> {
        self.torque.evaluate(self.model, t, q, &mut self.tau)?;
        match &mut self.solver {
            Solver::Tree(f) => f.acceleration(self.model, q, qd, &self.tau, qdd),
            Solver::Augmented(a) => a.acceleration(self.model, q, qd, &self.tau, qdd),
            Solver::Reduced(r) => r.acceleration(self.model, q, qd, &self.tau, qdd),
        }
    }
}

/// Records the state into a sample.
fn sample(
    plant: &mut Plant<'_>,
    t: f64,
    q: &[f64],
    qd: &[f64],
    residual: &mut [f64],
) -> SolverResult<Sample> {
    let n = q.len();
    let mut tau = vec![0.0; n];
    plant.torque.evaluate(plant.model, t, q, &mut tau)?;
    let kinetic = plant.model.kinetic_energy(q, qd)?;
    let potential = plant.model.potential_energy(q)?;
    let norm = if residual.is_empty() {
        0.0
    } else {
        plant.model.constraint_residual(q, residual)?;
        residual.iter().map(|r| r * r).sum::<f64>().sqrt()
    };
    if !(q.iter().chain(qd).all(|v| v.is_finite()) && kinetic.is_finite()) {
        return Err(SolverError::NonFinite(t));
    }
    Ok(Sample {
        t,
        q: q.to_vec(),
        qd: qd.to_vec(),
        tau,
        kinetic,
        potential,
        residual: norm,
    })
}

/// Simulates `model` from `(q0, qd0)` under `torque` (see the [module docs](self)).
pub fn simulate(
    model: &mut dyn DynamicsModel,
    q0: &[f64],
    qd0: &[f64],
    torque: &Torque,
    settings: &Settings,
) -> SolverResult<Trajectory> {
    simulate_with_progress(model, q0, qd0, torque, settings, &mut |_| {})
}

/// Checks the initial state's lengths, the torque table's width and the step settings.
fn check_inputs(
    n: usize,
    q0: &[f64],
    qd0: &[f64],
    torque: &Torque,
    settings: &Settings,
) -> SolverResult<()> {
    check_len("q0", q0, n)?;
    check_len("qd0", qd0, n)?;
    if let Torque::Table(table) = torque {
        if table.dof() != n {
            return Err(SolverError::Invalid(format!(
                "the torque table has {} torques per row, the robot {} coordinates",
                table.dof(),
                n
            )));
        }
    }
    if !(settings.dt > 0.0
        && settings.dt.is_finite()
        && settings.duration >= 0.0
        && settings.duration.is_finite())
    {
        return Err(SolverError::Invalid(
            "dt must be positive and the duration non-negative".into(),
        ));
    }
    Ok(())
}

/// The forward-dynamics solver for `model`: the tree's, or the loop method of
/// `settings` for a closed chain (the reduction's basis taken at `q`).
fn solver_for(
    model: &mut dyn DynamicsModel,
    q: &[f64],
    settings: &Settings,
) -> SolverResult<Solver> {
    let n = model.dof();
    if model.constraint_equations() == 0 {
        return Ok(Solver::Tree(ForwardDynamics::new(n)));
    }
    Ok(match &settings.loops {
        LoopMethod::Augmentation => {
            Solver::Augmented(Augmentation::new(&*model, settings.baumgarte))
        }
        LoopMethod::Reduction(basis) => {
            Solver::Reduced(Reduction::new(model, q, basis.clone(), settings.baumgarte)?)
        }
    })
}

/// [`simulate`], calling `progress(t)` with the simulated time after every recorded
/// sample (for a progress bar).
pub fn simulate_with_progress(
    model: &mut dyn DynamicsModel,
    q0: &[f64],
    qd0: &[f64],
    torque: &Torque,
    settings: &Settings,
    progress: &mut dyn FnMut(f64),
) -> SolverResult<Trajectory> {
    let n = model.dof();
    check_inputs(n, q0, qd0, torque, settings)?;
    let names: Vec<String> = (0..n)
        .map(|i| model.coordinate_name(i).to_string())
        .collect();
    let closed = model.constraint_equations() > 0;
    let mut state = State::new(0.0, q0.to_vec(), qd0.to_vec());
    let mut projection = Projection::new(&*model);
    let project = closed && settings.project;
    let mut initial_correction = 0.0;
    if project {
        projection.positions(model, &mut state.q)?;
        projection.velocities(model, &state.q, &mut state.qd)?;
        initial_correction = state
            .q
            .iter()
            .zip(q0)
            .fold(0.0, |a: f64, (x, y)| a.max((x - y).abs()));
    }
    let solver = solver_for(model, &state.q, settings)?;
    let mut residual = vec![0.0; model.constraint_equations()];
    let mut plant = Plant {
        model,
        torque,
        solver,
        tau: vec![0.0; n],
    };
    let steps = (settings.duration / settings.dt).round() as usize;
    let t_end = steps as f64 * settings.dt;
    let mut samples = Vec::with_capacity(steps + 1);
    samples.push(sample(&mut plant, 0.0, &state.q, &state.qd, &mut residual)?);
    let mut evaluations = 0;
    match settings.method {
        Method::Dopri5 => {
            let mut dopri = Dopri5::new(n);
            let mut k_out = 1usize;
            let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
            while k_out <= steps {
                let t_start = state.t;
                let h = dopri.step_adaptive(&mut plant, &mut state, t_end, &settings.tolerances)?;
                while k_out <= steps {
                    let t_out = k_out as f64 * settings.dt;
                    if t_out > state.t + 1e-9 * settings.dt {
                        break;
                    }
                    dopri.dense(((t_out - t_start) / h).clamp(0.0, 1.0), &mut q, &mut qd);
                    if project {
                        projection.positions(plant.model, &mut q)?;
                        projection.velocities(plant.model, &q, &mut qd)?;
                    }
                    samples.push(sample(&mut plant, t_out, &q, &qd, &mut residual)?);
                    progress(t_out);
                    k_out += 1;
                }
                if project {
                    projection.positions(plant.model, &mut state.q)?;
                    projection.velocities(plant.model, &state.q, &mut state.qd)?;
                    dopri.reset();
                }
            }
            evaluations = dopri.statistics().evaluations;
        }
        method => {
            let (mut stepper, per_step): (Box<dyn FixedStep>, usize) = match method {
                Method::Rk4 => (Box::new(Rk4::new(n)), 4),
                Method::Euler => (Box::new(SemiImplicitEuler::new(n)), 1),
                _ => (Box::new(BackwardEuler::new(n)), 0),
            };
            for k in 1..=steps {
                stepper.step(&mut plant, &mut state, settings.dt)?;
                state.t = k as f64 * settings.dt;
                if project {
                    projection.positions(plant.model, &mut state.q)?;
                    projection.velocities(plant.model, &state.q, &mut state.qd)?;
                }
                evaluations += per_step;
                samples.push(sample(
                    &mut plant,
                    state.t,
                    &state.q,
                    &state.qd,
                    &mut residual,
                )?);
                progress(state.t);
            }
        }
    }
    Ok(Trajectory {
        names,
        samples,
        evaluations,
        initial_correction,
    })
}

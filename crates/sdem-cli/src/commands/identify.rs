//! `sdem identify robot.toml data.csv [--consistent] [-o identified.toml]`: estimates the
//! robot's inertial parameters from measured motion and joint torques.
//!
//! The data file is CSV with a header naming the columns after the independent joints,
//! as `sdem eval` and `sdem simulate` do: `t`, `q_<joint>…`, `qd_<joint>…`,
//! `qdd_<joint>…`, `tau_<joint>…` (any order; other columns are ignored, blank lines and
//! lines starting with `#` skipped). `qd_` and `qdd_` are optional: when either set is
//! missing it is estimated from `t` and `q` by a Savitzky–Golay filter (a cubic fitted
//! over `2k + 1` samples centred on each one, `k = --half-width`; zero-phase, see
//! `sdem_num::identify::savitzky_golay`), and then `t` is required.
//!
//! The base parameters are fitted by ordinary least squares and printed with their
//! standard deviations, the condition number of the stacked regressor and the torque
//! residual RMS. `--consistent` adds the physically consistent fit (a semidefinite
//! program: every body's pseudo-inertia positive semi-definite). The model is the
//! rigid body (the description's joint friction stays out, as in every command
//! without `--friction`); `--friction` fits a viscous and a Coulomb coefficient,
//! `τ_f = fv q̇ + fc sign(q̇)` (non-negative in the consistent fit), on the joints
//! whose friction the description models (`friction = { viscous, coulomb }`, URDF
//! `<dynamics>`), or on every joint when it models none; `-o` then writes the
//! fitted friction into the joints' `friction` tables.
//!
//! `--weighted` fits by weighted least squares: an ordinary fit first, then each joint's
//! noise `σ̂_j` from its residual and every row of joint `j` weighted by `1 / σ̂_j`
//! (`sdem_num::identify::noise_weights`); the consistent fit then works on the weighted
//! rows too. The report gives `σ̂_j`; standard deviations and the condition number are
//! those of the weighted problem, residual RMS in the torques' own units.
//!
//! `-o` writes the robot description with every link's inertial data replaced by the
//! identified pseudo-inertia. The standard parameters written are the consistent fit
//! with `--consistent`; otherwise the standard parameters closest (Euclidean norm) to the
//! description's own that have the least-squares base parameters, so that what the data
//! cannot see keeps its prior value. A file that `sdem check` would reject (a body that
//! is not physically consistent) is not written: the command says to use `--consistent`.

use super::failure::Failure;
use std::fmt::Write;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use nalgebra::{DVector, SymmetricEigen};
use sdem_dynamics::model::{
    self, snap, toml_format, toml_writer, urdf, Description, Format, InertialDesc, LoadOptions,
    Located, RenderOptions,
};
use sdem_dynamics::{Friction, Robot};
use sdem_num::identify::{
    consistent_fit, least_squares, noise_weights, observe, observe_with_friction, pseudo_inertia,
    savitzky_golay, weighted_least_squares, BaseParameters, ConsistentFit, ConsistentOptions, Fit,
    Observation, Sample, SavitzkyGolay,
};
use sdem_num::{Oracle, PARAMETERS_PER_BODY};

/// Arguments of `sdem identify`.
#[derive(clap::Args)]
pub struct Args {
    /// The robot description (robot.toml or .urdf); its parameters are the prior.
    pub path: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
    /// CSV data: header `t, q_<joint>…, qd_<joint>…, qdd_<joint>…, tau_<joint>…`.
    pub data: PathBuf,
    /// Also fit physically consistent parameters (PSD pseudo-inertias, an SDP).
    #[arg(long)]
    pub consistent: bool,
    /// Fit viscous and Coulomb friction (`fv_<joint>`, `fc_<joint>`) on the joints
    /// whose friction the description models, or on every joint when it models
    /// none; without it the fit is of the rigid body alone.
    #[arg(long)]
    pub friction: bool,
    /// Weighted least squares: weigh each joint by 1/σ̂ of its noise, estimated from
    /// the ordinary fit's residual (also used by --consistent).
    #[arg(long)]
    pub weighted: bool,
    /// Write the description with the identified parameters here.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Samples on each side of the centre of the derivative filter (window 2k + 1).
    #[arg(long, default_value_t = 5)]
    pub half_width: usize,
}

/// The samples read from a data file, and whether derivatives were estimated.
#[derive(Clone, Debug, PartialEq)]
pub struct Data {
    /// One sample per data line.
    pub samples: Vec<Sample>,
    /// Whether `qd`/`qdd` came from the filter rather than the file.
    pub estimated: bool,
}

fn number(file: &str, line: usize, col: usize, name: &str, field: &str) -> Result<f64, String> {
    match field.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(format!(
            "{file}:{line}:{col}: column `{name}`: `{field}` is not finite"
        )),
        Err(_) => Err(format!(
            "{file}:{line}:{col}: column `{name}`: `{field}` is not a number"
        )),
    }
}

/// Parses the CSV `text` (named `file` in messages) for the `joints` in order. Messages
/// name the file, the line and the column (`file:line:column`, 1-based).
pub fn parse_data(
    text: &str,
    file: &str,
    joints: &[&str],
    filter: &SavitzkyGolay,
) -> Result<Data, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        return Err(format!("{file}: no header line"));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |want: &str| names.iter().position(|n| *n == want);
    let set = |prefix: &str| -> Vec<Option<usize>> {
        joints
            .iter()
            .map(|j| find(&format!("{prefix}_{j}")))
            .collect()
    };
    let missing = |prefix: &str, cols: &[Option<usize>]| -> Option<String> {
        let absent: Vec<String> = joints
            .iter()
            .zip(cols)
            .filter(|(_, c)| c.is_none())
            .map(|(j, _)| format!("`{prefix}_{j}`"))
            .collect();
        (!absent.is_empty()).then(|| {
            format!(
                "{file}:{}: missing column{} {} (the header needs q_<joint> and tau_<joint> for joints {}, \
                 and t or qd_<joint>, qdd_<joint>)",
                header_line + 1,
                if absent.len() > 1 { "s" } else { "" },
                absent.join(", "),
                joints.join(", ")
            )
        })
    };
    let (q_cols, tau_cols) = (set("q"), set("tau"));
    for (prefix, cols) in [("q", &q_cols), ("tau", &tau_cols)] {
        if let Some(e) = missing(prefix, cols) {
            return Err(e);
        }
    }
    let (qd_cols, qdd_cols) = (set("qd"), set("qdd"));
    for (prefix, cols) in [("qd", &qd_cols), ("qdd", &qdd_cols)] {
        // A set is either complete or absent.
        if cols.iter().any(Option::is_some) {
            if let Some(e) = missing(prefix, cols) {
                return Err(e);
            }
        }
    }
    let estimated = qd_cols.iter().any(Option::is_none) || qdd_cols.iter().any(Option::is_none);
    let t_col = find("t");
    if estimated && t_col.is_none() {
        return Err(format!(
            "{file}:{}: no `t` column: it is needed to estimate the velocities and accelerations \
             that the file does not give (qd_<joint>, qdd_<joint>)",
            header_line + 1
        ));
    }
    let mut t = Vec::new();
    let mut samples = Vec::new();
    let mut line_of = Vec::new();
    for (line_no, line) in lines {
        let line_no = line_no + 1;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(format!(
                "{file}:{line_no}: {} fields, the header has {}",
                fields.len(),
                names.len()
            ));
        }
        let read = |cols: &[Option<usize>]| -> Result<Vec<f64>, String> {
            cols.iter()
                .filter_map(|c| *c)
                .map(|c| number(file, line_no, c + 1, names[c], fields[c]))
                .collect()
        };
        if let Some(c) = t_col {
            t.push(number(file, line_no, c + 1, "t", fields[c])?);
        }
        samples.push(Sample {
            q: read(&q_cols)?,
            qd: if estimated {
                Vec::new()
            } else {
                read(&qd_cols)?
            },
            qdd: if estimated {
                Vec::new()
            } else {
                read(&qdd_cols)?
            },
            tau: read(&tau_cols)?,
        });
        line_of.push(line_no);
    }
    if samples.is_empty() {
        return Err(format!("{file}: no data lines after the header"));
    }
    if estimated {
        let times = Times {
            t: &t,
            column: t_col.map_or(0, |c| c + 1),
            lines: &line_of,
        };
        estimate_derivatives(file, joints, filter, &times, &mut samples)?;
    }
    Ok(Data { samples, estimated })
}

/// The samples' times, for messages with the `t` column's number (1-based) and each
/// sample's line.
struct Times<'a> {
    t: &'a [f64],
    column: usize,
    lines: &'a [usize],
}

/// Fills each sample's q̇ and q̈ from `q` over time by the Savitzky–Golay `filter`.
fn estimate_derivatives(
    file: &str,
    joints: &[&str],
    filter: &SavitzkyGolay,
    times: &Times<'_>,
    samples: &mut [Sample],
) -> Result<(), String> {
    let Times {
        t,
        column: t_col,
        lines: line_of,
    } = *times;
    if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
        return Err(format!(
            "{file}:{}:{}: column `t`: time {} does not increase (previous line {})",
            line_of[i],
            t_col,
            t[i],
            t[i - 1]
        ));
    }
    for (j, joint) in joints.iter().enumerate() {
        let q: Vec<f64> = samples.iter().map(|s| s.q[j]).collect();
        let d = savitzky_golay(t, &q, filter)
            .map_err(|e| format!("{file}: estimating q̇, q̈ of `{joint}`: {e}"))?;
        for (s, (v, a)) in samples
            .iter_mut()
            .zip(d.velocity.iter().zip(&d.acceleration))
        {
            s.qd.push(*v);
            s.qdd.push(*a);
        }
    }
    Ok(())
}

/// What `identify` produced: the printed report and, if asked, the description text.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The report for stdout.
    pub report: String,
    /// The robot.toml text with the identified parameters (`-o`).
    pub toml: Option<String>,
}

fn physical(block: &[f64]) -> f64 {
    SymmetricEigen::new(pseudo_inertia(block)).eigenvalues.min()
}

/// How `identify` fits (the command's flags).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Also fit physically consistent parameters.
    pub consistent: bool,
    /// Fit friction on every joint.
    pub friction: bool,
    /// Weighted least squares.
    pub weighted: bool,
}

/// The fits of one identification: ordinary or weighted least squares, and the
/// consistent fit when asked.
struct Fits {
    base: BaseParameters,
    observation: Observation,
    fit: Fit,
    /// The joints' noise estimates of the weighted fit.
    noise: Option<Vec<f64>>,
    /// The description's standard parameters.
    prior: DVector<f64>,
    consistent: Option<ConsistentFit>,
}

impl Fits {
    fn new(robot: &Robot, data: &Data, options: Options) -> Result<Fits, Failure> {
        let mut oracle = Oracle::new(robot)?.with_friction(options.friction);
        let base = BaseParameters::find(robot)?;
        let observation = if options.friction && robot.friction_joints().is_empty() {
            observe_with_friction(&mut oracle, &base, &data.samples)
        } else {
            observe(&mut oracle, &base, &data.samples)
        }?;
        let mut fit = least_squares(&observation)?;
        let mut noise = None;
        // With weights, the consistent fit works on the weighted rows as well.
        let (mut fitted, mut fitted_fit) = (observation.clone(), fit.clone());
        if options.weighted {
            let (weights, sigma) = noise_weights(&observation, &fit);
            fitted = observation.weighted(&weights)?;
            fitted_fit = least_squares(&fitted)?;
            fit = weighted_least_squares(&observation, &weights)?;
            noise = Some(sigma);
        }
        let prior = oracle.parameters();
        let consistent = match options.consistent {
            false => None,
            true => {
                let settings = ConsistentOptions::default();
                let mut c =
                    consistent_fit(&base, &fitted, &fitted_fit, prior.as_slice(), &settings)?;
                // Residuals in the torques' own units, weighted or not.
                let all: Vec<f64> = c.base.iter().chain(c.friction.iter()).copied().collect();
                (c.residual_rms, c.joint_rms) = observation.residual_rms(&DVector::from_vec(all));
                Some(c)
            }
        };
        Ok(Fits {
            base,
            observation,
            fit,
            noise,
            prior,
            consistent,
        })
    }

    /// The name of fitted parameter `k` (a base parameter, then the friction terms).
    fn parameter_name(&self, k: usize, joints: &[&str]) -> String {
        let (nb, nf) = (self.base.count(), self.observation.friction.len());
        match k.checked_sub(nb) {
            None => self.base.expression(k),
            Some(e) if e < nf => {
                format!(
                    "fv_{} (viscous friction)",
                    joints[self.observation.friction[e]]
                )
            }
            Some(e) => format!(
                "fc_{} (Coulomb friction)",
                joints[self.observation.friction[e - nf]]
            ),
        }
    }

    /// The table of fitted parameters: estimate, standard deviation, relative
    /// deviation, the consistent value, and the name.
    fn table(&self, out: &mut String, joints: &[&str]) {
        let mut header = format!(
            "{:>3}  {:>14}  {:>11}  {:>8}",
            "#", "estimate", "std dev", "rel."
        );
        if self.consistent.is_some() {
            let _ = write!(header, "  {:>14}", "consistent");
        }
        let _ = writeln!(out, "{header}  base parameter");
        let nb = self.base.count();
        for k in 0..self.fit.parameters.len() {
            let value = self.fit.parameters[k];
            let sd = self.fit.std_dev[k];
            let rel = if value != 0.0 {
                format!("{:.2}%", 100.0 * sd / value.abs())
            } else {
                "-".into()
            };
            let mut row = format!("{:>3}  {value:>14.6e}  {sd:>11.3e}  {rel:>8}", k + 1);
            if let Some(c) = &self.consistent {
                let v = if k < nb {
                    c.base[k]
                } else {
                    c.friction[k - nb]
                };
                let _ = write!(row, "  {v:>14.6e}");
            }
            let _ = writeln!(out, "{row}  {}", self.parameter_name(k, joints));
        }
    }

    /// The printed report.
    fn report(&self, robot: &Robot, data: &Data, joints: &[&str]) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "robot `{}`: {} base parameters of {} standard, from {} samples ({} torque equations)",
            robot.name,
            self.base.count(),
            self.base.standard_count(),
            data.samples.len(),
            self.observation.regressor.nrows()
        );
        let _ = writeln!(
            out,
            "velocities and accelerations: {}",
            if data.estimated {
                "estimated from t and q (Savitzky–Golay)"
            } else {
                "from the file"
            }
        );
        let _ = writeln!(out);
        self.table(&mut out, joints);
        let _ = writeln!(out);
        let per_joint = |values: &[f64]| -> String {
            joints
                .iter()
                .zip(values)
                .map(|(j, r)| format!("{j} {r:.4e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        if let Some(sigma) = &self.noise {
            let _ = writeln!(
                out,
                "weighted least squares, joint noise estimates: {}",
                per_joint(sigma)
            );
        }
        let _ = writeln!(out, "condition number: {:.4e}", self.fit.condition_number);
        let _ = writeln!(
            out,
            "torque residual RMS: {:.4e} ({})",
            self.fit.residual_rms,
            per_joint(&self.fit.joint_rms)
        );
        if let Some(c) = &self.consistent {
            let _ = writeln!(
                out,
                "consistent fit: torque residual RMS {:.4e} ({}), {} iterations",
                c.residual_rms,
                per_joint(&c.joint_rms),
                c.iterations
            );
        }
        out
    }

    /// The robot.toml text with the identified (consistent where fitted) parameters.
    fn toml(
        &self,
        robot: &Robot,
        description: &Description,
        joints: &[&str],
    ) -> Result<String, Failure> {
        let nb = self.base.count();
        let (standard, friction) = match &self.consistent {
            Some(c) => (c.standard.clone(), c.friction.clone()),
            None => (
                self.base
                    .to_standard(&self.fit.parameters.as_slice()[..nb], self.prior.as_slice())?,
                self.fit
                    .parameters
                    .rows(nb, self.fit.parameters.len() - nb)
                    .into_owned(),
            ),
        };
        let nf = self.observation.friction.len();
        let friction: Vec<(&str, Friction)> = self
            .observation
            .friction
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let f = Friction {
                    viscous: friction[k],
                    coulomb: friction[nf + k],
                };
                (joints[c], f)
            })
            .collect();
        write_identified(robot, description, &standard, &self.prior, &friction)
    }
}

/// Identifies `robot` from `data`; `description` (with its source name) is needed for
/// the robot.toml output.
pub fn identify(
    robot: &Robot,
    data: &Data,
    options: Options,
    description: Option<&Description>,
) -> Result<Outcome, Failure> {
    let fits = Fits::new(robot, data, options)?;
    let joints: Vec<&str> = robot
        .independent_joints()
        .into_iter()
        .map(|j| robot.joints[j].name.as_str())
        .collect();
    let report = fits.report(robot, data, &joints);
    let toml = match description {
        None => None,
        Some(description) => Some(fits.toml(robot, description, &joints)?),
    };
    Ok(Outcome { report, toml })
}

/// The description with each link's inertial data replaced by its pseudo-inertia from
/// `standard`, and the `friction` of the named joints.
fn write_identified(
    robot: &Robot,
    description: &Description,
    standard: &DVector<f64>,
    prior: &DVector<f64>,
    friction: &[(&str, Friction)],
) -> Result<String, Failure> {
    let mut description = description.clone();
    for &(name, f) in friction {
        if f.viscous < 0.0 || f.coulomb < 0.0 {
            return Err(format!(
                "the least-squares friction of joint `{name}` is negative (viscous {:.3e}, \
                 Coulomb {:.3e}), which no joint dissipates; rerun with --consistent",
                f.viscous, f.coulomb
            )
            .into());
        }
        let joint = description
            .joints
            .iter_mut()
            .find(|j| j.name.value == name)
            .ok_or_else(|| format!("joint `{name}` is not in the description"))?;
        joint.friction = Some(Located::unlocated(f));
    }
    for (b, body) in robot.bodies.iter().enumerate().skip(1) {
        let range = PARAMETERS_PER_BODY * (b - 1)..PARAMETERS_PER_BODY * b;
        let block = &standard.as_slice()[range.clone()];
        let smallest = physical(block);
        let scale = block.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if smallest < -1e-10 * scale {
            return Err(format!(
                "the least-squares parameters give link `{}` a pseudo-inertia that is not positive \
                 semi-definite (smallest eigenvalue {smallest:.3e}), so it is not a physical body; \
                 rerun with --consistent",
                body.name
            )
            .into());
        }
        match description
            .links
            .iter_mut()
            .find(|l| l.name.value == body.name)
        {
            Some(link) => {
                let j = pseudo_inertia(block);
                let rows: [[f64; 4]; 4] =
                    std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)]));
                link.inertial = InertialDesc::PseudoInertia(Located::unlocated(rows));
            }
            None => {
                let moved = block
                    .iter()
                    .zip(&prior.as_slice()[range])
                    .any(|(a, p)| (a - p).abs() > 1e-12 * (1.0 + p.abs()));
                if moved {
                    return Err(format!(
                        "body `{}` (generated from a composite joint) has identified parameters \
                         but no link in the description to hold them",
                        body.name
                    )
                    .into());
                }
            }
        }
    }
    Ok(toml_writer::write(&description, None))
}

/// Reads the description behind `path` (robot.toml or URDF) for rewriting, its
/// angles snapped as `load` asks.
fn read_description(path: &Path, load: &LoadOptions) -> Result<Description, String> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read `{name}`: {e}"))?;
    let description = match Format::of(path) {
        Some(Format::Toml) => toml_format::decode(&text).description.map(|mut d| {
            if let Some(tolerance) = load.snap_angles {
                snap::description(&mut d, tolerance);
            }
            d
        }),
        Some(Format::Urdf) => urdf::read_with(&text, load).description,
        None => None,
    };
    description.ok_or_else(|| format!("`{name}` gave no description"))
}

fn fail(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(1)
}

/// Runs the command.
pub fn run(args: &Args) -> ExitCode {
    let options = RenderOptions {
        color: std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
        width: 100,
    };
    let robot = match model::load_with(&args.path, &args.load.options()).map(|l| l.robot) {
        Ok(r) => r,
        Err(d) => {
            eprint!("{}", d.render(options));
            return ExitCode::from(1);
        }
    };
    let file = args.data.display().to_string();
    let text = match std::fs::read_to_string(&args.data) {
        Ok(t) => t,
        Err(e) => return fail(format!("cannot read {file}: {e}")),
    };
    let joints: Vec<&str> = robot
        .independent_joints()
        .into_iter()
        .map(|j| robot.joints[j].name.as_str())
        .collect();
    let filter = SavitzkyGolay {
        half_width: args.half_width,
        ..SavitzkyGolay::default()
    };
    let data = match parse_data(&text, &file, &joints, &filter) {
        Ok(d) => d,
        Err(e) => return fail(&e),
    };
    let description = match &args.output {
        Some(_) => match read_description(&args.path, &args.load.options()) {
            Ok(d) => Some(d),
            Err(e) => return fail(&e),
        },
        None => None,
    };
    let fitting = Options {
        consistent: args.consistent,
        friction: args.friction,
        weighted: args.weighted,
    };
    let outcome = match identify(&robot, &data, fitting, description.as_ref()) {
        Ok(o) => o,
        Err(e) => return fail(&e),
    };
    print!("{}", outcome.report);
    if let (Some(path), Some(toml)) = (&args.output, outcome.toml) {
        let text = format!(
            "# Inertial parameters identified by `sdem identify` from {}{}.\n\n{toml}",
            args.data
                .file_name()
                .map_or_else(|| file.clone(), |f| f.to_string_lossy().into_owned()),
            if args.consistent {
                " (consistent fit)"
            } else {
                ""
            }
        );
        let shown = path.display().to_string();
        // What is written must be physically consistent: strict, warnings rejected.
        let strict = LoadOptions {
            strict: true,
            snap_angles: None,
        };
        if let Err(d) = model::from_toml_str_with(&shown, &text, &strict) {
            eprint!("{}", d.render(options));
            return fail("the identified description does not validate; nothing written");
        }
        if let Err(e) = super::import::write_atomically(path, text.as_bytes()) {
            return fail(format!("cannot write `{shown}`: {e}"));
        }
        println!("wrote {shown}");
    }
    ExitCode::SUCCESS
}

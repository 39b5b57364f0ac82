//! Checking generated functions against the numeric reference: what `sdem verify`
//! runs before a user puts generated code on a robot.
//!
//! Every function of the standard API is evaluated at random states, in process
//! (the optimised program on an [`Engine`], the JIT or the IR interpreter: the
//! arithmetic the generated code performs) and optionally as compiled generated
//! C, and compared with the reference's value ([`expected`]); [`differences`]
//! compares two evaluations of the same functions (the JIT and the interpreter).
//! Errors are absolute and relative to
//! `max(1, |reference|∞)`; forward dynamics (fixed or floating base) is judged
//! by its backward error
//! `|M q̈ − (τ − c − g)|∞ / (1 + |τ − c − g|∞ + |M|∞ |q̈|∞)`, which does not
//! grow with the mass matrix's condition number.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use nalgebra::{DMatrix, DVector};
use sdem_codegen::api::{Generated, Kind};
use sdem_codegen::backend::{c, Unit};
use sdem_num::fixtures::SplitMix64;
use sdem_num::{Alignment, Oracle};

use crate::engine::Engine;
pub use crate::error::{Error, Result};

/// One random state: positions, velocities, accelerations and torques.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Accelerations.
    pub qdd: Vec<f64>,
    /// Joint forces (the input of forward dynamics).
    pub tau: Vec<f64>,
    /// The floating functions' base pose: position, unit quaternion (w, x, y, z).
    pub base_pose: Vec<f64>,
    /// The floating functions' base velocity (linear, angular; root frame).
    pub base_vel: Vec<f64>,
    /// The floating functions' base acceleration (the derivative of `base_vel`).
    pub base_acc: Vec<f64>,
    /// The floating forward dynamics' base wrench (force, moment; root frame).
    pub base_wrench: Vec<f64>,
}

impl State {
    /// The array a generated function's input of this name takes.
    pub fn array(&self, name: &str) -> Option<&[f64]> {
        match name {
            "q" => Some(&self.q),
            "qd" => Some(&self.qd),
            "qdd" => Some(&self.qdd),
            "tau" => Some(&self.tau),
            "base_pose" => Some(&self.base_pose),
            "base_vel" => Some(&self.base_vel),
            "base_acc" => Some(&self.base_acc),
            "base_wrench" => Some(&self.base_wrench),
            _ => None,
        }
    }
}

/// `count` states for `dof` coordinates from `seed`: q in [−3.1, 3.1], q̇ in [−2, 2],
/// q̈ in [−3, 3], τ in [−10, 10]; for the floating functions (drawn from a second
/// generator, so the others do not depend on them) a base position in [−1, 1]³, a
/// uniformly random unit quaternion, base velocity in [−2, 2] and acceleration
/// in [−3, 3], base wrench in [−10, 10]. The floating functions' `q`, `qd`,
/// `qdd`, `tau` are the last entries of the state's (the tree joints after the
/// base's six coordinates).
pub fn random_states(dof: usize, count: usize, seed: u64) -> Vec<State> {
    let mut rng = SplitMix64::new(seed);
    let mut base = SplitMix64::new(seed ^ 0x5DEE_CE66_D1CE_F10A);
    (0..count)
        .map(|_| State {
            q: rng.vector(dof, -3.1, 3.1),
            qd: rng.vector(dof, -2.0, 2.0),
            qdd: rng.vector(dof, -3.0, 3.0),
            tau: rng.vector(dof, -10.0, 10.0),
            base_pose: {
                let mut p = base.vector(3, -1.0, 1.0);
                p.extend(unit_quaternion(&mut base));
                p
            },
            base_vel: base.vector(6, -2.0, 2.0),
            base_acc: base.vector(6, -3.0, 3.0),
            base_wrench: base.vector(6, -10.0, 10.0),
        })
        .collect()
}

/// A uniformly distributed unit quaternion (rejection from the unit ball).
fn unit_quaternion(rng: &mut SplitMix64) -> Vec<f64> {
    loop {
        let v = rng.vector(4, -1.0, 1.0);
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 0.1 && n <= 1.0 {
            return v.iter().map(|x| x / n).collect();
        }
    }
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|r| (0..m.ncols()).map(move |c| m[(r, c)]))
        .collect()
}

/// The reference's value of `kind` at `st`, laid out as the generated function's
/// output (matrices row-major).
pub fn expected(
    oracle: &mut Oracle,
    generated: &Generated,
    kind: &Kind,
    st: &State,
) -> Result<Vec<f64>> {
    Ok(match kind {
        Kind::InverseDynamics => oracle
            .inverse_dynamics(&st.q, &st.qd, &st.qdd)?
            .as_slice()
            .to_vec(),
        Kind::MassMatrix => row_major(&oracle.mass_matrix(&st.q)?),
        Kind::Coriolis => oracle.coriolis(&st.q, &st.qd)?.as_slice().to_vec(),
        Kind::Gravity => oracle.gravity(&st.q)?.as_slice().to_vec(),
        Kind::ForwardDynamics => forward_dynamics(oracle, &st.q, &st.qd, &st.tau)?,
        Kind::Fk(f) => {
            let t = oracle.frame_pose(&st.q, &generated.frames[*f])?;
            row_major(&DMatrix::from_iterator(4, 4, t.iter().copied()))
        }
        Kind::Jacobian(f) => {
            row_major(&oracle.frame_jacobian(&st.q, &generated.frames[*f], Alignment::World)?)
        }
        Kind::Regressor => row_major(&oracle.full_regressor(&st.q, &st.qd, &st.qdd)?),
        Kind::Friction => oracle.friction(&st.qd)?.as_slice().to_vec(),
        Kind::BaseRegressor => {
            let columns = generated
                .base_columns
                .as_ref()
                .ok_or(Error::NoBaseColumns)?;
            let y = oracle.full_regressor(&st.q, &st.qd, &st.qdd)?;
            row_major(&y.select_columns(columns))
        }
        Kind::PotentialEnergy => vec![oracle.potential_energy(&st.q)?],
        Kind::LoopResidual => oracle.loop_residual(&st.q)?.as_slice().to_vec(),
        Kind::LoopJacobian => row_major(&oracle.loop_jacobian(&st.q)?),
        Kind::LoopGamma => oracle.loop_gamma(&st.q, &st.qd)?.as_slice().to_vec(),
        Kind::InverseDynamicsDerivatives => inverse_dynamics_derivatives(oracle, st)?,
        Kind::ForwardDynamicsDerivatives => forward_dynamics_derivatives(oracle, st)?,
        Kind::Floating(name) => floating_expected(oracle, name, st)?,
        Kind::JacobianDot(f) => jacobian_dot(oracle, &generated.frames[*f], st)?,
    })
}

/// The reference's q̈ = M⁻¹ (τ − bias).
fn forward_dynamics(oracle: &mut Oracle, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<Vec<f64>> {
    let m = oracle.mass_matrix(q)?;
    let b = DVector::from_column_slice(tau) - oracle.bias(q, qd)?;
    Ok(m.lu()
        .solve(&b)
        .ok_or(Error::SingularReference { floating: false })?
        .as_slice()
        .to_vec())
}

/// τ and its derivatives in q and q̇ by central differences, as
/// `inverse_dynamics_derivatives` lays them out.
fn inverse_dynamics_derivatives(oracle: &mut Oracle, st: &State) -> Result<Vec<f64>> {
    let mut tau = |q: &[f64], qd: &[f64]| {
        oracle
            .inverse_dynamics(q, qd, &st.qdd)
            .map(|t| t.as_slice().to_vec())
            .map_err(Error::from)
    };
    let mut out = tau(&st.q, &st.qd)?;
    let dq = central_difference(&st.q, |x| tau(x, &st.qd))?;
    let dqd = central_difference(&st.qd, |x| tau(&st.q, x))?;
    out.extend(dq);
    out.extend(dqd);
    Ok(out)
}

/// q̈ and its derivatives in q, q̇ and τ by central differences, as
/// `forward_dynamics_derivatives` lays them out.
fn forward_dynamics_derivatives(oracle: &mut Oracle, st: &State) -> Result<Vec<f64>> {
    let mut qdd = |q: &[f64], qd: &[f64], tau: &[f64]| forward_dynamics(oracle, q, qd, tau);
    let mut out = qdd(&st.q, &st.qd, &st.tau)?;
    let dq = central_difference(&st.q, |x| qdd(x, &st.qd, &st.tau))?;
    let dqd = central_difference(&st.qd, |x| qdd(&st.q, x, &st.tau))?;
    let dtau = central_difference(&st.tau, |x| qdd(&st.q, &st.qd, x))?;
    out.extend(dq);
    out.extend(dqd);
    out.extend(dtau);
    Ok(out)
}

/// The reference's value of the floating-base function `name` at `st`.
fn floating_expected(oracle: &mut Oracle, name: &str, st: &State) -> Result<Vec<f64>> {
    let tree = |x: &[f64]| -> Result<Vec<f64>> {
        x.get(6..)
            .map(<[f64]>::to_vec)
            .ok_or(Error::BaseCoordinates)
    };
    let (q, qd, qdd) = (tree(&st.q)?, tree(&st.qd)?, tree(&st.qdd)?);
    Ok(match name {
        "floating_forward_dynamics" => {
            let (m, b) = floating_system(oracle, st)?;
            m.lu()
                .solve(&b)
                .ok_or(Error::SingularReference { floating: true })?
                .as_slice()
                .to_vec()
        }
        "floating_inverse_dynamics" => oracle
            .floating_inverse_dynamics(&st.base_pose, &st.base_vel, &st.base_acc, &q, &qd, &qdd)?
            .as_slice()
            .to_vec(),
        "floating_mass_matrix" => row_major(&oracle.floating_mass_matrix(&q)?),
        "floating_bias" => oracle
            .floating_bias(&st.base_pose, &st.base_vel, &q, &qd)?
            .as_slice()
            .to_vec(),
        other => return Err(Error::NoReference(other.to_string())),
    })
}

/// J̇ of frame `name` along q̇ at `st`, by a central difference of the Jacobian.
fn jacobian_dot(oracle: &mut Oracle, name: &str, st: &State) -> Result<Vec<f64>> {
    let n = st.q.len();
    let h = FD_STEP * st.q.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let at = |oracle: &mut Oracle, s: f64| {
        let q: Vec<f64> = (0..n).map(|k| st.q[k] + s * st.qd[k]).collect();
        oracle
            .frame_jacobian(&q, name, Alignment::World)
            .map(|j| row_major(&j))
            .map_err(Error::from)
    };
    let (plus, minus) = (at(oracle, h)?, at(oracle, -h)?);
    Ok(plus
        .iter()
        .zip(&minus)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect())
}

/// The reference's floating-base system `M x = [base_wrench; tau] − bias` at
/// `st` (the tree joints are the state's entries after the first six).
pub fn floating_system(oracle: &mut Oracle, st: &State) -> Result<(DMatrix<f64>, DVector<f64>)> {
    let tree = |x: &[f64]| -> Result<Vec<f64>> {
        x.get(6..)
            .map(<[f64]>::to_vec)
            .ok_or(Error::BaseCoordinates)
    };
    let (q, qd, tau) = (tree(&st.q)?, tree(&st.qd)?, tree(&st.tau)?);
    let m = oracle.floating_mass_matrix(&q)?;
    let bias = oracle.floating_bias(&st.base_pose, &st.base_vel, &q, &qd)?;
    let forces: Vec<f64> = st.base_wrench.iter().chain(&tau).copied().collect();
    Ok((m, DVector::from_vec(forces) - bias))
}

/// The relative step of the central differences: `h = FD_STEP · max(1, |x|)`.
pub const FD_STEP: f64 = 1e-6;

/// `∂f/∂x` by central differences, `f.len() × x.len()` row-major.
fn central_difference(
    x: &[f64],
    mut f: impl FnMut(&[f64]) -> Result<Vec<f64>>,
) -> Result<Vec<f64>> {
    let n = x.len();
    let mut cols = Vec::with_capacity(n);
    let mut y = x.to_vec();
    for k in 0..n {
        let h = FD_STEP * x[k].abs().max(1.0);
        y[k] = x[k] + h;
        let plus = f(&y)?;
        y[k] = x[k] - h;
        let minus = f(&y)?;
        y[k] = x[k];
        cols.push(
            plus.iter()
                .zip(&minus)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect::<Vec<f64>>(),
        );
    }
    let m = cols.first().map_or(0, Vec::len);
    Ok((0..m)
        .flat_map(|i| cols.iter().map(move |c| c[i]))
        .collect())
}

/// The worst error of one function over the states.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The function's name.
    pub function: String,
    /// The largest absolute error.
    pub max_abs: f64,
    /// The largest relative error (see the [module docs](self)).
    pub max_rel: f64,
    /// The state (index) where the relative error is largest.
    pub worst_state: usize,
}

impl Row {
    fn new(function: String) -> Row {
        Row {
            function,
            max_abs: 0.0,
            max_rel: 0.0,
            worst_state: 0,
        }
    }

    /// Records the value `got` of state `si` against `want` (`M`, `b` for forward
    /// dynamics' backward error).
    fn record(
        &mut self,
        si: usize,
        got: &[f64],
        want: &[f64],
        fd: Option<(&DMatrix<f64>, &DVector<f64>)>,
    ) {
        let abs = got
            .iter()
            .zip(want)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let rel = match fd {
            Some((m, b)) => {
                let x = DVector::from_column_slice(got);
                let r = m * &x - b;
                r.amax() / (1.0 + b.amax() + m.amax() * x.amax())
            }
            None => abs / want.iter().fold(1.0f64, |m, x| m.max(x.abs())),
        };
        let rel = if got.iter().all(|x| x.is_finite()) && got.len() == want.len() {
            rel
        } else {
            f64::INFINITY
        };
        self.max_abs = self.max_abs.max(abs);
        if rel > self.max_rel || (rel.is_nan() && !self.max_rel.is_nan()) {
            self.max_rel = rel;
            self.worst_state = si;
        }
    }
}

/// Compares every function of `unit` (as [`sdem_codegen::generate`] made it,
/// with `generated`) with the reference: `values(si, k)` gives function k's
/// output at state si.
pub fn compare(
    oracle: &mut Oracle,
    generated: &Generated,
    unit: &Unit,
    states: &[State],
    mut values: impl FnMut(usize, usize) -> Result<Vec<f64>>,
) -> Result<Vec<Row>> {
    let mut rows: Vec<Row> = unit
        .functions
        .iter()
        .map(|f| Row::new(f.program.name.clone()))
        .collect();
    for (si, st) in states.iter().enumerate() {
        for (k, kind) in generated.kinds.iter().enumerate() {
            let want = expected(oracle, generated, kind, st)?;
            let got = values(si, k)?;
            let system = solved_system(oracle, kind, st)?;
            rows[k].record(si, &got, &want, system.as_ref().map(|(m, b)| (m, b)));
        }
    }
    Ok(rows)
}

/// The inputs of function k at a state, in parameter order: an array shorter
/// than the state's takes its last entries (the floating functions' tree joints).
pub fn inputs<'a>(unit: &Unit, k: usize, st: &'a State) -> Result<Vec<&'a [f64]>> {
    unit.functions[k]
        .program
        .inputs
        .iter()
        .map(|a| {
            let x = st
                .array(&a.name)
                .ok_or_else(|| Error::UnknownInput(a.name.clone()))?;
            x.get(x.len().saturating_sub(a.len)..)
                .filter(|t| t.len() == a.len)
                .ok_or_else(|| Error::InputLength {
                    name: a.name.clone(),
                    len: a.len,
                })
        })
        .collect()
}

/// Evaluates every function of `unit` at every state in process, on `engine`;
/// the outputs by state and function (output arrays concatenated).
pub fn evaluate_in_process(
    unit: &Unit,
    states: &[State],
    engine: Engine,
) -> Result<Vec<Vec<Vec<f64>>>> {
    let programs: Vec<_> = unit.functions.iter().map(|f| &f.program).collect();
    let mut executables = engine.compile(&programs).map_err(Error::engine)?;
    states
        .iter()
        .map(|st| {
            executables
                .iter_mut()
                .enumerate()
                .map(|(k, e)| {
                    let out = e
                        .eval_to_vecs(&inputs(unit, k, st)?)
                        .map_err(Error::engine)?;
                    Ok(out.concat())
                })
                .collect()
        })
        .collect()
}

/// The system `M x = b` that forward dynamics (fixed or floating base) solves at
/// `st`, by which its values are judged; `None` for every other kind.
fn solved_system(
    oracle: &mut Oracle,
    kind: &Kind,
    st: &State,
) -> Result<Option<(DMatrix<f64>, DVector<f64>)>> {
    Ok(match kind {
        Kind::ForwardDynamics => {
            let m = oracle.mass_matrix(&st.q)?;
            let b = DVector::from_column_slice(&st.tau) - oracle.bias(&st.q, &st.qd)?;
            Some((m, b))
        }
        Kind::Floating("floating_forward_dynamics") => Some(floating_system(oracle, st)?),
        _ => None,
    })
}

/// The largest differences between two evaluations `got` and `want` of `unit`'s
/// functions at `states` (by state, then function, as [`evaluate_in_process`]
/// returns them), absolute and relative to `max(1, |want|∞)`.
/// Forward dynamics is judged as the reference judges it, by the residual
/// `|M (got − want)|∞ / (1 + |M want|∞ + |M|∞ |got|∞)`: rounding differences
/// in a solve grow with the mass matrix's condition number, its residual does not.
pub fn differences(
    oracle: &mut Oracle,
    generated: &Generated,
    unit: &Unit,
    states: &[State],
    got: &[Vec<Vec<f64>>],
    want: &[Vec<Vec<f64>>],
) -> Result<Vec<Row>> {
    let mut rows: Vec<Row> = unit
        .functions
        .iter()
        .map(|f| Row::new(f.program.name.clone()))
        .collect();
    for (si, (st, (g, w))) in states.iter().zip(got.iter().zip(want)).enumerate() {
        for (k, kind) in generated.kinds.iter().enumerate() {
            let system = solved_system(oracle, kind, st)?.map(|(m, _)| {
                let b = &m * DVector::from_column_slice(&w[k]);
                (m, b)
            });
            rows[k].record(si, &g[k], &w[k], system.as_ref().map(|(m, b)| (m, b)));
        }
    }
    Ok(rows)
}

/// Compiles the generated C source `dir/PREFIX.c` (the files `sdem build` wrote for
/// `unit` with `options`) with a test driver and `compiler`, runs it on every state,
/// and returns the outputs by state and function. Works in a fresh directory under
/// the system's temporary directory, which it removes.
pub fn evaluate_generated_c(
    dir: &Path,
    unit: &Unit,
    options: &c::Options,
    compiler: &str,
    states: &[State],
) -> Result<Vec<Vec<Vec<f64>>>> {
    let prefix = c::writer::symbols(unit, options).prefix;
    let header = dir.join(format!("{prefix}.h"));
    let source = dir.join(format!("{prefix}.c"));
    for f in [&header, &source] {
        if !f.is_file() {
            return Err(Error::SourcesMissing {
                file: f.clone(),
                dir: dir.to_path_buf(),
            });
        }
    }
    let work = scratch_dir()?;
    let result = (|| {
        std::fs::write(work.join("driver.c"), c::harness::source(unit, options)).map_err(
            |source| Error::Io {
                what: format!("writing `{}`", work.join("driver.c").display()),
                source,
            },
        )?;
        let exe = work.join("driver");
        let out = Command::new(compiler)
            .args(["-std=c99", "-O1", "-o"])
            .arg(&exe)
            .arg("-I")
            .arg(dir)
            .arg(work.join("driver.c"))
            .arg(&source)
            .arg("-lm")
            .output()
            .map_err(|source| Error::Io {
                what: format!("cannot run the C compiler `{compiler}`"),
                source,
            })?;
        if !out.status.success() {
            return Err(Error::Compile {
                compiler: compiler.to_string(),
                source_file: source.clone(),
                stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
            });
        }
        let mut input = String::new();
        for st in states {
            for k in 0..unit.functions.len() {
                let _ = write!(input, "{k}");
                for a in inputs(unit, k, st)? {
                    for x in a {
                        let _ = write!(input, " {x:e}");
                    }
                }
                input.push('\n');
            }
        }
        let lines = run(&exe, &input)?;
        let per_state = unit.functions.len();
        if lines.len() != states.len() * per_state {
            return Err(Error::ResultCount {
                printed: lines.len(),
                calls: states.len() * per_state,
            });
        }
        Ok(lines.chunks(per_state).map(<[Vec<f64>]>::to_vec).collect())
    })();
    let _ = std::fs::remove_dir_all(&work);
    result
}

fn scratch_dir() -> Result<PathBuf> {
    let base = std::env::temp_dir();
    for attempt in 0..100u32 {
        let dir = base.join(format!("sdem-verify-{}-{attempt}", std::process::id()));
        if std::fs::create_dir(&dir).is_ok() {
            return Ok(dir);
        }
    }
    Err(Error::ScratchDir(base))
}

fn run(exe: &Path, input: &str) -> Result<Vec<Vec<f64>>> {
    use std::io::Write;
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|source| Error::Io {
            what: "cannot run the compiled driver".into(),
            source,
        })?;
    let mut stdin = child
        .stdin
        .take()
        .ok_or_else(|| Error::Driver("has no stdin".into()))?;
    let text = input.to_string();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let out = child.wait_with_output().map_err(|source| Error::Io {
        what: "waiting for the compiled driver".into(),
        source,
    })?;
    let _ = writer.join();
    if !out.status.success() {
        return Err(Error::Driver(format!("failed ({})", out.status)));
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            l.split_whitespace()
                .map(|x| {
                    x.parse::<f64>()
                        .map_err(|_| Error::Driver(format!("printed `{x}`")))
                })
                .collect()
        })
        .collect()
}

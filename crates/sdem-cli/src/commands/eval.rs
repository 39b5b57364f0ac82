//! `sdem eval robot.toml --function F --states states.csv [--format csv|json]`:
//! evaluates the symbolic model at given states.
//!
//! Functions: `inverse-dynamics` (τ), `mass-matrix` (D, row-major),
//! `coriolis` (h(q, q̇)), `gravity` (g), `fk:FRAME` (the top three rows of the
//! 4×4 pose, row-major), `jacobian:FRAME` (world-aligned, 6 × dof, row-major)
//! and `jacobian-body:FRAME` (body-aligned). FRAME is a frame or link name.
//! For floating-base robots also `floating-inverse-dynamics` (base wrench,
//! then τ of the tree joints), `floating-mass-matrix`, `floating-bias` and
//! `floating-forward-dynamics` (base acceleration, then q̈ of the tree joints;
//! see docs/generated-api.md, *Floating base*), evaluated by the generated
//! program (the recursions; nothing is derived symbolically).
//!
//! The derivative functions run the optimised program that `sdem build`
//! generates (through the IR evaluator): `inverse-dynamics-derivatives` (τ,
//! ∂τ/∂q, ∂τ/∂q̇), `forward-dynamics-derivatives` (q̈, ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ)
//! and `jacobian-dot:FRAME` (J̇, world-aligned, 6 × dof). A derivative column
//! `dtau_dq_<i>_<k>` is ∂τ_i/∂q_k.
//!
//! The state file is CSV with a header: `q_<joint>` for every independent
//! joint, plus `qd_<joint>` (coriolis, inverse dynamics and every derivative
//! function), `qdd_<joint>` (inverse dynamics and its derivatives) and
//! `tau_<joint>` (forward-dynamics derivatives); other columns are ignored, blank
//! lines and lines starting with `#` skipped. The output has one row per state
//! and a header naming each value after the joints in order.
//! The floating functions read
//! `q_<joint>`, `qd_<joint>`, `qdd_<joint>` of the tree joints (after the
//! base's six coordinates) and the base state: `base_x, base_y, base_z,
//! base_qw, base_qx, base_qy, base_qz` (pose), `base_vx, base_vy, base_vz,
//! base_wx, base_wy, base_wz` (velocity, root frame), `base_dvx` … `base_dwz`
//! (its derivative), `base_fx, base_fy, base_fz, base_nx, base_ny, base_nz`
//! (the base wrench, root frame) and `tau_<joint>`, each where the function
//! takes it.

use std::fmt::Write;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::robot::RobotOutputs;
use sdem_codegen::{OptLevel, Pipeline};
use sdem_dynamics::model::{self, RenderOptions};
use sdem_dynamics::{DeriveOptions, FrameSelection, Model, PolyMatrix};
use sdem_poly::{Point, Poly};

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Comma-separated values with a header line.
    Csv,
    /// One JSON object: robot, function, joints, output names, rows of values.
    Json,
}

/// Arguments of `sdem eval`.
#[derive(clap::Args)]
pub struct Args {
    /// The robot description (robot.toml or .urdf).
    pub path: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
    /// inverse-dynamics, mass-matrix, coriolis, gravity, fk:FRAME, jacobian:FRAME,
    /// jacobian-body:FRAME, inverse-dynamics-derivatives, forward-dynamics-derivatives
    /// or jacobian-dot:FRAME.
    #[arg(long)]
    pub function: String,
    /// CSV file of states: header `q_<joint>…, qd_<joint>…, qdd_<joint>…` (`tau_<joint>…`
    /// for forward-dynamics-derivatives).
    #[arg(long)]
    pub states: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    pub format: Format,
}

/// What to evaluate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Function {
    /// τ = D q̈ + h + g.
    InverseDynamics,
    /// D(q).
    MassMatrix,
    /// h(q, q̇).
    Coriolis,
    /// g(q).
    Gravity,
    /// The pose of a frame.
    Fk(String),
    /// The world-aligned Jacobian of a frame.
    Jacobian(String),
    /// The body-aligned Jacobian of a frame.
    JacobianBody(String),
    /// τ, ∂τ/∂q, ∂τ/∂q̇ (the generated `inverse_dynamics_derivatives`).
    InverseDynamicsDerivatives,
    /// q̈, ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ (the generated `forward_dynamics_derivatives`).
    ForwardDynamicsDerivatives,
    /// J̇ of a frame (the generated `jacobian_dot_FRAME`).
    JacobianDot(String),
    /// A floating-base function (`sdem_codegen::floating::FUNCTIONS`).
    Floating(&'static str),
}

impl Function {
    /// Parses the `--function` argument.
    pub fn parse(text: &str) -> Result<Function, String> {
        let frame = |name: &str| -> Result<String, String> {
            if name.is_empty() {
                Err(format!("`{text}` needs a frame name after the colon"))
            } else {
                Ok(name.to_string())
            }
        };
        Ok(match text {
            "inverse-dynamics" => Function::InverseDynamics,
            "mass-matrix" => Function::MassMatrix,
            "coriolis" => Function::Coriolis,
            "gravity" => Function::Gravity,
            "inverse-dynamics-derivatives" => Function::InverseDynamicsDerivatives,
            "forward-dynamics-derivatives" => Function::ForwardDynamicsDerivatives,
            "floating-inverse-dynamics" => Function::Floating("floating_inverse_dynamics"),
            "floating-mass-matrix" => Function::Floating("floating_mass_matrix"),
            "floating-bias" => Function::Floating("floating_bias"),
            "floating-forward-dynamics" => Function::Floating("floating_forward_dynamics"),
            _ => {
                if let Some(f) = text.strip_prefix("fk:") {
                    Function::Fk(frame(f)?)
                } else if let Some(f) = text.strip_prefix("jacobian:") {
                    Function::Jacobian(frame(f)?)
                } else if let Some(f) = text.strip_prefix("jacobian-body:") {
                    Function::JacobianBody(frame(f)?)
                } else if let Some(f) = text.strip_prefix("jacobian-dot:") {
                    Function::JacobianDot(frame(f)?)
                } else {
                    return Err(format!(
                        "unknown function `{text}`; expected inverse-dynamics, mass-matrix, coriolis, \
                         gravity, fk:FRAME, jacobian:FRAME, jacobian-body:FRAME, \
                         inverse-dynamics-derivatives, forward-dynamics-derivatives, \
                         jacobian-dot:FRAME, floating-inverse-dynamics, floating-mass-matrix, \
                         floating-bias or floating-forward-dynamics"
                    ));
                }
            }
        })
    }

    /// The input arrays the function reads, in order (the column prefixes).
    fn arrays(&self) -> &'static [&'static str] {
        match self {
            Function::InverseDynamics | Function::InverseDynamicsDerivatives => &["q", "qd", "qdd"],
            Function::ForwardDynamicsDerivatives => &["q", "qd", "tau"],
            Function::Coriolis | Function::JacobianDot(_) => &["q", "qd"],
            _ => &["q"],
        }
    }

    /// The generated function's name, for the functions evaluated as optimised programs.
    fn generated(&self) -> Option<String> {
        match self {
            Function::InverseDynamicsDerivatives => Some("inverse_dynamics_derivatives".into()),
            Function::ForwardDynamicsDerivatives => Some("forward_dynamics_derivatives".into()),
            Function::JacobianDot(f) => Some(format!("jacobian_dot_{f}")),
            _ => None,
        }
    }

    fn options(&self) -> DeriveOptions {
        let mut o = DeriveOptions::none();
        if let Some(name) = self.generated() {
            return sdem_codegen::builder::derive_options(&[name]);
        }
        match self {
            Function::InverseDynamics => o.inverse_dynamics = true,
            Function::MassMatrix => o.mass_matrix = true,
            Function::Coriolis => o.coriolis = true,
            Function::Gravity => o.gravity = true,
            Function::Fk(f) => o.frames = FrameSelection::Named(vec![f.clone()]),
            Function::Jacobian(f) | Function::JacobianBody(f) => {
                o.frames = FrameSelection::Named(vec![f.clone()]);
                o.jacobians = true;
            }
            Function::InverseDynamicsDerivatives
            | Function::ForwardDynamicsDerivatives
            | Function::JacobianDot(_) => {}
            Function::Floating(_) => {}
        }
        o
    }
}

/// The states read from a CSV file: one `(q, qd, qdd)` (or `(q, qd, tau)`) per data line.
#[derive(Clone, Debug, PartialEq)]
pub struct States {
    /// Positions, one vector per state.
    pub q: Vec<Vec<f64>>,
    /// Velocities (empty vectors when not needed).
    pub qd: Vec<Vec<f64>>,
    /// Accelerations, or joint forces when the third array read is `tau` (empty
    /// vectors when not needed).
    pub qdd: Vec<Vec<f64>>,
}

/// Parses CSV `text` (named `file` in messages) for the `joints` (in order),
/// reading the columns `<array>_<joint>` of each of `arrays` (`q` first, then
/// `qd`, then `qdd` or `tau`).
pub fn parse_states(
    text: &str,
    file: &str,
    joints: &[&str],
    arrays: &[&str],
) -> Result<States, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        return Err(format!("{file}: no header line"));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut columns: Vec<Vec<usize>> = Vec::new();
    let needs: String = arrays
        .iter()
        .map(|a| format!("{a}_<joint>"))
        .collect::<Vec<_>>()
        .join(", ");
    for k in 0..3 {
        let Some(prefix) = arrays.get(k) else {
            columns.push(Vec::new());
            continue;
        };
        let mut idx = Vec::new();
        for j in joints {
            let want = format!("{prefix}_{j}");
            match names.iter().position(|n| *n == want) {
                Some(i) => idx.push(i),
                None => {
                    return Err(format!(
                    "{file}:{}: missing column `{want}` (the header needs {needs} for joints {})",
                    header_line + 1,
                    joints.join(", ")
                ))
                }
            }
        }
        columns.push(idx);
    }
    let mut states = States {
        q: Vec::new(),
        qd: Vec::new(),
        qdd: Vec::new(),
    };
    for (line_no, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(format!(
                "{file}:{}: {} fields, the header has {}",
                line_no + 1,
                fields.len(),
                names.len()
            ));
        }
        let read = |idx: &[usize]| -> Result<Vec<f64>, String> {
            idx.iter()
                .map(|&i| {
                    let x: f64 = fields[i].parse().map_err(|_| {
                        format!(
                            "{file}:{}: column `{}`: `{}` is not a number",
                            line_no + 1,
                            names[i],
                            fields[i]
                        )
                    })?;
                    if x.is_finite() {
                        Ok(x)
                    } else {
                        Err(format!(
                            "{file}:{}: column `{}`: `{}` is not finite",
                            line_no + 1,
                            names[i],
                            fields[i]
                        ))
                    }
                })
                .collect()
        };
        states.q.push(read(&columns[0])?);
        states.qd.push(read(&columns[1])?);
        states.qdd.push(read(&columns[2])?);
    }
    Ok(states)
}

/// The derived outputs for `function` and their column names.
fn outputs<'m>(model: &'m Model, function: &Function) -> (Vec<&'m Poly>, Vec<String>) {
    let joints = model.symbols.coordinate_names();
    let vector = |v: &'m [Poly], prefix: &str| -> (Vec<&'m Poly>, Vec<String>) {
        (
            v.iter().collect(),
            joints.iter().map(|j| format!("{prefix}_{j}")).collect(),
        )
    };
    let matrix =
        |m: &'m PolyMatrix, rows: &[String], cols: &[String]| -> (Vec<&'m Poly>, Vec<String>) {
            let mut names = Vec::new();
            for r in rows {
                for c in cols {
                    names.push(format!("{r}_{c}"));
                }
            }
            (m.entries().iter().collect(), names)
        };
    let joint_names: Vec<String> = joints.iter().map(|j| j.to_string()).collect();
    let twist_rows: Vec<String> = ["vx", "vy", "vz", "wx", "wy", "wz"]
        .map(String::from)
        .to_vec();
    match function {
        Function::InverseDynamics => {
            vector(model.inverse_dynamics.as_deref().unwrap_or(&[]), "tau")
        }
        Function::Coriolis => vector(model.coriolis.as_deref().unwrap_or(&[]), "h"),
        Function::Gravity => vector(model.gravity.as_deref().unwrap_or(&[]), "g"),
        Function::MassMatrix => {
            let rows: Vec<String> = joint_names.iter().map(|j| format!("D_{j}")).collect();
            match &model.mass_matrix {
                Some(d) => matrix(d, &rows, &joint_names),
                None => (Vec::new(), Vec::new()),
            }
        }
        Function::Fk(_) => {
            let Some(f) = model.frames.first() else {
                return (Vec::new(), Vec::new());
            };
            let pose = &f.pose;
            let mut values = Vec::new();
            let mut names = Vec::new();
            for r in 0..3 {
                for c in 0..4 {
                    values.push(pose.get(r, c));
                    names.push(format!("T{r}{c}"));
                }
            }
            (values, names)
        }
        Function::Floating(_) => (Vec::new(), Vec::new()),
        Function::Jacobian(_) | Function::JacobianBody(_) => {
            let Some(f) = model.frames.first() else {
                return (Vec::new(), Vec::new());
            };
            let j = if matches!(function, Function::Jacobian(_)) {
                f.jacobian_world.as_ref()
            } else {
                f.jacobian_body.as_ref()
            };
            match j {
                Some(j) => matrix(j, &twist_rows, &joint_names),
                None => (Vec::new(), Vec::new()),
            }
        }
        // Evaluated as optimised programs (`run_generated`), not polynomials.
        Function::InverseDynamicsDerivatives
        | Function::ForwardDynamicsDerivatives
        | Function::JacobianDot(_) => (Vec::new(), Vec::new()),
    }
}

/// Evaluates `function` of the robot at every state; the rendered table.
pub fn evaluate(
    robot: &sdem_dynamics::Robot,
    function: &Function,
    states_text: &str,
    file: &str,
    format: Format,
) -> Result<String, String> {
    if let Function::Floating(name) = function {
        return evaluate_floating(robot, name, states_text, file, format);
    }
    let model = Model::derive(robot, &function.options()).map_err(|e| e.to_string())?;
    let joints = model.symbols.coordinate_names();
    let states = parse_states(states_text, file, &joints, function.arrays())?;
    let (names, rows) = match function.generated() {
        Some(name) => run_generated(robot, &model, &name, &states)?,
        None => {
            let (polys, names) = outputs(&model, function);
            let mut rows = Vec::with_capacity(states.q.len());
            for i in 0..states.q.len() {
                let p: Point = model
                    .symbols
                    .point(&states.q[i], &states.qd[i], &states.qdd[i])
                    .map_err(|e| e.to_string())?;
                rows.push(polys.iter().map(|e| e.eval(&p)).collect::<Vec<f64>>());
            }
            (names, rows)
        }
    };
    let joints: Vec<String> = joints.iter().map(|j| j.to_string()).collect();
    Ok(render(robot, function, &joints, &names, &rows, format))
}

/// The CSV columns of the floating functions' base arrays.
fn base_columns(array: &str) -> Option<Vec<String>> {
    let names: &[&str] = match array {
        "base_pose" => &["x", "y", "z", "qw", "qx", "qy", "qz"],
        "base_vel" => &["vx", "vy", "vz", "wx", "wy", "wz"],
        "base_acc" => &["dvx", "dvy", "dvz", "dwx", "dwy", "dwz"],
        "base_wrench" => &["fx", "fy", "fz", "nx", "ny", "nz"],
        _ => return None,
    };
    Some(names.iter().map(|n| format!("base_{n}")).collect())
}

/// A floating function by its generated program, on the CSV columns it takes.
fn evaluate_floating(
    robot: &sdem_dynamics::Robot,
    name: &'static str,
    text: &str,
    file: &str,
    format: Format,
) -> Result<String, String> {
    let program = sdem_codegen::floating::program(robot, name).map_err(|e| e.to_string())?;
    let joints: Vec<String> = robot.joints[6..].iter().map(|j| j.name.clone()).collect();
    let mut columns: Vec<Vec<String>> = Vec::new();
    for input in &program.inputs {
        columns.push(match base_columns(&input.name) {
            Some(c) => c,
            None => joints
                .iter()
                .map(|j| format!("{}_{j}", input.name))
                .collect(),
        });
    }
    let table = read_columns(text, file, &columns.concat())?;
    let mut evaluator =
        sdem_codegen::ir::eval::Evaluator::new(&program).map_err(|e| e.to_string())?;
    let mut rows = Vec::with_capacity(table.len());
    for row in &table {
        let mut at = 0;
        let arrays: Vec<&[f64]> = columns
            .iter()
            .map(|c| {
                let a = &row[at..at + c.len()];
                at += c.len();
                a
            })
            .collect();
        let out = evaluator.eval_to_vecs(&arrays).map_err(|e| e.to_string())?;
        rows.push(out.concat());
    }
    let coordinates: Vec<String> = [
        "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(joints.iter().cloned())
    .collect();
    let base = ["fx", "fy", "fz", "nx", "ny", "nz"];
    let names: Vec<String> = match name {
        "floating_mass_matrix" => coordinates
            .iter()
            .flat_map(|r| coordinates.iter().map(move |c| format!("M_{r}_{c}")))
            .collect(),
        "floating_bias" => coordinates.iter().map(|c| format!("bias_{c}")).collect(),
        "floating_forward_dynamics" => base_columns("base_acc")
            .unwrap_or_default()
            .into_iter()
            .chain(joints.iter().map(|j| format!("qdd_{j}")))
            .collect(),
        _ => base
            .iter()
            .map(|b| format!("base_{b}"))
            .chain(joints.iter().map(|j| format!("tau_{j}")))
            .collect(),
    };
    Ok(render(
        robot,
        &Function::Floating(name),
        &joints,
        &names,
        &rows,
        format,
    ))
}

/// Reads the named columns of a CSV table (header first; other columns ignored,
/// blank and `#` lines skipped), one row of values per data line.
fn read_columns(text: &str, file: &str, wanted: &[String]) -> Result<Vec<Vec<f64>>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        return Err(format!("{file}: no header line"));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let idx = wanted
        .iter()
        .map(|w| {
            names.iter().position(|n| n == w).ok_or_else(|| {
                format!(
                    "{file}:{}: missing column `{w}` (the header needs {})",
                    header_line + 1,
                    wanted.join(", ")
                )
            })
        })
        .collect::<Result<Vec<usize>, String>>()?;
    lines
        .map(|(line_no, line)| {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(format!(
                    "{file}:{}: {} fields, the header has {}",
                    line_no + 1,
                    fields.len(),
                    names.len()
                ));
            }
            idx.iter()
                .map(|&i| {
                    fields[i]
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            format!(
                                "{file}:{}: column `{}`: `{}` is not a finite number",
                                line_no + 1,
                                names[i],
                                fields[i]
                            )
                        })
                })
                .collect()
        })
        .collect()
}

/// The table of values in `format`.
fn render(
    robot: &sdem_dynamics::Robot,
    function: &Function,
    joints: &[String],
    names: &[String],
    rows: &[Vec<f64>],
    format: Format,
) -> String {
    let mut out = String::new();
    match format {
        Format::Csv => {
            out.push_str(&names.join(","));
            out.push('\n');
            for row in rows {
                let cells: Vec<String> = row.iter().map(|x| x.to_string()).collect();
                out.push_str(&cells.join(","));
                out.push('\n');
            }
        }
        Format::Json => {
            let quoted = |v: &[String]| {
                v.iter()
                    .map(|s| json_string(s))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let _ = writeln!(out, "{{");
            let _ = writeln!(out, "  \"robot\": {},", json_string(&robot.name));
            let _ = writeln!(
                out,
                "  \"function\": {},",
                json_string(&function_name(function))
            );
            let _ = writeln!(out, "  \"joints\": [{}],", quoted(joints));
            let _ = writeln!(out, "  \"outputs\": [{}],", quoted(names));
            let _ = writeln!(out, "  \"values\": [");
            for (i, row) in rows.iter().enumerate() {
                let cells: Vec<String> = row.iter().map(|x| x.to_string()).collect();
                let sep = if i + 1 < rows.len() { "," } else { "" };
                let _ = writeln!(out, "    [{}]{sep}", cells.join(", "));
            }
            let _ = writeln!(out, "  ]");
            let _ = writeln!(out, "}}");
        }
    }
    out
}

/// Runs the optimised program of the generated function `name` (as `sdem build`
/// makes it, `-O2`, `--method auto`) at every state; column names and rows.
fn run_generated(
    robot: &sdem_dynamics::Robot,
    model: &Model,
    name: &str,
    states: &States,
) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let outputs = RobotOutputs::from_model(model)
        .map_err(|e| e.to_string())?
        .with_robot(robot);
    let kinds = outputs
        .select(&[name.to_string()])
        .map_err(|e| e.to_string())?;
    let (unit, _) = outputs
        .compile(&kinds, &Pipeline::new(OptLevel::O2))
        .map_err(|e| e.to_string())?;
    let program = &unit.functions[0].program;
    let joints: Vec<String> = outputs.joints.iter().map(|j| j.name.clone()).collect();
    let twist = ["vx", "vy", "vz", "wx", "wy", "wz"].map(String::from);
    let mut names = Vec::new();
    for o in &program.outputs {
        match o.shape.as_slice() {
            [_] => names.extend(joints.iter().map(|j| format!("{}_{j}", o.name))),
            [r, _] => {
                let rows: &[String] = if o.name == "Jdot" && *r == 6 {
                    &twist
                } else {
                    &joints
                };
                for row in rows {
                    names.extend(joints.iter().map(|j| format!("{}_{row}_{j}", o.name)));
                }
            }
            _ => return Err(format!("{name}: output {} has an unexpected shape", o.name)),
        }
    }
    let mut ev = Evaluator::new(program).map_err(|e| e.to_string())?;
    let mut rows = Vec::with_capacity(states.q.len());
    for i in 0..states.q.len() {
        let all = [&states.q[i], &states.qd[i], &states.qdd[i]];
        let inputs: Vec<&[f64]> = all[..program.inputs.len()]
            .iter()
            .map(|v| v.as_slice())
            .collect();
        let out = ev.eval_to_vecs(&inputs).map_err(|e| e.to_string())?;
        rows.push(out.concat());
    }
    Ok((names, rows))
}

fn function_name(f: &Function) -> String {
    match f {
        Function::InverseDynamics => "inverse-dynamics".into(),
        Function::MassMatrix => "mass-matrix".into(),
        Function::Coriolis => "coriolis".into(),
        Function::Gravity => "gravity".into(),
        Function::Fk(n) => format!("fk:{n}"),
        Function::Jacobian(n) => format!("jacobian:{n}"),
        Function::JacobianBody(n) => format!("jacobian-body:{n}"),
        Function::InverseDynamicsDerivatives => "inverse-dynamics-derivatives".into(),
        Function::ForwardDynamicsDerivatives => "forward-dynamics-derivatives".into(),
        Function::JacobianDot(n) => format!("jacobian-dot:{n}"),
        Function::Floating(n) => n.replace('_', "-"),
    }
}

/// A JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn fail(message: &str) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(1)
}

/// Runs the command.
pub fn run(args: &Args) -> ExitCode {
    let function = match Function::parse(&args.function) {
        Ok(f) => f,
        Err(e) => return fail(&e),
    };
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
    let file = display(&args.states);
    let text = match std::fs::read_to_string(&args.states) {
        Ok(t) => t,
        Err(e) => return fail(&format!("cannot read {file}: {e}")),
    };
    match evaluate(&robot, &function, &text, &file, args.format) {
        Ok(out) => {
            print!("{out}");
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e),
    }
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn functions_parse() {
        assert_eq!(Function::parse("gravity").unwrap(), Function::Gravity);
        assert_eq!(
            Function::parse("fk:tool").unwrap(),
            Function::Fk("tool".into())
        );
        assert_eq!(
            Function::parse("jacobian-body:t").unwrap(),
            Function::JacobianBody("t".into())
        );
        assert!(Function::parse("fk:").is_err());
        assert_eq!(
            Function::parse("jacobian-dot:tool").unwrap(),
            Function::JacobianDot("tool".into())
        );
        assert_eq!(
            Function::parse("forward-dynamics-derivatives").unwrap(),
            Function::ForwardDynamicsDerivatives
        );
        assert_eq!(
            Function::parse("floating-bias").unwrap(),
            Function::Floating("floating_bias")
        );
        assert_eq!(
            Function::parse("floating-forward-dynamics").unwrap(),
            Function::Floating("floating_forward_dynamics")
        );
        assert!(Function::parse("energy")
            .unwrap_err()
            .contains("unknown function"));
    }

    #[test]
    fn states_parse_and_report_errors_with_lines() {
        let text = "# comment\nt,q_a,q_b,qd_a,qd_b\n0,1,2,3,4\n\n1,5,6,7,8\n";
        let s = parse_states(text, "s.csv", &["a", "b"], &["q", "qd"]).unwrap();
        assert_eq!(s.q, vec![vec![1.0, 2.0], vec![5.0, 6.0]]);
        assert_eq!(s.qd, vec![vec![3.0, 4.0], vec![7.0, 8.0]]);
        assert!(s.qdd.iter().all(Vec::is_empty));
        let e = parse_states(text, "s.csv", &["a", "b"], &["q", "qd", "qdd"]).unwrap_err();
        assert!(e.starts_with("s.csv:2: missing column `qdd_a`"), "{e}");
        let e = parse_states(text, "s.csv", &["a", "b"], &["q", "qd", "tau"]).unwrap_err();
        assert_eq!(
            e,
            "s.csv:2: missing column `tau_a` (the header needs q_<joint>, qd_<joint>, \
             tau_<joint> for joints a, b)"
        );
        let e = parse_states("q_a\n1\nx\n", "s.csv", &["a"], &["q"]).unwrap_err();
        assert_eq!(e, "s.csv:3: column `q_a`: `x` is not a number");
        let e = parse_states("q_a,q_b\n1\n", "s.csv", &["a", "b"], &["q"]).unwrap_err();
        assert_eq!(e, "s.csv:2: 1 fields, the header has 2");
        assert!(parse_states("", "s.csv", &["a"], &["q"]).is_err());
    }
}

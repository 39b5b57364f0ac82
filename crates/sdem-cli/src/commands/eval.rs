//! `sdem eval robot.toml --function F --states states.csv [--format csv|json]`:
//! evaluates one function at given states.
//!
//! F is any function `sdem build` generates, by the same name
//! (`inverse_dynamics` or `inverse-dynamics`, `mass_matrix`, `coriolis`,
//! `gravity`, `forward_dynamics`, `fk_FRAME` or `fk:FRAME`, `jacobian_FRAME`,
//! `regressor`, `friction`, `inverse_dynamics_derivatives`,
//! `forward_dynamics_derivatives`, `jacobian_dot_FRAME`, the floating-base
//! functions, …): it runs the optimised program `sdem build` writes for the
//! same options (`-O`, `--method`, `--max-terms`, `--friction`; made by the same
//! `sdem_codegen::generate`), compiled in process by the JIT (`--engine interp`:
//! through the IR interpreter). Two extras have no
//! generated function and are evaluated from the derived polynomials:
//! `jacobian-body:FRAME` (the body-aligned Jacobian) and `fk:BODY` /
//! `jacobian:BODY` for a body that is not a named frame.
//!
//! The state file is CSV with a header: `<input>_<joint>` for every input array
//! the function takes (`q_<joint>`, `qd_<joint>`, `qdd_<joint>` or
//! `tau_<joint>`), joints in coordinate order; other columns are ignored, blank
//! lines and lines starting with `#` skipped. The output has one row per state
//! and a header naming each value `<output>_<row>[_<column>]` after the joints
//! (`tau_j1`, `M_j1_j2`; the Jacobians' rows `vx vy vz wx wy wz`; the transform's
//! three top rows as `T00` … `T23`). A derivative column `dtau_dq_<i>_<k>` is
//! ∂τ_i/∂q_k.
//! The floating functions read
//! `q_<joint>`, `qd_<joint>`, `qdd_<joint>` of the tree joints (after the
//! base's six coordinates) and the base state: `base_x, base_y, base_z,
//! base_qw, base_qx, base_qy, base_qz` (pose), `base_vx, base_vy, base_vz,
//! base_wx, base_wy, base_wz` (velocity, root frame), `base_dvx` … `base_dwz`
//! (its derivative), `base_fx, base_fy, base_fz, base_nx, base_ny, base_nz`
//! (the base wrench, root frame) and `tau_<joint>`, each where the function
//! takes it.

use super::failure::Failure;
use std::fmt::Write;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::generate_args::GenerateArgs;
use sdem_cli::engine::{Engine, Executable};
use sdem_codegen::api::catalogue::normalise;
use sdem_codegen::{generate, Program};
use sdem_dynamics::model::{self, RenderOptions};
use sdem_dynamics::{DeriveOptions, FrameSelection, Model, PolyMatrix, Robot};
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
    /// A generated function, by its `sdem build` name (`_` or `-`; `fk:FRAME` for
    /// fk_FRAME), or jacobian-body:FRAME.
    #[arg(long)]
    pub function: String,
    /// CSV file of states: header `q_<joint>…, qd_<joint>…, qdd_<joint>…` (or
    /// `tau_<joint>…`), as the function takes them.
    #[arg(long)]
    pub states: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    pub format: Format,
    /// How the program is generated, as for `sdem build`.
    #[command(flatten)]
    pub generate: GenerateArgs,
    /// Also write the IR of the program evaluated into this directory (FUNCTION.ir).
    #[arg(long, value_name = "DIR")]
    pub emit_ir: Option<PathBuf>,
    /// What runs the generated program.
    #[arg(long, value_enum, default_value = "jit")]
    pub engine: super::EngineArg,
}

/// What to evaluate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Function {
    /// A function of the generated API, by its name as given.
    Generated(String),
    /// The body-aligned Jacobian of a frame or body (from the polynomials).
    JacobianBody(String),
    /// The pose of a body that is not a named frame (from the polynomials).
    BodyFk(String),
    /// The world-aligned Jacobian of a body that is not a named frame.
    BodyJacobian(String),
}

impl Function {
    /// Parses the `--function` argument for `robot`.
    pub fn parse(text: &str, robot: &Robot) -> Result<Function, String> {
        let key = normalise(text);
        let frame_of = |prefix: &str| key.strip_prefix(prefix).filter(|f| !f.is_empty());
        if text.ends_with(':') {
            return Err(format!("`{text}` needs a frame name after the colon"));
        }
        if let Some(f) = frame_of("jacobian_body_") {
            return Ok(Function::JacobianBody(original(text, f)));
        }
        let is_frame = |f: &str| robot.frames.iter().any(|x| normalise(&x.name) == f);
        let is_body = |f: &str| robot.bodies.iter().any(|b| normalise(&b.name) == f);
        for (prefix, make) in [
            ("fk_", Function::BodyFk as fn(String) -> Function),
            ("jacobian_", Function::BodyJacobian),
        ] {
            let Some(f) = frame_of(prefix) else { continue };
            if key.starts_with("jacobian_dot_") || is_frame(f) {
                break;
            }
            if is_body(f) {
                return Ok(make(original(text, f)));
            }
            return Err(format!("no frame or body named `{}`", original(text, f)));
        }
        Ok(Function::Generated(text.to_string()))
    }
}

/// The frame part of `text` as written (its last `len` characters).
fn original(text: &str, frame: &str) -> String {
    let n = frame.chars().count();
    let skip = text.chars().count().saturating_sub(n);
    text.chars().skip(skip).collect()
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

/// `program` prepared for evaluation by `engine`.
fn executable(program: &Program, engine: Engine) -> Result<Executable, Failure> {
    let mut e = engine.compile(&[program])?;
    Ok(e.remove(0))
}

/// The derived polynomials of an eval-only `function` and their column names.
fn polynomials<'m>(model: &'m Model, function: &Function) -> (Vec<&'m Poly>, Vec<String>) {
    let joints: Vec<String> = model
        .symbols
        .coordinate_names()
        .iter()
        .map(|j| j.to_string())
        .collect();
    let twist: Vec<String> = TWIST.map(String::from).to_vec();
    let matrix = |m: &'m PolyMatrix, prefix: &str| -> (Vec<&'m Poly>, Vec<String>) {
        let names = twist
            .iter()
            .flat_map(|r| joints.iter().map(move |c| format!("{prefix}_{r}_{c}")))
            .collect();
        (m.entries().iter().collect(), names)
    };
    let Some(f) = model.frames.first() else {
        return (Vec::new(), Vec::new());
    };
    match function {
        Function::BodyFk(_) => {
            let mut values = Vec::new();
            let mut names = Vec::new();
            for r in 0..3 {
                for c in 0..4 {
                    values.push(f.pose.get(r, c));
                    names.push(format!("T{r}{c}"));
                }
            }
            (values, names)
        }
        Function::BodyJacobian(_) => match &f.jacobian_world {
            Some(j) => matrix(j, "J"),
            None => (Vec::new(), Vec::new()),
        },
        Function::JacobianBody(_) => match &f.jacobian_body {
            Some(j) => matrix(j, "J"),
            None => (Vec::new(), Vec::new()),
        },
        Function::Generated(_) => (Vec::new(), Vec::new()),
    }
}

/// The rows of a Jacobian: linear, then angular velocity.
const TWIST: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];

/// Evaluates `function` of the robot at every state, as `args` (the command's
/// format, generation options, `--emit-ir` and engine) say; the rendered table.
pub fn evaluate(
    robot: &Robot,
    function: &Function,
    states_text: &str,
    file: &str,
    args: &Args,
) -> Result<String, Failure> {
    let format = args.format;
    let (frame, jacobians) = match function {
        Function::Generated(name) => {
            return evaluate_generated(robot, name, states_text, file, args)
        }
        Function::BodyFk(f) => (f, false),
        Function::BodyJacobian(f) | Function::JacobianBody(f) => (f, true),
    };
    // The chain's program grows linearly with the depth, the polynomials do not.
    if let Some(program) = chain_program(robot, function) {
        let joints: Vec<String> = robot
            .independent_joints()
            .iter()
            .map(|&j| robot.joints[j].name.clone())
            .collect();
        let engine = Engine::from(args.engine);
        return evaluate_program(robot, &program, &joints, states_text, file, format, engine);
    }
    let options = DeriveOptions {
        frames: FrameSelection::Named(vec![frame.clone()]),
        jacobians,
        ..DeriveOptions::none()
    };
    let model = Model::derive(robot, &options)?;
    let joints = model.symbols.coordinate_names();
    let states = parse_states(states_text, file, &joints, &["q"])?;
    let (polys, names) = polynomials(&model, function);
    let mut rows = Vec::with_capacity(states.q.len());
    for i in 0..states.q.len() {
        let p: Point = model
            .symbols
            .point(&states.q[i], &states.qd[i], &states.qdd[i])?;
        rows.push(polys.iter().map(|e| e.eval(&p)).collect::<Vec<f64>>());
    }
    let joints: Vec<String> = joints.iter().map(|j| j.to_string()).collect();
    let name = match function {
        Function::BodyFk(f) => format!("fk:{f}"),
        Function::BodyJacobian(f) => format!("jacobian:{f}"),
        _ => format!("jacobian-body:{frame}"),
    };
    Ok(render(robot, &name, &joints, &names, &rows, format))
}

/// The generated program of `name` (as `sdem build` makes it with these
/// options) at every state.
fn evaluate_generated(
    robot: &Robot,
    name: &str,
    states_text: &str,
    file: &str,
    args: &Args,
) -> Result<String, Failure> {
    let (format, generate_args, emit_ir) = (args.format, &args.generate, args.emit_ir.as_deref());
    let engine = Engine::from(args.engine);
    let options = generate_args.options(&[name.to_string()]);
    let (unit, _) = generate(robot, &options)?;
    if let Some(dir) = emit_ir {
        super::generate_args::emit_ir(dir, &unit)?;
    }
    let function = unit
        .functions
        .first()
        .ok_or_else(|| format!("{name}: nothing was generated"))?;
    let program = &function.program;
    if sdem_codegen::floating::FUNCTIONS.contains(&program.name.as_str()) {
        return evaluate_floating(robot, program, states_text, file, format, engine);
    }
    let joints: Vec<String> = unit.joints.iter().map(|j| j.name.clone()).collect();
    evaluate_program(robot, program, &joints, states_text, file, format, engine)
}

/// A body's pose or world-aligned Jacobian by the chain of frame products
/// (`sdem_codegen::lower::kinematics`, couplings through `lower::coupled`), named
/// as the table calls it; `None` where the chain does not apply.
fn chain_program(robot: &Robot, function: &Function) -> Option<Program> {
    use sdem_codegen::lower::{coupled, kinematics};
    if !sdem_codegen::robot::RobotOutputs::recursion_applies(robot) {
        return None;
    }
    match function {
        Function::BodyFk(f) => coupled::lower(robot, |r| kinematics::fk(r, f, &format!("fk:{f}"))),
        Function::BodyJacobian(f) => coupled::lower(robot, |r| {
            kinematics::jacobian(r, f, &format!("jacobian:{f}"))
        }),
        _ => None,
    }
}

/// `program` (inputs among `q`, `qd`, `qdd`, over `joints`) at every state.
fn evaluate_program(
    robot: &Robot,
    program: &Program,
    joints: &[String],
    states_text: &str,
    file: &str,
    format: Format,
    engine: Engine,
) -> Result<String, Failure> {
    let arrays: Vec<&str> = program.inputs.iter().map(|i| i.name.as_str()).collect();
    if arrays.len() > 3 || arrays.contains(&"pi") {
        return Err(format!(
            "{}: inputs {} cannot be read from a state file",
            program.name,
            arrays.join(", ")
        )
        .into());
    }
    let names = column_names(program, joints)?;
    let joint_refs: Vec<&str> = joints.iter().map(String::as_str).collect();
    let states = parse_states(states_text, file, &joint_refs, &arrays)?;
    let keep = kept_values(program);
    let mut ev = executable(program, engine)?;
    let mut rows = Vec::with_capacity(states.q.len());
    for i in 0..states.q.len() {
        let all = [&states.q[i], &states.qd[i], &states.qdd[i]];
        let inputs: Vec<&[f64]> = all[..arrays.len()].iter().map(|v| v.as_slice()).collect();
        let out = ev.eval_to_vecs(&inputs)?.concat();
        rows.push(keep.iter().map(|&k| out[k]).collect());
    }
    Ok(render(robot, &program.name, joints, &names, &rows, format))
}

/// The indices of the program's output values shown (all but the transform's
/// constant last row).
fn kept_values(program: &Program) -> Vec<usize> {
    let mut keep = Vec::new();
    let mut at = 0;
    for o in &program.outputs {
        let len = o.values.len();
        let shown = if o.name == "T" && o.shape == [4, 4] {
            12
        } else {
            len
        };
        keep.extend(at..at + shown);
        at += len;
    }
    keep
}

/// The column names of a program's outputs: `<output>_<joint>` for vectors,
/// `<output>_<row>_<column>` for matrices (rows and columns named after the
/// joints, the twist components of a Jacobian, or numbered), `T00` … `T23` for
/// the transform.
fn column_names(program: &Program, joints: &[String]) -> Result<Vec<String>, String> {
    let n = joints.len();
    let mut names = Vec::new();
    for o in &program.outputs {
        let twist = matches!(o.name.as_str(), "J" | "Jdot");
        let label = |len: usize, k: usize, rows: bool| -> String {
            if rows && twist && len == 6 {
                TWIST[k].to_string()
            } else if len == n {
                joints[k].clone()
            } else {
                k.to_string()
            }
        };
        match o.shape.as_slice() {
            [4, 4] if o.name == "T" => {
                for r in 0..3 {
                    names.extend((0..4).map(|c| format!("T{r}{c}")));
                }
            }
            [len] => {
                names.extend((0..*len).map(|k| format!("{}_{}", o.name, label(*len, k, false))))
            }
            [r, c] => {
                for i in 0..*r {
                    for k in 0..*c {
                        names.push(format!(
                            "{}_{}_{}",
                            o.name,
                            label(*r, i, true),
                            label(*c, k, false)
                        ));
                    }
                }
            }
            _ => {
                return Err(format!(
                    "{}: output {} has an unexpected shape",
                    program.name, o.name
                ))
            }
        }
    }
    Ok(names)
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
    robot: &Robot,
    program: &Program,
    text: &str,
    file: &str,
    format: Format,
    engine: Engine,
) -> Result<String, Failure> {
    let name = program.name.as_str();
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
    let mut evaluator = executable(program, engine)?;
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
        let out = evaluator.eval_to_vecs(&arrays)?;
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
    Ok(render(robot, name, &joints, &names, &rows, format))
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
    robot: &Robot,
    function: &str,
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
            let _ = writeln!(out, "  \"function\": {},", json_string(function));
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
    let function = match Function::parse(&args.function, &robot) {
        Ok(f) => f,
        Err(e) => return fail(&e),
    };
    let file = display(&args.states);
    let text = match std::fs::read_to_string(&args.states) {
        Ok(t) => t,
        Err(e) => return fail(format!("cannot read {file}: {e}")),
    };
    match evaluate(&robot, &function, &text, &file, args) {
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
        let robot = sdem_num::fixtures::planar_two_link(1.0, 0.8, 2.0, 1.5);
        let body = robot.bodies[1].name.clone();
        let parse = |text: &str| Function::parse(text, &robot);
        assert_eq!(
            parse("gravity").unwrap(),
            Function::Generated("gravity".into())
        );
        assert_eq!(
            parse("jacobian-body:t").unwrap(),
            Function::JacobianBody("t".into())
        );
        assert!(parse("fk:").is_err());
        assert_eq!(
            parse(&format!("fk:{body}")).unwrap(),
            Function::BodyFk(body.clone())
        );
        assert_eq!(
            parse(&format!("jacobian_{body}")).unwrap(),
            Function::BodyJacobian(body.clone())
        );
        assert!(parse("fk:nowhere")
            .unwrap_err()
            .contains("no frame or body named `nowhere`"));
        assert_eq!(
            parse("jacobian-dot:tool").unwrap(),
            Function::Generated("jacobian-dot:tool".into())
        );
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

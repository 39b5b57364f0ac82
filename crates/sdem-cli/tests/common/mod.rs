//! Helpers shared by the command-line tests: the example robots, the `sdem`
//! binary and its output.
// Each test binary includes this module and uses its own subset of it.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::{Command, Output};

use sdem_cli::verify::State;
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::robot::Kind;
use sdem_codegen::Program;
use sdem_dynamics::Robot;

/// The five dynamics functions, in API order.
pub const DYNAMICS: [Kind; 5] = [
    Kind::InverseDynamics,
    Kind::MassMatrix,
    Kind::Coriolis,
    Kind::Gravity,
    Kind::ForwardDynamics,
];

/// `examples/NAME` of the repository.
pub fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// The robot of `examples/NAME`.
pub fn robot(name: &str) -> Robot {
    sdem_dynamics::model::load(example(name)).expect("the example loads")
}

/// `program`'s outputs, concatenated, at `st`, with `pi` for the input of that name.
pub fn run(program: &Program, st: &State, pi: &[f64]) -> Vec<f64> {
    let inputs: Vec<&[f64]> = program
        .inputs
        .iter()
        .map(|i| match i.name.as_str() {
            "pi" => pi,
            name => st.array(name).expect("the state has every input"),
        })
        .collect();
    Evaluator::new(program)
        .expect("a valid program")
        .eval_to_vecs(&inputs)
        .expect("evaluates")
        .concat()
}

/// Every robot description (`.toml`, `.urdf`) in `examples/`, sorted.
pub fn examples() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(example(""))
        .expect("the examples directory")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
        .collect();
    paths.sort();
    paths
}

/// Runs the `sdem` binary with `args`, colour off.
pub fn sdem<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sdem"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("sdem runs")
}

/// Standard output and standard error, together.
pub fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

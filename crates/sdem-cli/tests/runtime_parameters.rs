//! Runtime inertial parameters (`--params runtime`): the generated dynamics with
//! an input `pi` equal the numeric reference of the robot whose inertias are
//! `pi`, and with the robot's own parameters they equal the constant-folded
//! functions.

use sdem_cli::verify::{expected, random_states};
use sdem_codegen::api::Generated;
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_codegen::robot::RobotOutputs;
use sdem_codegen::Program;
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_num::fixtures::{random_tree, SplitMix64};
use sdem_num::Oracle;

/// The constant-folded and the runtime-parameter outputs of `robot`.
mod common;
use common::{robot as example, run, DYNAMICS};

fn outputs(robot: &Robot) -> (RobotOutputs, RobotOutputs) {
    let options = DeriveOptions {
        regressor: true,
        ..DeriveOptions::dynamics()
    };
    let model = Model::derive(robot, &options).unwrap();
    let folded = RobotOutputs::from_model(&model).unwrap();
    let runtime = folded.clone().with_runtime_parameters().unwrap();
    (folded, runtime)
}

fn programs(outputs: &RobotOutputs, level: OptLevel) -> Vec<Program> {
    let (unit, _) = outputs.compile(&DYNAMICS, &Pipeline::new(level)).unwrap();
    unit.functions.into_iter().map(|f| f.program).collect()
}

fn parameters(robot: &Robot) -> Vec<f64> {
    robot.bodies[1..]
        .iter()
        .flat_map(|b| b.inertia.standard_parameters())
        .collect()
}

fn close(got: &[f64], want: &[f64], tol: f64) -> bool {
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    got.len() == want.len()
        && got
            .iter()
            .zip(want)
            .all(|(a, b)| (a - b).abs() <= tol * scale)
}

/// Random physical inertias into a copy of `robot`; the generated functions at
/// those `pi` against the reference on the copy, and at the robot's own `pi`
/// against the constant-folded functions.
fn check(robot: &Robot, level: OptLevel, seed: u64) {
    let (folded, runtime) = outputs(robot);
    let p = runtime.runtime_parameters.unwrap();
    assert_eq!(p, 10 * (robot.bodies.len() - 1));
    let with_pi = programs(&runtime, level);
    let constant = programs(&folded, level);
    for prog in &with_pi {
        assert_eq!(prog.inputs.last().unwrap().name, "pi", "{}", prog.name);
        assert_eq!(prog.inputs.last().unwrap().len, p);
    }
    let mut rng = SplitMix64::new(seed);
    let states = random_states(robot.joints.len(), 3, seed);
    let own = parameters(robot);
    for st in &states {
        for (a, b) in with_pi.iter().zip(&constant) {
            let (got, want) = (run(a, st, &own), run(b, st, &[]));
            assert!(close(&got, &want, 1e-9), "{}: {got:?} vs {want:?}", a.name);
        }
        let mut other = robot.clone();
        for body in &mut other.bodies[1..] {
            body.inertia = rng.inertia();
        }
        let pi = parameters(&other);
        let mut oracle = Oracle::new(&other).unwrap();
        for (kind, prog) in DYNAMICS.iter().zip(&with_pi) {
            let want =
                expected(&mut oracle, &Generated::of(&runtime, Vec::new()), kind, st).unwrap();
            let got = run(prog, st, &pi);
            assert!(
                close(&got, &want, 1e-8),
                "{}: {got:?} vs {want:?}",
                prog.name
            );
        }
    }
}

#[test]
fn puma560_with_runtime_parameters_matches_the_reference() {
    check(&example("puma560.toml"), OptLevel::O2, 1);
}

#[test]
fn arm7_with_runtime_parameters_matches_the_reference() {
    check(&example("arm7.urdf"), OptLevel::O1, 2);
}

#[test]
fn tree_with_runtime_parameters_matches_the_reference() {
    check(&random_tree(3, 5), OptLevel::O2, 3);
}

#[test]
fn regressor_is_required() {
    let model = Model::derive(&random_tree(4, 2), &DeriveOptions::dynamics()).unwrap();
    let outputs = RobotOutputs::from_model(&model).unwrap();
    assert!(outputs.with_runtime_parameters().is_err());
}

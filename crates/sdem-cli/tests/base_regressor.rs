//! The generated base regressor and the `runtime-base` dynamics: `Y_b π_b` equals the
//! reference's torque at random states (`π_b = K π` from the robot's own standard
//! parameters, then its friction coefficients), the runtime-base functions at `π_b`
//! equal the constant-folded ones, and a base map of another robot is refused.

use nalgebra::DVector;
use sdem_cli::base::base_map;
use sdem_cli::verify::{expected, random_states};
use sdem_codegen::api::Generated;
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_codegen::robot::{Kind, RobotOutputs};
use sdem_codegen::Program;
use sdem_dynamics::{DeriveOptions, Friction, Model, Robot};
use sdem_num::fixtures::random_tree;
use sdem_num::identify::BaseParameters;
use sdem_num::Oracle;

mod common;
use common::{robot as example, run, DYNAMICS};

fn outputs(robot: &Robot) -> RobotOutputs {
    let options = DeriveOptions {
        regressor: true,
        ..DeriveOptions::dynamics()
    };
    let model = Model::derive(robot, &options).unwrap();
    RobotOutputs::from_model(&model)
        .unwrap()
        .with_friction(robot)
        .unwrap()
        .with_base_parameters(&base_map(robot).unwrap())
        .unwrap()
}

fn programs(outputs: &RobotOutputs, kinds: &[Kind], level: OptLevel) -> Vec<Program> {
    let (unit, _) = outputs.compile(kinds, &Pipeline::new(level)).unwrap();
    unit.functions.into_iter().map(|f| f.program).collect()
}

fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    assert_eq!(got.len(), want.len(), "{what}");
    for (a, b) in got.iter().zip(want) {
        assert!((a - b).abs() <= tol * scale, "{what}: {got:?} vs {want:?}");
    }
}

/// `π_b`: `K π` of the robot's standard parameters, then its friction coefficients.
fn base_parameters(robot: &Robot) -> Vec<f64> {
    let base = BaseParameters::find(robot).unwrap();
    let oracle = Oracle::new(robot).unwrap().with_friction(true);
    let mut pb = base.to_base(oracle.parameters().as_slice()).unwrap();
    let f = oracle.friction_parameters();
    pb = DVector::from_iterator(pb.len() + f.len(), pb.iter().chain(f.iter()).copied());
    pb.as_slice().to_vec()
}

fn check(robot: &Robot, level: OptLevel, seed: u64) {
    let out = outputs(robot);
    let base = out.base.as_ref().unwrap();
    let found = BaseParameters::find(robot).unwrap();
    assert_eq!(
        base.count,
        found.count() + 2 * robot.friction_joints().len()
    );
    let yb = &programs(&out, &[Kind::BaseRegressor], level)[0];
    assert_eq!(yb.outputs[0].shape, vec![robot.dof(), base.count]);
    let pb = base_parameters(robot);
    let mut oracle = Oracle::new(robot).unwrap().with_friction(true);
    let runtime = out.clone().with_runtime_base_parameters().unwrap();
    assert_eq!(runtime.runtime_parameters, Some(base.count));
    let with_pb = programs(&runtime, &DYNAMICS, level);
    let folded = programs(&out, &DYNAMICS, level);
    for st in &random_states(robot.dof(), 20, seed) {
        // Y_b itself is the reference's regressor, reduced.
        let y = run(yb, st, &[]);
        let want = expected(
            &mut oracle,
            &Generated::of(&out, Vec::new()),
            &Kind::BaseRegressor,
            st,
        )
        .unwrap();
        assert_close(&y, &want, 1e-9, "base_regressor");
        // Y_b π_b = τ.
        let n = robot.dof();
        let tau: Vec<f64> = (0..n)
            .map(|i| (0..base.count).map(|k| y[i * base.count + k] * pb[k]).sum())
            .collect();
        let want = oracle.inverse_dynamics(&st.q, &st.qd, &st.qdd).unwrap();
        assert_close(&tau, want.as_slice(), 1e-9, "Yb pi_b");
        // The runtime-base functions at π_b are the constant-folded ones.
        for (a, b) in with_pb.iter().zip(&folded) {
            assert_close(&run(a, st, &pb), &run(b, st, &[]), 1e-8, &a.name);
        }
    }
}

#[test]
fn puma560_base_regressor_reproduces_the_torques() {
    check(&example("puma560.toml"), OptLevel::O2, 11);
}

#[test]
fn puma560_with_friction_base_regressor_reproduces_the_torques() {
    let mut robot = example("puma560.toml");
    robot.joints[1].friction = Some(Friction {
        viscous: 1.5,
        coulomb: 0.7,
    });
    robot.joints[3].friction = Some(Friction {
        viscous: 0.2,
        coulomb: 0.0,
    });
    check(&robot, OptLevel::O2, 12);
}

#[test]
fn scara_base_regressor_reproduces_the_torques() {
    check(&example("scara.toml"), OptLevel::O2, 13);
}

#[test]
fn tree_base_regressor_reproduces_the_torques() {
    check(&random_tree(5, 4), OptLevel::O1, 14);
}

#[test]
fn a_base_map_of_another_robot_is_refused() {
    let options = DeriveOptions {
        regressor: true,
        ..DeriveOptions::dynamics()
    };
    // The PUMA with every link 10% longer: the same structure, other coefficients
    // (a2² m3 and the like).
    let robot = example("puma560.toml");
    let mut other = robot.clone();
    for j in &mut other.joints {
        j.origin.translation *= 1.1;
        j.post.translation *= 1.1;
    }
    let model = Model::derive(&robot, &options).unwrap();
    let outputs = RobotOutputs::from_model(&model).unwrap();
    let err = outputs
        .with_base_parameters(&base_map(&other).unwrap())
        .unwrap_err()
        .to_string();
    assert!(err.contains("does not reduce"), "{err}");
    // And runtime-base parameters need a map.
    let outputs = RobotOutputs::from_model(&model).unwrap();
    assert!(outputs.with_runtime_base_parameters().is_err());
}

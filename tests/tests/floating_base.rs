//! The floating-base functions (`floating_inverse_dynamics`,
//! `floating_mass_matrix`, `floating_bias`, `floating_forward_dynamics`: free
//! root body, base pose and
//! spatial velocity) against the numeric reference's free-body RNEA and CRBA, at
//! random states with uniformly random unit quaternions: the quadruped, the
//! 39-coordinate humanoid (fewer states), a floating SCARA (the fixed example
//! given `base = "floating"`) and random floating trees with general axes, in
//! process (the IR evaluator) and, for the quadruped, as compiled C. Also: the
//! floating functions are in the default selection exactly for floating bases,
//! a quaternion of any non-zero length gives the same result, and the humanoid's
//! outputs need no symbolic derivation. Floating forward dynamics, compiled as C
//! for the quadruped and the humanoid, is checked against the reference's
//! `M x = [base_wrench; tau] − bias` solved by LU, and the reference's
//! inverse dynamics of its result gives the forces back.

use sdem_cli::verify::{
    compare, evaluate_generated_c, evaluate_in_process, floating_system, random_states,
};
use sdem_codegen::backend::{c, write_files};
use sdem_codegen::floating;
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_codegen::robot::{Kind, RobotOutputs};
use sdem_dynamics::{model, DeriveOptions, Model, Robot};
use sdem_num::fixtures::random_floating_tree;
use sdem_num::Oracle;
use sdem_tests::examples_dir;

const TOL: f64 = 1e-9;

fn names() -> Vec<String> {
    floating::FUNCTIONS.iter().map(|f| f.to_string()).collect()
}

/// The floating functions of `robot`, compiled at -O2 without any derivation.
fn unit(robot: &Robot) -> (RobotOutputs, Vec<Kind>, sdem_codegen::backend::Unit) {
    let outputs = RobotOutputs::floating_only(robot).unwrap();
    let kinds = outputs.select(&names()).unwrap();
    let (unit, reports) = outputs
        .compile(&kinds, &Pipeline::new(OptLevel::O2))
        .unwrap();
    assert_eq!(reports.len(), floating::FUNCTIONS.len());
    (outputs, kinds, unit)
}

/// Checks the floating functions of `robot` in process at `count` states.
fn check_in_process(robot: &Robot, seed: u64, count: usize) {
    check_some_in_process(robot, seed, count, &floating::FUNCTIONS);
}

/// Checks the floating functions `names` of `robot` in process at `count` states.
fn check_some_in_process(robot: &Robot, seed: u64, count: usize, names: &[&str]) {
    let outputs = RobotOutputs::floating_only(robot).unwrap();
    let names: Vec<String> = names.iter().map(|n| n.to_string()).collect();
    let kinds = outputs.select(&names).unwrap();
    let (unit, _) = outputs
        .compile(&kinds, &Pipeline::new(OptLevel::O2))
        .unwrap();
    let mut oracle = Oracle::new(robot).unwrap();
    let states = random_states(robot.joints.len(), count, seed);
    let values = evaluate_in_process(&unit, &states, sdem_cli::engine::Engine::Jit).unwrap();
    let generated = sdem_codegen::api::Generated::of(&outputs, kinds.clone());
    let rows = compare(&mut oracle, &generated, &unit, &states, |si, k| {
        Ok(values[si][k].clone())
    })
    .unwrap();
    for row in rows {
        assert!(
            row.max_rel <= TOL,
            "{}: {} off by {:e} (state {})",
            robot.name,
            row.function,
            row.max_rel,
            row.worst_state
        );
    }
}

fn example(name: &str) -> Robot {
    model::load(examples_dir().join(name)).unwrap()
}

#[test]
fn quadruped_matches_the_reference() {
    check_in_process(&example("quadruped.toml"), 1, 300);
}

#[test]
fn humanoid_matches_the_reference() {
    let robot = example("humanoid.toml");
    assert_eq!(robot.joints.len(), 39);
    assert!(!sdem_codegen::api::Budget::default().lagrange_euler_fits(&robot));
    check_in_process(&robot, 2, 40);
}

#[test]
fn floating_scara_matches_the_reference() {
    let text = std::fs::read_to_string(examples_dir().join("scara.toml")).unwrap();
    let robot = model::from_toml_str(
        "scara_floating.toml",
        &format!("base = \"floating\"\n{text}"),
    )
    .unwrap()
    .robot;
    assert_eq!(robot.joints.len(), 10);
    // The massless base turns about its z axis exactly as joint 1 does, so the
    // floating mass matrix is singular (rows 5 and 6 agree): no forward dynamics.
    let m = Oracle::new(&robot)
        .unwrap()
        .floating_mass_matrix(&[0.3, -0.2, 0.1, 0.4])
        .unwrap();
    assert!((m.row(5) - m.row(6)).amax() < 1e-12);
    check_some_in_process(&robot, 3, 300, &floating::FUNCTIONS[..3]);
}

#[test]
fn random_floating_trees_match_the_reference() {
    for seed in 0..5 {
        check_in_process(
            &random_floating_tree(90 + seed, 1 + 2 * seed as usize),
            4 + seed,
            100,
        );
    }
}

#[test]
fn quadruped_generated_c_matches_the_reference() {
    let robot = example("quadruped.toml");
    let (outputs, kinds, unit) = unit(&robot);
    let dir = std::env::temp_dir().join(format!("sdem-floating-c-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let options = c::Options::default();
    write_files(&dir, &c::write(&unit, &options).unwrap()).unwrap();
    let header = std::fs::read_to_string(dir.join("quadruped.h")).unwrap();
    assert!(
        header.contains("base_pose[7] = root origin in the world"),
        "{header}"
    );
    assert!(header.contains("base_wrench[6]"), "{header}");
    let states = random_states(robot.joints.len(), 200, 5);
    let values = evaluate_generated_c(&dir, &unit, &options, "cc", &states).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let mut oracle = Oracle::new(&robot).unwrap();
    let generated = sdem_codegen::api::Generated::of(&outputs, kinds.clone());
    let rows = compare(&mut oracle, &generated, &unit, &states, |si, k| {
        Ok(values[si][k].clone())
    })
    .unwrap();
    for row in rows {
        assert!(row.max_rel <= TOL, "{}: {:e}", row.function, row.max_rel);
    }
}

#[test]
fn floating_functions_are_default_for_floating_bases_only() {
    let with = |robot: &Robot| {
        let opts = DeriveOptions::dynamics();
        let model = Model::derive(robot, &opts).unwrap();
        let outputs = RobotOutputs::from_model(&model).unwrap().with_robot(robot);
        outputs
            .kinds()
            .iter()
            .map(|k| outputs.function_name(k))
            .collect::<Vec<_>>()
    };
    let floating_names = with(&random_floating_tree(7, 2));
    for f in floating::FUNCTIONS {
        assert!(floating_names.iter().any(|n| n == f), "{floating_names:?}");
    }
    assert!(floating_names.iter().any(|n| n == "inverse_dynamics"));
    let fixed = with(&example("scara.toml"));
    assert!(
        !fixed.iter().any(|n| n.starts_with("floating")),
        "{fixed:?}"
    );
    assert!(RobotOutputs::floating_only(&example("scara.toml")).is_err());
    assert!(sdem_codegen::api::Budget::default().lagrange_euler_fits(&example("quadruped.toml")));
}

#[test]
fn the_quaternion_is_normalised() {
    let robot = example("quadruped.toml");
    let (_, _, unit) = unit(&robot);
    let f = &unit.functions[0].program;
    assert_eq!(f.name, "floating_inverse_dynamics");
    let mut ev = Evaluator::new(f).unwrap();
    let st = &random_states(robot.joints.len(), 1, 9)[0];
    let tree = |x: &[f64]| x[6..].to_vec();
    let (q, qd, qdd) = (tree(&st.q), tree(&st.qd), tree(&st.qdd));
    let run = |ev: &mut Evaluator, pose: &[f64]| {
        ev.eval_to_vecs(&[pose, &st.base_vel, &st.base_acc, &q, &qd, &qdd])
            .unwrap()
            .concat()
    };
    let unit_pose = run(&mut ev, &st.base_pose);
    let mut long = st.base_pose.clone();
    for x in &mut long[3..] {
        *x *= 2.5;
    }
    let scaled = run(&mut ev, &long);
    for (a, b) in unit_pose.iter().zip(&scaled) {
        assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "{a} vs {b}");
    }
    // The base position does not enter the dynamics.
    let mut moved = st.base_pose.clone();
    moved[0] += 10.0;
    assert_eq!(run(&mut ev, &moved), unit_pose);
}

#[test]
fn floating_inputs_and_outputs_are_laid_out_as_documented() {
    let robot = example("quadruped.toml");
    let (_, _, unit) = unit(&robot);
    let shape = |k: usize| {
        let p = &unit.functions[k].program;
        (
            p.inputs
                .iter()
                .map(|i| (i.name.clone(), i.len))
                .collect::<Vec<_>>(),
            p.outputs
                .iter()
                .map(|o| (o.name.clone(), o.shape.clone()))
                .collect::<Vec<_>>(),
        )
    };
    let s = |x: &str| x.to_string();
    assert_eq!(
        shape(0),
        (
            vec![
                (s("base_pose"), 7),
                (s("base_vel"), 6),
                (s("base_acc"), 6),
                (s("q"), 12),
                (s("qd"), 12),
                (s("qdd"), 12)
            ],
            vec![(s("base_wrench"), vec![6]), (s("tau"), vec![12])]
        )
    );
    assert_eq!(shape(1), (vec![(s("q"), 12)], vec![(s("M"), vec![18, 18])]));
    assert_eq!(
        shape(3),
        (
            vec![
                (s("base_pose"), 7),
                (s("base_vel"), 6),
                (s("base_wrench"), 6),
                (s("q"), 12),
                (s("qd"), 12),
                (s("tau"), 12)
            ],
            vec![(s("base_acc"), vec![6]), (s("qdd"), vec![12])]
        )
    );
    assert_eq!(
        shape(2),
        (
            vec![
                (s("base_pose"), 7),
                (s("base_vel"), 6),
                (s("q"), 12),
                (s("qd"), 12)
            ],
            vec![(s("bias"), vec![18])]
        )
    );
}

/// `floating_forward_dynamics` of `robot` as compiled C at `count` states: its
/// result against the reference's solve of `M x = [base_wrench; tau] − bias`
/// (nalgebra LU), and the reference's floating inverse dynamics of the result
/// against `[base_wrench; tau]`, both relative to the larger of 1 and the
/// vector's largest entry.
fn check_forward_dynamics_c(robot: &Robot, count: usize, seed: u64) {
    let (_, _, unit) = unit(robot);
    let k = unit
        .functions
        .iter()
        .position(|f| f.program.name == "floating_forward_dynamics")
        .unwrap();
    let dir = std::env::temp_dir().join(format!(
        "sdem-floating-fd-{}-{}",
        robot.name,
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let options = c::Options::default();
    write_files(&dir, &c::write(&unit, &options).unwrap()).unwrap();
    let states = random_states(robot.joints.len(), count, seed);
    let values = evaluate_generated_c(&dir, &unit, &options, "cc", &states).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let mut oracle = Oracle::new(robot).unwrap();
    let rel = |got: &[f64], want: &[f64]| {
        let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        got.iter()
            .zip(want)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale
    };
    let (mut worst_solve, mut worst_back) = (0.0f64, 0.0f64);
    for (si, st) in states.iter().enumerate() {
        let x = values[si][k].clone();
        assert_eq!(x.len(), robot.joints.len());
        let (m, b) = floating_system(&mut oracle, st).unwrap();
        let want = m.lu().solve(&b).unwrap();
        worst_solve = worst_solve.max(rel(&x, want.as_slice()));
        let tree = |v: &[f64]| v[6..].to_vec();
        let back = oracle
            .floating_inverse_dynamics(
                &st.base_pose,
                &st.base_vel,
                &x[..6],
                &tree(&st.q),
                &tree(&st.qd),
                &x[6..],
            )
            .unwrap();
        let forces: Vec<f64> = st.base_wrench.iter().chain(&st.tau[6..]).copied().collect();
        worst_back = worst_back.max(rel(back.as_slice(), &forces));
    }
    assert!(
        worst_solve <= TOL && worst_back <= TOL,
        "{}: solve {worst_solve:e}, inverse dynamics back {worst_back:e}",
        robot.name
    );
}

#[test]
fn quadruped_forward_dynamics_c_inverts_inverse_dynamics() {
    check_forward_dynamics_c(&example("quadruped.toml"), 200, 11);
}

#[test]
fn humanoid_forward_dynamics_c_inverts_inverse_dynamics() {
    check_forward_dynamics_c(&example("humanoid.toml"), 200, 12);
}

//! Forward dynamics by the articulated-body algorithm (`sdem_codegen::aba`,
//! `--method aba`) against the numeric reference's `M⁻¹(τ − c − g)` (LU of the
//! oracle's CRBA mass matrix, RNEA bias): in process through the IR evaluator
//! for every example robot it applies to (trees without couplings or loops) and
//! for random chains and trees with prismatic joints and friction, and as
//! compiled C for some of them; 1e-9 relative. Also: `--method auto` keeps the
//! cheapest of the three forward-dynamics routes and reports it, and ABA wins
//! for a 30-joint chain.

use std::path::Path;

use nalgebra::DVector;
use sdem_cli::verify::{evaluate_generated_c, random_states};
use sdem_codegen::backend::c;
use sdem_codegen::backend::{write_files, Unit};
use sdem_codegen::builder::derive_options_for;
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::passes::{OptLevel, Pipeline, Route};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_codegen::{aba, Program};
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_num::fixtures::{random_chain, random_tree, SplitMix64};
use sdem_num::Oracle;

const TOL: f64 = 1e-9;

fn load(path: &Path) -> Robot {
    sdem_dynamics::model::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `|got − want|∞ ≤ TOL · max(1, |want|∞)`.
fn close(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let err = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err <= TOL * scale, "{what}: {got:?} vs reference {want:?}");
}

/// Condition numbers of M above this make the reference's own q̈ uncertain
/// beyond [`TOL`] (a spherical joint near its singular configuration): there
/// the backward error is checked instead.
const WELL_CONDITIONED: f64 = 1e5;

/// Checks q̈ `got` against the reference at (q, q̇, τ): the forward error where M
/// is well conditioned, and always the backward error
/// `|M q̈ − (τ − c − g)|∞ / (1 + |τ − c − g|∞ + |M|∞ |q̈|∞) ≤ 1e-12`.
fn check_qdd(oracle: &mut Oracle, q: &[f64], qd: &[f64], tau: &[f64], got: &[f64], what: &str) {
    let m = oracle.mass_matrix(q).unwrap();
    let b = DVector::from_column_slice(tau) - oracle.bias(q, qd).unwrap();
    let x = DVector::from_column_slice(got);
    let backward = (&m * &x - &b).amax() / (1.0 + b.amax() + m.amax() * x.amax());
    assert!(backward <= 1e-12, "{what}: backward error {backward:e}");
    let sv = m.singular_values();
    if sv.max() / sv.min() < WELL_CONDITIONED {
        let want = m.lu().solve(&b).unwrap();
        close(got, want.as_slice(), what);
    }
}

fn optimised(p: Program) -> Program {
    Pipeline::new(OptLevel::O2).run_program(p).unwrap().0
}

/// The ABA program of `robot` (with its friction) against the reference at `count` states.
fn check_in_process(robot: &Robot, seed: u64, count: usize) {
    let friction = friction_of(robot);
    let program = optimised(aba::forward_dynamics(robot, &friction).expect("ABA applies"));
    let mut ev = Evaluator::new(&program).unwrap();
    let mut oracle = Oracle::new(robot).unwrap().with_friction(true);
    let n = robot.dof();
    let mut rng = SplitMix64::new(seed);
    for st in 0..count {
        let q = rng.vector(n, -3.1, 3.1);
        let qd = rng.vector(n, -2.0, 2.0);
        let tau = rng.vector(n, -10.0, 10.0);
        let got = ev.eval_to_vecs(&[&q, &qd, &tau]).unwrap().remove(0);
        check_qdd(
            &mut oracle,
            &q,
            &qd,
            &tau,
            &got,
            &format!("{} state {st}", robot.name),
        );
    }
}

/// The friction of `robot` as `forward_dynamics` adds it to the bias.
fn friction_of(robot: &Robot) -> sdem_codegen::friction::FrictionOutputs {
    let model = Model::derive(robot, &DeriveOptions::none()).unwrap();
    RobotOutputs::from_model(&model)
        .unwrap()
        .with_friction(robot)
        .unwrap()
        .friction
}

/// The example robots ABA applies to (no couplings, no loops).
fn aba_examples() -> Vec<Robot> {
    sdem_tests::description_paths()
        .iter()
        .map(|p| load(p))
        .filter(|r| r.couplings.is_empty() && r.loops.is_empty())
        .collect()
}

#[test]
fn aba_matches_the_reference_on_every_example() {
    let robots = aba_examples();
    assert!(robots.len() >= 8, "only {} examples", robots.len());
    for (k, robot) in robots.iter().enumerate() {
        let count = if robot.dof() > 20 { 50 } else { 200 };
        check_in_process(robot, 300 + k as u64, count);
    }
}

#[test]
fn aba_matches_the_reference_on_random_trees() {
    for seed in 0..4 {
        check_in_process(&random_chain(seed, 3 + seed as usize), 400 + seed, 200);
        check_in_process(&random_tree(seed, 8), 410 + seed, 200);
    }
    check_in_process(&random_chain(30, 30), 420, 100);
    let mut robot = random_chain(31, 5);
    for (j, viscous, coulomb) in [(0, 0.8, 1.5), (2, 0.0, 0.4), (4, 2.0, 0.0)] {
        robot.joints[j].friction = Some(sdem_dynamics::Friction { viscous, coulomb });
    }
    check_in_process(&robot, 430, 200);
}

/// ABA does not apply to couplings or loops; those keep the other routes.
#[test]
fn aba_leaves_couplings_and_loops_out() {
    let none = sdem_codegen::friction::FrictionOutputs::default();
    let mut skipped = 0;
    for path in sdem_tests::description_paths() {
        let robot = load(&path);
        if !robot.couplings.is_empty() || !robot.loops.is_empty() {
            assert!(
                aba::forward_dynamics(&robot, &none).is_none(),
                "{}",
                robot.name
            );
            skipped += 1;
        }
    }
    assert!(skipped >= 2, "{skipped}");
}

/// `forward_dynamics` of `robot` compiled by `method` at -O2 (the Lagrange–Euler
/// polynomials derived only when `le` is wanted).
fn compiled(robot: &Robot, method: Method, with_le: bool) -> (Program, Route) {
    let (mut unit, route) = compiled_unit(robot, method, with_le);
    (unit.functions.remove(0).program, route)
}

fn compiled_unit(robot: &Robot, method: Method, with_le: bool) -> (Unit, Route) {
    let options = if with_le {
        DeriveOptions {
            loops: false,
            ..DeriveOptions::dynamics()
        }
    } else {
        derive_options_for(&["forward_dynamics".into()], Method::Recursive, robot)
            .expect("known functions")
    };
    let model = Model::derive(robot, &options).unwrap();
    let outputs = RobotOutputs::from_model(&model)
        .unwrap()
        .with_robot(robot)
        .with_method(method);
    let (unit, reports) = outputs
        .compile(&[Kind::ForwardDynamics], &Pipeline::new(OptLevel::O2))
        .unwrap();
    (unit, reports[0].route)
}

#[test]
fn generated_c_of_aba_matches_the_reference() {
    let dir = std::env::temp_dir().join(format!("sdem-aba-c-{}", std::process::id()));
    let robots: Vec<Robot> = ["puma560.toml", "arm7.urdf", "human15.toml", "scara.toml"]
        .iter()
        .map(|f| load(&sdem_tests::examples_dir().join(f)))
        .chain([random_chain(12, 12)])
        .collect();
    for (k, robot) in robots.iter().enumerate() {
        let (unit, route) = compiled_unit(robot, Method::Articulated, false);
        assert_eq!(route, Route::Articulated);
        let _ = std::fs::remove_dir_all(&dir);
        let options = c::Options::default();
        write_files(&dir, &c::write(&unit, &options).unwrap()).unwrap();
        let states = random_states(robot.dof(), 200, 500 + k as u64);
        let values = evaluate_generated_c(&dir, &unit, &options, "cc", &states).unwrap();
        let mut oracle = Oracle::new(robot).unwrap();
        for (si, st) in states.iter().enumerate() {
            let what = format!("{} C state {si}", robot.name);
            check_qdd(&mut oracle, &st.q, &st.qd, &st.tau, &values[si][0], &what);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `auto` costs no more than any route, names the route it kept, and `aba`
/// gives the same q̈ as the others; up to 7 joints with the Lagrange–Euler
/// route, the 30-joint chain with the recursive ones (where ABA must win).
#[test]
fn auto_keeps_the_cheapest_forward_dynamics() {
    let mut robots: Vec<(Robot, bool)> = aba_examples()
        .into_iter()
        .filter(|r| r.dof() <= 7)
        .map(|r| (r, true))
        .collect();
    robots.push((random_chain(30, 30), false));
    for (k, (robot, with_le)) in robots.iter().enumerate() {
        let (ne, _) = compiled(robot, Method::Recursive, *with_le);
        let (ab, _) = compiled(robot, Method::Articulated, *with_le);
        let (auto, route) = compiled(robot, Method::Auto, *with_le);
        let cost = |p: &Program| p.op_counts().cost();
        let mut best = cost(&ne).min(cost(&ab));
        if *with_le {
            let (le, _) = compiled(robot, Method::LagrangeEuler, true);
            best = best.min(cost(&le));
        }
        assert!(
            cost(&auto) <= best,
            "{}: auto {} > {best}",
            robot.name,
            cost(&auto)
        );
        assert_eq!(
            route == Route::Articulated,
            cost(&ab) == cost(&auto) && cost(&ab) < cost(&ne),
            "{}: route {route}, aba {}, ne {}, auto {}",
            robot.name,
            cost(&ab),
            cost(&ne),
            cost(&auto)
        );
        if !*with_le {
            assert_eq!(route, Route::Articulated, "{}", robot.name);
        }
        let mut a = Evaluator::new(&ab).unwrap();
        let mut b = Evaluator::new(&ne).unwrap();
        let mut rng = SplitMix64::new(600 + k as u64);
        let n = robot.dof();
        for _ in 0..20 {
            let (q, qd, tau) = (
                rng.vector(n, -3.0, 3.0),
                rng.vector(n, -2.0, 2.0),
                rng.vector(n, -10.0, 10.0),
            );
            let x = a.eval_to_vecs(&[&q, &qd, &tau]).unwrap().remove(0);
            let y = b.eval_to_vecs(&[&q, &qd, &tau]).unwrap().remove(0);
            close(&x, &y, &format!("{} aba vs ne", robot.name));
        }
    }
}

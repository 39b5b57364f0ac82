//! The recursive lowerings of the kinematic and identification functions
//! (`sdem_codegen::lower::{kinematics, potential, regressor}`) against the numeric
//! oracle and against the Lagrange–Euler polynomials, in-process through the IR
//! evaluator, for every example robot, random chains and trees (prismatic joints
//! included) and a floating-base tree: fk, the world-aligned Jacobian, its time
//! derivative, the potential energy and the regressor (friction columns included).
//! Also: `--method ne` takes them, `auto` keeps the cheaper.

use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::lower::{kinematics, potential, regressor};
use sdem_codegen::passes::{OptLevel, Pipeline, Route};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_codegen::Program;
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_num::fixtures::{random_chain, random_floating_tree, random_tree, SplitMix64};
use sdem_num::{Alignment, Oracle};

fn optimised(p: Program) -> Program {
    Pipeline::new(OptLevel::O2).run_program(p).unwrap().0
}

/// `|got − want|∞ ≤ tol · (1 + |want|∞)`.
fn close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = 1.0 + want.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * scale,
            "{what}[{i}]: {g} vs {w} (scale {scale})"
        );
    }
}

fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)])
        .collect()
}

/// The recursive programs of one robot, optimised.
struct Recursive {
    fk: Vec<Evaluator>,
    jacobian: Vec<Evaluator>,
    jacobian_dot: Vec<Evaluator>,
    potential: Evaluator,
    regressor: Evaluator,
}

impl Recursive {
    fn of(robot: &Robot, outputs: &RobotOutputs) -> Recursive {
        let ev = |p: Program| Evaluator::new(&optimised(p)).unwrap();
        let names: Vec<&str> = robot.frames.iter().map(|f| f.name.as_str()).collect();
        Recursive {
            fk: names
                .iter()
                .map(|f| ev(kinematics::fk(robot, f, "fk").unwrap()))
                .collect(),
            jacobian: names
                .iter()
                .map(|f| ev(kinematics::jacobian(robot, f, "jacobian").unwrap()))
                .collect(),
            jacobian_dot: names
                .iter()
                .map(|f| ev(kinematics::jacobian_dot(robot, f, "jdot").unwrap().unwrap()))
                .collect(),
            potential: ev(potential::potential_energy(robot).unwrap()),
            regressor: ev(regressor::regressor(robot, &outputs.friction).unwrap()),
        }
    }
}

/// Checks every recursive program of `robot` against the oracle at `states` random
/// states, and against the Lagrange–Euler polynomials when `le` (1e-10 relative).
fn check(robot: &Robot, seed: u64, states: usize, le: bool) {
    let options = if le {
        DeriveOptions {
            loops: false,
            ..DeriveOptions::default()
        }
    } else {
        DeriveOptions::none()
    };
    let model = Model::derive(robot, &options).unwrap();
    let outputs = RobotOutputs::from_model(&model)
        .unwrap()
        .with_robot(robot)
        .with_friction(robot)
        .unwrap();
    let mut rec = Recursive::of(robot, &outputs);
    let mut oracle = Oracle::new(robot).unwrap();
    let n = oracle.dof();
    let mut rng = SplitMix64::new(seed);
    for st in 0..states {
        let q = rng.vector(n, -3.1, 3.1);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -3.0, 3.0);
        let what = |f: &str| format!("{} {f} state {st}", robot.name);
        let at = model.symbols.point(&q, &qd, &qdd).unwrap();
        for (k, frame) in robot.frames.iter().enumerate() {
            let name = frame.name.as_str();
            let t = &rec.fk[k].eval_to_vecs(&[&q]).unwrap()[0];
            let want = oracle.frame_pose(&q, name).unwrap();
            let want: Vec<f64> = (0..16).map(|i| want[(i / 4, i % 4)]).collect();
            close(t, &want, 1e-9, &what(&format!("fk_{name} vs oracle")));
            let j = &rec.jacobian[k].eval_to_vecs(&[&q]).unwrap()[0];
            let want = oracle.frame_jacobian(&q, name, Alignment::World).unwrap();
            close(
                j,
                &row_major(&want),
                1e-9,
                &what(&format!("J_{name} vs oracle")),
            );
            // J̇ q̇ is the frame's acceleration at q̈ = 0.
            let jd = &rec.jacobian_dot[k].eval_to_vecs(&[&q, &qd]).unwrap()[0];
            let jdqd: Vec<f64> = (0..6)
                .map(|r| (0..n).map(|c| jd[r * n + c] * qd[c]).sum())
                .collect();
            let zero = vec![0.0; n];
            let want = oracle
                .frame_acceleration(&q, &qd, &zero, name, Alignment::World)
                .unwrap();
            close(
                &jdqd,
                want.as_slice(),
                1e-9,
                &what(&format!("Jdot_{name} qd")),
            );
            if le {
                let lf = model.frames.iter().find(|f| f.name == name).unwrap();
                let want: Vec<f64> = lf.pose.entries().iter().map(|p| p.eval(&at)).collect();
                close(t, &want, 1e-10, &what(&format!("fk_{name} vs L-E")));
                let lj = lf.jacobian_world.as_ref().unwrap();
                let want: Vec<f64> = lj.entries().iter().map(|p| p.eval(&at)).collect();
                close(j, &want, 1e-10, &what(&format!("J_{name} vs L-E")));
            }
        }
        let v = rec.potential.eval_to_vecs(&[&q]).unwrap()[0][0];
        let want = oracle.potential_energy(&q).unwrap();
        close(&[v], &[want], 1e-9, &what("V vs oracle"));
        let y = &rec.regressor.eval_to_vecs(&[&q, &qd, &qdd]).unwrap()[0];
        let want = oracle.full_regressor(&q, &qd, &qdd).unwrap();
        close(y, &row_major(&want), 1e-9, &what("Y vs oracle"));
        let cols = want.ncols();
        let ym = nalgebra::DMatrix::from_row_slice(n, cols, y);
        let tau = ym * oracle.full_parameters();
        let want = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        close(tau.as_slice(), want.as_slice(), 1e-9, &what("Y pi vs tau"));
        if le {
            let pe = model.potential_energy.as_ref().unwrap().eval(&at);
            close(&[v], &[pe], 1e-10, &what("V vs L-E"));
            let ly = model.regressor.as_ref().unwrap();
            let inertial = ly.cols();
            for i in 0..n {
                let got = &y[i * cols..i * cols + inertial];
                let want: Vec<f64> = (0..inertial).map(|c| ly.get(i, c).eval(&at)).collect();
                close(got, &want, 1e-10, &what(&format!("Y row {i} vs L-E")));
            }
        }
    }
}

#[test]
fn recursive_kinematics_match_oracle_and_lagrange_euler_on_examples() {
    let mut checked = 0;
    for (k, path) in sdem_tests::description_paths().iter().enumerate() {
        let robot = sdem_dynamics::model::load(path).unwrap();
        if !robot.couplings.is_empty() {
            assert!(regressor::regressor(&robot, &Default::default()).is_none());
            assert!(potential::potential_energy(&robot).is_none());
            continue;
        }
        check(&robot, 60 + k as u64, 30, robot.dof() <= 7);
        checked += 1;
    }
    assert!(checked >= 6, "only {checked} examples checked");
}

#[test]
fn recursive_kinematics_match_oracle_on_random_trees() {
    for seed in 0..5 {
        check(
            &random_chain(seed, 4 + seed as usize % 3),
            70 + seed,
            20,
            true,
        );
        check(&random_tree(seed, 6), 80 + seed, 20, true);
    }
    check(&random_floating_tree(3, 5), 91, 20, false);
}

/// `--method ne` takes the recursive route for every kinematic function, `le` the
/// polynomials, and `auto` never costs more than either; the routes agree.
#[test]
fn methods_agree_and_auto_keeps_the_cheaper_for_kinematics() {
    let robot = sdem_dynamics::model::load(sdem_tests::examples_dir().join("arm7.urdf")).unwrap();
    let model = Model::derive(&robot, &DeriveOptions::default()).unwrap();
    let outputs = RobotOutputs::from_model(&model)
        .unwrap()
        .with_robot(&robot)
        .with_friction(&robot)
        .unwrap();
    let mut kinds: Vec<Kind> = outputs
        .kinds()
        .into_iter()
        .filter(|k| {
            matches!(
                k,
                Kind::Fk(_) | Kind::Jacobian(_) | Kind::Regressor | Kind::PotentialEnergy
            )
        })
        .collect();
    kinds.push(Kind::JacobianDot(0));
    assert!(kinds.len() >= 5, "{kinds:?}");
    let pipeline = Pipeline::new(OptLevel::O2);
    let compile = |m: Method| outputs.clone().with_method(m).compile(&kinds, &pipeline);
    let (le, le_r) = compile(Method::LagrangeEuler).unwrap();
    let (ne, ne_r) = compile(Method::Recursive).unwrap();
    let (auto, auto_r) = compile(Method::Auto).unwrap();
    let n = robot.dof();
    let mut rng = SplitMix64::new(5);
    for f in 0..kinds.len() {
        let (a, b, c) = (
            &le.functions[f].program,
            &ne.functions[f].program,
            &auto.functions[f].program,
        );
        assert_eq!(ne_r[f].route, Route::Recursive, "{}", b.name);
        assert_eq!(le_r[f].route, Route::LagrangeEuler, "{}", a.name);
        let (cl, cn, ca) = (
            a.op_counts().cost(),
            b.op_counts().cost(),
            c.op_counts().cost(),
        );
        assert!(ca <= cl.min(cn), "{}: auto {ca}, le {cl}, ne {cn}", a.name);
        if auto_r[f].route == Route::Recursive {
            assert!(
                auto_r[f].passes.iter().any(|p| p.kept),
                "{}: the choice is recorded",
                c.name
            );
        }
        let (mut ea, mut eb) = (Evaluator::new(a).unwrap(), Evaluator::new(b).unwrap());
        for _ in 0..10 {
            let arrays: Vec<Vec<f64>> = a.inputs.iter().map(|_| rng.vector(n, -3.0, 3.0)).collect();
            let inputs: Vec<&[f64]> = arrays.iter().map(Vec::as_slice).collect();
            let (x, y) = (
                ea.eval_to_vecs(&inputs).unwrap(),
                eb.eval_to_vecs(&inputs).unwrap(),
            );
            for (xo, yo) in x.iter().zip(&y) {
                close(yo, xo, 1e-10, &format!("{} ne vs le", a.name));
            }
        }
    }
}

/// The corpus arms of `/work/shared/CORPUS.md` found under the corpus prefix given by
/// `SDEM_CORPUS` (the `robots/` folder of example-robot-data), if set.
fn corpus_arms() -> Vec<std::path::PathBuf> {
    let Some(root) = std::env::var_os("SDEM_CORPUS") else {
        return Vec::new();
    };
    let root = std::path::PathBuf::from(root);
    [
        "xarm_description/urdf/xarm7.urdf",
        "panda_description/urdf/panda.urdf",
        "ur_description/urdf/ur5_robot.urdf",
        "z1_description/urdf/z1.urdf",
    ]
    .iter()
    .map(|p| root.join(p))
    .filter(|p| p.exists())
    .collect()
}

/// The actual term counts of the Lagrange–Euler outputs that
/// `sdem_dynamics::estimate_terms` predicts, by name.
fn actual_terms(model: &Model) -> Vec<(String, f64)> {
    let len = |v: &[sdem_poly::Poly]| v.iter().map(|p| p.len()).sum::<usize>() as f64;
    let mut out = vec![
        (
            "mass_matrix".to_string(),
            model.mass_matrix.as_ref().unwrap().term_count() as f64,
        ),
        ("coriolis".into(), len(model.coriolis.as_ref().unwrap())),
        ("gravity".into(), len(model.gravity.as_ref().unwrap())),
        (
            "inverse_dynamics".into(),
            len(model.inverse_dynamics.as_ref().unwrap()),
        ),
        (
            "potential_energy".into(),
            model.potential_energy.as_ref().unwrap().len() as f64,
        ),
        (
            "regressor".into(),
            model.regressor.as_ref().unwrap().term_count() as f64,
        ),
    ];
    for f in &model.frames {
        out.push((format!("fk_{}", f.name), f.pose.term_count() as f64));
        out.push((
            format!("jacobian_{}", f.name),
            f.jacobian_world.as_ref().unwrap().term_count() as f64,
        ));
    }
    out
}

/// The size estimate bounds every Lagrange–Euler output it predicts and is within
/// the documented factor of it (`sdem_dynamics::estimate`): on every example robot
/// without couplings up to 7 joints, random chains and trees, and the corpus arms
/// when `SDEM_CORPUS` names the corpus.
#[test]
fn estimate_bounds_and_predicts_the_lagrange_euler_sizes() {
    let mut robots: Vec<Robot> = sdem_tests::description_paths()
        .iter()
        .chain(&corpus_arms())
        // Corpus files this version cannot load yet are left out.
        .filter_map(|p| sdem_dynamics::model::load(p).ok())
        .filter(|r| r.couplings.is_empty() && r.dof() <= 7)
        .collect();
    robots.extend((0..3).map(|s| random_chain(s, 5)));
    robots.extend((0..2).map(|s| random_tree(s, 6)));
    let mut worst = 0.0f64;
    for robot in &robots {
        let options = DeriveOptions {
            loops: false,
            ..DeriveOptions::default()
        };
        let model = Model::derive(robot, &options).unwrap();
        let estimate = sdem_dynamics::estimate_terms(robot).unwrap();
        for (name, actual) in actual_terms(&model) {
            let predicted = estimate.function_terms(&name).unwrap();
            let ratio = predicted / actual.max(1.0);
            println!(
                "{:24} {:28} actual {:>9} estimate {:>9} ratio {ratio:.2}",
                robot.name, name, actual, predicted
            );
            assert!(
                predicted >= actual,
                "{} {name}: estimate {predicted} below the actual {actual}",
                robot.name
            );
            if actual >= 100.0 {
                worst = worst.max(ratio);
            }
        }
    }
    assert!(worst <= ESTIMATE_FACTOR, "worst ratio {worst}");
}

/// The documented bound on estimate / actual for outputs of at least 100 terms.
const ESTIMATE_FACTOR: f64 = 100.0;

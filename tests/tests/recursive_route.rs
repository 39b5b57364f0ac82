//! The recursive lowerings (Newton–Euler for τ, c, g; composite-rigid-body for M)
//! against the numeric oracle, in-process through the IR evaluator, for every
//! example robot, random chains and trees (prismatic joints included) and
//! floating-base trees: 1e-9 relative at random states. Also: `--method le` and
//! `ne` agree, `auto` keeps the cheaper, and the size budget stops large forms.

use sdem_codegen::builder::derive_options_for;
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::passes::{OptLevel, Pipeline, Route};
use sdem_codegen::rnea::{self, Terms};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_codegen::{crba, generate, Error, Options, Program};
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_num::fixtures::{random_chain, random_floating_tree, random_tree, SplitMix64};
use sdem_num::Oracle;

fn optimised(p: Program) -> Program {
    Pipeline::new(OptLevel::O2).run_program(p).unwrap().0
}

fn close(got: &[f64], want: &[f64], what: &str) {
    let scale = 1.0 + want.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-9 * scale,
            "{what}[{i}]: {g} vs oracle {w}"
        );
    }
    assert_eq!(got.len(), want.len(), "{what}: length");
}

/// Checks M, τ, c and g of the recursive route at `states` random states.
fn check(robot: &Robot, seed: u64, states: usize) {
    let mut oracle = Oracle::new(robot).unwrap();
    let n = oracle.dof();
    let m = optimised(crba::mass_matrix(robot).expect("a tree without couplings"));
    let tau = optimised(rnea::recursion(robot, Terms::InverseDynamics).unwrap());
    let c = optimised(rnea::recursion(robot, Terms::Coriolis).unwrap());
    let g = optimised(rnea::recursion(robot, Terms::Gravity).unwrap());
    let bias = optimised(rnea::recursion(robot, Terms::Bias).unwrap());
    let mut ev: Vec<Evaluator> = [&m, &tau, &c, &g, &bias]
        .iter()
        .map(|p| Evaluator::new(p).unwrap())
        .collect();
    let mut rng = SplitMix64::new(seed);
    for st in 0..states {
        let q = rng.vector(n, -3.1, 3.1);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -3.0, 3.0);
        let what = |f: &str| format!("{} {f} state {st}", robot.name);
        let mo = oracle.mass_matrix(&q).unwrap();
        let want: Vec<f64> = (0..n * n).map(|i| mo[(i / n, i % n)]).collect();
        close(&ev[0].eval_to_vecs(&[&q]).unwrap()[0], &want, &what("M"));
        let want = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        let got = &ev[1].eval_to_vecs(&[&q, &qd, &qdd]).unwrap()[0];
        close(got, want.as_slice(), &what("tau"));
        let want = oracle.coriolis(&q, &qd).unwrap();
        close(
            &ev[2].eval_to_vecs(&[&q, &qd]).unwrap()[0],
            want.as_slice(),
            &what("c"),
        );
        let want = oracle.gravity(&q).unwrap();
        close(
            &ev[3].eval_to_vecs(&[&q]).unwrap()[0],
            want.as_slice(),
            &what("g"),
        );
        let want = oracle.bias(&q, &qd).unwrap();
        close(
            &ev[4].eval_to_vecs(&[&q, &qd]).unwrap()[0],
            want.as_slice(),
            &what("bias"),
        );
    }
}

#[test]
fn recursive_route_matches_oracle_on_examples() {
    let mut checked = 0;
    for (k, path) in sdem_tests::description_paths().iter().enumerate() {
        let robot = sdem_dynamics::model::load(path).unwrap();
        if !robot.couplings.is_empty() {
            assert!(crba::mass_matrix(&robot).is_none());
            continue;
        }
        check(&robot, 10 + k as u64, 100);
        checked += 1;
    }
    assert!(checked >= 6, "only {checked} examples checked");
}

#[test]
fn recursive_route_matches_oracle_on_random_trees() {
    for seed in 0..6 {
        check(&random_chain(seed, 4 + seed as usize % 3), 20 + seed, 50);
        check(&random_tree(seed, 7), 30 + seed, 50);
    }
    check(&random_floating_tree(3, 8), 41, 50);
}

/// The dynamics functions with both routes forced, and with `auto`.
fn compiled(
    outputs: &RobotOutputs,
    method: Method,
) -> (Vec<Program>, Vec<sdem_codegen::passes::Report>) {
    let (unit, reports) = outputs
        .clone()
        .with_method(method)
        .compile(&DYNAMICS, &Pipeline::new(OptLevel::O2))
        .unwrap();
    (
        unit.functions.into_iter().map(|f| f.program).collect(),
        reports,
    )
}

const DYNAMICS: [Kind; 5] = [
    Kind::InverseDynamics,
    Kind::MassMatrix,
    Kind::Coriolis,
    Kind::Gravity,
    Kind::ForwardDynamics,
];

/// `le` and `ne` agree for every example (up to 7 DOF: the Lagrange–Euler
/// derivation of larger ones is slow in tests) and `auto` never costs more than either.
#[test]
fn methods_agree_and_auto_keeps_the_cheaper() {
    let mut checked = 0;
    for (k, path) in sdem_tests::description_paths().iter().enumerate() {
        let robot = sdem_dynamics::model::load(path).unwrap();
        if !robot.couplings.is_empty() || robot.dof() > 7 {
            continue;
        }
        let options = DeriveOptions {
            loops: false,
            ..DeriveOptions::dynamics()
        };
        let model = Model::derive(&robot, &options).unwrap();
        let outputs = RobotOutputs::from_model(&model).unwrap().with_robot(&robot);
        let (le, le_reports) = compiled(&outputs, Method::LagrangeEuler);
        let (ne, ne_reports) = compiled(&outputs, Method::Recursive);
        let (auto, auto_reports) = compiled(&outputs, Method::Auto);
        let n = robot.dof();
        let mut rng = SplitMix64::new(50 + k as u64);
        for f in 0..DYNAMICS.len() {
            assert_eq!(le_reports[f].route, Route::LagrangeEuler);
            assert_eq!(ne_reports[f].route, Route::Recursive);
            let (cl, cn, ca) = (
                le[f].op_counts().cost(),
                ne[f].op_counts().cost(),
                auto[f].op_counts().cost(),
            );
            // auto never costs more than either route (forward dynamics may pair the
            // recursive bias with the Lagrange–Euler M, and cost less than both).
            assert!(
                ca <= cl.min(cn),
                "{} {}: auto {ca}, le {cl}, ne {cn}",
                robot.name,
                le[f].name
            );
            // The recursive candidates are made first, so a tie keeps the recursion.
            if auto_reports[f].route == Route::LagrangeEuler {
                assert_eq!(ca, cl);
            }
            let mut a = Evaluator::new(&le[f]).unwrap();
            let mut b = Evaluator::new(&ne[f]).unwrap();
            for _ in 0..20 {
                let arrays: Vec<Vec<f64>> = le[f]
                    .inputs
                    .iter()
                    .map(|_| rng.vector(n, -3.0, 3.0))
                    .collect();
                let inputs: Vec<&[f64]> = arrays.iter().map(Vec::as_slice).collect();
                let (x, y) = (
                    a.eval_to_vecs(&inputs).unwrap(),
                    b.eval_to_vecs(&inputs).unwrap(),
                );
                for (xo, yo) in x.iter().zip(&y) {
                    close(yo, xo, &format!("{} {} ne vs le", robot.name, le[f].name));
                }
            }
        }
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} examples checked");
}

/// The expression-size budget: the Lagrange–Euler route fails with a message naming
/// the function, its size and the option to try; `auto` takes the recursive route.
#[test]
fn the_size_budget_stops_large_lagrange_euler_forms() {
    let robot = random_chain(7, 5);
    let model = Model::derive(&robot, &DeriveOptions::dynamics()).unwrap();
    let outputs = RobotOutputs::from_model(&model)
        .unwrap()
        .with_robot(&robot)
        .with_max_terms(Some(200));
    let pipeline = Pipeline::new(OptLevel::O2);
    let err = outputs
        .clone()
        .with_method(Method::LagrangeEuler)
        .compile(&[Kind::MassMatrix], &pipeline)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("mass_matrix: the Lagrange-Euler form has ")
            && err.contains("over the budget of 200 (--max-terms)")
            && err.contains("try --method ne"),
        "{err}"
    );
    let (_, reports) = outputs.compile(&DYNAMICS, &pipeline).unwrap();
    assert!(reports.iter().all(|r| r.route == Route::Recursive));
    // Without a recursive form (no tree given) the budget is an error whatever the method.
    let err = RobotOutputs::from_model(&model)
        .unwrap()
        .with_max_terms(Some(200))
        .compile(&[Kind::MassMatrix], &pipeline)
        .unwrap_err()
        .to_string();
    assert!(err.contains("raise --max-terms"), "{err}");
}

/// `--max-terms` is checked while deriving: under `--method le` the derivation stops
/// at the first entry of D, h, g or τ over the limit (the error names the entry,
/// the limit and `--method ne`); `auto` derives again without the Lagrange–Euler
/// dynamics, says so, and the recursions make the function.
#[test]
fn max_terms_stops_the_derivation() {
    let robot = random_chain(7, 5);
    let mut options = Options::functions(["mass_matrix"]);
    options.method = Method::LagrangeEuler;
    options.budget.max_terms = Some(200);
    let err = generate(&robot, &options).unwrap_err();
    assert!(
        matches!(&err, Error::Budget { function, limit: 200, .. }
            if function.starts_with("the ") && function.contains(" entry ")),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains("over the budget of 200 (--max-terms)") && text.contains("try --method ne"),
        "{text}"
    );
    // Auto, with the estimate's budget lifted so that the polynomials are planned.
    options.method = Method::Auto;
    options.budget.lagrange_euler_terms = f64::INFINITY;
    let (_, generated) = generate(&robot, &options).unwrap();
    assert!(
        generated
            .notes
            .iter()
            .any(|n| n.contains("over the limit of 200") && n.contains("recursions")),
        "{:?}",
        generated.notes
    );
    assert_eq!(generated.functions[0].route, Route::Recursive);
}

/// Compiles the dynamics functions of `robot` as `sdem build --method ne` does:
/// no Lagrange–Euler polynomials derived, the recursions alone.
fn recursive_only(robot: &Robot) -> Vec<Program> {
    let options = derive_options_for(&[], Method::Recursive, robot).expect("known functions");
    let model = Model::derive(robot, &options).unwrap();
    assert!(model.mass_matrix.is_none() && model.gravity.is_none());
    let outputs = RobotOutputs::from_model(&model)
        .unwrap()
        .with_robot(robot)
        .with_method(Method::Recursive);
    assert!(!outputs.has_lagrange_euler_dynamics());
    let kinds = outputs.kinds();
    assert_eq!(kinds[..DYNAMICS.len()], DYNAMICS);
    // The regressor and the potential energy come from their recursive lowerings.
    assert!(model.regressor.is_none() && model.potential_energy.is_none());
    assert!(kinds.contains(&Kind::PotentialEnergy) && kinds.contains(&Kind::Regressor));
    let (unit, reports) = outputs
        .compile(&DYNAMICS, &Pipeline::new(OptLevel::O2))
        .unwrap();
    assert!(reports.iter().all(|r| r.route == Route::Recursive));
    unit.functions.into_iter().map(|f| f.program).collect()
}

/// `--method ne` skips the Lagrange–Euler derivation: the dynamics functions of
/// the examples and of a 40-joint tree (whose polynomials would be far too large)
/// still match the oracle, forward dynamics included.
#[test]
fn the_recursive_route_needs_no_lagrange_euler_derivation() {
    let mut robots: Vec<Robot> = sdem_tests::description_paths()
        .iter()
        .map(|p| sdem_dynamics::model::load(p).unwrap())
        .filter(RobotOutputs::recursion_applies)
        // Coupled robots take the recursions through their coupling, but the recursive
        // regressor needs a tree without couplings.
        .filter(|r| r.couplings.is_empty())
        // The humanoid: its regressor (still Lagrange-Euler) is out of reach.
        .filter(|r| sdem_codegen::api::Budget::default().lagrange_euler_fits(r))
        .collect();
    robots.push(random_tree(5, 40));
    for (k, robot) in robots.iter().enumerate() {
        let programs = recursive_only(robot);
        let mut oracle = Oracle::new(robot).unwrap();
        let n = oracle.dof();
        let mut ev: Vec<Evaluator> = programs
            .iter()
            .map(|p| Evaluator::new(p).unwrap())
            .collect();
        let mut rng = SplitMix64::new(70 + k as u64);
        for st in 0..10 {
            let q = rng.vector(n, -3.1, 3.1);
            let qd = rng.vector(n, -2.0, 2.0);
            let qdd = rng.vector(n, -3.0, 3.0);
            let what = |f: &str| format!("{} {f} state {st} (ne only)", robot.name);
            let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
            let got = &ev[0].eval_to_vecs(&[&q, &qd, &qdd]).unwrap()[0];
            close(got, tau.as_slice(), &what("tau"));
            let mo = oracle.mass_matrix(&q).unwrap();
            let want: Vec<f64> = (0..n * n).map(|i| mo[(i / n, i % n)]).collect();
            close(&ev[1].eval_to_vecs(&[&q]).unwrap()[0], &want, &what("M"));
            // forward dynamics inverts inverse dynamics: qdd back from tau.
            let out = ev[4].eval_to_vecs(&[&q, &qd, tau.as_slice()]).unwrap();
            let qdd_back = out.last().unwrap();
            let scale = 1.0 + qdd.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for (i, (a, b)) in qdd_back.iter().zip(&qdd).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-7 * scale,
                    "{}: qdd[{i}] {a} vs {b}",
                    what("fd")
                );
            }
        }
    }
}

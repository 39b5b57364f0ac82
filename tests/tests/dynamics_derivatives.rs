//! The derivative functions against the generated base functions and against
//! each other, in process through the IR evaluator:
//!
//! - `forward_dynamics_derivatives`: `∂q̈/∂τ · M = I`, `M · ∂q̈/∂q = −∂τ/∂q` and
//!   `M · ∂q̈/∂q̇ = −∂τ/∂q̇` with `∂τ` from `inverse_dynamics_derivatives` at the
//!   computed q̈ (consistency with the inverse derivatives), and every block
//!   against central differences of the generated `forward_dynamics` (step
//!   `h = 1e-6 · max(1, |x|)`, error ≤ 1e-6 of `max(1, |q̈|∞, |ref|∞)`, as
//!   `sdem verify` measures it);
//! - `inverse_dynamics_derivatives`: both routes (the Lagrange–Euler
//!   polynomials differentiated in the ring, the Newton–Euler DAG in forward
//!   mode) agree, and `auto` keeps the cheaper.
//!
//! - joint friction: both derivative functions of a chain with viscous and
//!   Coulomb friction (a prismatic joint among them), by both routes, against
//!   central differences of the numeric reference, which adds the same friction.
//!
//! The oracle comparison of the examples (finite differences of the numeric
//! reference at 200 states per example) is `crates/sdem-cli/tests/derivatives.rs`.

use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::passes::{OptLevel, Pipeline, Route};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_codegen::Program;
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_num::fixtures::{random_chain, SplitMix64};
use sdem_num::Oracle;

fn example(name: &str) -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name);
    sdem_dynamics::model::load(&path).unwrap()
}

fn outputs(robot: &Robot) -> RobotOutputs {
    let model = Model::derive(robot, &DeriveOptions::dynamics()).unwrap();
    RobotOutputs::from_model(&model).unwrap().with_robot(robot)
}

fn programs(outputs: &RobotOutputs, kinds: &[Kind], method: Method) -> (Vec<Program>, Vec<Route>) {
    let (unit, reports) = outputs
        .clone()
        .with_method(method)
        .compile(kinds, &Pipeline::new(OptLevel::O2))
        .unwrap();
    (
        unit.functions.into_iter().map(|f| f.program).collect(),
        reports.iter().map(|r| r.route).collect(),
    )
}

fn scale(x: &[f64]) -> f64 {
    x.iter().fold(1.0f64, |m, v| m.max(v.abs()))
}

fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let s = scale(want);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol * s, "{what}[{i}]: {g} vs {w}");
    }
}

/// `a · b` for n×n row-major matrices.
fn mul(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    (0..n * n)
        .map(|e| (0..n).map(|k| a[e / n * n + k] * b[k * n + e % n]).sum())
        .collect()
}

const STEP: f64 = 1e-6;

/// `∂f/∂x` by central differences, row-major (row: output, column: element of x).
fn differences(x: &[f64], mut f: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let n = x.len();
    let mut cols = Vec::new();
    let mut y = x.to_vec();
    for k in 0..n {
        let h = STEP * x[k].abs().max(1.0);
        y[k] = x[k] + h;
        let p = f(&y);
        y[k] = x[k] - h;
        let m = f(&y);
        y[k] = x[k];
        cols.push(
            p.iter()
                .zip(&m)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect::<Vec<_>>(),
        );
    }
    (0..cols[0].len())
        .flat_map(|i| cols.iter().map(move |c| c[i]))
        .collect()
}

fn check_forward(robot: &Robot, method: Method, states: usize, seed: u64) {
    let kinds = [
        Kind::MassMatrix,
        Kind::ForwardDynamics,
        Kind::InverseDynamicsDerivatives,
        Kind::ForwardDynamicsDerivatives,
    ];
    let (p, _) = programs(&outputs(robot), &kinds, method);
    let mut ev: Vec<Evaluator> = p.iter().map(|p| Evaluator::new(p).unwrap()).collect();
    let names: Vec<&str> = p[3].outputs.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["qdd", "dqdd_dq", "dqdd_dqd", "dqdd_dtau"]);
    let inputs: Vec<&str> = p[3].inputs.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(inputs, ["q", "qd", "tau"]);
    let n = robot.dof();
    let mut rng = SplitMix64::new(seed);
    let identity: Vec<f64> = (0..n * n)
        .map(|e| if e / n == e % n { 1.0 } else { 0.0 })
        .collect();
    for st in 0..states {
        let what = |f: &str| format!("{} {method:?} state {st}: {f}", robot.name);
        let q = rng.vector(n, -3.1, 3.1);
        let qd = rng.vector(n, -2.0, 2.0);
        let tau = rng.vector(n, -10.0, 10.0);
        let out = ev[3].eval_to_vecs(&[&q, &qd, &tau]).unwrap();
        let (qdd, dq, dqd, dtau) = (&out[0], &out[1], &out[2], &out[3]);
        let m = &ev[0].eval_to_vecs(&[&q]).unwrap()[0];
        let fd = &ev[1].eval_to_vecs(&[&q, &qd, &tau]).unwrap()[0];
        assert_close(qdd, fd, 1e-9, &what("qdd vs forward_dynamics"));
        let inv = ev[2].eval_to_vecs(&[&q, &qd, qdd]).unwrap();
        assert_close(&inv[0], &tau, 1e-9, &what("tau(q, qd, qdd(tau))"));
        let tol = 1e-9 * scale(m) * scale(dtau);
        assert_close(&mul(dtau, m, n), &identity, tol, &what("dqdd_dtau M = I"));
        assert_close(&mul(m, dtau, n), &identity, tol, &what("M dqdd_dtau = I"));
        for (d, dt, name) in [(dq, &inv[1], "dq"), (dqd, &inv[2], "dqd")] {
            let minus: Vec<f64> = dt.iter().map(|x| -x).collect();
            let tol = 1e-9 * scale(m) * scale(d) / scale(&minus);
            assert_close(
                &mul(m, d, n),
                &minus,
                tol,
                &what(&format!("M dqdd_{name} = -dtau_{name}")),
            );
        }
        let mut fwd = |q: &[f64], qd: &[f64], tau: &[f64]| {
            ev[1].eval_to_vecs(&[q, qd, tau]).unwrap().remove(0)
        };
        // The differences' rounding error grows with |q̈| (up to 1e5 where the PUMA's
        // light wrist meets τ of 10 N m): errors relative to max(1, |q̈|∞, |ref|∞).
        let fd_close = |got: &[f64], num: &[f64], what: &str| {
            let tol = 1e-6 * scale(qdd).max(scale(num)) / scale(num);
            assert_close(got, num, tol, what);
        };
        let num = differences(&q, |x| fwd(x, &qd, &tau));
        fd_close(dq, &num, &what("dqdd_dq vs differences"));
        let num = differences(&qd, |x| fwd(&q, x, &tau));
        fd_close(dqd, &num, &what("dqdd_dqd vs differences"));
        let num = differences(&tau, |x| fwd(&q, &qd, x));
        fd_close(dtau, &num, &what("dqdd_dtau vs differences"));
    }
}

#[test]
fn forward_derivatives_are_consistent_with_inverse_ones_and_differences() {
    for name in ["puma560.toml", "scara.toml", "stanford.toml"] {
        check_forward(&example(name), Method::Auto, 200, 7);
    }
    // A chain with prismatic joints, both routes.
    let chain = random_chain(5, 4);
    check_forward(&chain, Method::LagrangeEuler, 50, 8);
    check_forward(&chain, Method::Recursive, 50, 9);
}

#[test]
fn forward_derivatives_of_the_seven_joint_arm() {
    check_forward(&example("arm7.urdf"), Method::Recursive, 200, 11);
}

/// Both routes of `inverse_dynamics_derivatives` agree, `ne` is the DAG route and
/// `auto` keeps the cheaper.
#[test]
fn inverse_derivative_routes_agree_and_auto_keeps_the_cheaper() {
    let kinds = [Kind::InverseDynamicsDerivatives];
    for (k, robot) in [
        example("puma560.toml"),
        example("stanford.toml"),
        random_chain(3, 5),
    ]
    .iter()
    .enumerate()
    {
        let out = outputs(robot);
        let (le, le_route) = programs(&out, &kinds, Method::LagrangeEuler);
        let (ne, ne_route) = programs(&out, &kinds, Method::Recursive);
        let (auto, auto_route) = programs(&out, &kinds, Method::Auto);
        assert_eq!(
            (le_route[0], ne_route[0]),
            (Route::LagrangeEuler, Route::Recursive)
        );
        let (cl, cn, ca) = (
            le[0].op_counts().cost(),
            ne[0].op_counts().cost(),
            auto[0].op_counts().cost(),
        );
        assert_eq!(
            ca,
            cl.min(cn),
            "{}: auto {ca}, le {cl}, ne {cn}",
            robot.name
        );
        assert_eq!(auto_route[0] == Route::Recursive, cn < cl, "{}", robot.name);
        let (mut a, mut b) = (
            Evaluator::new(&le[0]).unwrap(),
            Evaluator::new(&ne[0]).unwrap(),
        );
        let n = robot.dof();
        let mut rng = SplitMix64::new(60 + k as u64);
        for _ in 0..50 {
            let x: Vec<Vec<f64>> = (0..3).map(|_| rng.vector(n, -3.0, 3.0)).collect();
            let inputs: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
            let (u, v) = (
                a.eval_to_vecs(&inputs).unwrap(),
                b.eval_to_vecs(&inputs).unwrap(),
            );
            for (uo, vo) in u.iter().zip(&v) {
                assert_close(vo, uo, 1e-9, &format!("{} ne vs le", robot.name));
            }
        }
    }
}

/// `--method ne` derives no Lagrange–Euler polynomials, and the derivative functions
/// still build (from the recursions alone) and equal those built with them.
#[test]
fn derivatives_without_lagrange_euler_polynomials() {
    let robot = example("arm7.urdf");
    let names = [
        "inverse_dynamics_derivatives".to_string(),
        "forward_dynamics_derivatives".to_string(),
    ];
    let options = sdem_codegen::builder::derive_options_for(&names, Method::Recursive, &robot)
        .expect("known functions");
    assert!(!options.mass_matrix && !options.inverse_dynamics);
    let model = Model::derive(&robot, &options).unwrap();
    let bare = RobotOutputs::from_model(&model).unwrap().with_robot(&robot);
    assert!(!bare.has_lagrange_euler_dynamics());
    let kinds = [
        Kind::InverseDynamicsDerivatives,
        Kind::ForwardDynamicsDerivatives,
    ];
    let (a, routes) = programs(&bare, &kinds, Method::Recursive);
    assert_eq!(routes, [Route::Recursive, Route::Recursive]);
    let (b, _) = programs(&outputs(&robot), &kinds, Method::Recursive);
    let mut rng = SplitMix64::new(77);
    for (pa, pb) in a.iter().zip(&b) {
        let (mut ea, mut eb) = (Evaluator::new(pa).unwrap(), Evaluator::new(pb).unwrap());
        for _ in 0..20 {
            let x: Vec<Vec<f64>> = (0..3).map(|_| rng.vector(7, -3.0, 3.0)).collect();
            let inputs: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
            let (u, v) = (
                ea.eval_to_vecs(&inputs).unwrap(),
                eb.eval_to_vecs(&inputs).unwrap(),
            );
            assert_eq!(u, v, "{}", pa.name);
        }
    }
}

/// Joint friction `F_v q̇ + F_c sign(q̇)` is in both derivative functions, by both
/// routes: `∂τ/∂q̇` gains `F_v` on the diagonal (sign has zero derivative away from
/// 0), and the forward derivatives follow. Checked against central differences of
/// the reference (which adds the same friction) at states with every `|q̇| ≥ 0.05`,
/// so that no difference step crosses a Coulomb jump.
#[test]
fn friction_is_in_both_derivative_functions_by_both_routes() {
    let mut robot = random_chain(31, 5);
    for (j, viscous, coulomb) in [(0, 0.8, 1.5), (2, 0.0, 0.4), (3, 1.3, 0.7), (4, 2.0, 0.0)] {
        robot.joints[j].friction = Some(sdem_dynamics::Friction { viscous, coulomb });
    }
    let model = Model::derive(&robot, &DeriveOptions::dynamics()).unwrap();
    let out = RobotOutputs::from_model(&model)
        .unwrap()
        .with_robot(&robot)
        .with_friction(&robot)
        .unwrap();
    let kinds = [
        Kind::InverseDynamicsDerivatives,
        Kind::ForwardDynamicsDerivatives,
    ];
    let mut oracle = Oracle::new(&robot).unwrap().with_friction(true);
    let n = robot.dof();
    for (method, route, seed) in [
        (Method::LagrangeEuler, Route::LagrangeEuler, 41),
        (Method::Recursive, Route::Recursive, 42),
    ] {
        let (p, routes) = programs(&out, &kinds, method);
        assert_eq!(routes, [route, route]);
        let (mut inv, mut fwd) = (
            Evaluator::new(&p[0]).unwrap(),
            Evaluator::new(&p[1]).unwrap(),
        );
        let mut rng = SplitMix64::new(seed);
        for st in 0..40 {
            let what = |f: &str| format!("{method:?} state {st}: {f}");
            let q = rng.vector(n, -3.1, 3.1);
            let qd: Vec<f64> = rng
                .vector(n, -2.0, 2.0)
                .into_iter()
                .map(|v| {
                    if v.abs() < 0.05 {
                        v + 0.1f64.copysign(v)
                    } else {
                        v
                    }
                })
                .collect();
            let qdd = rng.vector(n, -3.0, 3.0);
            let tau = rng.vector(n, -10.0, 10.0);
            let mut id = |q: &[f64], qd: &[f64], qdd: &[f64]| {
                oracle
                    .inverse_dynamics(q, qd, qdd)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            };
            let got = inv.eval_to_vecs(&[&q, &qd, &qdd]).unwrap();
            assert_close(&got[0], &id(&q, &qd, &qdd), 1e-9, &what("tau"));
            let num = differences(&q, |x| id(x, &qd, &qdd));
            assert_close(&got[1], &num, 1e-6, &what("dtau_dq"));
            let num = differences(&qd, |x| id(&q, x, &qdd));
            assert_close(&got[2], &num, 1e-6, &what("dtau_dqd"));
            let mut qdd_of = |q: &[f64], qd: &[f64], tau: &[f64]| {
                let m = oracle.mass_matrix(q).unwrap();
                let b = nalgebra::DVector::from_column_slice(tau) - oracle.bias(q, qd).unwrap();
                m.lu().solve(&b).unwrap().as_slice().to_vec()
            };
            let got = fwd.eval_to_vecs(&[&q, &qd, &tau]).unwrap();
            let acc = qdd_of(&q, &qd, &tau);
            assert_close(&got[0], &acc, 1e-9, &what("qdd"));
            let fd_close = |got: &[f64], num: &[f64], what: &str| {
                let tol = 1e-6 * scale(&acc).max(scale(num)) / scale(num);
                assert_close(got, num, tol, what);
            };
            let num = differences(&q, |x| qdd_of(x, &qd, &tau));
            fd_close(&got[1], &num, &what("dqdd_dq"));
            let num = differences(&qd, |x| qdd_of(&q, x, &tau));
            fd_close(&got[2], &num, &what("dqdd_dqd"));
            let num = differences(&tau, |x| qdd_of(&q, &qd, x));
            fd_close(&got[3], &num, &what("dqdd_dtau"));
        }
    }
}

/// The recursive route builds the Jacobians both by forward mode (a tangent per
/// element of q and q̇) and by reverse mode (an adjoint sweep per joint) and keeps
/// the cheaper, recording the choice as the pass `adjoint`: reverse for the 7-joint
/// arm, forward for the PUMA 560 (the values of both modes agree:
/// `sdem_codegen::adjoint`'s tests; the kept program is checked against
/// differences above).
#[test]
fn the_recursive_route_keeps_the_cheaper_of_forward_and_reverse_mode() {
    for (file, reverse) in [("arm7.urdf", true), ("puma560.toml", false)] {
        let robot = example(file);
        let names = ["inverse_dynamics_derivatives".to_string()];
        let options = sdem_codegen::builder::derive_options_for(&names, Method::Recursive, &robot)
            .expect("known functions");
        let model = Model::derive(&robot, &options).unwrap();
        let out = RobotOutputs::from_model(&model)
            .unwrap()
            .with_robot(&robot)
            .with_method(Method::Recursive);
        let (unit, reports) = out
            .compile(
                &[Kind::InverseDynamicsDerivatives],
                &Pipeline::new(OptLevel::O2),
            )
            .unwrap();
        let choice = reports[0]
            .passes
            .iter()
            .find(|p| p.info.name == "adjoint")
            .expect("the choice is reported");
        assert_eq!(choice.kept, reverse, "{file}");
        assert_eq!(
            choice.after.ops.cost(),
            choice.before.ops.cost().min(choice.after.ops.cost())
        );
        assert_eq!(
            unit.functions[0].program.op_counts().cost(),
            choice.after.ops.cost(),
            "{file}"
        );
        if reverse {
            assert!(choice.after.ops.cost() < choice.before.ops.cost(), "{file}");
        }
    }
}

/// `jacobian_dot_FRAME` at -O2 is the cheaper of the Lagrange–Euler polynomials
/// differentiated in the ring and one tangent along q̇ on the optimised Jacobian's
/// DAG (the pass `jdot-dag`): the DAG form for the 7-joint arm, and both agree
/// (the form -O1 keeps, the ring's, is the reference here; both against
/// differences of the oracle: `crates/sdem-cli/tests/derivatives.rs`).
#[test]
fn jacobian_dot_keeps_the_cheaper_of_the_ring_and_the_dag() {
    let robot = example("arm7.urdf");
    let options = DeriveOptions {
        loops: false,
        ..DeriveOptions::default()
    };
    let model = Model::derive(&robot, &options).unwrap();
    let out = RobotOutputs::from_model(&model).unwrap();
    let kind = Kind::JacobianDot(0);
    let (o2, reports) = out
        .compile(std::slice::from_ref(&kind), &Pipeline::new(OptLevel::O2))
        .unwrap();
    let choice = reports[0]
        .passes
        .iter()
        .find(|p| p.info.name == "jdot-dag")
        .expect("the choice is reported");
    assert!(choice.kept, "{choice:?}");
    assert!(choice.after.ops.cost() < choice.before.ops.cost());
    let (o1, _) = out.compile(&[kind], &Pipeline::new(OptLevel::O1)).unwrap();
    let (a, b) = (&o2.functions[0].program, &o1.functions[0].program);
    assert_eq!(a.op_counts().cost(), choice.after.ops.cost());
    let (mut ea, mut eb) = (Evaluator::new(a).unwrap(), Evaluator::new(b).unwrap());
    let mut rng = SplitMix64::new(81);
    for _ in 0..50 {
        let q = rng.vector(7, -3.1, 3.1);
        let qd = rng.vector(7, -2.0, 2.0);
        let (u, v) = (
            ea.eval_to_vecs(&[&q, &qd]).unwrap(),
            eb.eval_to_vecs(&[&q, &qd]).unwrap(),
        );
        assert_close(&u[0], &v[0], 1e-12, "Jdot dag vs ring");
    }
}

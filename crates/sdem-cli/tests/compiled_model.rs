//! The in-process compiled model against the numeric reference: every method
//! of the dynamics-model trait for every example robot at random states, on the
//! JIT and on the interpreter, the two against each other, and whole simulations
//! run on the compiled model and the oracle.

use std::path::PathBuf;

use sdem_cli::compiled::CompiledModel;
use sdem_cli::engine::Engine;
use sdem_codegen::OptLevel;
use sdem_dynamics::{model, Robot};
use sdem_num::fixtures::SplitMix64;
use sdem_num::simulate::{simulate, Method, Settings, Torque};
use sdem_num::{DynamicsModel, ForwardDynamics, OracleModel};

const TOL: f64 = 1e-9;

fn examples() -> Vec<(String, Robot)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples directory")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
        .collect();
    paths.sort();
    // Floating-base robots too large for the Lagrange-Euler model (the humanoid)
    // have only the floating functions, which the compiled model does not use.
    paths
        .into_iter()
        .map(|p| {
            let robot = model::load(&p).unwrap_or_else(|e| panic!("{}: {e:?}", p.display()));
            (p.display().to_string(), robot)
        })
        .filter(|(_, r)| sdem_codegen::api::Budget::default().lagrange_euler_fits(r))
        .collect()
}

fn close(got: &[f64], want: &[f64], what: &str) {
    close_to(got, want, TOL, what);
}

fn close_to(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = 1.0 + want.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol * scale, "{what}[{i}]: {g} vs {w}");
    }
}

/// The model of `robot` on `engine` (rigid-body dynamics, -O2).
fn model_on(robot: &Robot, engine: Engine) -> CompiledModel {
    let options = sdem_codegen::Options {
        level: OptLevel::O2,
        ..sdem_codegen::Options::default()
    };
    let model = CompiledModel::with_engine(robot, &options, engine).unwrap();
    assert_eq!(model.engine(), engine.resolve());
    model
}

/// Every method of `a` and `b` at 50 random states, within `tol` relative.
fn agree(a: &mut dyn DynamicsModel, b: &mut dyn DynamicsModel, tol: f64, what: &str) {
    let (n, m) = (b.dof(), b.constraint_equations());
    assert_eq!(a.dof(), n, "{what}: dof");
    assert_eq!(a.constraint_equations(), m, "{what}: loop equations");
    for i in 0..n {
        assert_eq!(a.coordinate_name(i), b.coordinate_name(i));
    }
    let mut rng = SplitMix64::new(11);
    for _ in 0..50 {
        let q = rng.vector(n, -3.0, 3.0);
        let qd = rng.vector(n, -2.0, 2.0);
        let tau = rng.vector(n, -5.0, 5.0);
        let mut pair = |f: &mut dyn FnMut(&mut dyn DynamicsModel, &mut [f64]), len, which| {
            let (mut x, mut y) = (vec![0.0; len], vec![0.0; len]);
            f(a, &mut x);
            f(b, &mut y);
            close_to(&x, &y, tol, &format!("{what}: {which}"));
        };
        pair(&mut |d, o| d.mass_matrix(&q, o).unwrap(), n * n, "D");
        pair(&mut |d, o| d.bias(&q, &qd, o).unwrap(), n, "bias");
        pair(&mut |d, o| d.gravity(&q, o).unwrap(), n, "g");
        pair(
            &mut |d, o| o[0] = d.kinetic_energy(&q, &qd).unwrap(),
            1,
            "T",
        );
        pair(&mut |d, o| o[0] = d.potential_energy(&q).unwrap(), 1, "V");
        pair(&mut |d, o| d.constraint_residual(&q, o).unwrap(), m, "Φ");
        pair(
            &mut |d, o| d.constraint_jacobian(&q, o).unwrap(),
            m * n,
            "Φ_q",
        );
        pair(&mut |d, o| d.constraint_gamma(&q, &qd, o).unwrap(), m, "γ");
        if m == 0 {
            accelerations_agree(a, b, [&q, &qd, &tau], tol, what);
        }
    }
}

/// The forward dynamics of `a` and `b` at `(q, q̇, τ)`, judged by the residual
/// in `b`'s mass matrix `D`, as `sdem verify` judges it: rounding differences
/// in a solve grow with the condition number of `D` (the human's reaches 1e-11
/// relative in q̈), the residual stays at the rounding of the terms:
/// |D (q̈_a − q̈_b)|∞ ≤ tol (1 + |D q̈_b|∞ + |D|∞ |q̈_a|∞).
fn accelerations_agree(
    a: &mut dyn DynamicsModel,
    b: &mut dyn DynamicsModel,
    [q, qd, tau]: [&[f64]; 3],
    tol: f64,
    what: &str,
) {
    let n = b.dof();
    let mut forward = ForwardDynamics::new(n);
    let (mut x, mut y, mut d) = (vec![0.0; n], vec![0.0; n], vec![0.0; n * n]);
    forward.acceleration(a, q, qd, tau, &mut x).unwrap();
    forward.acceleration(b, q, qd, tau, &mut y).unwrap();
    b.mass_matrix(q, &mut d).unwrap();
    let max = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0f64, |m, x| m.max(x.abs()));
    let row = |i: usize, v: &[f64]| (0..n).map(|j| d[i * n + j] * v[j]).sum::<f64>();
    let diff: Vec<f64> = x.iter().zip(&y).map(|(x, y)| x - y).collect();
    let residual = max(&mut (0..n).map(|i| row(i, &diff)));
    let scale = 1.0
        + max(&mut (0..n).map(|i| row(i, &y)))
        + max(&mut (0..n).map(|i| d[i * n..(i + 1) * n].iter().map(|v| v.abs()).sum()))
            * max(&mut x.iter().copied());
    assert!(
        residual <= tol * scale,
        "{what}: q̈ residual {residual:e} against scale {scale:e}"
    );
}

/// A tree's model evaluates q̈ with its one forward-dynamics program, which
/// agrees with solving its own mass matrix against its bias; a closed chain's
/// (or a singular tree's) has none and leaves the solve to the caller.
#[test]
fn a_tree_model_has_forward_dynamics_in_one_program() {
    for (name, robot) in examples() {
        let mut model = CompiledModel::new(&robot, OptLevel::O2).unwrap();
        let n = model.dof();
        let mut rng = SplitMix64::new(5);
        let (q, qd, tau) = (
            rng.vector(n, -3.0, 3.0),
            rng.vector(n, -2.0, 2.0),
            rng.vector(n, -5.0, 5.0),
        );
        let mut direct = vec![0.0; n];
        let has = model.forward_dynamics(&q, &qd, &tau, &mut direct).unwrap();
        let regular = sdem_codegen::api::driver::massless_coordinates(&robot).is_empty();
        assert_eq!(has, robot.loops.is_empty() && regular, "{name}");
        if !has {
            continue;
        }
        let (mut d, mut bias) = (vec![0.0; n * n], vec![0.0; n]);
        model.mass_matrix(&q, &mut d).unwrap();
        model.bias(&q, &qd, &mut bias).unwrap();
        // D q̈ + bias = τ, the residual relative to the terms' size.
        for i in 0..n {
            let row: f64 = (0..n).map(|j| d[i * n + j] * direct[j]).sum();
            let size = 1.0 + tau[i].abs() + bias[i].abs() + row.abs();
            assert!(
                (row + bias[i] - tau[i]).abs() <= 1e-10 * size,
                "{name}: row {i}: {} vs {}",
                row + bias[i],
                tau[i]
            );
        }
    }
}

#[test]
fn both_engines_match_the_oracle_and_each_other_for_every_example() {
    let robots = examples();
    assert!(robots.len() >= 5, "expected the example robots");
    for (name, robot) in &robots {
        let mut oracle = OracleModel::new(robot).unwrap();
        let mut jit = model_on(robot, Engine::Jit);
        let mut interp = model_on(robot, Engine::Interp);
        agree(&mut jit, &mut oracle, TOL, &format!("{name}, JIT"));
        agree(
            &mut interp,
            &mut oracle,
            TOL,
            &format!("{name}, interpreter"),
        );
        agree(
            &mut jit,
            &mut interp,
            1e-12,
            &format!("{name}, JIT vs interpreter"),
        );
    }
}

#[test]
fn the_default_model_runs_on_the_jit() {
    for (name, robot) in examples() {
        let mut compiled = CompiledModel::new(&robot, OptLevel::O2).unwrap();
        assert_eq!(compiled.engine(), Engine::Jit.resolve(), "{name}");
        let mut interp = model_on(&robot, Engine::Interp);
        agree(&mut compiled, &mut interp, 1e-12, &name);
    }
}

#[test]
fn simulations_agree_on_both_engines() {
    for (name, robot) in examples() {
        if !["puma560", "fourbar", "slider_crank"].contains(&robot.name.as_str()) {
            continue;
        }
        let mut compiled = CompiledModel::new(&robot, OptLevel::O2).unwrap();
        let mut oracle = OracleModel::new(&robot).unwrap();
        let n = oracle.dof();
        let q0: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
        let settings = Settings {
            method: Method::Rk4,
            duration: 0.2,
            dt: 1e-3,
            ..Settings::default()
        };
        let a = simulate(&mut compiled, &q0, &vec![0.0; n], &Torque::Zero, &settings).unwrap();
        let b = simulate(&mut oracle, &q0, &vec![0.0; n], &Torque::Zero, &settings).unwrap();
        assert_eq!(a.samples.len(), b.samples.len());
        for (x, y) in a.samples.iter().zip(&b.samples) {
            close(&x.q, &y.q, &format!("{name}: q at t = {}", x.t));
            close(&x.qd, &y.qd, &format!("{name}: qd at t = {}", x.t));
        }
    }
}

/// A robot with joint friction: the compiled model's bias includes it as the oracle's
/// does, and a passive simulation loses energy to it (without friction the same run
/// keeps its energy).
#[test]
fn friction_is_simulated_on_both_engines() {
    let mut robot = examples()
        .into_iter()
        .find(|(_, r)| r.name == "puma560")
        .expect("the PUMA 560 example")
        .1;
    let frictionless = robot.clone();
    for j in [1, 2] {
        robot.joints[j].friction = Some(sdem_dynamics::Friction {
            viscous: 2.0,
            coulomb: 0.5,
        });
    }
    let options = sdem_codegen::Options {
        friction: true,
        ..sdem_codegen::Options::default()
    };
    let mut compiled = CompiledModel::with_options(&robot, &options).unwrap();
    let mut oracle = OracleModel::with_friction(&robot, true).unwrap();
    let n = oracle.dof();
    let q0: Vec<f64> = (0..n).map(|i| 0.2 + 0.1 * i as f64).collect();
    let qd0: Vec<f64> = (0..n).map(|i| 0.5 - 0.2 * i as f64).collect();
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    compiled.bias(&q0, &qd0, &mut a).unwrap();
    oracle.bias(&q0, &qd0, &mut b).unwrap();
    close(&a, &b, "bias with friction");
    let settings = Settings {
        method: Method::Rk4,
        duration: 0.3,
        dt: 1e-3,
        ..Settings::default()
    };
    let x = simulate(&mut compiled, &q0, &qd0, &Torque::Zero, &settings).unwrap();
    let y = simulate(&mut oracle, &q0, &qd0, &Torque::Zero, &settings).unwrap();
    for (s, t) in x.samples.iter().zip(&y.samples) {
        close(&s.q, &t.q, &format!("q at t = {}", s.t));
    }
    let energy = |tr: &sdem_num::simulate::Trajectory, k: usize| tr.samples[k].energy();
    let last = x.samples.len() - 1;
    assert!(
        energy(&x, last) < energy(&x, 0) - 1e-3,
        "friction dissipates"
    );
    let mut plain = CompiledModel::new(&frictionless, OptLevel::O2).unwrap();
    let z = simulate(&mut plain, &q0, &qd0, &Torque::Zero, &settings).unwrap();
    assert!((energy(&z, last) - energy(&z, 0)).abs() < 1e-6 * energy(&z, 0).abs().max(1.0));
    // Without --friction the same robot is the rigid body: as the frictionless one.
    let mut rigid = CompiledModel::new(&robot, OptLevel::O2).unwrap();
    let w = simulate(&mut rigid, &q0, &qd0, &Torque::Zero, &settings).unwrap();
    for (s, t) in w.samples.iter().zip(&z.samples) {
        close(&s.q, &t.q, &format!("rigid q at t = {}", s.t));
    }
}

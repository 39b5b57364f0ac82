//! Workspace-level end-to-end tests for sdem; the tests live in `tests/tests/`.
//!
//! This library holds what several of those test files share: the example robots and the
//! comparison of a symbolic [`Model`] with the numeric reference [`Oracle`].

pub mod accuracy;

use std::path::{Path, PathBuf};

use std::f64::consts::FRAC_PI_2;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sdem_dynamics::{
    Base, Body, DeriveOptions, Frame, Inertia, Joint, JointKind, Limits, Model, Robot, Transform,
};
use sdem_num::fixtures::SplitMix64;
use sdem_num::{Alignment, Oracle};
use sdem_poly::{Point, Poly};

/// Relative tolerance of symbolic-vs-numeric comparisons.
pub const TOL: f64 = 1e-9;

/// The `examples/` folder of the workspace.
pub fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

/// Every robot description (`*.toml`, `*.urdf`) in `examples/` and `tests/in/good/`,
/// sorted, the humanoid included.
pub fn description_paths() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut paths: Vec<PathBuf> = ["examples", "tests/in/good"]
        .iter()
        .filter_map(|d| std::fs::read_dir(root.join(d)).ok())
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
        .collect();
    paths.sort();
    paths
}

/// Every robot description in `examples/` (`*.toml`, `*.urdf`) whose
/// Lagrange–Euler model is in reach, sorted: floating-base robots over
/// the Lagrange-Euler budget (`sdem_codegen::api::Budget`; the
/// humanoid) are left out; their floating functions are tested in
/// `tests/floating_base.rs`.
pub fn example_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(examples_dir())
        .expect("examples/ exists")
        .map(|e| e.expect("readable examples/").path())
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("toml" | "urdf")
            )
        })
        .filter(|p| {
            !sdem_dynamics::model::load(p)
                .is_ok_and(|r| !sdem_codegen::api::Budget::default().lagrange_euler_fits(&r))
        })
        .collect();
    files.sort();
    files
}

/// A vector of polynomials evaluated at a point.
pub fn eval(v: &[Poly], p: &Point) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|e| e.eval(p)))
}

/// Asserts `|a − b|∞ ≤ TOL · (1 + max(|a|∞, |b|∞))`, naming the robot and the quantity.
pub fn check(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str, robot: &str) {
    assert_eq!(a.shape(), b.shape(), "{robot}: {what} shape");
    let scale = 1.0 + a.amax().max(b.amax());
    let err = (a - b).amax();
    assert!(
        err <= TOL * scale,
        "{robot}: {what} differs by {err:e}\nsymbolic {a}\noracle {b}"
    );
}

/// [`check`] for vectors.
pub fn check_vec(a: &DVector<f64>, b: &DVector<f64>, what: &str, robot: &str) {
    check(
        &DMatrix::from_column_slice(a.len(), 1, a.as_slice()),
        &DMatrix::from_column_slice(b.len(), 1, b.as_slice()),
        what,
        robot,
    );
}

/// The standard inertial parameters π of every non-root body, in body order (τ = Y·π).
pub fn parameters(robot: &Robot) -> DVector<f64> {
    DVector::from_iterator(
        10 * (robot.bodies.len() - 1),
        robot.bodies[1..]
            .iter()
            .flat_map(|b| b.inertia.standard_parameters()),
    )
}

/// All loop residuals of a model, stacked in loop order, at a point.
pub fn stacked_residual(model: &Model, p: &Point) -> DVector<f64> {
    let phi: Vec<Poly> = model
        .loops
        .iter()
        .flat_map(|l| l.residual.clone())
        .collect();
    eval(&phi, p)
}

/// All loop Jacobians Φ_q of a model, stacked in loop order, at a point.
pub fn stacked_loop_jacobian(model: &Model, p: &Point) -> DMatrix<f64> {
    let rows: Vec<DMatrix<f64>> = model.loops.iter().map(|l| l.jacobian.eval(p)).collect();
    let m = rows.iter().map(|r| r.nrows()).sum();
    let mut out = DMatrix::zeros(m, model.dof());
    let mut at = 0;
    for r in &rows {
        out.rows_mut(at, r.nrows()).copy_from(r);
        at += r.nrows();
    }
    out
}

/// Derives the default model of `robot` and compares every output group with the oracle at
/// `states` random states drawn from `seed`: D (also symmetric and positive definite), h, g,
/// V, τ, Y·π, frame poses, world and body Jacobians, and the loop Φ, Φ_q and γ.
pub fn compare_with_oracle(robot: &Robot, name: &str, seed: u64, states: usize) {
    let model = Model::derive(robot, &DeriveOptions::default()).expect("derive");
    let mut oracle = Oracle::new(robot).expect("oracle");
    let n = model.dof();
    assert_eq!(n, oracle.dof(), "{name}: dof");
    let pi = parameters(robot);
    let mut rng = SplitMix64::new(seed);
    for _ in 0..states {
        let q = rng.vector(n, -3.0, 3.0);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -2.0, 2.0);
        let p = model.symbols.point(&q, &qd, &qdd).expect("point");
        let d = model.mass_matrix.as_ref().expect("D").eval(&p);
        check(&d, &oracle.mass_matrix(&q).unwrap(), "D", name);
        assert!((&d - d.transpose()).amax() == 0.0, "{name}: D symmetric");
        assert!(
            d.clone().cholesky().is_some(),
            "{name}: D positive definite"
        );
        let h = eval(model.coriolis.as_ref().expect("h"), &p);
        check_vec(&h, &oracle.coriolis(&q, &qd).unwrap(), "h", name);
        let g = eval(model.gravity.as_ref().expect("g"), &p);
        check_vec(&g, &oracle.gravity(&q).unwrap(), "g", name);
        let v = model.potential_energy.as_ref().expect("V").eval(&p);
        let want_v = oracle.potential_energy(&q).unwrap();
        assert!(
            (v - want_v).abs() <= TOL * (1.0 + want_v.abs()),
            "{name}: V = {v}, oracle {want_v}"
        );
        let tau = eval(model.inverse_dynamics.as_ref().expect("τ"), &p);
        let want = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        check_vec(&tau, &want, "τ", name);
        let y = model.regressor.as_ref().expect("Y").eval(&p);
        check_vec(&(y * &pi), &tau, "Y·π", name);
        for f in &model.frames {
            let pose = oracle.frame_pose(&q, &f.name).unwrap();
            let pose = DMatrix::from_iterator(4, 4, pose.iter().copied());
            check(&f.pose.eval(&p), &pose, "pose", name);
            for (sym, alignment) in [
                (&f.jacobian_world, Alignment::World),
                (&f.jacobian_body, Alignment::Body),
            ] {
                check(
                    &sym.as_ref().expect("Jacobian").eval(&p),
                    &oracle.frame_jacobian(&q, &f.name, alignment).unwrap(),
                    &format!("{alignment:?} Jacobian of {}", f.name),
                    name,
                );
            }
        }
        if !model.loops.is_empty() {
            let phi = stacked_residual(&model, &p);
            check_vec(&phi, &oracle.loop_residual(&q).unwrap(), "Φ", name);
            let phi_q = stacked_loop_jacobian(&model, &p);
            check(&phi_q, &oracle.loop_jacobian(&q).unwrap(), "Φ_q", name);
            let gamma: Vec<Poly> = model.loops.iter().flat_map(|l| l.gamma.clone()).collect();
            check_vec(
                &eval(&gamma, &p),
                &oracle.loop_gamma(&q, &qd).unwrap(),
                "γ",
                name,
            );
        }
    }
}

/// A PUMA 560-like arm: standard DH geometry (Corke's table), general inertias
/// (full tensors, offset centres of mass), a tool frame.
pub fn puma_like() -> Robot {
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0];
    let d = [0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0];
    let alpha = [FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let masses = [0.0, 17.4, 4.8, 0.82, 0.34, 0.09];
    let mut bodies = vec![Body {
        name: "base".into(),
        inertia: Inertia::zero(),
    }];
    let mut joints = Vec::new();
    for i in 0..6 {
        let post = Transform::translation(0.0, 0.0, d[i])
            .compose(&Transform::translation(a[i], 0.0, 0.0))
            .compose(&Transform::rotation_about(&Vector3::x(), alpha[i]));
        joints.push(Joint {
            name: format!("j{}", i + 1),
            kind: JointKind::Revolute,
            parent: i,
            child: i + 1,
            origin: Transform::identity(),
            axis: Vector3::z(),
            post,
            limits: Limits::default(),
            actuated: true,
            friction: None,
        });
        let k = i as f64;
        let m = if masses[i] > 0.0 { masses[i] } else { 2.0 };
        bodies.push(Body {
            name: format!("link{}", i + 1),
            inertia: Inertia {
                mass: m,
                com: Vector3::new(0.01 * k - 0.02, 0.03 - 0.005 * k, 0.015 * k + 0.01),
                inertia_com: Matrix3::new(
                    0.13 + 0.01 * k,
                    0.004,
                    -0.003,
                    0.004,
                    0.12 + 0.02 * k,
                    0.002,
                    -0.003,
                    0.002,
                    0.09 + 0.005 * k,
                ) * (m / 10.0),
            },
        });
    }
    Robot {
        name: "puma_like".into(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        base: Base::Fixed,
        bodies,
        joints,
        frames: vec![Frame {
            name: "tool".into(),
            body: 6,
            transform: Transform::translation(0.0, 0.0, 0.1),
        }],
        couplings: vec![],
        loops: vec![],
    }
}

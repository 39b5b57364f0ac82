//! The symbolic Lagrange–Euler model (sdem-dynamics) against the independent
//! numeric spatial-algebra reference (sdem-num's `Oracle`: RNEA, CRBA, poses,
//! Jacobians, loop equations), on random robots at many random states.

use nalgebra::{DMatrix, DVector};
use sdem_dynamics::{CoriolisMethod, DeriveOptions, Model, Robot};
use sdem_num::fixtures::{
    random_chain, random_coupled_tree, random_floating_tree, random_tree, random_tree_with_loops,
    SplitMix64,
};
use sdem_num::{Alignment, Oracle};
use sdem_poly::Poly;

const STATES: usize = 200;
const TOL: f64 = 1e-9;

fn eval(v: &[Poly], p: &sdem_poly::Point) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|e| e.eval(p)))
}

/// `|a − b|∞ ≤ tol · (1 + max(|a|∞, |b|∞))`.
fn check(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str, robot: &str) {
    assert_eq!(a.shape(), b.shape(), "{robot}: {what} shape");
    let scale = 1.0 + a.amax().max(b.amax());
    let err = (a - b).amax();
    assert!(
        err <= TOL * scale,
        "{robot}: {what} differs by {err:e}\nsymbolic {a}\noracle {b}"
    );
}

fn check_vec(a: &DVector<f64>, b: &DVector<f64>, what: &str, robot: &str) {
    check(
        &DMatrix::from_column_slice(a.len(), 1, a.as_slice()),
        &DMatrix::from_column_slice(b.len(), 1, b.as_slice()),
        what,
        robot,
    );
}

fn parameters(robot: &Robot) -> DVector<f64> {
    DVector::from_iterator(
        10 * (robot.bodies.len() - 1),
        robot.bodies[1..]
            .iter()
            .flat_map(|b| b.inertia.standard_parameters()),
    )
}

/// Compares every output group of the default derivation with the oracle.
fn compare(robot: &Robot, seed: u64, states: usize) {
    let model = Model::derive(robot, &DeriveOptions::default()).expect("derive");
    let mut oracle = Oracle::new(robot).expect("oracle");
    let n = model.dof();
    assert_eq!(n, oracle.dof(), "{}: dof", robot.name);
    let pi = parameters(robot);
    let mut rng = SplitMix64::new(seed);
    let name = robot.name.as_str();
    for _ in 0..states {
        let q = rng.vector(n, -3.0, 3.0);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -2.0, 2.0);
        let p = model.symbols.point(&q, &qd, &qdd).unwrap();
        let d = model.mass_matrix.as_ref().unwrap().eval(&p);
        check(&d, &oracle.mass_matrix(&q).unwrap(), "D", name);
        assert!(
            (&d - d.transpose()).amax() == 0.0,
            "{name}: D not symmetric"
        );
        assert!(
            d.clone().cholesky().is_some(),
            "{name}: D not positive definite"
        );
        let h = eval(model.coriolis.as_ref().unwrap(), &p);
        check_vec(&h, &oracle.coriolis(&q, &qd).unwrap(), "h", name);
        let g = eval(model.gravity.as_ref().unwrap(), &p);
        check_vec(&g, &oracle.gravity(&q).unwrap(), "g", name);
        let tau = eval(model.inverse_dynamics.as_ref().unwrap(), &p);
        check_vec(
            &tau,
            &oracle.inverse_dynamics(&q, &qd, &qdd).unwrap(),
            "τ",
            name,
        );
        let y = model.regressor.as_ref().unwrap().eval(&p);
        check_vec(&(y * &pi), &tau, "Y·π", name);
        for f in &model.frames {
            check(
                &f.pose.eval(&p),
                &DMatrix::from_iterator(
                    4,
                    4,
                    oracle.frame_pose(&q, &f.name).unwrap().iter().copied(),
                ),
                "pose",
                name,
            );
            let jw = oracle
                .frame_jacobian(&q, &f.name, Alignment::World)
                .unwrap();
            check(
                &f.jacobian_world.as_ref().unwrap().eval(&p),
                &jw,
                "world Jacobian",
                name,
            );
            let jb = oracle.frame_jacobian(&q, &f.name, Alignment::Body).unwrap();
            check(
                &f.jacobian_body.as_ref().unwrap().eval(&p),
                &jb,
                "body Jacobian",
                name,
            );
        }
        if !model.loops.is_empty() {
            let phi: Vec<Poly> = model
                .loops
                .iter()
                .flat_map(|l| l.residual.clone())
                .collect();
            check_vec(
                &eval(&phi, &p),
                &oracle.loop_residual(&q).unwrap(),
                "Φ",
                name,
            );
            let rows: Vec<DMatrix<f64>> = model.loops.iter().map(|l| l.jacobian.eval(&p)).collect();
            let m = rows.iter().map(|r| r.nrows()).sum();
            let mut phi_q = DMatrix::zeros(m, n);
            let mut at = 0;
            for r in &rows {
                phi_q.rows_mut(at, r.nrows()).copy_from(r);
                at += r.nrows();
            }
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

#[test]
fn random_trees_match_the_oracle() {
    for seed in 0..6 {
        compare(&random_tree(seed, 3 + seed as usize), 1000 + seed, STATES);
    }
}

#[test]
fn random_chains_match_the_oracle() {
    for seed in 0..3 {
        compare(
            &random_chain(10 + seed, 4 + seed as usize),
            2000 + seed,
            STATES,
        );
    }
}

#[test]
fn coupled_trees_match_the_oracle() {
    for seed in 0..6 {
        compare(
            &random_coupled_tree(20 + seed, 5 + seed as usize),
            3000 + seed,
            STATES,
        );
    }
}

#[test]
fn trees_with_loops_match_the_oracle() {
    for seed in 0..4 {
        compare(
            &random_tree_with_loops(30 + seed, 4 + seed as usize),
            4000 + seed,
            STATES,
        );
    }
}

#[test]
fn floating_trees_match_the_oracle() {
    for seed in 0..2 {
        compare(
            &random_floating_tree(40 + seed, 3 + seed as usize),
            5000 + seed,
            STATES,
        );
    }
}

#[test]
fn direct_h_matches_the_oracle() {
    let robot = random_coupled_tree(50, 7);
    let opts = DeriveOptions {
        coriolis_method: CoriolisMethod::Direct,
        ..DeriveOptions::dynamics()
    };
    let model = Model::derive(&robot, &opts).unwrap();
    let mut oracle = Oracle::new(&robot).unwrap();
    let mut rng = SplitMix64::new(6000);
    for _ in 0..STATES {
        let q = rng.vector(model.dof(), -3.0, 3.0);
        let qd = rng.vector(model.dof(), -2.0, 2.0);
        let p = model.symbols.point(&q, &qd, &[]).unwrap();
        let h = eval(model.coriolis.as_ref().unwrap(), &p);
        check_vec(
            &h,
            &oracle.coriolis(&q, &qd).unwrap(),
            "direct h",
            &robot.name,
        );
    }
}

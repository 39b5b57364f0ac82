//! The symbolic deriver (`sdem_dynamics::Model`) against the independent numeric reference
//! (`sdem_num::Oracle`, spatial-algebra RNEA/CRBA) at random states: mass matrix, velocity
//! terms, gravity, inverse dynamics, regressor, frame poses and Jacobians, and the
//! loop-closure residual, Jacobian and γ, on chains, trees, coupled trees, trees with loops
//! and a floating base.

use nalgebra::{DMatrix, DVector};
use sdem_dynamics::{DeriveOptions, Model, PolyMatrix, Robot};
use sdem_num::fixtures::{
    planar_two_link, random_chain, random_coupled_tree, random_floating_tree, random_tree,
    random_tree_with_loops, SplitMix64,
};
use sdem_num::{Alignment, Oracle};

fn assert_close(got: &DMatrix<f64>, want: &DMatrix<f64>, what: &str) {
    assert_eq!(got.shape(), want.shape(), "{what}: shapes differ");
    let err = (got - want).amax();
    let scale = 1.0 + want.amax();
    assert!(
        err <= 1e-9 * scale,
        "{what}: symbolic and numeric differ by {err:e}\n symbolic {got}\n numeric {want}"
    );
}

fn column(v: DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v.as_slice())
}

fn check(robot: &Robot, seed: u64) {
    let model = Model::derive(robot, &DeriveOptions::default()).unwrap();
    let mut oracle = Oracle::new(robot).unwrap();
    let n = oracle.dof();
    assert_eq!(model.symbols.dof(), n, "{}", robot.name);
    let mut rng = SplitMix64::new(seed);
    for _ in 0..3 {
        let q = rng.vector(n, -3.0, 3.0);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -2.0, 2.0);
        let p = model.symbols.point(&q, &qd, &qdd).unwrap();
        let eval = |v: &Vec<_>| PolyMatrix::column(v.clone()).eval(&p);
        let name = &robot.name;
        assert_close(
            &model.mass_matrix.as_ref().unwrap().eval(&p),
            &oracle.mass_matrix(&q).unwrap(),
            &format!("{name}: M"),
        );
        assert_close(
            &eval(model.coriolis.as_ref().unwrap()),
            &column(oracle.coriolis(&q, &qd).unwrap()),
            &format!("{name}: h"),
        );
        assert_close(
            &eval(model.gravity.as_ref().unwrap()),
            &column(oracle.gravity(&q).unwrap()),
            &format!("{name}: g"),
        );
        assert_close(
            &eval(model.inverse_dynamics.as_ref().unwrap()),
            &column(oracle.inverse_dynamics(&q, &qd, &qdd).unwrap()),
            &format!("{name}: τ"),
        );
        assert_close(
            &model.regressor.as_ref().unwrap().eval(&p),
            &oracle.regressor(&q, &qd, &qdd).unwrap(),
            &format!("{name}: Y"),
        );
        for f in &model.frames {
            let frame = &f.name;
            let pose = oracle.frame_pose(&q, frame).unwrap();
            assert_close(
                &f.pose.eval(&p),
                &DMatrix::from_column_slice(4, 4, pose.as_slice()),
                &format!("{name}: pose of {frame}"),
            );
            for (sym, alignment) in [
                (&f.jacobian_world, Alignment::World),
                (&f.jacobian_body, Alignment::Body),
            ] {
                assert_close(
                    &sym.as_ref().unwrap().eval(&p),
                    &oracle.frame_jacobian(&q, frame, alignment).unwrap(),
                    &format!("{name}: {alignment:?} Jacobian of {frame}"),
                );
            }
        }
        if !robot.loops.is_empty() {
            let phi: Vec<_> = model
                .loops
                .iter()
                .flat_map(|l| l.residual.clone())
                .collect();
            assert_close(
                &eval(&phi),
                &column(oracle.loop_residual(&q).unwrap()),
                &format!("{name}: Φ"),
            );
            let gamma: Vec<_> = model.loops.iter().flat_map(|l| l.gamma.clone()).collect();
            assert_close(
                &eval(&gamma),
                &column(oracle.loop_gamma(&q, &qd).unwrap()),
                &format!("{name}: γ"),
            );
            let numeric = oracle.loop_jacobian(&q).unwrap();
            let mut row = 0;
            for l in &model.loops {
                let j = l.jacobian.eval(&p);
                assert_close(
                    &j,
                    &numeric.rows(row, j.nrows()).into_owned(),
                    &format!("{name}: Φ_q of {}", l.name),
                );
                row += j.nrows();
            }
            assert_eq!(row, numeric.nrows());
        }
    }
}

#[test]
fn planar_arm_and_chains() {
    check(&planar_two_link(1.0, 0.8, 2.0, 1.5), 1);
    check(&random_chain(1, 4), 2);
    check(&random_chain(8, 6), 3);
}

#[test]
fn branching_trees() {
    check(&random_tree(2, 5), 4);
    check(&random_tree(9, 7), 5);
}

#[test]
fn coupled_trees() {
    check(&random_coupled_tree(4, 6), 6);
    check(&random_coupled_tree(11, 7), 7);
}

#[test]
fn trees_with_loop_closures() {
    check(&random_tree_with_loops(61, 5), 8);
    check(&random_tree_with_loops(62, 6), 9);
}

#[test]
fn floating_base() {
    check(&random_floating_tree(5, 2), 10);
}

//! Loop-closure residuals against their definitions evaluated on independently composed
//! placements; loop Jacobians against finite differences of the residual.

use nalgebra::{DMatrix, DVector, Vector3};
use sdem_dynamics::{Frame, LoopClosure, LoopKind, Robot, Transform};

use super::{along, assert_close, assert_close_v, d5, frame_placement, state, unit, vee};
use crate::fixtures::{
    random_coupled_tree, random_floating_tree, random_tree_with_loops, SplitMix64,
};
use crate::Oracle;

/// The documented residual, written out again from the placements of the two frames.
fn residual(robot: &Robot, q: &[f64]) -> DVector<f64> {
    let mut out = Vec::new();
    for l in &robot.loops {
        let a = frame_placement(robot, q, l.frame_a);
        let b = frame_placement(robot, q, l.frame_b);
        out.extend((a.translation - b.translation).iter());
        match l.kind {
            LoopKind::Point => {}
            LoopKind::Revolute => {
                let za: Vector3<f64> = a.rotation.column(2).into();
                out.push(b.rotation.column(0).dot(&za));
                out.push(b.rotation.column(1).dot(&za));
            }
            LoopKind::Weld => out.extend(vee(&(a.rotation.transpose() * b.rotation)).iter()),
        }
    }
    DVector::from_vec(out)
}

/// Adds the three kinds of closure between frames on the robot's bodies.
fn with_loops(mut robot: Robot, rng: &mut SplitMix64) -> Robot {
    let bodies = robot.bodies.len();
    for (k, kind) in [LoopKind::Weld, LoopKind::Revolute, LoopKind::Point]
        .into_iter()
        .enumerate()
    {
        let ia = robot.frames.len();
        for (name, body) in [("a", 1 + rng.below(bodies - 1)), ("b", rng.below(bodies))] {
            robot.frames.push(Frame {
                name: format!("loop{k}{name}"),
                body,
                transform: rng.transform(0.3),
            });
        }
        robot.loops.push(LoopClosure {
            name: format!("loop{k}"),
            frame_a: ia,
            frame_b: ia + 1,
            kind,
        });
    }
    robot
}

#[test]
fn loop_residuals_and_jacobians() {
    let mut rng = SplitMix64::new(60);
    let robots = vec![
        random_tree_with_loops(61, 6),
        random_tree_with_loops(62, 9),
        with_loops(random_coupled_tree(4, 8), &mut rng),
        with_loops(random_floating_tree(63, 3), &mut rng),
    ];
    for robot in robots {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        assert_eq!(oracle.loop_equations(), 14);
        for _ in 0..3 {
            let (q, _, _) = state(&mut rng, n);
            let phi = oracle.loop_residual(&q).unwrap();
            assert_close_v(&phi, &residual(&robot, &q), 1e-13, "Φ");
            let mut fd = DMatrix::zeros(phi.len(), n);
            for i in 0..n {
                let e = unit(n, i);
                let col = d5(|t| oracle.loop_residual(&along(&q, &e, t)).unwrap(), 1e-3);
                fd.set_column(i, &col);
            }
            assert_close(&oracle.loop_jacobian(&q).unwrap(), &fd, 1e-9, &robot.name);
        }
    }
}

#[test]
fn weld_error_is_the_relative_rotation_vector_for_small_rotations() {
    // Frame b = frame a rotated by a small θ about a's axes: e ≈ θ, and e = 0 when equal.
    let mut robot = random_tree_with_loops(64, 3);
    robot.loops.clear();
    let theta = Vector3::new(1e-4, -2e-4, 3e-4);
    let base = Transform::from_xyz_rpy([0.1, 0.2, 0.3], [0.3, 0.2, -0.1]);
    let small = Transform::rotation_about(&(theta / theta.norm()), theta.norm());
    for (name, t) in [("wa", base), ("wb", base.compose(&small))] {
        robot.frames.push(Frame {
            name: name.to_string(),
            body: 2,
            transform: t,
        });
    }
    let k = robot.frames.len();
    robot.loops.push(LoopClosure {
        name: "weld".to_string(),
        frame_a: k - 2,
        frame_b: k - 1,
        kind: LoopKind::Weld,
    });
    let mut oracle = Oracle::new(&robot).unwrap();
    let phi = oracle.loop_residual(&[0.3, -0.2, 0.5]).unwrap();
    assert!(phi.rows(0, 3).norm() < 1e-15);
    assert!((phi.rows(3, 3) - theta).norm() < 1e-10);
}

#[test]
fn loop_gamma_matches_finite_differences() {
    // γ = −d/dt (Φ_q q̇) along q + t q̇, and Φ̈ = Φ_q q̈ − γ along q + t q̇ + ½ t² q̈.
    let mut rng = SplitMix64::new(65);
    let robots = vec![
        random_tree_with_loops(66, 7),
        with_loops(random_coupled_tree(11, 10), &mut rng),
        with_loops(random_floating_tree(67, 2), &mut rng),
    ];
    for robot in robots {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        for _ in 0..2 {
            let (q, qd, qdd) = state(&mut rng, n);
            let v = DVector::from_column_slice(&qd);
            let gamma = oracle.loop_gamma(&q, &qd).unwrap();
            let fd = -d5(
                |t| oracle.loop_jacobian(&along(&q, &qd, t)).unwrap() * &v,
                1e-3,
            );
            assert_close_v(&gamma, &fd, 1e-8, &robot.name);
            let h = 1e-2;
            let phi = |o: &mut Oracle, t: f64| {
                let qt: Vec<f64> = (0..n)
                    .map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i])
                    .collect();
                o.loop_residual(&qt).unwrap()
            };
            let second = (phi(&mut oracle, 2.0 * h) * -1.0 + phi(&mut oracle, h) * 16.0
                - phi(&mut oracle, 0.0) * 30.0
                + phi(&mut oracle, -h) * 16.0
                - phi(&mut oracle, -2.0 * h))
                / (12.0 * h * h);
            let expected =
                oracle.loop_jacobian(&q).unwrap() * DVector::from_column_slice(&qdd) - &gamma;
            assert_close_v(&second, &expected, 1e-6, &robot.name);
        }
    }
}

//! Poses against placements composed from `Joint::transform`; frame Jacobians against
//! finite differences of `frame_pose`.

use nalgebra::{DMatrix, Matrix3, Matrix4, Vector3};

use super::{along, assert_close, d5m, frame_placement, poses, sample_robots, state, unit, vee};
use crate::fixtures::SplitMix64;
use crate::{Alignment, Oracle};

fn rotation(t: &Matrix4<f64>) -> Matrix3<f64> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

fn position(t: &Matrix4<f64>) -> Vector3<f64> {
    t.fixed_view::<3, 1>(0, 3).into_owned()
}

#[test]
fn poses_match_composed_joint_transforms() {
    let mut rng = SplitMix64::new(40);
    for robot in sample_robots() {
        let mut oracle = Oracle::new(&robot).unwrap();
        let (q, _, _) = state(&mut rng, oracle.dof());
        let expected = poses(&robot, &q);
        for (b, x) in expected.iter().enumerate() {
            let got = oracle.body_pose(&q, b).unwrap();
            assert_close(
                &DMatrix::from_column_slice(4, 4, got.as_slice()),
                &DMatrix::from_column_slice(4, 4, x.to_matrix().as_slice()),
                1e-13,
                "body pose",
            );
        }
        for (k, f) in robot.frames.iter().enumerate() {
            let got = oracle.frame_pose(&q, &f.name).unwrap();
            let x = frame_placement(&robot, &q, k).to_matrix();
            assert_close(
                &DMatrix::from_column_slice(4, 4, got.as_slice()),
                &DMatrix::from_column_slice(4, 4, x.as_slice()),
                1e-13,
                "frame pose",
            );
        }
    }
}

#[test]
fn frame_jacobians_match_finite_differences() {
    let mut rng = SplitMix64::new(41);
    for robot in sample_robots() {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        let (q, _, _) = state(&mut rng, n);
        for f in &robot.frames {
            let t0 = oracle.frame_pose(&q, &f.name).unwrap();
            let r0 = rotation(&t0);
            let mut world = DMatrix::zeros(6, n);
            let mut body = DMatrix::zeros(6, n);
            for i in 0..n {
                let e = unit(n, i);
                let mut pose = |t: f64| oracle.frame_pose(&along(&q, &e, t), &f.name).unwrap();
                let pdot = super::d5(
                    |t| nalgebra::DVector::from_column_slice(position(&pose(t)).as_slice()),
                    1e-3,
                );
                let rdot = d5m(|t| rotation(&pose(t)), 1e-3);
                let pdot = Vector3::new(pdot[0], pdot[1], pdot[2]);
                world.fixed_view_mut::<3, 1>(0, i).copy_from(&pdot);
                world
                    .fixed_view_mut::<3, 1>(3, i)
                    .copy_from(&vee(&(rdot * r0.transpose())));
                body.fixed_view_mut::<3, 1>(0, i)
                    .copy_from(&(r0.transpose() * pdot));
                body.fixed_view_mut::<3, 1>(3, i)
                    .copy_from(&vee(&(r0.transpose() * rdot)));
            }
            let jw = oracle
                .frame_jacobian(&q, &f.name, Alignment::World)
                .unwrap();
            let jb = oracle.frame_jacobian(&q, &f.name, Alignment::Body).unwrap();
            assert_close(
                &jw,
                &world,
                1e-9,
                &format!("{} world J of {}", robot.name, f.name),
            );
            assert_close(
                &jb,
                &body,
                1e-9,
                &format!("{} body J of {}", robot.name, f.name),
            );
        }
    }
}

#[test]
fn frame_velocity_and_acceleration_match_the_jacobian_and_its_derivative() {
    let mut rng = SplitMix64::new(42);
    for robot in sample_robots() {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        let (q, qd, qdd) = state(&mut rng, n);
        let v = nalgebra::DVector::from_column_slice(&qd);
        for f in robot.frames.iter().take(3) {
            for alignment in [Alignment::World, Alignment::Body] {
                let jv = oracle.frame_jacobian(&q, &f.name, alignment).unwrap() * &v;
                let got = oracle.frame_velocity(&q, &qd, &f.name, alignment).unwrap();
                let got = nalgebra::DVector::from_column_slice(got.as_slice());
                assert_close(
                    &DMatrix::from_column_slice(6, 1, got.as_slice()),
                    &DMatrix::from_column_slice(6, 1, jv.as_slice()),
                    1e-12,
                    "velocity",
                );
            }
            // World acceleration = d/dt (J q̇) along q(t) = q + t q̇ + ½ t² q̈.
            let fd = super::d5(
                |t| {
                    let qt: Vec<f64> = (0..n)
                        .map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i])
                        .collect();
                    let vt: Vec<f64> = (0..n).map(|i| qd[i] + t * qdd[i]).collect();
                    let w = oracle
                        .frame_velocity(&qt, &vt, &f.name, Alignment::World)
                        .unwrap();
                    nalgebra::DVector::from_column_slice(w.as_slice())
                },
                1e-3,
            );
            let acc = oracle
                .frame_acceleration(&q, &qd, &qdd, &f.name, Alignment::World)
                .unwrap();
            assert_close(
                &DMatrix::from_column_slice(6, 1, acc.as_slice()),
                &DMatrix::from_column_slice(6, 1, fd.as_slice()),
                1e-8,
                "acceleration",
            );
            let body = oracle
                .frame_acceleration(&q, &qd, &qdd, &f.name, Alignment::Body)
                .unwrap();
            let r = rotation(&oracle.frame_pose(&q, &f.name).unwrap());
            let lin = r.transpose() * acc.fixed_rows::<3>(0);
            assert!((body.fixed_rows::<3>(0) - lin).norm() < 1e-12 * (1.0 + lin.norm()));
        }
    }
}

//! The single pendulum and the planar two-link arm against their textbook equations.

use nalgebra::DVector;

use super::{assert_close, assert_close_v, state};
use crate::fixtures::{Pendulum, PlanarTwoLink, SplitMix64};
use crate::Oracle;

#[test]
fn pendulum_matches_closed_form() {
    let p = Pendulum {
        mass: 1.3,
        com: 0.7,
        inertia: 0.05,
    };
    let mut oracle = Oracle::new(&p.robot()).unwrap();
    let mut rng = SplitMix64::new(10);
    for _ in 0..20 {
        let (q, qd, qdd) = state(&mut rng, 1);
        let m = oracle.mass_matrix(&q).unwrap();
        assert!((m[(0, 0)] - p.mass_matrix()).abs() < 1e-12);
        let g = oracle.gravity(&q).unwrap();
        assert!((g[0] - p.gravity(q[0])).abs() < 1e-12);
        let h = oracle.coriolis(&q, &qd).unwrap();
        assert!(
            h[0].abs() < 1e-12,
            "a single revolute joint has no velocity terms"
        );
        let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        let expected = p.mass_matrix() * qdd[0] + p.gravity(q[0]);
        assert!((tau[0] - expected).abs() < 1e-12);
    }
}

fn two_link() -> PlanarTwoLink {
    PlanarTwoLink {
        l1: 0.9,
        lc1: 0.35,
        lc2: 0.45,
        m1: 2.1,
        m2: 1.4,
        i1: 0.12,
        i2: 0.07,
    }
}

#[test]
fn two_link_matches_closed_form() {
    let arm = two_link();
    let mut oracle = Oracle::new(&arm.robot()).unwrap();
    let mut rng = SplitMix64::new(11);
    for _ in 0..20 {
        let (q, qd, qdd) = state(&mut rng, 2);
        let m = arm.mass_matrix(&q);
        let h = arm.coriolis(&q, &qd);
        let g = arm.gravity(&q);
        assert_close(&oracle.mass_matrix(&q).unwrap(), &m, 1e-12, "M");
        assert_close_v(&oracle.coriolis(&q, &qd).unwrap(), &h, 1e-12, "h");
        assert_close_v(&oracle.gravity(&q).unwrap(), &g, 1e-12, "g");
        assert_close_v(&oracle.bias(&q, &qd).unwrap(), &(&h + &g), 1e-12, "h + g");
        let tau = &m * DVector::from_column_slice(&qdd) + &h + &g;
        assert_close_v(
            &oracle.inverse_dynamics(&q, &qd, &qdd).unwrap(),
            &tau,
            1e-12,
            "τ",
        );
    }
}

#[test]
fn two_link_tip_pose_and_energy() {
    let arm = two_link();
    let mut oracle = Oracle::new(&arm.robot()).unwrap();
    let q = [0.4, -1.1];
    let qd = [0.8, -0.3];
    let t = oracle.frame_pose(&q, "tip").unwrap();
    let reach = 2.0 * arm.lc2;
    let x = arm.l1 * q[0].cos() + reach * (q[0] + q[1]).cos();
    let y = arm.l1 * q[0].sin() + reach * (q[0] + q[1]).sin();
    assert!((t[(0, 3)] - x).abs() < 1e-12 && (t[(1, 3)] - y).abs() < 1e-12);
    assert!((t[(0, 0)] - (q[0] + q[1]).cos()).abs() < 1e-12);
    let m = arm.mass_matrix(&q);
    let v = DVector::from_column_slice(&qd);
    let ke = 0.5 * (v.transpose() * &m * &v)[(0, 0)];
    assert!((oracle.kinetic_energy(&q, &qd).unwrap() - ke).abs() < 1e-12);
    // Potential energy with gravity −9.81 along y: Σ m g y_com.
    let g = crate::fixtures::G;
    let y1 = arm.lc1 * q[0].sin();
    let y2 = arm.l1 * q[0].sin() + arm.lc2 * (q[0] + q[1]).sin();
    let pe = g * (arm.m1 * y1 + arm.m2 * y2);
    assert!((oracle.potential_energy(&q).unwrap() - pe).abs() < 1e-12);
}

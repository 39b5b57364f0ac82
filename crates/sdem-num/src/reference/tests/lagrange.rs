//! Lagrange's equations `τ = d/dt ∂L/∂q̇ − ∂L/∂q` by finite differences of energies that are
//! computed from body placements composed with `Joint::transform`, independently of the
//! oracle.

use nalgebra::{DVector, Matrix3, Vector3};
use sdem_dynamics::Robot;

use super::{along, assert_close_v, d5, d5s, poses, sample_robots, state, unit, vee};
use crate::fixtures::{PlanarTwoLink, SplitMix64};
use crate::Oracle;

const H: f64 = 1e-3;

/// Kinetic energy from centre-of-mass velocities and angular velocities, both obtained by
/// differentiating body placements along `q + t q̇`.
fn kinetic(robot: &Robot, q: &[f64], qd: &[f64]) -> f64 {
    let at = |t: f64| poses(robot, &along(q, qd, t));
    // Placements at t = −2H, −H, H, 2H for the fourth-order central difference.
    let samples = [at(-2.0 * H), at(-H), at(H), at(2.0 * H)];
    let weights = [1.0, -8.0, 8.0, -1.0];
    let now = at(0.0);
    let mut total = 0.0;
    for (b, body) in robot.bodies.iter().enumerate() {
        let i = &body.inertia;
        let mut v = Vector3::zeros();
        let mut rdot = Matrix3::zeros();
        for (x, w) in samples.iter().zip(weights) {
            v += (x[b].translation + x[b].rotation * i.com) * (w / (12.0 * H));
            rdot += x[b].rotation * (w / (12.0 * H));
        }
        let r = now[b].rotation;
        let w: Vector3<f64> = vee(&(rdot * r.transpose()));
        let iw = r * i.inertia_com * r.transpose();
        total += 0.5 * i.mass * v.norm_squared() + 0.5 * w.dot(&(iw * w));
    }
    total
}

/// Potential energy of gravity from body placements.
fn potential(robot: &Robot, q: &[f64]) -> f64 {
    poses(robot, q)
        .iter()
        .zip(&robot.bodies)
        .map(|(x, b)| {
            -b.inertia.mass
                * robot
                    .gravity
                    .dot(&(x.translation + x.rotation * b.inertia.com))
        })
        .sum()
}

/// The generalised momentum `p = ∂T/∂q̇` (exact central difference: T is quadratic in q̇).
fn momentum(robot: &Robot, q: &[f64], qd: &[f64]) -> DVector<f64> {
    let n = q.len();
    DVector::from_iterator(
        n,
        (0..n).map(|i| {
            let e = unit(n, i);
            (kinetic(robot, q, &along(qd, &e, 1.0)) - kinetic(robot, q, &along(qd, &e, -1.0))) / 2.0
        }),
    )
}

/// `τ = d/dt p − ∂T/∂q + ∂V/∂q`, with `d/dt p = (∂p/∂q) q̇ + p(q, q̈)` (p is linear in q̇).
fn lagrange_tau(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
    let n = q.len();
    let dp = d5(|t| momentum(robot, &along(q, qd, t), qd), H) + momentum(robot, q, qdd);
    let mut tau = dp;
    for i in 0..n {
        let e = unit(n, i);
        let dt = d5s(|t| kinetic(robot, &along(q, &e, t), qd), H);
        let dv = d5s(|t| potential(robot, &along(q, &e, t)), H);
        tau[i] += dv - dt;
    }
    tau
}

fn check(robot: &Robot, seed: u64, states: usize) {
    let mut oracle = Oracle::new(robot).unwrap();
    let mut rng = SplitMix64::new(seed);
    let n = oracle.dof();
    for _ in 0..states {
        let (q, qd, qdd) = state(&mut rng, n);
        let expected = lagrange_tau(robot, &q, &qd, &qdd);
        let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        assert_close_v(&tau, &expected, 1e-6, &robot.name);
        let ke = kinetic(robot, &q, &qd);
        let got = oracle.kinetic_energy(&q, &qd).unwrap();
        assert!(
            (got - ke).abs() < 1e-9 * (1.0 + ke),
            "{}: T {got} vs {ke}",
            robot.name
        );
        let pe = potential(robot, &q);
        assert!((oracle.potential_energy(&q).unwrap() - pe).abs() < 1e-10 * (1.0 + pe.abs()));
    }
}

#[test]
fn lagrange_equations_hold_on_the_two_link_arm() {
    let arm = PlanarTwoLink {
        l1: 1.1,
        lc1: 0.5,
        lc2: 0.3,
        m1: 1.0,
        m2: 2.0,
        i1: 0.1,
        i2: 0.2,
    };
    check(&arm.robot(), 30, 3);
}

#[test]
fn lagrange_equations_hold_on_random_robots() {
    for (k, robot) in sample_robots().iter().enumerate() {
        check(robot, 31 + k as u64, 1);
    }
}

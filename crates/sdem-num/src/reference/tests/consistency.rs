//! CRBA against RNEA columns, symmetry and definiteness; `h` against derivatives of `M`;
//! `g` against the derivative of the potential energy; kinetic energy against `M`.

use nalgebra::DVector;

use super::{along, assert_close, assert_close_v, d5, d5s, sample_robots, state, unit};
use crate::fixtures::SplitMix64;
use crate::Oracle;

#[test]
fn mass_matrix_columns_are_rnea_differences() {
    let mut rng = SplitMix64::new(20);
    for robot in sample_robots() {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        for _ in 0..3 {
            let (q, _, _) = state(&mut rng, n);
            let zero = vec![0.0; n];
            let m = oracle.mass_matrix(&q).unwrap();
            let base = oracle.inverse_dynamics(&q, &zero, &zero).unwrap();
            for i in 0..n {
                let col = oracle.inverse_dynamics(&q, &zero, &unit(n, i)).unwrap() - &base;
                assert_close_v(&m.column(i).into_owned(), &col, 1e-12, &robot.name);
            }
            assert_close(&m, &m.transpose(), 1e-14, "symmetry");
            assert!(
                m.clone().cholesky().is_some(),
                "{}: M not positive definite",
                robot.name
            );
            let g = oracle.gravity(&q).unwrap();
            assert_close_v(&base, &g, 1e-14, "τ(q, 0, 0) = g(q)");
        }
    }
}

#[test]
fn velocity_terms_follow_from_the_mass_matrix() {
    // h = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q, with M's derivatives by finite differences.
    let mut rng = SplitMix64::new(21);
    for robot in sample_robots() {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        for _ in 0..2 {
            let (q, qd, _) = state(&mut rng, n);
            let v = DVector::from_column_slice(&qd);
            let h_step = 1e-3;
            let mdot_v = d5(
                |t| oracle.mass_matrix(&along(&q, &qd, t)).unwrap() * &v,
                h_step,
            );
            let mut grad = DVector::zeros(n);
            for i in 0..n {
                let e = unit(n, i);
                grad[i] = d5s(
                    |t| {
                        let m = oracle.mass_matrix(&along(&q, &e, t)).unwrap();
                        (v.transpose() * m * &v)[(0, 0)]
                    },
                    h_step,
                );
            }
            let expected = mdot_v - grad * 0.5;
            let h = oracle.coriolis(&q, &qd).unwrap();
            assert_close_v(&h, &expected, 1e-7, &robot.name);
            let bias = oracle.bias(&q, &qd).unwrap();
            let g = oracle.gravity(&q).unwrap();
            assert_close_v(&bias, &(h + g), 1e-12, "bias = h + g");
        }
    }
}

#[test]
fn gravity_is_the_gradient_of_potential_energy_and_kinetic_energy_is_quadratic_in_m() {
    let mut rng = SplitMix64::new(22);
    for robot in sample_robots() {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        let (q, qd, _) = state(&mut rng, n);
        let mut grad = DVector::zeros(n);
        for i in 0..n {
            let e = unit(n, i);
            grad[i] = d5s(
                |t| oracle.potential_energy(&along(&q, &e, t)).unwrap(),
                1e-3,
            );
        }
        assert_close_v(&oracle.gravity(&q).unwrap(), &grad, 1e-8, &robot.name);
        let v = DVector::from_column_slice(&qd);
        let m = oracle.mass_matrix(&q).unwrap();
        let ke = 0.5 * (v.transpose() * m * &v)[(0, 0)];
        let got = oracle.kinetic_energy(&q, &qd).unwrap();
        assert!(
            (got - ke).abs() < 1e-12 * (1.0 + ke),
            "{}: {got} vs {ke}",
            robot.name
        );
    }
}

#[test]
fn power_balance_along_the_motion() {
    // d(T + V)/dt = q̇ᵀ τ along q(t) = q + t q̇ + ½ t² q̈ at t = 0.
    let mut rng = SplitMix64::new(23);
    for robot in sample_robots() {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        let (q, qd, qdd) = state(&mut rng, n);
        let energy = |o: &mut Oracle, t: f64| {
            let qt: Vec<f64> = (0..n)
                .map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i])
                .collect();
            let vt: Vec<f64> = (0..n).map(|i| qd[i] + t * qdd[i]).collect();
            o.kinetic_energy(&qt, &vt).unwrap() + o.potential_energy(&qt).unwrap()
        };
        let de = d5s(|t| energy(&mut oracle, t), 1e-3);
        let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        let power = DVector::from_column_slice(&qd).dot(&tau);
        assert!(
            (de - power).abs() < 1e-7 * (1.0 + power.abs()),
            "{}: {de} vs {power}",
            robot.name
        );
    }
}

#[test]
fn regressor_is_linear_in_the_standard_parameters() {
    // Y(q, q̇, q̈) π' = τ of the same robot with other inertias π', for random physical π'.
    let mut rng = SplitMix64::new(24);
    for robot in sample_robots() {
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        let (q, qd, qdd) = state(&mut rng, n);
        let y = oracle.regressor(&q, &qd, &qdd).unwrap();
        let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        assert_close_v(&(&y * oracle.parameters()), &tau, 1e-12, "Y π = τ");
        let mut other = robot.clone();
        for b in other.bodies.iter_mut().skip(1) {
            b.inertia = rng.inertia();
        }
        let pi = DVector::from_iterator(
            y.ncols(),
            other.bodies[1..]
                .iter()
                .flat_map(|b| b.inertia.standard_parameters()),
        );
        let mut o2 = Oracle::new(&other).unwrap();
        assert_close_v(&o2.parameters(), &pi, 1e-14, "parameters");
        let tau2 = o2.inverse_dynamics(&q, &qd, &qdd).unwrap();
        assert_close_v(&(&y * pi), &tau2, 1e-12, &robot.name);
    }
}

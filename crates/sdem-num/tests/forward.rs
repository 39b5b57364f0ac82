//! Tree forward dynamics against closed forms, and the singular mass matrix diagnostic.

use sdem_dynamics::Inertia;
use sdem_num::fixtures::{planar_two_link, PlanarTwoLink};
use sdem_num::{ForwardDynamics, OracleModel, SolverError};

#[test]
fn two_link_acceleration_matches_the_closed_form() {
    let arm = PlanarTwoLink {
        l1: 1.0,
        lc1: 0.5,
        lc2: 0.4,
        m1: 2.0,
        m2: 1.5,
        i1: 0.2,
        i2: 0.1,
    };
    let mut model = OracleModel::new(&arm.robot()).unwrap();
    let mut forward = ForwardDynamics::new(2);
    let (q, qd, tau) = ([0.3, -0.7], [0.5, 1.0], [1.2, -0.4]);
    let mut qdd = [0.0; 2];
    forward
        .acceleration(&mut model, &q, &qd, &tau, &mut qdd)
        .unwrap();
    // Closed form: M q̈ = τ − C − g.
    let m = arm.mass_matrix(&q);
    let rhs = nalgebra::DVector::from_column_slice(&tau) - arm.coriolis(&q, &qd) - arm.gravity(&q);
    let expected = m.lu().solve(&rhs).unwrap();
    for i in 0..2 {
        assert!(
            (qdd[i] - expected[i]).abs() < 1e-12,
            "{qdd:?} vs {expected}"
        );
    }
}

#[test]
fn massless_links_give_a_named_singular_mass_matrix_error() {
    let mut robot = planar_two_link(1.0, 0.8, 2.0, 1.5);
    robot.bodies[2].inertia = Inertia::zero();
    let mut model = OracleModel::new(&robot).unwrap();
    let mut forward = ForwardDynamics::new(2);
    let mut qdd = [0.0; 2];
    let err = forward
        .acceleration(&mut model, &[0.1, 0.2], &[0.0; 2], &[0.0; 2], &mut qdd)
        .unwrap_err();
    let last = robot.joints[1].name.clone();
    match &err {
        SolverError::SingularMassMatrix { joints, .. } => {
            assert_eq!(joints, std::slice::from_ref(&last))
        }
        other => panic!("expected a singular mass matrix, got {other}"),
    }
    assert!(err.to_string().contains(&last), "{err}");
    assert!(qdd.iter().all(|v| v.is_finite()));
}

//! Bad input gives errors, never panics.

use nalgebra::DMatrix;

use crate::fixtures::{random_tree, random_tree_with_loops};
use crate::{Alignment, Oracle, OracleError};

#[test]
fn wrong_lengths_and_names_are_errors() {
    let robot = random_tree_with_loops(70, 4);
    let mut oracle = Oracle::new(&robot).unwrap();
    let q = [0.1; 4];
    let short = [0.0; 3];
    let wrong = |e: OracleError| matches!(e, OracleError::WrongLength { .. });
    assert!(wrong(oracle.inverse_dynamics(&short, &q, &q).unwrap_err()));
    assert!(wrong(oracle.inverse_dynamics(&q, &short, &q).unwrap_err()));
    assert!(wrong(oracle.inverse_dynamics(&q, &q, &short).unwrap_err()));
    assert!(wrong(oracle.mass_matrix(&short).unwrap_err()));
    assert!(wrong(oracle.coriolis(&q, &short).unwrap_err()));
    assert!(wrong(oracle.kinetic_energy(&q, &short).unwrap_err()));
    assert!(wrong(oracle.loop_residual(&short).unwrap_err()));
    let mut tau = [0.0; 5];
    assert!(wrong(
        oracle
            .inverse_dynamics_into(&q, &q, &q, &mut tau)
            .unwrap_err()
    ));
    let mut m = DMatrix::zeros(3, 4);
    assert!(matches!(
        oracle.mass_matrix_into(&q, &mut m),
        Err(OracleError::WrongShape { .. })
    ));
    assert_eq!(
        oracle.frame_pose(&q, "nope").unwrap_err(),
        OracleError::UnknownFrame("nope".to_string())
    );
    assert!(oracle.frame_jacobian(&q, "nope", Alignment::World).is_err());
    assert_eq!(
        oracle.body_pose(&q, 5).unwrap_err(),
        OracleError::UnknownBody(5)
    );
    assert!(oracle.body_pose(&q, 4).is_ok());
}

#[test]
fn broken_robots_are_rejected() {
    let good = random_tree(71, 4);
    let mut r = good.clone();
    r.joints[2].parent = 3;
    assert!(matches!(Oracle::new(&r), Err(OracleError::InvalidRobot(_))));
    let mut r = good.clone();
    r.bodies.pop();
    assert!(Oracle::new(&r).is_err());
    let mut r = good.clone();
    r.joints[1].axis *= 2.0;
    assert!(Oracle::new(&r).is_err());
    let mut r = good.clone();
    for (f, l) in [(1, 2), (2, 1)] {
        r.couplings.push(sdem_dynamics::Coupling {
            follower: f,
            leader: l,
            multiplier: 1.0,
            offset: 0.0,
        });
    }
    assert!(Oracle::new(&r).is_err(), "a coupling cycle");
    let mut r = good.clone();
    r.frames[0].body = 9;
    assert!(Oracle::new(&r).is_err());
    let mut r = random_tree_with_loops(72, 4);
    r.loops[0].frame_b = 99;
    assert!(Oracle::new(&r).is_err());
}

#[test]
fn chained_couplings_compose() {
    // q1 = 2 q0 + 0.1 and q2 = −q1 + 0.3 give q2 = −2 q0 + 0.2.
    let mut r = random_tree(73, 3);
    r.couplings.push(sdem_dynamics::Coupling {
        follower: 1,
        leader: 0,
        multiplier: 2.0,
        offset: 0.1,
    });
    r.couplings.push(sdem_dynamics::Coupling {
        follower: 2,
        leader: 1,
        multiplier: -1.0,
        offset: 0.3,
    });
    let oracle = Oracle::new(&r).unwrap();
    assert_eq!(oracle.dof(), 1);
    let full = oracle.expand_positions(&[0.5]).unwrap();
    assert!((full[1] - 1.1).abs() < 1e-15 && (full[2] + 0.8).abs() < 1e-15);
    assert_eq!(
        oracle.coupling_matrix().column(0).as_slice(),
        &[1.0, 2.0, -2.0]
    );
}

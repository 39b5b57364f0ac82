//! Closed chains: projection keeps the loops closed, augmentation and reduction agree, the
//! dead centre of a slider-crank is diagnosed, and the inverse dynamics of the Delta robot
//! agrees with the Lagrange-multiplier form and with forward dynamics.

mod common;

use sdem_num::constrained::augment::Augmentation;
use sdem_num::constrained::inverse::{multiplier_inverse_dynamics, ClosedChainInverse};
use sdem_num::constrained::project::Projection;
use sdem_num::constrained::reduce::{analyse, Basis, Reduction};
use sdem_num::constrained::Baumgarte;
use sdem_num::fixtures::SplitMix64;
use sdem_num::linalg::{from_row_major, Decomposition};
use sdem_num::simulate::{simulate, LoopMethod, Method, Settings, Torque, Trajectory};
use sdem_num::{DynamicsModel, OracleModel, SolverError};

fn run(name: &str, loops: LoopMethod, duration: f64) -> Trajectory {
    let robot = common::example(name);
    let mut model = OracleModel::new(&robot).unwrap();
    let q0 = common::assembled(name);
    let qd0 = vec![0.0; q0.len()];
    let settings = Settings {
        method: Method::Rk4,
        duration,
        dt: 1e-3,
        loops,
        ..Settings::default()
    };
    simulate(&mut model, &q0, &qd0, &Torque::Zero, &settings).unwrap()
}

fn check_mechanism(name: &str) {
    let augmented = run(name, LoopMethod::Augmentation, 10.0);
    let residual = augmented
        .samples
        .iter()
        .map(|s| s.residual)
        .fold(0.0, f64::max);
    assert!(residual < 1e-10, "{name}: residual {residual:e}");
    // It moves (released under gravity), so the test is not vacuous.
    let travel = augmented
        .samples
        .iter()
        .map(|s| (s.q[0] - augmented.samples[0].q[0]).abs())
        .fold(0.0, f64::max);
    assert!(travel > 0.1, "{name}: the crank moved only {travel}");
    let reduced = run(name, LoopMethod::Reduction(Basis::NullSpace), 10.0);
    let mut worst = 0.0f64;
    for (a, b) in augmented.samples.iter().zip(&reduced.samples) {
        for (x, y) in a.q.iter().zip(&b.q).chain(a.qd.iter().zip(&b.qd)) {
            worst = worst.max((x - y).abs());
        }
    }
    assert!(
        worst < 1e-7,
        "{name}: augmentation vs reduction differ by {worst:e}"
    );
    // The energy of the passive mechanism is (nearly) conserved: the constraint forces do
    // no work, and projection removes only O(h⁵) drift.
    let e0 = augmented.samples[0].energy();
    let scale = augmented
        .samples
        .iter()
        .map(|s| s.kinetic)
        .fold(0.0, f64::max);
    let drift = augmented
        .samples
        .iter()
        .map(|s| (s.energy() - e0).abs())
        .fold(0.0, f64::max);
    assert!(
        drift < 1e-5 * scale,
        "{name}: energy drift {drift:e} of {scale:e}"
    );
}

#[test]
fn four_bar_stays_closed_and_both_formulations_agree() {
    check_mechanism("fourbar.toml");
}

#[test]
fn slider_crank_stays_closed_and_both_formulations_agree() {
    check_mechanism("slider_crank.toml");
}

#[test]
fn redundant_planar_loop_equations_have_rank_two() {
    for name in ["fourbar.toml", "slider_crank.toml"] {
        let robot = common::example(name);
        let mut model = OracleModel::new(&robot).unwrap();
        let a = analyse(&mut model, &common::assembled(name)).unwrap();
        assert_eq!((a.rank, a.mobility), (2, 1), "{name}: {a:?}");
    }
}

#[test]
fn reduction_by_joint_partition_matches_augmentation() {
    let robot = common::example("slider_crank.toml");
    let mut model = OracleModel::new(&robot).unwrap();
    let q = common::assembled("slider_crank.toml");
    let qd = admissible_velocity(&mut model, &q, 7);
    let tau = [0.3, 0.0, 0.0];
    let mut aug = Augmentation::new(&model, Baumgarte::default());
    let mut red =
        Reduction::new(&mut model, &q, Basis::Joints(vec![0]), Baumgarte::default()).unwrap();
    let (mut a, mut r) = ([0.0; 3], [0.0; 3]);
    aug.acceleration(&mut model, &q, &qd, &tau, &mut a).unwrap();
    red.acceleration(&mut model, &q, &qd, &tau, &mut r).unwrap();
    for i in 0..3 {
        assert!(
            (a[i] - r[i]).abs() < 1e-9 * (1.0 + a[i].abs()),
            "{a:?} vs {r:?}"
        );
    }
    assert!((red.independent_accelerations()[0] - a[0]).abs() < 1e-9);
}

#[test]
fn slider_crank_at_dead_centre_is_diagnosed() {
    let robot = common::example("slider_crank.toml");
    let mut model = OracleModel::new(&robot).unwrap();
    // Dead centre: crank and rod aligned along x, slider at r + l = 0.25 m.
    let dead = [0.0, 0.0, 0.25];
    let mut phi = vec![0.0; model.constraint_equations()];
    model.constraint_residual(&dead, &mut phi).unwrap();
    assert!(phi.iter().all(|v| v.abs() < 1e-15));
    // Driven from the slider, the crank angle is not determined at the dead centre.
    let regular = common::assembled("slider_crank.toml");
    let mut red = Reduction::new(
        &mut model,
        &regular,
        Basis::Joints(vec![2]),
        Baumgarte::default(),
    )
    .unwrap();
    let mut qdd = [0.0; 3];
    red.acceleration(&mut model, &regular, &[0.0; 3], &[0.0; 3], &mut qdd)
        .unwrap();
    let err = red
        .acceleration(&mut model, &dead, &[0.0; 3], &[0.0; 3], &mut qdd)
        .unwrap_err();
    match &err {
        SolverError::SingularConfiguration {
            reason,
            singular_values,
        } => {
            assert!(reason.contains("slide"), "{reason}");
            assert!(
                singular_values.last().unwrap().abs() < 1e-12,
                "{singular_values:?}"
            );
        }
        other => panic!("expected a singular configuration, got {other}"),
    }
    assert!(err.to_string().contains("singular configuration"));
    // Likewise a piston-actuated engine cannot be given a crank acceleration at dead centre.
    let mut inverse = ClosedChainInverse::new(&model, vec![2]).unwrap();
    assert!(matches!(
        inverse.solve(&mut model, &dead, &[0.0; 3], &[0.0; 3]),
        Err(SolverError::SingularConfiguration { .. })
    ));
    // The crank drives through the dead centre without trouble.
    let mut inverse = ClosedChainInverse::new(&model, vec![0]).unwrap();
    let qdd = [1.0, -0.25 / 0.2, 0.0];
    inverse.solve(&mut model, &dead, &[0.0; 3], &qdd).unwrap();
}

#[test]
fn projection_restores_a_perturbed_state() {
    let robot = common::example("fourbar.toml");
    let mut model = OracleModel::new(&robot).unwrap();
    let mut q = common::assembled("fourbar.toml");
    q[1] += 0.05;
    q[2] -= 0.03;
    let mut qd = vec![0.4, 1.0, -0.2];
    let mut projection = Projection::new(&model);
    let iterations = projection.positions(&mut model, &mut q).unwrap();
    assert!((2..30).contains(&iterations), "{iterations}");
    projection.velocities(&mut model, &q, &mut qd).unwrap();
    let m = model.constraint_equations();
    let (mut phi, mut phi_q) = (vec![0.0; m], vec![0.0; m * 3]);
    model.constraint_residual(&q, &mut phi).unwrap();
    model.constraint_jacobian(&q, &mut phi_q).unwrap();
    assert!(phi.iter().all(|v| v.abs() <= 1e-12), "{phi:?}");
    for i in 0..m {
        let v: f64 = (0..3).map(|j| phi_q[i * 3 + j] * qd[j]).sum();
        assert!(v.abs() < 1e-12);
    }
}

/// A random admissible velocity `N z` at `q`.
fn admissible_velocity(model: &mut OracleModel, q: &[f64], seed: u64) -> Vec<f64> {
    let (n, m) = (model.dof(), model.constraint_equations());
    let mut phi_q = vec![0.0; m * n];
    model.constraint_jacobian(q, &mut phi_q).unwrap();
    let svd = Decomposition::new(from_row_major(&phi_q, m, n).as_ref()).unwrap();
    let null = svd.null_space();
    let mut rng = SplitMix64::new(seed);
    let z = rng.vector(null.ncols(), -1.0, 1.0);
    (0..n)
        .map(|i| (0..z.len()).map(|a| null[(i, a)] * z[a]).sum())
        .collect()
}

/// An admissible motion of the Delta robot: `q̇ = N z`, `q̈ = Φ_q⁺ γ + N w`.
fn delta_motion(model: &mut OracleModel, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = common::assembled("delta.toml");
    let (n, m) = (model.dof(), model.constraint_equations());
    let qd = admissible_velocity(model, &q, seed);
    let mut gamma = vec![0.0; m];
    model.constraint_gamma(&q, &qd, &mut gamma).unwrap();
    let mut phi_q = vec![0.0; m * n];
    model.constraint_jacobian(&q, &mut phi_q).unwrap();
    let svd = Decomposition::new(from_row_major(&phi_q, m, n).as_ref()).unwrap();
    let mut particular = vec![0.0; n];
    svd.pinv_solve(&gamma, &mut particular);
    let w = admissible_velocity(model, &q, seed + 1);
    let qdd = particular
        .iter()
        .zip(&w)
        .map(|(a, b)| a + 2.0 * b)
        .collect();
    (q, qd, qdd)
}

#[test]
fn delta_inverse_dynamics_matches_multipliers_and_forward_dynamics() {
    let robot = common::example("delta.toml");
    let mut model = OracleModel::new(&robot).unwrap();
    let actuated = ClosedChainInverse::actuated_coordinates(&robot);
    let names: Vec<&str> = actuated.iter().map(|&a| model.coordinate_name(a)).collect();
    assert_eq!(names, ["shoulder1", "shoulder2", "shoulder3"]);
    let (q, qd, qdd) = delta_motion(&mut model, 11);
    let mut inverse = ClosedChainInverse::new(&model, actuated.clone()).unwrap();
    let solution = inverse.solve(&mut model, &q, &qd, &qdd).unwrap();
    let (tau, lambda) = multiplier_inverse_dynamics(&mut model, &actuated, &q, &qd, &qdd).unwrap();
    let scale = tau.iter().fold(1.0f64, |a, t| a.max(t.abs()));
    for (a, b) in solution.actuated.iter().zip(&tau) {
        assert!(
            (a - b).abs() < 1e-9 * scale,
            "{:?} vs {tau:?}",
            solution.actuated
        );
    }
    for (a, b) in solution.multipliers.iter().zip(&lambda) {
        assert!(
            (a - b).abs() < 1e-8 * scale,
            "{:?} vs {lambda:?}",
            solution.multipliers
        );
    }
    // Forward dynamics under these torques reproduces the motion and the multipliers.
    let mut forward = Augmentation::new(&model, Baumgarte::NONE);
    let mut back = vec![0.0; q.len()];
    forward
        .acceleration(&mut model, &q, &qd, &solution.tau, &mut back)
        .unwrap();
    for (a, b) in back.iter().zip(&qdd) {
        assert!(
            (a - b).abs() < 1e-8 * (1.0 + b.abs()),
            "{back:?} vs {qdd:?}"
        );
    }
    for (a, b) in forward.multipliers().iter().zip(&solution.multipliers) {
        assert!((a - b).abs() < 1e-8 * scale);
    }
}

#[test]
fn redundantly_actuated_delta_distributes_torques_within_limits() {
    let mut robot = common::example("delta.toml");
    for j in robot.joints.iter_mut() {
        if j.name == "plate_x" || j.name == "plate_y" {
            j.actuated = true;
        }
    }
    let mut model = OracleModel::new(&robot).unwrap();
    let actuated = ClosedChainInverse::actuated_coordinates(&robot);
    assert_eq!(actuated.len(), 5);
    let (q, qd, qdd) = delta_motion(&mut model, 5);
    let mut inverse = ClosedChainInverse::new(&model, actuated.clone()).unwrap();
    // Unlimited: the minimum-norm distribution (pseudo-inverse) and the QP agree.
    let free = inverse.solve(&mut model, &q, &qd, &qdd).unwrap();
    let inf = vec![f64::INFINITY; 5];
    let neg_inf = vec![f64::NEG_INFINITY; 5];
    let qp = inverse
        .distribute(&mut model, &q, &qd, &qdd, &neg_inf, &inf)
        .unwrap();
    let scale = free.actuated.iter().fold(0.0f64, |a, t| a.max(t.abs()));
    for (a, b) in qp.actuated.iter().zip(&free.actuated) {
        assert!(
            (a - b).abs() < 1e-6 * scale,
            "{:?} vs {:?}",
            qp.actuated,
            free.actuated
        );
    }
    // Limit the largest torque to 70 % of its free value: the QP moves load elsewhere.
    let (big, _) = free
        .actuated
        .iter()
        .enumerate()
        .fold(
            (0, 0.0f64),
            |(k, m), (i, t)| if t.abs() > m { (i, t.abs()) } else { (k, m) },
        );
    let limit = 0.7 * free.actuated[big].abs();
    let upper: Vec<f64> = (0..5)
        .map(|i| if i == big { limit } else { 10.0 * scale })
        .collect();
    let lower: Vec<f64> = upper.iter().map(|u| -u).collect();
    let limited = inverse
        .distribute(&mut model, &q, &qd, &qdd, &lower, &upper)
        .unwrap();
    for (i, t) in limited.actuated.iter().enumerate() {
        assert!(
            *t <= upper[i] * (1.0 + 1e-6) && *t >= lower[i] * (1.0 + 1e-6),
            "{i}: {t}"
        );
    }
    assert!(
        (limited.actuated[big].abs() - limit).abs() < 1e-5 * scale,
        "the limit is active"
    );
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(norm(&limited.actuated) > norm(&free.actuated));
    assert!(limited.residual < 1e-6 * scale, "{}", limited.residual);
    // The distributed torques produce the motion.
    let mut forward = Augmentation::new(&model, Baumgarte::NONE);
    let mut back = vec![0.0; q.len()];
    forward
        .acceleration(&mut model, &q, &qd, &limited.tau, &mut back)
        .unwrap();
    for (a, b) in back.iter().zip(&qdd) {
        assert!(
            (a - b).abs() < 1e-5 * (1.0 + b.abs()),
            "{back:?} vs {qdd:?}"
        );
    }
    // Limits that cannot be met are reported, not ignored.
    let tight = vec![1e-6 * scale; 5];
    let neg: Vec<f64> = tight.iter().map(|u| -u).collect();
    assert!(matches!(
        inverse.distribute(&mut model, &q, &qd, &qdd, &neg, &tight),
        Err(SolverError::TorqueDistribution(_))
    ));
}

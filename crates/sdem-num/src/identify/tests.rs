//! Tests of identification against the numeric reference.

use nalgebra::{DVector, SymmetricEigen, Vector3};
use sdem_dynamics::Robot;

use super::*;
use crate::fixtures::{self, SplitMix64};
use crate::reference::Oracle;

fn puma() -> Robot {
    sdem_dynamics::model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/puma560.toml"
    ))
    .unwrap()
}

/// A standard normal variate (Box–Muller).
fn gaussian(rng: &mut SplitMix64) -> f64 {
    let u = rng.unit().max(1e-300);
    let v = rng.unit();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// Samples along `trajectory` (`count` per period) with torques from the oracle plus
/// Gaussian noise of standard deviation `noise`.
fn synthetic(
    oracle: &mut Oracle,
    trajectory: &FourierTrajectory,
    count: usize,
    noise: f64,
    seed: u64,
) -> Vec<Sample> {
    let mut rng = SplitMix64::new(seed);
    trajectory
        .period_samples(count)
        .into_iter()
        .map(|(_, [q, qd, qdd])| {
            let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
            let tau = tau.iter().map(|t| t + noise * gaussian(&mut rng)).collect();
            Sample { q, qd, qdd, tau }
        })
        .collect()
}

#[test]
fn planar_two_link_base_parameters_by_hand() {
    // τ of a planar 2R arm (joints about z, l1 = 0.5): D11 = Izz1 + l1² m2 + Izz2 +
    // 2 l1 (mx2 c2 − my2 s2), D12 = Izz2 + l1 (mx2 c2 − my2 s2), D22 = Izz2; gravity in the
    // plane adds mx1 + l1 m2 and my1. So 6 base parameters with gravity in the plane,
    // 4 without gravity or with gravity along the joint axes.
    let mut robot = fixtures::planar_two_link(0.5, 0.8, 2.0, 1.5);
    let base = BaseParameters::find(&robot).unwrap();
    let expressions: Vec<String> = (0..base.count()).map(|k| base.expression(k)).collect();
    assert_eq!(
        expressions,
        [
            "mx_b1 + 0.5 m_b2",
            "my_b1",
            "Izz_b1 + 0.25 m_b2",
            "mx_b2",
            "my_b2",
            "Izz_b2"
        ]
    );
    let (independent, dependent) = base.margin();
    assert!(
        independent > 1e-3 && dependent < 1e-12,
        "{:?}",
        base.margin()
    );
    for gravity in [Vector3::zeros(), Vector3::new(0.0, 0.0, -9.81)] {
        robot.gravity = gravity;
        let base = BaseParameters::find(&robot).unwrap();
        let expressions: Vec<String> = (0..base.count()).map(|k| base.expression(k)).collect();
        assert_eq!(
            expressions,
            ["Izz_b1 + 0.25 m_b2", "mx_b2", "my_b2", "Izz_b2"]
        );
    }
}

#[test]
fn puma560_has_36_base_parameters() {
    // 36 is the figure the base-parameter literature (Gautier and Khalil's regrouping)
    // gives for the PUMA 560's structure without friction or motor inertias. Counted by
    // hand from the combinations below: link 1 turns about a fixed vertical axis and keeps
    // only its moment about it; each of links 2–6 keeps 7 of its 10 parameters (its mass
    // and two more regroup into the links before it): 1 + 5 · 7 = 36.
    let base = BaseParameters::find(&puma()).unwrap();
    assert_eq!(base.count(), 36);
    let (independent, dependent) = base.margin();
    assert!(
        independent > 1e-4 && dependent < 1e-10,
        "{:?}",
        base.margin()
    );
    // Standard DH puts frame 2 on joint 3's axis, a2 = 0.4318 from joint 2's: the masses
    // of links 2–6, all carried through that point, act on joint 2 like the first moment
    // a2·m and the inertia a2²·m of link 2, so they regroup into mx2 and Izz2
    // (0.4318² = 0.18645124), and d3 = 0.15005 puts d3² = 0.0225150025 of m3 into the
    // moment of link 1 about its axis.
    let expression = |name: &str| {
        (0..base.count())
            .find(|&k| base.name(k) == name)
            .map(|k| base.expression(k))
            .unwrap()
    };
    let masses = ["m_link2", "m_link3", "m_link4", "m_link5", "m_link6"];
    let izz2: Vec<String> = masses
        .iter()
        .map(|m| format!(" - 0.18645124 {m}"))
        .collect();
    assert_eq!(
        expression("Izz_link2"),
        format!("Izz_link2{}", izz2.concat())
    );
    let mx2: Vec<String> = masses.iter().map(|m| format!(" + 0.4318 {m}")).collect();
    assert_eq!(expression("mx_link2"), format!("mx_link2{}", mx2.concat()));
    assert!(expression("Iyy_link1").contains(" + 0.0225150025 m_link3"));
    // The wrist: link 6 only turns about joint 6, which passes through link 5's origin.
    assert_eq!(expression("mz_link5"), "mz_link5 + mz_link6");
    let kept: Vec<usize> = (1..=6)
        .map(|b| {
            base.independent()
                .iter()
                .filter(|&&c| c / 10 == b - 1)
                .count()
        })
        .collect();
    assert_eq!(kept, [1, 7, 7, 7, 7, 7]);
}

#[test]
fn reduced_regressor_reproduces_the_torques() {
    let robots = [
        puma(),
        fixtures::random_chain(3, 6),
        fixtures::random_tree(5, 7),
        fixtures::random_coupled_tree(9, 6),
    ];
    for robot in robots {
        let mut oracle = Oracle::new(&robot).unwrap();
        let base = BaseParameters::find(&robot).unwrap();
        let pi = oracle.parameters();
        let pi_b = base.to_base(pi.as_slice()).unwrap();
        let mut rng = SplitMix64::new(77);
        for _ in 0..20 {
            let n = oracle.dof();
            let q = rng.vector(n, -3.0, 3.0);
            let qd = rng.vector(n, -2.0, 2.0);
            let qdd = rng.vector(n, -2.0, 2.0);
            let y = oracle.regressor(&q, &qd, &qdd).unwrap();
            let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
            let reduced = base.reduce(&y) * &pi_b;
            let scale = 1.0 + tau.amax();
            assert!(
                (&reduced - &tau).amax() < 1e-8 * scale,
                "{}: {reduced} vs {tau}",
                robot.name
            );
        }
        // The closest standard parameters to a prior keep the base parameters.
        let prior = DVector::from_element(pi.len(), 0.1);
        let back = base.to_standard(pi_b.as_slice(), prior.as_slice()).unwrap();
        let again = base.to_base(back.as_slice()).unwrap();
        assert!((again - &pi_b).amax() < 1e-9 * (1.0 + pi_b.amax()));
    }
}

#[test]
fn pseudo_inertia_matches_the_model() {
    let mut rng = SplitMix64::new(4);
    for _ in 0..10 {
        let inertia = rng.inertia();
        let ours = pseudo_inertia(&inertia.standard_parameters());
        assert!((ours - inertia.pseudo_inertia()).amax() < 1e-12);
    }
}

#[test]
fn least_squares_recovers_the_base_parameters() {
    let robot = puma();
    let mut oracle = Oracle::new(&robot).unwrap();
    let base = BaseParameters::find(&robot).unwrap();
    let (trajectory, condition) =
        FourierTrajectory::search(&mut oracle, &base, 5, 0.2, 2.0, 8, 400, 1).unwrap();
    let noise = 1e-5;
    let samples = synthetic(&mut oracle, &trajectory, 2000, noise, 11);
    let observation = observe(&mut oracle, &base, &samples).unwrap();
    let fit = least_squares(&observation).unwrap();
    assert!(
        (fit.condition_number - condition).abs() < 0.05 * condition,
        "{} vs {condition}",
        fit.condition_number
    );
    let truth = base.to_base(oracle.parameters().as_slice()).unwrap();
    let scale = truth.amax();
    let mut worst_z: f64 = 0.0;
    let pi = oracle.parameters();
    for k in 0..base.count() {
        let err = (fit.parameters[k] - truth[k]).abs();
        // 1% of the value, of the sum of its terms' magnitudes when they cancel, or of
        // a thousandth of the largest base parameter for those that are zero.
        let terms: f64 = (0..pi.len())
            .map(|c| (base.combination()[(k, c)] * pi[c]).abs())
            .sum();
        assert!(
            err <= 0.01 * truth[k].abs().max(terms).max(1e-3 * scale),
            "{}: {} vs {}",
            base.expression(k),
            fit.parameters[k],
            truth[k]
        );
        worst_z = worst_z.max(err / fit.std_dev[k]);
    }
    // The errors are consistent with the reported standard deviations.
    assert!(worst_z < 5.0, "largest error {worst_z} standard deviations");
    assert!(
        (fit.residual_rms / noise - 1.0).abs() < 0.1,
        "{}",
        fit.residual_rms
    );
    // Torques predicted on held-out data: RMS close to the noise level.
    let held_out = synthetic(&mut oracle, &trajectory, 500, noise, 12);
    let held = observe(&mut oracle, &base, &held_out).unwrap();
    let (rms, _) = held.residual_rms(&fit.parameters);
    assert!((rms / noise - 1.0).abs() < 0.15, "held-out RMS {rms}");
}

/// A three-joint arm whose last body is light, so that poor data make least squares
/// report an impossible last body.
fn light_tip_robot() -> Robot {
    let mut robot = fixtures::random_chain(21, 3);
    robot.bodies[3].inertia.mass *= 0.02;
    robot.bodies[3].inertia.inertia_com *= 0.02;
    robot
}

fn physical(standard: &[f64]) -> bool {
    standard
        .chunks(crate::PARAMETERS_PER_BODY)
        .all(|p| SymmetricEigen::new(pseudo_inertia(p)).eigenvalues.min() >= -1e-12)
}

#[test]
fn consistent_fit_keeps_bodies_physical_at_high_noise() {
    let robot = light_tip_robot();
    let mut oracle = Oracle::new(&robot).unwrap();
    let base = BaseParameters::find(&robot).unwrap();
    let trajectory = FourierTrajectory::random(3, 2, 0.2, 0.6, 5);
    let samples = synthetic(&mut oracle, &trajectory, 60, 2.0, 3);
    let observation = observe(&mut oracle, &base, &samples).unwrap();
    let fit = least_squares(&observation).unwrap();
    // The least-squares base parameters admit no physical body near the prior: the
    // standard parameters closest to the prior (zero) are impossible.
    let prior = vec![0.0; base.standard_count()];
    let ls_standard = base.to_standard(fit.parameters.as_slice(), &prior).unwrap();
    assert!(
        !physical(ls_standard.as_slice()),
        "least squares stayed physical"
    );
    let consistent = consistent_fit(
        &base,
        &observation,
        &fit,
        &prior,
        &ConsistentOptions::default(),
    )
    .unwrap();
    assert!(physical(consistent.standard.as_slice()));
    assert!(consistent.min_eigenvalues.iter().all(|&e| e >= -1e-12));
    assert!(consistent.residual_rms >= fit.residual_rms * (1.0 - 1e-9));
    assert!(
        consistent.residual_rms < 1.1 * fit.residual_rms,
        "{} vs {}",
        consistent.residual_rms,
        fit.residual_rms
    );
}

#[test]
fn consistent_fit_agrees_with_least_squares_on_good_data() {
    let robot = fixtures::random_chain(8, 3);
    let mut oracle = Oracle::new(&robot).unwrap();
    let base = BaseParameters::find(&robot).unwrap();
    let trajectory = FourierTrajectory::random(3, 4, 0.2, 2.0, 9);
    let samples = synthetic(&mut oracle, &trajectory, 400, 1e-4, 2);
    let observation = observe(&mut oracle, &base, &samples).unwrap();
    let fit = least_squares(&observation).unwrap();
    let prior = oracle.parameters();
    let consistent = consistent_fit(
        &base,
        &observation,
        &fit,
        prior.as_slice(),
        &ConsistentOptions::default(),
    )
    .unwrap();
    let diff = (&consistent.base - &fit.parameters).amax();
    assert!(diff < 1e-3 * fit.parameters.amax(), "{diff}");
    assert!(consistent.residual_rms < 1.01 * fit.residual_rms);
}

#[test]
fn savitzky_golay_differentiates_without_delay() {
    // A cubic passes through exactly, even with uneven spacing.
    let t: Vec<f64> = (0..200)
        .map(|k| 0.01 * k as f64 + 0.002 * (k as f64).sin())
        .collect();
    let x: Vec<f64> = t
        .iter()
        .map(|&t| 1.0 - 2.0 * t + 0.5 * t * t - t * t * t)
        .collect();
    let d = savitzky_golay(&t, &x, &SavitzkyGolay::default()).unwrap();
    for (i, &t) in t.iter().enumerate() {
        assert!((d.velocity[i] - (-2.0 + t - 3.0 * t * t)).abs() < 1e-8);
        assert!((d.acceleration[i] - (1.0 - 6.0 * t)).abs() < 1e-6);
    }
    // A sine sampled at 1 kHz with noise: no phase lag, small error.
    let mut rng = SplitMix64::new(1);
    let t: Vec<f64> = (0..2000).map(|k| 0.001 * k as f64).collect();
    let x: Vec<f64> = t
        .iter()
        .map(|&t| (3.0 * t).sin() + 1e-6 * gaussian(&mut rng))
        .collect();
    let filter = SavitzkyGolay {
        half_width: 20,
        degree: 3,
    };
    let d = savitzky_golay(&t, &x, &filter).unwrap();
    for (i, &ti) in t.iter().enumerate().take(1980).skip(20) {
        assert!((d.velocity[i] - 3.0 * (3.0 * ti).cos()).abs() < 1e-3);
        assert!((d.acceleration[i] + 9.0 * (3.0 * ti).sin()).abs() < 0.1);
    }
    assert!(matches!(
        savitzky_golay(
            &[0.0, 1.0, 1.0],
            &[0.0; 3],
            &SavitzkyGolay {
                half_width: 1,
                degree: 2
            }
        ),
        Err(IdentifyError::TimeNotIncreasing { index: 2, .. })
    ));
    assert!(savitzky_golay(&t[..5], &x[..5], &filter).is_err());
}

#[test]
fn fourier_trajectory_derivatives_and_search() {
    let trajectory = FourierTrajectory::random(3, 4, 0.5, 1.0, 3);
    let h = 1e-5;
    for t in [0.0, 0.37, 1.2] {
        let [q, qd, qdd] = trajectory.state(t);
        let [qp, qdp, _] = trajectory.state(t + h);
        let [qm, qdm, _] = trajectory.state(t - h);
        for i in 0..3 {
            assert!(((qp[i] - qm[i]) / (2.0 * h) - qd[i]).abs() < 1e-7);
            assert!(((qdp[i] - qdm[i]) / (2.0 * h) - qdd[i]).abs() < 1e-6);
            assert!(qd[i].abs() <= 1.0);
        }
        // Periodic with period 1/f.
        let [q2, _, _] = trajectory.state(t + 2.0);
        assert!((0..3).all(|i| (q2[i] - q[i]).abs() < 1e-9));
    }
    let robot = fixtures::random_chain(2, 3);
    let mut oracle = Oracle::new(&robot).unwrap();
    let base = BaseParameters::find(&robot).unwrap();
    let first = FourierTrajectory::random(3, 3, 0.2, 1.0, 40);
    let c_first = excitation_condition(&mut oracle, &base, &first, 100).unwrap();
    let (_, c_best) =
        FourierTrajectory::search(&mut oracle, &base, 3, 0.2, 1.0, 6, 100, 40).unwrap();
    assert!(c_best <= c_first && c_best.is_finite());
}

#[test]
fn loops_are_rejected() {
    let robot = fixtures::random_tree_with_loops(1, 6);
    assert!(matches!(
        BaseParameters::find(&robot),
        Err(IdentifyError::Loops(_))
    ));
}

#[test]
fn friction_is_identified_and_kept_non_negative() {
    let robot = fixtures::random_chain(8, 3);
    let mut oracle = Oracle::new(&robot).unwrap();
    let base = BaseParameters::find(&robot).unwrap();
    let trajectory = FourierTrajectory::random(3, 4, 0.2, 2.0, 9);
    let viscous = [0.8, 0.5, 0.0];
    let coulomb = [0.3, 0.0, 0.2];
    let mut samples = synthetic(&mut oracle, &trajectory, 400, 1e-4, 2);
    for s in &mut samples {
        for j in 0..3 {
            s.tau[j] += viscous[j] * s.qd[j] + coulomb[j] * s.qd[j].signum();
        }
    }
    let observation = observe_with_friction(&mut oracle, &base, &samples).unwrap();
    let fit = least_squares(&observation).unwrap();
    let nb = base.count();
    for j in 0..3 {
        assert!(
            (fit.parameters[nb + j] - viscous[j]).abs() < 1e-3,
            "{fit:?}"
        );
        assert!((fit.parameters[nb + 3 + j] - coulomb[j]).abs() < 1e-3);
    }
    let truth = base.to_base(oracle.parameters().as_slice()).unwrap();
    assert!((fit.parameters.rows(0, nb) - &truth).amax() < 1e-3 * truth.amax());
    // Without the friction columns the same data fit far worse.
    let plain = least_squares(&observe(&mut oracle, &base, &samples).unwrap()).unwrap();
    assert!(plain.residual_rms > 100.0 * fit.residual_rms);
    let consistent = consistent_fit(
        &base,
        &observation,
        &fit,
        oracle.parameters().as_slice(),
        &ConsistentOptions::default(),
    )
    .unwrap();
    assert_eq!(consistent.friction.len(), 6);
    assert!(consistent.friction.iter().all(|&f| f >= 0.0));
    assert!((consistent.friction[0] - viscous[0]).abs() < 1e-3);
    assert!(consistent.residual_rms < 1.01 * fit.residual_rms);
}

#[test]
fn modelled_friction_is_in_the_torques_and_recovered_within_one_percent() {
    let mut robot = puma();
    let truth = [(0, 2.5, 1.2), (2, 1.1, 0.4), (4, 0.3, 0.15)];
    for &(j, viscous, coulomb) in &truth {
        robot.joints[j].friction = Some(sdem_dynamics::Friction { viscous, coulomb });
    }
    let mut oracle = Oracle::new(&robot).unwrap().with_friction(true);
    // With friction on, the oracle's torque is the rigid-body torque plus the
    // friction, and the full regressor reproduces it; without, the rigid torque.
    let q0 = [0.1, -0.4, 0.3, 0.2, -0.5, 0.7];
    let qd0 = [0.5, -1.0, 0.0, 0.2, -0.3, 0.1];
    let rigid_of_friction_robot = Oracle::new(&robot)
        .unwrap()
        .inverse_dynamics(&q0, &qd0, &[0.3; 6])
        .unwrap();
    let mut frictionless = Oracle::new(&puma()).unwrap();
    let (q, qd, qdd) = (
        [0.1, -0.4, 0.3, 0.2, -0.5, 0.7],
        [0.5, -1.0, 0.0, 0.2, -0.3, 0.1],
        [0.3; 6],
    );
    let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
    let rigid = frictionless.inverse_dynamics(&q, &qd, &qdd).unwrap();
    assert!((&rigid - &rigid_of_friction_robot).amax() < 1e-12);
    let expected_friction = [2.5 * 0.5 + 1.2, 0.0, 0.0, 0.0, -0.3 * 0.3 - 0.15, 0.0];
    for j in 0..6 {
        assert!(
            (tau[j] - rigid[j] - expected_friction[j]).abs() < 1e-12,
            "joint {j}"
        );
    }
    let full = oracle.full_regressor(&q, &qd, &qdd).unwrap() * oracle.full_parameters();
    assert!((full - &tau).amax() < 1e-10 * tau.amax());
    // Identification recovers the friction of the modelled joints.
    let base = BaseParameters::find(&robot).unwrap();
    let trajectory = FourierTrajectory::random(6, 4, 0.2, 1.0, 21);
    let samples = synthetic(&mut oracle, &trajectory, 200, 1e-4, 5);
    let observation = observe(&mut oracle, &base, &samples).unwrap();
    assert_eq!(observation.friction, vec![0, 2, 4]);
    let fit = least_squares(&observation).unwrap();
    let nb = base.count();
    for (k, &(_, viscous, coulomb)) in truth.iter().enumerate() {
        let (fv, fc) = (fit.parameters[nb + k], fit.parameters[nb + 3 + k]);
        assert!(
            (fv - viscous).abs() < 0.01 * viscous,
            "fv {k}: {fv} vs {viscous}"
        );
        assert!(
            (fc - coulomb).abs() < 0.01 * coulomb,
            "fc {k}: {fc} vs {coulomb}"
        );
    }
}

#[test]
fn weighted_least_squares_uses_the_noise_of_each_joint() {
    let robot = puma();
    let mut oracle = Oracle::new(&robot).unwrap();
    let base = BaseParameters::find(&robot).unwrap();
    let trajectory = FourierTrajectory::random(6, 4, 0.2, 1.0, 21);
    // Joint 1 (the shoulder) is 300 times noisier than the others.
    let noise = [0.01, 3.0, 0.01, 0.01, 0.01, 0.01];
    let mut rng = SplitMix64::new(17);
    let samples: Vec<Sample> = trajectory
        .period_samples(300)
        .into_iter()
        .map(|(_, [q, qd, qdd])| {
            let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
            let tau = (0..6)
                .map(|j| tau[j] + noise[j] * gaussian(&mut rng))
                .collect();
            Sample { q, qd, qdd, tau }
        })
        .collect();
    let observation = observe(&mut oracle, &base, &samples).unwrap();
    let ordinary = least_squares(&observation).unwrap();
    let (weights, sigma) = noise_weights(&observation, &ordinary);
    // The noisy joint's estimate is its noise, within 20%; the others' are far below
    // (above their own noise: the ordinary fit spreads joint 1's noise over them).
    assert!((sigma[1] / noise[1] - 1.0).abs() < 0.2, "{sigma:?}");
    for j in [0, 2, 3, 4, 5] {
        assert!(weights[j] > 10.0 * weights[1], "{sigma:?}");
    }
    let weighted = weighted_least_squares(&observation, &weights).unwrap();
    let truth = base.to_base(oracle.parameters().as_slice()).unwrap();
    let error = |fit: &Fit| (fit.parameters.rows(0, base.count()) - &truth).norm();
    assert!(
        error(&weighted) < 0.5 * error(&ordinary),
        "weighted {} vs ordinary {}",
        error(&weighted),
        error(&ordinary)
    );
    // Its standard deviations are those of the weighted problem: smaller too.
    assert!(weighted.std_dev.norm() < ordinary.std_dev.norm());
    // Equal weights are ordinary least squares.
    let same = weighted_least_squares(&observation, &[2.0; 6]).unwrap();
    assert!((same.parameters - &ordinary.parameters).amax() < 1e-9 * truth.amax());
    assert!(weighted_least_squares(&observation, &[1.0, 0.0, 1.0, 1.0, 1.0, 1.0]).is_err());
}

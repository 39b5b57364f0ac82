//! Passive (τ = 0) robots conserve energy under Dormand–Prince at tight tolerance; a
//! pendulum swings with its analytic small-angle period.

mod common;

use std::f64::consts::PI;

use sdem_num::fixtures::{Pendulum, G};
use sdem_num::integrate::dopri5::Tolerances;
use sdem_num::simulate::{simulate, Method, Settings, Torque, Trajectory};
use sdem_num::OracleModel;

fn tight(duration: f64) -> Settings {
    Settings {
        method: Method::Dopri5,
        duration,
        dt: 1e-2,
        tolerances: Tolerances {
            rtol: 1e-12,
            atol: 1e-12,
            ..Tolerances::default()
        },
        ..Settings::default()
    }
}

/// Largest `|E(t) − E(0)|` relative to the energy scale of the run: the larger of `|E(0)|`
/// and the peak kinetic energy.
fn relative_drift(trajectory: &Trajectory) -> f64 {
    let e0 = trajectory.samples[0].energy();
    let peak_kinetic = trajectory
        .samples
        .iter()
        .map(|s| s.kinetic)
        .fold(0.0, f64::max);
    let drift = trajectory
        .samples
        .iter()
        .map(|s| (s.energy() - e0).abs())
        .fold(0.0, f64::max);
    drift / e0.abs().max(peak_kinetic)
}

#[test]
fn passive_puma560_conserves_energy_over_5_s() {
    let robot = common::example("puma560.toml");
    let mut model = OracleModel::new(&robot).unwrap();
    let q0 = [0.3, -0.5, 0.8, 0.2, -0.4, 0.6];
    let qd0 = [0.5, -0.3, 0.2, 1.0, -0.5, 0.8];
    let trajectory = simulate(&mut model, &q0, &qd0, &Torque::Zero, &tight(5.0)).unwrap();
    let peak = trajectory
        .samples
        .iter()
        .map(|s| s.kinetic)
        .fold(0.0, f64::max);
    // The arm really moves: it falls under gravity and its energy changes form.
    assert!(peak > 10.0 * trajectory.samples[0].kinetic, "{peak}");
    let drift = relative_drift(&trajectory);
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
}

#[test]
fn passive_seven_joint_arm_conserves_energy_over_5_s() {
    let robot = common::example("arm7.urdf");
    let mut model = OracleModel::new(&robot).unwrap();
    assert_eq!(robot.dof(), 7);
    let q0 = [0.2, -0.6, 0.4, -1.2, 0.3, 0.9, -0.2];
    let qd0 = [0.3, 0.0, -0.4, 0.2, 0.6, -0.3, 0.5];
    let trajectory = simulate(&mut model, &q0, &qd0, &Torque::Zero, &tight(5.0)).unwrap();
    let drift = relative_drift(&trajectory);
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
    // RK4 at 1 kHz drifts more than the tight adaptive run but stays small.
    let rk4 = Settings {
        method: Method::Rk4,
        duration: 1.0,
        dt: 1e-3,
        ..Settings::default()
    };
    let trajectory = simulate(&mut model, &q0, &qd0, &Torque::Zero, &rk4).unwrap();
    assert!(relative_drift(&trajectory) < 1e-6);
}

#[test]
fn gravity_compensation_holds_the_arm_still() {
    let robot = common::example("puma560.toml");
    let mut model = OracleModel::new(&robot).unwrap();
    let q0 = [0.3, -0.5, 0.8, 0.2, -0.4, 0.6];
    let settings = Settings {
        duration: 0.5,
        ..Settings::default()
    };
    let trajectory = simulate(&mut model, &q0, &[0.0; 6], &Torque::Gravity, &settings).unwrap();
    let last = trajectory.samples.last().unwrap();
    for (a, b) in last.q.iter().zip(&q0) {
        assert!((a - b).abs() < 1e-10, "{:?}", last.q);
    }
}

#[test]
fn pendulum_has_the_small_angle_period() {
    let pendulum = Pendulum {
        mass: 1.3,
        com: 0.4,
        inertia: 0.05,
    };
    let mut model = OracleModel::new(&pendulum.robot()).unwrap();
    let period = 2.0 * PI * (pendulum.mass_matrix() / (pendulum.mass * G * pendulum.com)).sqrt();
    // Amplitude 1e-3 rad: the finite-amplitude correction θ₀²/16 ≈ 6e-8 is far below 1e-6.
    let down = -PI / 2.0;
    let mut settings = tight(5.0 * period);
    settings.dt = 1e-3;
    let trajectory =
        simulate(&mut model, &[down + 1e-3], &[0.0], &Torque::Zero, &settings).unwrap();
    // Downward zero crossings of q − q_down, by linear interpolation between samples.
    let crossings: Vec<f64> = trajectory
        .samples
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (w[0].q[0] - down, w[1].q[0] - down);
            (a > 0.0 && b <= 0.0).then(|| w[0].t + a / (a - b) * (w[1].t - w[0].t))
        })
        .collect();
    assert!(crossings.len() >= 4, "{crossings:?}");
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let error = (measured / period - 1.0).abs();
    assert!(
        error < 1e-6,
        "period {measured} vs {period}: relative error {error:e}"
    );
}

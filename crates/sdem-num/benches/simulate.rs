//! Simulation throughput through the numeric reference: `cargo bench -p sdem-num --bench
//! simulate`.
//!
//! Integrates 10 s of the 7-joint arm (`examples/arm7.urdf`) at 1 kHz with RK4 (40,000
//! forward-dynamics calls: CRBA, RNEA and a Cholesky solve each), passive from a fixed
//! start, and prints a table of wall time, forward-dynamics calls per second and
//! simulated-time speed-up. The fastest of 5 runs is reported (the figure least disturbed
//! by other work on a shared machine).

use std::path::PathBuf;
use std::time::Instant;

use sdem_num::simulate::{simulate, Method, Settings, Torque};
use sdem_num::OracleModel;

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arm7.urdf");
    let robot = sdem_dynamics::model::load(&path).expect("examples/arm7.urdf loads");
    let mut model = OracleModel::new(&robot).expect("a valid robot");
    let q0 = [0.2, -0.6, 0.4, -1.2, 0.3, 0.9, -0.2];
    let qd0 = [0.3, 0.0, -0.4, 0.2, 0.6, -0.3, 0.5];
    let settings = Settings {
        method: Method::Rk4,
        duration: 10.0,
        dt: 1e-3,
        ..Settings::default()
    };
    let mut best = f64::INFINITY;
    let mut evaluations = 0;
    let mut drift = 0.0;
    for _ in 0..5 {
        let start = Instant::now();
        let trajectory =
            simulate(&mut model, &q0, &qd0, &Torque::Zero, &settings).expect("simulates");
        best = best.min(start.elapsed().as_secs_f64());
        evaluations = trajectory.evaluations;
        let e0 = trajectory.samples[0].energy();
        drift = trajectory
            .samples
            .iter()
            .map(|s| (s.energy() - e0).abs())
            .fold(0.0, f64::max);
    }
    println!("| robot | method | simulated | steps | forward-dynamics calls | wall time | calls/s | real-time factor | energy drift |");
    println!("|---|---|---|---|---|---|---|---|---|");
    println!(
        "| 7-joint arm (`arm7.urdf`) | RK4, dt = 1 ms | 10 s | 10,000 | {evaluations} | {:.1} ms | {:.0} | {:.0}× | {drift:.1e} J |",
        best * 1e3,
        evaluations as f64 / best,
        10.0 / best
    );
}

//! Simulation throughput on each engine, side by side: `cargo bench -p sdem-cli --bench
//! simulate`.
//!
//! Integrates 10 s of the 7-joint arm (`examples/arm7.urdf`) at 1 kHz with RK4 (40,000
//! forward-dynamics calls, plus the energies of one recorded sample per step), passive
//! from a fixed start, through the numeric reference (CRBA, RNEA) and through the code
//! generator's optimised programs run in process ([`CompiledModel`]) on each engine: the
//! JIT (the default) and the IR interpreter. Prints wall time, forward-dynamics calls per
//! second, the real-time factor and the ratio to the reference; the fastest of 5 runs
//! each (the figure least disturbed by other work on a shared machine), the runs of the
//! engines interleaved; and the time to derive, optimise and prepare each model.

use std::path::PathBuf;
use std::time::Instant;

use sdem_cli::compiled::CompiledModel;
use sdem_cli::engine::Engine;
use sdem_codegen::OptLevel;
use sdem_num::simulate::{simulate, Method, Settings, Torque};
use sdem_num::{DynamicsModel, OracleModel};

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arm7.urdf");
    let robot = sdem_dynamics::model::load(&path).expect("examples/arm7.urdf loads");
    let options = sdem_codegen::Options {
        level: OptLevel::O2,
        ..sdem_codegen::Options::default()
    };
    let mut prepare = Vec::new();
    let mut model = |engine: Engine| -> Box<dyn DynamicsModel> {
        let start = Instant::now();
        let model = CompiledModel::with_engine(&robot, &options, engine).expect("compiles");
        prepare.push((engine, start.elapsed().as_secs_f64(), model.engine()));
        Box::new(model)
    };
    let jit = model(Engine::Jit);
    let interp = model(Engine::Interp);
    let mut engines: Vec<(&str, Box<dyn DynamicsModel>)> = vec![
        (
            "reference (RNEA/CRBA)",
            Box::new(OracleModel::new(&robot).expect("a valid robot")),
        ),
        ("compiled programs, JIT", jit),
        ("compiled programs, interpreter", interp),
    ];
    let q0 = [0.2, -0.6, 0.4, -1.2, 0.3, 0.9, -0.2];
    let qd0 = [0.3, 0.0, -0.4, 0.2, 0.6, -0.3, 0.5];
    let settings = Settings {
        method: Method::Rk4,
        duration: 10.0,
        dt: 1e-3,
        ..Settings::default()
    };
    let mut best = vec![f64::INFINITY; engines.len()];
    let mut evaluations = 0;
    let mut drift = vec![0.0; engines.len()];
    for _ in 0..5 {
        for (k, (_, model)) in engines.iter_mut().enumerate() {
            let start = Instant::now();
            let trajectory =
                simulate(model.as_mut(), &q0, &qd0, &Torque::Zero, &settings).expect("simulates");
            best[k] = best[k].min(start.elapsed().as_secs_f64());
            evaluations = trajectory.evaluations;
            let e0 = trajectory.samples[0].energy();
            drift[k] = trajectory
                .samples
                .iter()
                .map(|s| (s.energy() - e0).abs())
                .fold(0.0, f64::max);
        }
    }
    println!(
        "7-joint arm (`arm7.urdf`), RK4, dt = 1 ms, 10 s simulated ({evaluations} \
         forward-dynamics calls)"
    );
    for (engine, seconds, ran) in prepare {
        println!(
            "preparing the model for `{engine}` (derivation, optimisation, compilation) \
             took {:.0} ms; it runs on `{ran}`",
            seconds * 1e3
        );
    }
    println!("| engine | wall time | calls/s | real-time factor | vs reference | energy drift |");
    println!("|---|---|---|---|---|---|");
    for (k, (name, _)) in engines.iter().enumerate() {
        println!(
            "| {name} | {:.1} ms | {:.0} | {:.0}× | {:.2}× | {:.1e} J |",
            best[k] * 1e3,
            evaluations as f64 / best[k],
            10.0 / best[k],
            best[0] / best[k],
            drift[k]
        );
    }
}

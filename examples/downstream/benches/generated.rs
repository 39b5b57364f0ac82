//! Generated Rust against the numeric oracle, in one run:
//! `cargo bench -p sdem-downstream --bench generated`.
//!
//! (a) ns per call of inverse dynamics τ, the mass matrix D and forward dynamics q̈
//!     for the PUMA 560 and the 7-joint arm, over 1,000 random states; the oracle's
//!     calls are its allocation-free `*_into` forms (RNEA, CRBA) and its forward
//!     dynamics is sdem-num's `ForwardDynamics` (CRBA + RNEA + faer Cholesky).
//! (b) 10 s of the 7-joint arm at 1 kHz with RK4 (40,000 forward-dynamics calls),
//!     passive from a fixed start: through the generated `forward_dynamics`
//!     (unrolled LDLᵀ), through the generated `DynamicsModel` impl with sdem-num's
//!     `ForwardDynamics`, and through the oracle.
//!
//! (c) ns per call for the 7-joint arm: the generated τ, the generated
//!     `inverse_dynamics_derivatives` (τ, ∂τ/∂q, ∂τ/∂q̇, recursive route) and the
//!     oracle's central differences of τ (2·2·7 RNEA calls, step 1e-6).
//!
//! Each figure is the fastest of several runs (least disturbed by other work on a
//! shared machine).

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use sdem_downstream::{arm7, arm7_derivatives, puma560};
use sdem_num::fixtures::SplitMix64;
use sdem_num::integrate::rk4::Rk4;
use sdem_num::integrate::{FixedStep, SecondOrderSystem, State};
use sdem_num::{DynamicsModel, ForwardDynamics, Oracle, OracleModel, SolverResult};

const STATES: usize = 1000;
const RUNS: usize = 7;

fn robot(file: &str) -> sdem_dynamics::Robot {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(file);
    sdem_dynamics::model::load(path).expect("the example loads")
}

/// The fastest of `RUNS` runs of `f` over all states, in ns per state.
fn time(mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..RUNS {
        let start = Instant::now();
        f();
        best = best.min(start.elapsed().as_secs_f64());
    }
    best * 1e9 / STATES as f64
}

/// Random states `(q, q̇, q̈)` of `N` coordinates.
fn states<const N: usize>(seed: u64) -> Vec<[[f64; N]; 3]> {
    let mut rng = SplitMix64::new(seed);
    let mut v = |b: f64| -> [f64; N] { std::array::from_fn(|_| rng.uniform(-b, b)) };
    (0..STATES).map(|_| [v(3.1), v(2.0), v(3.0)]).collect()
}

/// The per-call rows of one robot: function, generated ns, oracle ns.
macro_rules! per_call {
    ($m:ident, $file:literal, $label:literal) => {{
        const N: usize = $m::DOF;
        let robot = robot($file);
        let mut oracle = Oracle::new(&robot).expect("a valid robot");
        let mut model = OracleModel::new(&robot).expect("a valid robot");
        let mut forward = ForwardDynamics::new(N);
        let xs = states::<N>(1);
        let mut out = [0.0; N];
        let mut matrix = [[0.0; N]; N];
        let mut vec_out = vec![0.0; N];
        let mut d = nalgebra::DMatrix::zeros(N, N);
        let rows = [
            (
                "τ (inverse dynamics)",
                time(|| {
                    for [q, qd, qdd] in &xs {
                        $m::inverse_dynamics(black_box(q), qd, qdd, &mut out);
                        black_box(&out);
                    }
                }),
                time(|| {
                    for [q, qd, qdd] in &xs {
                        oracle
                            .inverse_dynamics_into(black_box(q), qd, qdd, &mut vec_out)
                            .unwrap();
                        black_box(&vec_out);
                    }
                }),
            ),
            (
                "D (mass matrix)",
                time(|| {
                    for [q, _, _] in &xs {
                        $m::mass_matrix(black_box(q), &mut matrix);
                        black_box(&matrix);
                    }
                }),
                time(|| {
                    for [q, _, _] in &xs {
                        oracle.mass_matrix_into(black_box(q), &mut d).unwrap();
                        black_box(&d);
                    }
                }),
            ),
            (
                "q̈ (forward dynamics)",
                time(|| {
                    for [q, qd, tau] in &xs {
                        $m::forward_dynamics(black_box(q), qd, tau, &mut out);
                        black_box(&out);
                    }
                }),
                time(|| {
                    for [q, qd, tau] in &xs {
                        forward
                            .acceleration(&mut model, black_box(q), qd, tau, &mut vec_out)
                            .unwrap();
                        black_box(&vec_out);
                    }
                }),
            ),
        ];
        for (what, generated, reference) in rows {
            println!(
                "| {} | {what} | {generated:.0} | {reference:.0} | {:.1}× |",
                $label,
                reference / generated
            );
        }
    }};
}

/// The arm with zero torque through the generated `forward_dynamics`.
struct GeneratedArm;

impl SecondOrderSystem for GeneratedArm {
    fn dof(&self) -> usize {
        arm7::DOF
    }

    fn acceleration(&mut self, _: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]) -> SolverResult<()> {
        let q: &[f64; arm7::DOF] = q.try_into().expect("DOF positions");
        let qd: &[f64; arm7::DOF] = qd.try_into().expect("DOF velocities");
        let out: &mut [f64; arm7::DOF] = qdd.try_into().expect("DOF accelerations");
        arm7::forward_dynamics(q, qd, &[0.0; arm7::DOF], out);
        Ok(())
    }
}

/// The arm with zero torque through a `DynamicsModel` and sdem-num's forward dynamics.
struct ModelArm<'a> {
    model: &'a mut dyn DynamicsModel,
    forward: ForwardDynamics,
}

impl SecondOrderSystem for ModelArm<'_> {
    fn dof(&self) -> usize {
        arm7::DOF
    }

    fn acceleration(&mut self, _: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]) -> SolverResult<()> {
        self.forward
            .acceleration(self.model, q, qd, &[0.0; arm7::DOF], qdd)
    }
}

/// 10 s at 1 kHz with RK4: the fastest wall time in s and the state at 1 s (the
/// passive arm is chaotic: trajectories that differ by rounding part within seconds,
/// so agreement is compared early).
fn simulate(system: &mut dyn SecondOrderSystem) -> (f64, State) {
    let q0 = vec![0.2, -0.6, 0.4, -1.2, 0.3, 0.9, -0.2];
    let qd0 = vec![0.3, 0.0, -0.4, 0.2, 0.6, -0.3, 0.5];
    let mut best = f64::INFINITY;
    let mut last = State::new(0.0, q0.clone(), qd0.clone());
    for _ in 0..5 {
        let mut rk4 = Rk4::new(arm7::DOF);
        let mut state = State::new(0.0, q0.clone(), qd0.clone());
        let start = Instant::now();
        for step in 0..10_000 {
            rk4.step(system, &mut state, 1e-3).expect("a step");
            if step == 999 {
                last = state.clone();
            }
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    (best, last)
}

/// (c): τ, its generated derivatives and the oracle's differences for the arm.
fn derivatives() {
    const N: usize = arm7::DOF;
    let mut oracle = Oracle::new(&robot("arm7.urdf")).expect("a valid robot");
    let xs = states::<N>(2);
    let mut tau = [0.0; N];
    let (mut dq, mut dqd) = ([[0.0; N]; N], [[0.0; N]; N]);
    let generated_tau = time(|| {
        for [q, qd, qdd] in &xs {
            arm7_derivatives::inverse_dynamics(black_box(q), qd, qdd, &mut tau);
            black_box(&tau);
        }
    });
    let generated = time(|| {
        for [q, qd, qdd] in &xs {
            arm7_derivatives::inverse_dynamics_derivatives(
                black_box(q),
                qd,
                qdd,
                &mut tau,
                &mut dq,
                &mut dqd,
            );
            black_box((&tau, &dq, &dqd));
        }
    });
    let (mut plus, mut minus) = (vec![0.0; N], vec![0.0; N]);
    let mut fd = [[0.0; N]; 2 * N];
    let reference = time(|| {
        for [q, qd, qdd] in &xs {
            let (mut x, mut v) = (*q, *qd);
            for k in 0..2 * N {
                let h = 1e-6;
                let e = if k < N { &mut x[k] } else { &mut v[k - N] };
                *e += h;
                oracle
                    .inverse_dynamics_into(&x, &v, qdd, &mut plus)
                    .unwrap();
                let e = if k < N { &mut x[k] } else { &mut v[k - N] };
                *e -= 2.0 * h;
                oracle
                    .inverse_dynamics_into(&x, &v, qdd, &mut minus)
                    .unwrap();
                let e = if k < N { &mut x[k] } else { &mut v[k - N] };
                *e += h;
                for i in 0..N {
                    fd[k][i] = (plus[i] - minus[i]) / (2.0 * h);
                }
            }
            black_box(&fd);
        }
    });
    println!("| generated τ | generated τ, ∂τ/∂q, ∂τ/∂q̇ | oracle differences | derivatives / τ | oracle / derivatives |");
    println!("|---|---|---|---|---|");
    println!(
        "| {generated_tau:.0} ns | {generated:.0} ns | {reference:.0} ns | {:.1}× | {:.1}× |",
        generated / generated_tau,
        reference / generated
    );
}

fn main() {
    println!("(a) ns per call, fastest of {RUNS} runs over {STATES} random states");
    println!();
    println!("| robot | function | generated Rust | oracle | oracle / generated |");
    println!("|---|---|---|---|---|");
    per_call!(puma560, "puma560.toml", "PUMA 560 (6)");
    per_call!(arm7, "arm7.urdf", "7-joint arm (7)");
    println!();
    println!("(c) the 7-joint arm's τ-derivatives, ns per call, fastest of {RUNS} runs");
    println!();
    derivatives();
    println!();
    println!(
        "(b) 10 s of the 7-joint arm at 1 kHz, RK4 (40,000 forward-dynamics calls), fastest of 5"
    );
    println!();
    println!("| through | wall time | calls/s | vs oracle | max |q − q_oracle| at 1 s |");
    println!("|---|---|---|---|---|");
    let robot = robot("arm7.urdf");
    let mut oracle = OracleModel::new(&robot).expect("a valid robot");
    let (reference, end) = simulate(&mut ModelArm {
        model: &mut oracle,
        forward: ForwardDynamics::new(arm7::DOF),
    });
    let (direct, end_direct) = simulate(&mut GeneratedArm);
    let (via_model, end_model) = simulate(&mut ModelArm {
        model: &mut arm7::Model,
        forward: ForwardDynamics::new(arm7::DOF),
    });
    let gap = |s: &State| {
        s.q.iter()
            .zip(&end.q)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
    };
    for (what, t, gap) in [
        ("generated `forward_dynamics`", direct, gap(&end_direct)),
        (
            "generated `DynamicsModel` + faer Cholesky",
            via_model,
            gap(&end_model),
        ),
        ("oracle (`OracleModel` + faer Cholesky)", reference, 0.0),
    ] {
        println!(
            "| {what} | {:.2} ms | {:.2e} | {:.1}× faster | {gap:.1e} |",
            t * 1e3,
            40_000.0 / t,
            reference / t
        );
    }
}

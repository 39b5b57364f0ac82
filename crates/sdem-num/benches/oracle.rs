//! Per-call timings of the numeric reference: `cargo bench -p sdem-num`.
//!
//! Prints a table of nanoseconds per call (the fastest of 15 batches) for RNEA
//! (`inverse_dynamics_into`), CRBA (`mass_matrix_into`) and a world frame Jacobian
//! (`frame_jacobian_into`), on random robots from `sdem_num::fixtures`. Set
//! `SDEM_BENCH_CALLS=n` to run each kernel exactly `n` times instead (instruction counts), and
//! `SDEM_BENCH_ONLY=k` to run only the k-th robot.

use std::hint::black_box;
use std::time::Instant;

use nalgebra::DMatrix;
use sdem_dynamics::Robot;
use sdem_num::fixtures::{random_chain, random_floating_tree, random_tree, SplitMix64};
use sdem_num::{Alignment, Oracle};

/// Fastest batch of 15 (about 20 ms each), in nanoseconds per call: on a shared machine the
/// minimum is the figure least disturbed by other work.
///
/// With `SDEM_BENCH_CALLS=n` set, each kernel instead runs exactly `n` times (for counting
/// instructions under `valgrind --tool=callgrind`).
fn time_ns(mut f: impl FnMut()) -> f64 {
    if let Some(n) = std::env::var("SDEM_BENCH_CALLS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        let t = Instant::now();
        for _ in 0..n {
            f();
        }
        return t.elapsed().as_nanos() as f64 / n.max(1) as f64;
    }
    let start = Instant::now();
    let mut calls = 0u64;
    while start.elapsed().as_millis() < 20 {
        f();
        calls += 1;
    }
    let batch = calls.max(1);
    let mut samples: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..batch {
                f();
            }
            t.elapsed().as_nanos() as f64 / batch as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[0]
}

fn row(label: &str, robot: &Robot) {
    let mut oracle = Oracle::new(robot).expect("fixture robots are valid");
    let n = oracle.dof();
    let mut rng = SplitMix64::new(99);
    let q = rng.vector(n, -3.0, 3.0);
    let qd = rng.vector(n, -2.0, 2.0);
    let qdd = rng.vector(n, -3.0, 3.0);
    let mut tau = vec![0.0; n];
    let mut m = DMatrix::zeros(n, n);
    let mut j = DMatrix::zeros(6, n);
    let frame = robot
        .frames
        .last()
        .expect("fixtures have frames")
        .name
        .clone();
    let rnea = time_ns(|| {
        oracle
            .inverse_dynamics_into(black_box(&q), black_box(&qd), black_box(&qdd), &mut tau)
            .unwrap();
        black_box(&tau);
    });
    let crba = time_ns(|| {
        oracle.mass_matrix_into(black_box(&q), &mut m).unwrap();
        black_box(&m);
    });
    let jac = time_ns(|| {
        oracle
            .frame_jacobian_into(black_box(&q), &frame, Alignment::World, &mut j)
            .unwrap();
        black_box(&j);
    });
    println!("| {label} | {n} | {rnea:.0} | {crba:.0} | {jac:.0} |");
}

fn main() {
    let robots = [
        (
            "random 7-joint arm (`random_chain(7, 7)`)",
            random_chain(7, 7),
        ),
        (
            "random 30-joint tree (`random_tree(30, 30)`)",
            random_tree(30, 30),
        ),
        (
            "floating base + 12-joint tree (`random_floating_tree(18, 12)`)",
            random_floating_tree(18, 12),
        ),
    ];
    // `SDEM_BENCH_ONLY=k` runs only the k-th robot (0-based).
    let only = std::env::var("SDEM_BENCH_ONLY")
        .ok()
        .and_then(|v| v.parse::<usize>().ok());
    println!("| robot | dof | RNEA ns | CRBA ns | frame Jacobian ns |");
    println!("|---|---|---|---|---|");
    for (k, (label, robot)) in robots.iter().enumerate() {
        if only.is_none_or(|o| o == k) {
            row(label, robot);
        }
    }
}

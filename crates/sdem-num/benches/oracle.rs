//! Per-call timings of the numeric reference: `cargo bench -p sdem-num`.
//!
//! Prints a table of nanoseconds per call (the median of 15 batches) for RNEA
//! (`inverse_dynamics_into`), CRBA (`mass_matrix_into`) and a world frame Jacobian
//! (`frame_jacobian_into`), on random robots from `sdem_num::fixtures`.

use std::hint::black_box;
use std::time::Instant;

use nalgebra::DMatrix;
use sdem_dynamics::Robot;
use sdem_num::fixtures::{random_chain, random_floating_tree, random_tree, SplitMix64};
use sdem_num::{Alignment, Oracle};

/// Median nanoseconds per call of `f` over 15 batches of about 20 ms each.
fn time_ns(mut f: impl FnMut()) -> f64 {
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
    samples[samples.len() / 2]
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
    println!("| robot | dof | RNEA ns | CRBA ns | frame Jacobian ns |");
    println!("|---|---|---|---|---|");
    row(
        "random 7-joint arm (`random_chain(7, 7)`)",
        &random_chain(7, 7),
    );
    row(
        "random 30-joint tree (`random_tree(30, 30)`)",
        &random_tree(30, 30),
    );
    row(
        "floating base + 12-joint tree (`random_floating_tree(18, 12)`)",
        &random_floating_tree(18, 12),
    );
}

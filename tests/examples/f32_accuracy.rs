//! Writes docs/f32-accuracy.md to stdout: the `f32` error of every dynamics
//! function of every example robot, in the order the `f64` pipeline leaves and
//! after `sum-order` (what the f32 targets generate).
//!
//! Run: `cargo run --profile test -p sdem-tests --example f32_accuracy > docs/f32-accuracy.md`
//! (optional arguments: the number of states, default 4096, then robot file names).

use sdem_codegen::robot::Method;
use sdem_tests::accuracy::{robot_rows, Error32, Row};

const STATES: usize = 4096;

/// `before → after`.
fn fmt(b: f64, a: f64) -> String {
    format!("{b:.1e} → {a:.1e}")
}

/// Prints one table row and records its after/before median ratio.
fn print_row(name: &str, row: &Row, ratios: &mut Vec<f64>) {
    let (b, a): (Error32, Error32) = (row.before, row.after);
    if b.median > 0.0 {
        ratios.push(a.median / b.median);
    }
    println!(
        "| {name} | {} | {} | {} | {} | {} | {} |",
        row.function,
        row.adds.1,
        fmt(b.median, a.median),
        fmt(b.p99, a.p99),
        fmt(b.normwise, a.normwise),
        fmt(b.elementwise, a.elementwise),
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let count: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(STATES);
    let mut files = sdem_tests::examples_dir()
        .read_dir()
        .expect("examples/")
        .map(|e| e.expect("readable examples/").path())
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("toml" | "urdf")
            )
        })
        .collect::<Vec<_>>();
    files.sort();
    let only = &args[args.len().min(1)..];
    if !only.is_empty() {
        files.retain(|p| only.iter().any(|o| p.ends_with(o)));
    }
    println!("# Accuracy of f32 code\n");
    println!("Regenerate with:\n");
    println!(
        "    cargo run --profile test -p sdem-tests --example f32_accuracy > docs/f32-accuracy.md\n"
    );
    println!(
        "Every dynamics function of every example robot (`-O2`, the default route), evaluated \
         in `f32` by the in-process evaluator (`Evaluator::eval_f32`, the arithmetic of the \
         generated f32 Rust, C and WGSL) at {count} random states, against the same program \
         in `f64` (which agrees with the numeric oracle to about 1e-12). Inputs are drawn in \
         `f64` within the joint limits (±π without; qd ±2, qdd ±4, tau ±20) and rounded to \
         `f32` first, so only the program's own rounding is measured. The unit roundoff of \
         `f32` is 6.0e-8.\n"
    );
    println!(
        "- **median**, **p99**, **max**: of `|y32 − y|∞ / |y|∞` over the states (`y` all \
         outputs of one state together);\n\
         - **element**: the largest `|y32_i − y_i| / |y_i|` over states and the elements with \
         `|y_i| ≥ 1e-3·|y|∞` (an element that is a small difference of large terms keeps the \
         terms' absolute error);\n\
         - **before**: the order the `f64` pipeline leaves; **after**: with the `sum-order` \
         pass, which the f32 targets run (WGSL, `--precision f32`); the addition count is the \
         same or lower (hash-consing may merge reassociated partial sums).\n"
    );
    println!(
        "`forward_dynamics` is the solve `M·qdd = tau − bias`: its error in `qdd` grows with \
         the condition number of `M`, so robots with light distal bodies (the humanoids, the \
         quadruped) show large relative errors at some states; its residual stays at the \
         level of the other functions (the WGSL tests check the residual).\n"
    );
    println!("| robot | function | adds | median | p99 | max | element |");
    println!("| --- | --- | ---: | ---: | ---: | ---: | ---: |");
    let mut ratios = Vec::new();
    for path in files {
        let name = path
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        for row in robot_rows(&path, Method::Auto, count, 0xacc) {
            print_row(&name, &row, &mut ratios);
        }
    }
    let geo = geometric_mean(&ratios);
    let better = ratios.iter().filter(|&&r| r < 1.0).count();
    let worse = ratios.iter().filter(|&&r| r > 1.0).count();
    println!(
        "\nMedian error after/before: geometric mean {geo:.2} over {} functions ({better} \
         lower, {worse} higher, the rest equal).",
        ratios.len()
    );
    println!("\n## Long sums: the Lagrange–Euler route (`--method le`)\n");
    println!(
        "The recursive programs the default route keeps add few terms at a time; the \
         Lagrange–Euler polynomials, Horner-factored, have sums of dozens to hundreds of \
         terms, where the order matters more.\n"
    );
    println!("| robot | function | adds | median | p99 | max | element |");
    println!("| --- | --- | ---: | ---: | ---: | ---: | ---: |");
    let mut ratios = Vec::new();
    for name in ["puma560.toml", "arm7.urdf"] {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let path = sdem_tests::examples_dir().join(name);
        for row in robot_rows(&path, Method::LagrangeEuler, count, 0xacc) {
            print_row(name, &row, &mut ratios);
        }
    }
    println!(
        "\nMedian error after/before: geometric mean {:.2} over {} functions.",
        geometric_mean(&ratios),
        ratios.len()
    );
}

fn geometric_mean(ratios: &[f64]) -> f64 {
    (ratios.iter().map(|r| r.ln()).sum::<f64>() / ratios.len().max(1) as f64).exp()
}

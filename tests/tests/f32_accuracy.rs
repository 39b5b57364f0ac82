//! The accuracy of generated `f32` code, measured in process (the arithmetic of
//! the generated f32 Rust, C and WGSL; see `sdem_tests::accuracy`): the PUMA 560,
//! the Stanford arm and the SCARA, every dynamics function, 1,024 random states.
//!
//! - Bound: after `sum-order` (what the f32 targets generate), the normwise error
//!   `|y32 − y|∞ / |y|∞` stays under 1e-5, the documented tolerance, at every
//!   state (measured at 4,096 states: at most 3.5e-6, the PUMA's Coriolis terms;
//!   docs/f32-accuracy.md has the full table).
//! - Improvement: the pass lowers the median error (geometric mean of the ratios
//!   under 0.97; measured about 0.9) and makes no function's median worse by more
//!   than 5 %.

use sdem_codegen::robot::Method;
use sdem_tests::accuracy::robot_rows;

const STATES: usize = 1024;
const BOUND: f64 = 1e-5;

#[test]
fn sum_order_lowers_f32_error_within_the_documented_bound() {
    let mut ratios = Vec::new();
    for file in ["puma560.toml", "stanford.toml", "scara.toml"] {
        let path = sdem_tests::examples_dir().join(file);
        for row in robot_rows(&path, Method::Auto, STATES, 0xf32) {
            let what = format!("{file} {}", row.function);
            let (b, a) = (row.before, row.after);
            eprintln!(
                "{what}: median {:.2e} -> {:.2e}, max {:.2e} -> {:.2e}",
                b.median, a.median, b.normwise, a.normwise
            );
            assert!(row.adds.1 <= row.adds.0, "{what}: more additions");
            assert!(a.normwise <= BOUND, "{what}: error {:e}", a.normwise);
            assert!(a.median > 0.0 && b.median > 0.0, "{what}: no rounding seen");
            assert!(
                a.median <= 1.05 * b.median,
                "{what}: median {:e} -> {:e}",
                b.median,
                a.median
            );
            ratios.push(a.median / b.median);
        }
    }
    let geo = (ratios.iter().map(|r| r.ln()).sum::<f64>() / ratios.len() as f64).exp();
    eprintln!("median ratio after/before: geometric mean {geo:.3}");
    assert!(geo < 0.97, "sum-order does not help: {geo}");
}

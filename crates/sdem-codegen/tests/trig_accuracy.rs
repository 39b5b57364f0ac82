//! The batched sine and cosine of generated code (`Trig::Inline`) against the
//! system's maths library (`f64::sin`/`cos` call the same libm the C code links):
//!
//! - the Rust reference `trig::sincos` (which the generated Rust computes
//!   operation for operation) is within 1 ulp of `sin` and `cos` at 300,000
//!   dense samples in [-4, 4], 100,000 in [-LIMIT, LIMIT], the five doubles
//!   nearest every multiple of π/4 up to LIMIT (where the reduction cancels or
//!   the quadrant changes) and the edge cases (±0, subnormals, ±LIMIT and their
//!   neighbours); beyond LIMIT, and for NaN and ±∞, it is libm exactly;
//! - the generated C helper, compiled by `cc` (and clang), with products and sums
//!   separate and with them fused (`-DFP_FAST_FMA`: `fma` calls), is within 1 ulp of
//!   libm at a subset of those points, in a function whose angles are inputs,
//!   computed values (`2 q0 + 0.3`) and values that are themselves trig
//!   (`sin(cos q1)`, which stays a libm call), compared with the IR evaluator.

mod common;

use common::cc::{build_with, compilers, run, scratch};
use common::Rng;
use sdem_codegen::backend::c::Options;
use sdem_codegen::backend::trig::{sincos, LIMIT};
use sdem_codegen::backend::{JointKind, Trig, Unit, UnitFunction, UnitJoint};
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::ir::{Builder, Expr, InputArray, OutputArray};

/// The distance of `a` and `b` in units in the last place (0 for equal values,
/// ±0 equal; a huge number when only one is NaN).
fn ulps(a: f64, b: f64) -> u64 {
    if a.is_nan() || b.is_nan() {
        return if a.is_nan() && b.is_nan() {
            0
        } else {
            u64::MAX
        };
    }
    let key = |x: f64| {
        let i = x.to_bits() as i64;
        if i < 0 {
            i64::MIN - i
        } else {
            i
        }
    };
    key(a).abs_diff(key(b))
}

/// The doubles `d` steps away from `x` (towards +∞ for d > 0).
fn step(x: f64, d: i64) -> f64 {
    let mut y = x;
    for _ in 0..d.unsigned_abs() {
        y = if d > 0 { y.next_up() } else { y.next_down() };
    }
    y
}

/// Points where the reduction is hardest: next to every multiple of π/4 up to LIMIT.
fn near_multiples(every: usize) -> Vec<f64> {
    let kmax = (LIMIT / std::f64::consts::FRAC_PI_4) as i64;
    (-kmax..=kmax)
        .step_by(every)
        .flat_map(|k| {
            let x = k as f64 * std::f64::consts::FRAC_PI_4;
            (-2..=2).map(move |d| step(x, d))
        })
        .filter(|x| x.abs() <= LIMIT)
        .collect()
}

fn edge_cases() -> Vec<f64> {
    let mut v = vec![
        0.0,
        -0.0,
        f64::from_bits(1),
        -f64::from_bits(1),
        f64::MIN_POSITIVE,
        1e-300,
        1e-8,
        -1e-8,
        LIMIT,
        -LIMIT,
        LIMIT.next_down(),
        LIMIT.next_up(),
        -LIMIT.next_up(),
        1e6,
        1e300,
        -1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    v.extend((-8..=8).map(|k| k as f64));
    v
}

fn dense(rng: &mut Rng, n: usize, half_width: f64) -> Vec<f64> {
    (0..n)
        .map(|_| (2.0 * rng.unit() - 1.0) * half_width)
        .collect()
}

#[test]
fn the_reference_is_within_one_ulp_of_libm() {
    let mut rng = Rng(5);
    let mut points = dense(&mut rng, 300_000, 4.0);
    points.extend(dense(&mut rng, 100_000, LIMIT));
    points.extend(near_multiples(1));
    points.extend(edge_cases());
    let mut worst = (0, 0.0);
    for &x in &points {
        let (s, c) = sincos(x);
        let e = ulps(s, x.sin()).max(ulps(c, x.cos()));
        if e > worst.0 {
            worst = (e, x);
        }
        if x.is_nan() || x.abs() > LIMIT {
            assert_eq!(s.to_bits(), x.sin().to_bits(), "sin({x:e}) from libm");
            assert_eq!(c.to_bits(), x.cos().to_bits(), "cos({x:e}) from libm");
        }
    }
    assert!(worst.0 <= 1, "{} ulp at x = {:e}", worst.0, worst.1);
}

#[test]
fn the_reference_keeps_exact_values() {
    assert_eq!(sincos(0.0), (0.0, 1.0));
    let (s, c) = sincos(std::f64::consts::FRAC_PI_2);
    assert_eq!((s, c), (1.0, std::f64::consts::FRAC_PI_2.cos()));
    assert!(sincos(f64::NAN).0.is_nan() && sincos(f64::INFINITY).1.is_nan());
}

/// x[0..16] → s = sin x, c = cos x, plus sin(2 x0 + 0.3) and sin(cos x1).
fn unit() -> Unit {
    let n = 16;
    let mut b = Builder::new(
        "angles",
        vec![InputArray {
            name: "x".into(),
            len: n,
        }],
    );
    let xs: Vec<_> = (0..n).map(|i| b.input(0, i)).collect();
    let s: Vec<_> = xs.iter().map(|&x| b.add(Expr::Sin(x))).collect();
    let c: Vec<_> = xs.iter().map(|&x| b.add(Expr::Cos(x))).collect();
    let two = b.constant(2.0);
    let k = b.constant(0.3);
    let twice = b.product(two, xs[0]);
    let coupled = b.sum(twice, k);
    let nested = b.add(Expr::Sin(c[1]));
    let extra = vec![b.add(Expr::Sin(coupled)), b.add(Expr::Cos(coupled)), nested];
    for (name, values) in [("s", s), ("c", c), ("extra", extra)] {
        b.output(OutputArray {
            name: name.into(),
            shape: vec![values.len()],
            values,
            symmetric: false,
        });
    }
    Unit {
        robot: "trig".into(),
        joints: vec![UnitJoint {
            name: "j".into(),
            kind: JointKind::Revolute,
        }],
        functions: vec![UnitFunction {
            program: b.finish(),
            summary: "sin and cos of 16 angles".into(),
        }],
    }
}

#[test]
fn generated_c_is_within_one_ulp_of_libm() {
    let unit = unit();
    let program = &unit.functions[0].program;
    let mut rng = Rng(9);
    let mut points = dense(&mut rng, 8_000, 4.0);
    points.extend(dense(&mut rng, 2_000, LIMIT));
    points.extend(near_multiples(37));
    points.extend(edge_cases());
    let calls: Vec<(usize, Vec<Vec<f64>>)> = points
        .chunks(16)
        .filter(|c| c.len() == 16)
        .map(|c| (0, vec![c.to_vec()]))
        .collect();
    let options = Options {
        trig: Trig::Inline,
        ..Options::default()
    };
    let text = sdem_codegen::backend::c::write(&unit, &options).unwrap()[1]
        .content
        .clone();
    assert!(text.contains("trig_sincos(angle + 8, sine + 8, cosine + 8);"));
    assert!(text.contains("= sin(t"), "sin(cos x1) stays a libm call");
    let mut evaluator = Evaluator::new(program).unwrap();
    for (compiler, flags) in compilers()
        .into_iter()
        .flat_map(|c| [(c, &[][..]), (c, &["-DFP_FAST_FMA"][..])])
    {
        let dir = scratch(&format!("trig-{compiler}{}", flags.concat()));
        let exe = build_with(&dir, &unit, &options, compiler, flags);
        // In runs of 100 calls, so the input fits a pipe's buffer while the output is read.
        let got: Vec<Vec<f64>> = calls.chunks(100).flat_map(|c| run(&exe, c)).collect();
        assert_eq!(got.len(), calls.len());
        for ((_, input), out) in calls.iter().zip(&got) {
            let x = &input[0];
            for i in 0..16 {
                let (s, c) = (out[i], out[16 + i]);
                assert!(
                    ulps(s, x[i].sin()) <= 1 && ulps(c, x[i].cos()) <= 1,
                    "{compiler}: x = {:e}: ({s:e}, {c:e}) vs ({:e}, {:e})",
                    x[i],
                    x[i].sin(),
                    x[i].cos()
                );
            }
            let want = evaluator.eval_to_vecs(&[x]).unwrap();
            for (g, w) in out[32..].iter().zip(&want[2]) {
                assert!(
                    ulps(*g, *w) <= 4,
                    "{compiler}: extra outputs at x0 = {:e}: {g:e} vs {w:e}",
                    x[0]
                );
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

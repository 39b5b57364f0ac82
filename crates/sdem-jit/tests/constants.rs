//! Constants and inputs, which the generated code reads from memory at each use
//! (constants from a pool of the function's distinct values): every constant
//! keeps its value in both precisions (signed zeros, subnormals, values that
//! round in `f32`, a pool long enough for 32-bit offsets), inputs read many times
//! and stored straight to outputs are the caller's, and a function's constants
//! live as long as any of its compiled siblings; a constant used many times
//! costs one load per use, not the instructions that build it in a register.

use sdem_codegen::ir::{Builder, Expr, Handle, InputArray, OutputArray};
use sdem_codegen::Program;
use sdem_jit::{compile, Options, Trig};

/// Constants that exercise the pool: both zeros, a subnormal, values that round
/// in `f32`, repeats; then 300 distinct ones (offsets past 127 bytes).
fn constants() -> Vec<f64> {
    let mut c = vec![0.0, -0.0, 5e-324, 0.1, -1.0 / 3.0, 1.0, 0.5, 1e30, 0.1];
    c.extend((0..300).map(|k| 1.0 + f64::from(k) / 7.0));
    c
}

/// `y[k] = c[k]`, `z[k] = c[k]·x0 + x1` for each constant, and the inputs stored as
/// they are: `w = [x1, x0, x1]`.
fn program(c: &[f64]) -> Program {
    let mut b = Builder::new(
        "constants",
        vec![InputArray {
            name: "x".into(),
            len: 2,
        }],
    );
    let (x0, x1) = (b.input(0, 0), b.input(0, 1));
    let consts: Vec<Handle<Expr>> = c.iter().map(|&v| b.constant(v)).collect();
    let z: Vec<Handle<Expr>> = consts
        .iter()
        .map(|&k| {
            let p = b.add(Expr::Mul(k, x0));
            b.add(Expr::Add(p, x1))
        })
        .collect();
    for (name, values) in [("y", consts), ("z", z), ("w", vec![x1, x0, x1])] {
        b.output(OutputArray {
            name: name.into(),
            shape: vec![values.len()],
            values,
            symmetric: false,
        });
    }
    b.finish()
}

#[test]
fn constants_and_inputs_keep_their_values_in_both_precisions() {
    let c = constants();
    let p = program(&c);
    let n = c.len();
    let x = [0.75, -2.0];
    for fma in [false, true] {
        let options = Options {
            fma,
            trig: Trig::Libm,
            ..Options::default()
        };
        let f = compile::<f64>(&[&p], &options).unwrap().remove(0);
        let (mut y, mut z, mut w) = (vec![0.0; n], vec![0.0; n], [0.0; 3]);
        f.eval(&[&x], &mut [&mut y, &mut z, &mut w]).unwrap();
        for k in 0..n {
            assert_eq!(y[k].to_bits(), c[k].to_bits(), "constant {k}");
            let want = if fma {
                c[k].mul_add(x[0], x[1])
            } else {
                c[k] * x[0] + x[1]
            };
            let host_fused = fma && sdem_jit::host_has_fma().unwrap();
            if host_fused || !fma {
                assert_eq!(z[k].to_bits(), want.to_bits(), "{k}: {} vs {want}", z[k]);
            }
        }
        assert_eq!(w, [x[1], x[0], x[1]]);

        let f = compile::<f32>(&[&p], &options).unwrap().remove(0);
        let x = x.map(|v| v as f32);
        let (mut y, mut z, mut w) = (vec![0.0f32; n], vec![0.0f32; n], [0.0f32; 3]);
        f.eval(&[&x], &mut [&mut y, &mut z, &mut w]).unwrap();
        for k in 0..n {
            assert_eq!(y[k].to_bits(), (c[k] as f32).to_bits(), "f32 constant {k}");
            let ck = c[k] as f32;
            let unfused = ck * x[0] + x[1];
            assert!(
                (z[k] - unfused).abs() <= 4.0 * f32::EPSILON * (ck * x[0]).abs().max(1.0),
                "f32 {k}: {} vs {unfused}",
                z[k]
            );
        }
        assert_eq!(w, [x[1], x[0], x[1]]);
    }
}

#[test]
fn a_function_keeps_its_constants_when_its_siblings_are_dropped() {
    let c = constants();
    let (p, q) = (program(&c), program(&c[1..]));
    let mut functions = compile::<f64>(&[&q, &p], &Options::default()).unwrap();
    let f = functions.remove(1);
    drop(functions);
    let n = c.len();
    let (mut y, mut z, mut w) = (vec![0.0; n], vec![0.0; n], [0.0; 3]);
    f.eval(&[&[1.0, 0.0]], &mut [&mut y, &mut z, &mut w])
        .unwrap();
    for k in 0..n {
        assert_eq!(y[k].to_bits(), c[k].to_bits(), "constant {k}");
    }
}

/// `y[k] = c·x[k]` for `k < uses`: one constant used `uses` times.
fn repeated(c: f64, uses: usize) -> Program {
    let mut b = Builder::new(
        "repeated",
        vec![InputArray {
            name: "x".into(),
            len: uses,
        }],
    );
    let values: Vec<Handle<Expr>> = (0..uses)
        .map(|k| {
            let (c, x) = (b.constant(c), b.input(0, k));
            b.add(Expr::Mul(c, x))
        })
        .collect();
    b.output(OutputArray {
        name: "y".into(),
        shape: vec![uses],
        values,
        symmetric: false,
    });
    b.finish()
}

/// A constant sits once in memory and each use reads it there with one load (4
/// to 6 bytes of x86-64, 4 of AArch64), about what zero costs, which is made in
/// a register: rebuilt in a register at each use, a constant would cost another
/// 11 (x86-64) or 16 (AArch64) bytes per use.
#[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
#[test]
fn a_constant_used_many_times_is_not_rebuilt_at_each_use() {
    const USES: usize = 200;
    let options = Options {
        fma: false,
        ..Options::default()
    };
    let x: Vec<f64> = (0..USES).map(|k| k as f64 - 50.0).collect();
    let size = |c: f64| {
        let p = repeated(c, USES);
        let f = compile::<f64>(&[&p], &options).unwrap().remove(0);
        let mut y = vec![1.0; USES];
        f.eval(&[&x], &mut [&mut y]).unwrap();
        for (y, x) in y.iter().zip(&x) {
            assert_eq!(y.to_bits(), (c * x).to_bits());
        }
        f.code_size()
    };
    let (zero, other) = (size(0.0), size(0.1));
    let per_use = (other as f64 - zero as f64) / USES as f64;
    assert!(per_use <= 6.0, "{per_use} more bytes per use than for zero");
}

//! Random IR programs (every operation: `sign`, division, `sqrt`, `sin`, `cos`
//! among them, on inputs that make NaN, zero and infinity likely) through the JIT
//! and the IR evaluator:
//!
//! - without multiply-adds and with the maths library's `sin`/`cos`, the JIT
//!   performs the evaluator's IEEE operations one for one: equal bit for bit in
//!   `f64` and in `f32` (NaN equal to NaN);
//! - with the inline `sin`/`cos`, equal bit for bit to the evaluator with
//!   `sin`/`cos` replaced by `sdem_codegen::backend::trig::sincos` (its
//!   reference, the helper without multiply-adds);
//! - with multiply-adds (the default), within the rounding that fusing adds on
//!   programs whose values stay moderate;
//! - a batch of states equals the states one by one, on one thread or several,
//!   and two states at a time (`Options::pairs`) too, bit for bit.

use proptest::prelude::*;
use sdem_codegen::backend::trig::sincos;
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::ir::{Builder, Expr, Handle, InputArray, OutputArray};
use sdem_codegen::Program;
use sdem_jit::{compile, Function, Options, Threads, Trig};

/// One random operation: which, and operand picks (indices into the values so far).
#[derive(Clone, Debug)]
struct Op {
    kind: u8,
    a: usize,
    b: usize,
    c: f64,
}

fn op() -> impl Strategy<Value = Op> {
    (
        0u8..11,
        any::<usize>(),
        any::<usize>(),
        prop_oneof![Just(0.0), Just(1.0), Just(-2.5), -10.0..10.0f64],
    )
        .prop_map(|(kind, a, b, c)| Op { kind, a, b, c })
}

/// A program over two input arrays (3 and 2 elements) with the ops applied in
/// order, each to earlier values; outputs: the last values, as a 2×2 matrix and a
/// vector, one element an input and one a constant.
fn program(ops: &[Op]) -> Program {
    let inputs = vec![
        InputArray {
            name: "x".into(),
            len: 3,
        },
        InputArray {
            name: "y".into(),
            len: 2,
        },
    ];
    let mut b = Builder::new("random", inputs);
    let mut vals: Vec<Handle<Expr>> = (0..3).map(|i| b.input(0, i)).collect();
    vals.extend((0..2).map(|i| b.input(1, i)));
    for o in ops {
        let (x, y) = (vals[o.a % vals.len()], vals[o.b % vals.len()]);
        let v = match o.kind {
            0 => b.constant(o.c),
            1 => b.sum(x, y),
            2 => b.difference(x, y),
            3 => b.product(x, y),
            4 => b.add(Expr::Div(x, y)),
            5 => b.add(Expr::Neg(x)),
            6 => b.add(Expr::Sqrt(x)),
            7 => b.add(Expr::Sign(x)),
            8 => b.add(Expr::Sin(x)),
            9 => b.add(Expr::Cos(x)),
            _ => {
                let p = b.product(x, y);
                b.sum(p, vals[(o.a / 7) % vals.len()])
            }
        };
        vals.push(v);
    }
    let last = |k: usize| vals[vals.len() - 1 - k % vals.len()];
    let konst = b.constant(0.25);
    let outputs = [
        OutputArray {
            name: "m".into(),
            shape: vec![2, 2],
            values: vec![last(0), last(1), last(2), vals[0]],
            symmetric: false,
        },
        OutputArray {
            name: "v".into(),
            shape: vec![3],
            values: vec![last(3), konst, last(0)],
            symmetric: false,
        },
    ];
    for o in outputs {
        b.output(o);
    }
    b.finish()
}

fn input() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(1.0),
        Just(f64::NAN),
        Just(1e300),
        Just(1e6),
        -4.0..4.0f64,
    ]
}

/// The outputs of a program of `+`, `−`, `×`, `sin`, `cos` and constants, with a
/// first-order bound on the error of any evaluation that rounds each operation
/// (and `sin`, `cos`) to within 2⁻⁵² relative: `e(a ± b) = e(a) + e(b) + u·(|a| + |b|)`,
/// `e(a·b) = e(a)·|b| + e(b)·|a| + u·|a·b|`, `e(sin a) = e(a) + u` (magnitudes
/// bounded through the DAG, so cancellation keeps the terms' error).
fn with_error_bounds(p: &Program, x: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let u = f64::EPSILON;
    let n = p.exprs.len();
    let (mut v, mut m, mut e) = (vec![0.0; n], vec![0.0; n], vec![0.0f64; n]);
    for (h, ex) in p.exprs.iter() {
        let i = h.index();
        (v[i], m[i], e[i]) = match *ex {
            Expr::Const(c) => (c, c.abs(), 0.0),
            Expr::Input { array, index } => {
                let c = [x, y][array as usize][index as usize];
                (c, c.abs(), 0.0)
            }
            Expr::Add(a, b) | Expr::Sub(a, b) => {
                let (a, b) = (a.index(), b.index());
                let val = if matches!(ex, Expr::Add(..)) {
                    v[a] + v[b]
                } else {
                    v[a] - v[b]
                };
                (val, m[a] + m[b], e[a] + e[b] + u * (m[a] + m[b]))
            }
            Expr::Mul(a, b) => {
                let (a, b) = (a.index(), b.index());
                (
                    v[a] * v[b],
                    m[a] * m[b],
                    e[a] * m[b] + e[b] * m[a] + u * m[a] * m[b],
                )
            }
            Expr::Sin(a) => (v[a.index()].sin(), 1.0, e[a.index()] + u),
            Expr::Cos(a) => (v[a.index()].cos(), 1.0, e[a.index()] + u),
            other => unreachable!("no {other:?} in smooth programs"),
        };
    }
    let pick = |w: &[f64]| -> Vec<f64> {
        p.outputs
            .iter()
            .flat_map(|o| o.values.iter().map(|h| w[h.index()]))
            .collect()
    };
    (pick(&v), pick(&e))
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn jit<T: sdem_jit::Real>(p: &Program, trig: Trig, fma: bool) -> Function<T> {
    compile::<T>(
        &[p],
        &Options {
            trig,
            fma,
            ..Options::default()
        },
    )
    .expect("a verified program compiles")
    .remove(0)
}

fn run_jit(f: &Function<f64>, x: &[f64], y: &[f64]) -> Vec<f64> {
    let (mut m, mut v) = ([0.0; 4], [0.0; 3]);
    f.eval(&[x, y], &mut [&mut m, &mut v]).expect("arrays fit");
    m.iter().chain(&v).copied().collect()
}

/// The first output of a batch of `states` states of `f` (on `threads` threads)
/// that differs from its state evaluated alone, described.
fn batch_differs(
    f: &Function<f64>,
    states: usize,
    x: &[f64],
    y: &[f64],
    threads: usize,
) -> Option<String> {
    let (mut m, mut v) = (vec![0.0; 4 * states], vec![0.0; 3 * states]);
    let outputs: &mut [&mut [f64]] = &mut [&mut m, &mut v];
    f.eval_batch_threads(states, &[x, y], outputs, Threads::Fixed(threads))
        .expect("arrays fit");
    (0..states).find_map(|s| {
        let one = run_jit(f, &x[3 * s..3 * s + 3], &y[2 * s..2 * s + 2]);
        let batch = m[4 * s..4 * s + 4].iter().chain(&v[3 * s..3 * s + 3]);
        one.iter()
            .zip(batch)
            .find(|(a, b)| !same(**a, **b))
            .map(|(a, b)| format!("state {s} of {states}: {a:e} alone, {b:e} in the batch"))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn without_fma_the_jit_is_the_evaluator_bit_for_bit(
        ops in prop::collection::vec(op(), 1..40),
        x in prop::collection::vec(input(), 3),
        y in prop::collection::vec(input(), 2),
    ) {
        let p = program(&ops);
        let want = Evaluator::new(&p).unwrap().eval_to_vecs(&[&x, &y]).unwrap().concat();
        let got = run_jit(&jit::<f64>(&p, Trig::Libm, false), &x, &y);
        for (g, w) in got.iter().zip(&want) {
            prop_assert!(same(*g, *w), "{g:e} vs {w:e}\n{got:?}\n{want:?}");
        }

        let (x32, y32): (Vec<f32>, Vec<f32>) =
            (x.iter().map(|&v| v as f32).collect(), y.iter().map(|&v| v as f32).collect());
        let mut e = Evaluator::new(&p).unwrap();
        let (mut m, mut v) = ([0f32; 4], [0f32; 3]);
        e.eval_f32(&[&x32, &y32], &mut [&mut m, &mut v]).unwrap();
        let f = jit::<f32>(&p, Trig::Libm, false);
        let (mut m2, mut v2) = ([0f32; 4], [0f32; 3]);
        f.eval(&[&x32, &y32], &mut [&mut m2, &mut v2]).unwrap();
        for (g, w) in m2.iter().chain(&v2).zip(m.iter().chain(&v)) {
            prop_assert!(same(*g as f64, *w as f64), "f32: {g:e} vs {w:e}");
        }
    }

    #[test]
    fn the_inline_trig_is_the_reference_sincos_bit_for_bit(
        ops in prop::collection::vec(op(), 1..40),
        x in prop::collection::vec(input(), 3),
        y in prop::collection::vec(input(), 2),
    ) {
        let p = program(&ops);
        let got = run_jit(&jit::<f64>(&p, Trig::Inline, false), &x, &y);
        // The same program with each sin/cos replaced by the reference's value is
        // not an IR program; evaluate it here, in arena order.
        let mut s = vec![0.0; p.exprs.len()];
        for (h, e) in p.exprs.iter() {
            let v = |k: Handle<Expr>| s[k.index()];
            s[h.index()] = match *e {
                Expr::Const(c) => c,
                Expr::Input { array, index } => [&x, &y][array as usize][index as usize],
                Expr::Sin(a) => sincos(v(a)).0,
                Expr::Cos(a) => sincos(v(a)).1,
                Expr::Sqrt(a) => v(a).sqrt(),
                Expr::Sign(a) => if v(a) > 0.0 { 1.0 } else if v(a) < 0.0 { -1.0 } else { 0.0 },
                Expr::Neg(a) => -v(a),
                Expr::Add(a, b) => v(a) + v(b),
                Expr::Sub(a, b) => v(a) - v(b),
                Expr::Mul(a, b) => v(a) * v(b),
                Expr::Div(a, b) => v(a) / v(b),
            };
        }
        let want: Vec<f64> = p.outputs.iter().flat_map(|o| o.values.iter().map(|h| s[h.index()])).collect();
        for (g, w) in got.iter().zip(&want) {
            prop_assert!(same(*g, *w), "{g:e} vs {w:e}");
        }
    }

    #[test]
    fn with_fma_the_jit_stays_within_rounding_of_the_evaluator(
        ops in prop::collection::vec(op(), 1..30),
        x in prop::collection::vec(-2.0..2.0f64, 3),
        y in prop::collection::vec(-2.0..2.0f64, 2),
    ) {
        // Only +, −, ×, sin, cos and fused a·b + c: no division, sqrt or sign, whose
        // values jump under a rounding change.
        let smooth: Vec<Op> = ops
            .into_iter()
            .map(|o| Op { kind: [0, 1, 2, 3, 8, 9, 10][o.kind as usize % 7], ..o })
            .collect();
        let p = program(&smooth);
        let got = run_jit(&jit::<f64>(&p, Trig::Inline, true), &x, &y);
        let (want, bound) = with_error_bounds(&p, &x, &y);
        for ((g, w), e) in got.iter().zip(&want).zip(&bound) {
            // Both are within `e` of the exact value.
            prop_assert!((g - w).abs() <= 2.0 * e, "{g:e} vs {w:e} (bound {e:e})");
        }
    }

    #[test]
    fn a_batch_is_its_states_on_any_number_of_threads(
        ops in prop::collection::vec(op(), 1..30),
        states in 0usize..40,
        seed in any::<u64>(),
        threads in 1usize..6,
    ) {
        let p = program(&ops);
        let f = jit::<f64>(&p, Trig::Inline, true);
        let mut r = seed | 1;
        let mut next = || {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            (r >> 11) as f64 / (1u64 << 53) as f64 * 8.0 - 4.0
        };
        let x: Vec<f64> = (0..3 * states).map(|_| next()).collect();
        let y: Vec<f64> = (0..2 * states).map(|_| next()).collect();
        let differs = batch_differs(&f, states, &x, &y, threads);
        prop_assert!(differs.is_none(), "{}", differs.unwrap_or_default());
    }

    #[test]
    fn two_states_at_a_time_are_the_states_one_by_one_bit_for_bit(
        ops in prop::collection::vec(op(), 1..40),
        states in 0usize..12,
        fma in any::<bool>(),
        libm in any::<bool>(),
        threads in 1usize..4,
        x in prop::collection::vec(input(), 3 * 12),
        y in prop::collection::vec(input(), 2 * 12),
    ) {
        // NaN, ±0, 1e300 (the maths library's lane) and 1e6 among the inputs;
        // odd counts leave a last state to the one-state code. With the maths
        // library's trig, and in f32, there is no such code: batches as before.
        let p = program(&ops);
        let trig = if libm { Trig::Libm } else { Trig::Inline };
        let options = Options { fma, trig, pairs: true, ..Options::default() };
        let f = compile::<f64>(&[&p], &options).expect("a verified program compiles").remove(0);
        let (x, y) = (&x[..3 * states], &y[..2 * states]);
        let differs = batch_differs(&f, states, x, y, threads);
        prop_assert!(differs.is_none(), "{}", differs.unwrap_or_default());

        let f32_ = compile::<f32>(&[&p], &options).expect("a verified program compiles").remove(0);
        let (x32, y32): (Vec<f32>, Vec<f32>) =
            (x.iter().map(|&v| v as f32).collect(), y.iter().map(|&v| v as f32).collect());
        let (mut m, mut v) = (vec![0f32; 4 * states], vec![0f32; 3 * states]);
        f32_.eval_batch(states, &[&x32, &y32], &mut [&mut m, &mut v]).expect("arrays fit");
        for s in 0..states {
            let (mut m1, mut v1) = ([0f32; 4], [0f32; 3]);
            let ins: [&[f32]; 2] = [&x32[3 * s..3 * s + 3], &y32[2 * s..2 * s + 2]];
            f32_.eval(&ins, &mut [&mut m1, &mut v1]).expect("arrays fit");
            let batch = m[4 * s..4 * s + 4].iter().chain(&v[3 * s..3 * s + 3]);
            for (a, b) in m1.iter().chain(&v1).zip(batch) {
                prop_assert!(same(*a as f64, *b as f64), "f32 state {s}: {a:e} vs {b:e}");
            }
        }
    }

    #[test]
    fn compiling_on_several_threads_gives_the_same_functions(
        programs in prop::collection::vec(prop::collection::vec(op(), 1..30), 1..6),
        threads in 2usize..5,
        x in prop::collection::vec(input(), 3),
        y in prop::collection::vec(input(), 2),
    ) {
        let programs: Vec<Program> = programs.iter().map(|ops| program(ops)).collect();
        let refs: Vec<&Program> = programs.iter().collect();
        let on = |threads| {
            compile::<f64>(&refs, &Options { threads: Threads::Fixed(threads), ..Options::default() })
                .expect("verified programs compile")
        };
        let (one, many) = (on(1), on(threads));
        prop_assert_eq!(one.len(), programs.len());
        for (a, b) in one.iter().zip(&many) {
            prop_assert_eq!(a.name(), b.name());
            for (u, v) in run_jit(a, &x, &y).iter().zip(&run_jit(b, &x, &y)) {
                prop_assert!(same(*u, *v), "{u:e} vs {v:e}");
            }
        }
    }
}

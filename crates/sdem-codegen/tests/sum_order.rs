//! The `sum-order` pass and the `f32` evaluator: the pass preserves value and
//! never costs more on random functions, handles signs without extra
//! negations, and makes long sums round less in `f32`; the evaluator computes
//! in `f32` exactly.

mod common;

use common::{assert_close, random_case, random_inputs, reference, Rng};
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::ir::{text, verify::verify, Builder, InputArray, OutputArray, Program};
use sdem_codegen::lower::{lower, Strategy};
use sdem_codegen::passes::sum_order::{self, Ranges, Samples};
use sdem_codegen::passes::{cse, fold};

fn eval(p: &Program, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let refs: Vec<&[f64]> = inputs.iter().map(|v| v.as_slice()).collect();
    Evaluator::new(p).unwrap().eval_to_vecs(&refs).unwrap()
}

fn eval32(p: &Program, inputs: &[Vec<f32>]) -> Vec<f32> {
    let refs: Vec<&[f32]> = inputs.iter().map(|v| v.as_slice()).collect();
    let mut out: Vec<Vec<f32>> = p.outputs.iter().map(|o| vec![0.0; o.len()]).collect();
    let mut outs: Vec<&mut [f32]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    Evaluator::new(p)
        .unwrap()
        .eval_f32(&refs, &mut outs)
        .unwrap();
    out.concat()
}

#[test]
fn preserves_value_and_never_costs_more() {
    for seed in 0..16 {
        let case = random_case(seed, 4, 14);
        let sop = case.f.to_sop(&case.vars).unwrap();
        let mut rng = Rng(seed + 7000);
        for strategy in [Strategy::Literal, Strategy::Horner] {
            let p = fold::run(&cse::run(&fold::run(&lower(&sop, strategy).unwrap())));
            let samples = Samples::draw(&p, &Ranges::default(), 16);
            for q in [
                sum_order::run(&p, &samples),
                sum_order::run(&p, &Samples::default()),
            ] {
                verify(&q).unwrap();
                let (a, b) = (q.op_counts(), p.op_counts());
                assert!(
                    a.add <= b.add && a.neg <= b.neg && a.mul <= b.mul,
                    "{a} vs {b}"
                );
                for _ in 0..4 {
                    let x = random_inputs(&mut rng, case.n);
                    assert_close(&eval(&q, &x), &reference(&case, &x), 1e-9, "sum-order");
                }
            }
        }
    }
}

#[test]
fn signs_are_carried_not_negated() {
    // y0 = −a − b − c − d (one negation), y1 = a − (b − (c − d)) (none).
    let p = text::parse(
        "program \"s\"\ninput \"x\" 4\nv0 = load 0 0\nv1 = load 0 1\nv2 = load 0 2\n\
         v3 = load 0 3\nv4 = neg v0\nv5 = sub v4 v1\nv6 = sub v5 v2\nv7 = sub v6 v3\n\
         v8 = sub v2 v3\nv9 = sub v1 v8\nv10 = sub v0 v9\noutput \"y\" [2] = v7 v10\n",
    )
    .unwrap();
    verify(&p).unwrap();
    let q = sum_order::run(&p, &Samples::draw(&p, &Ranges::default(), 8));
    verify(&q).unwrap();
    assert_eq!(q.op_counts().neg, 1, "{}", text::print(&q));
    assert_eq!(q.op_counts().add, 6);
    let x = vec![vec![1.0, 20.0, 300.0, 4000.0]];
    assert_eq!(eval(&q, &x), vec![vec![-4321.0, -3719.0]]);
}

/// `Σ_i k_i·x_i` written as one left-to-right chain, with coefficients over
/// eight decades, in order of decreasing size (the worst order for rounding).
fn long_sum(terms: usize) -> Program {
    let mut b = Builder::new(
        "long",
        vec![InputArray {
            name: "x".into(),
            len: terms,
        }],
    );
    let mut acc = None;
    for i in 0..terms {
        let k =
            b.constant(10f64.powf(4.0 - 8.0 * i as f64 / terms as f64) * (1.0 + i as f64 % 7.0));
        let x = b.input(0, i);
        let t = b.product(k, x);
        acc = Some(match acc {
            None => t,
            Some(a) => b.sum(a, t),
        });
    }
    b.output(OutputArray {
        name: "y".into(),
        shape: vec![1],
        values: vec![acc.unwrap()],
        symmetric: false,
    });
    b.finish()
}

#[test]
fn long_sums_round_less_in_f32() {
    let p = long_sum(2000);
    let q = sum_order::run(&p, &Samples::draw(&p, &Ranges::default(), 16));
    verify(&q).unwrap();
    assert_eq!(q.op_counts(), p.op_counts());
    let mut rng = Rng(99);
    let (mut before, mut after) = (0.0f64, 0.0f64);
    for _ in 0..64 {
        // Positive inputs: no cancellation, so the reference is well conditioned.
        let x: Vec<f32> = (0..2000).map(|_| (rng.unit() as f32 + 1.5) / 2.5).collect();
        let x64 = vec![x.iter().map(|&v| v as f64).collect::<Vec<f64>>()];
        let want = eval(&p, &x64)[0][0];
        let x32 = vec![x];
        before = before.max((eval32(&p, &x32)[0] as f64 - want).abs() / want.abs());
        after = after.max((eval32(&q, &x32)[0] as f64 - want).abs() / want.abs());
    }
    // Recursive summation of 2000 terms errs by up to ~2000 u in the worst case
    // and ~√2000 u typically; the Huffman order keeps it near a few u.
    assert!(after < 2e-7, "after {after:e}");
    assert!(after * 4.0 < before, "before {before:e}, after {after:e}");
}

#[test]
fn the_f32_evaluator_computes_in_f32() {
    let p = text::parse(
        "program \"e\"\ninput \"x\" 2\nv0 = load 0 0\nv1 = load 0 1\nv2 = const 0.1\n\
         v3 = add v0 v2\nv4 = sin v1\nv5 = mul v3 v4\nv6 = div v5 v1\noutput \"y\" [2] = v3 v6\n",
    )
    .unwrap();
    let (a, b) = (0.2f32, 1.3f32);
    let want = [a + 0.1f32, (a + 0.1f32) * b.sin() / b];
    assert_eq!(eval32(&p, &[vec![a, b]]), want);
    assert_ne!((a + 0.1f32) as f64, a as f64 + 0.1);
}

//! The IR: text round trip, the verifier's rejections, the evaluator, the solve.

mod common;

use common::{random_case, random_inputs, Rng};
use sdem_codegen::function::{Function, Input, Output, Solve};
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::ir::text::{parse, print};
use sdem_codegen::ir::verify::{verify, VerifyError};
use sdem_codegen::lower::{lower, Strategy};
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_poly::Poly;

#[test]
fn text_form_round_trips() {
    for seed in 0..12 {
        let case = random_case(seed, 4, 10);
        let sop = case.f.to_sop(&case.vars).unwrap();
        for level in [OptLevel::O0, OptLevel::O2] {
            let (p, _) = Pipeline::new(level).run(&sop).unwrap();
            let text = print(&p);
            let back = parse(&text).unwrap();
            assert_eq!(back, p);
            assert_eq!(print(&back), text);
        }
    }
}

#[test]
fn text_form_escapes_names() {
    let src = "program \"we\\\"ird\\\\ \\u{e4} ; x\"\ninput \"q\" 1\nv0 = load 0 0 ; a comment\n\
               output \"y\" [1] = v0\n";
    let p = parse(src).unwrap();
    assert_eq!(p.name, "we\"ird\\ \u{e4} ; x");
    assert_eq!(parse(&print(&p)).unwrap(), p);
}

#[test]
fn parse_errors_name_the_line() {
    let err = parse("program \"p\"\ninput \"q\" 1\nv0 = frob v1\n").unwrap_err();
    assert!(err.to_string().contains("line 3"), "{err}");
    assert!(parse("program \"p\"\nv1 = const 1.0\n").is_err());
}

fn rejects(src: &str) -> VerifyError {
    verify(&parse(src).unwrap()).unwrap_err()
}

#[test]
fn verifier_rejects_broken_programs() {
    let head = "program \"p\"\ninput \"q\" 2\n";
    let ok = format!("{head}v0 = load 0 0\nv1 = load 0 1\nv2 = add v0 v1\noutput \"y\" [1] = v2\n");
    verify(&parse(&ok).unwrap()).unwrap();
    use VerifyError::*;
    type Expect = fn(&VerifyError) -> bool;
    let cases: Vec<(String, Expect)> = vec![
        (format!("{head}v0 = neg v0\noutput \"y\" [1] = v0\n"), |e| {
            matches!(e, ForwardReference { .. })
        }),
        (
            format!("{head}v0 = load 0 2\noutput \"y\" [1] = v0\n"),
            |e| matches!(e, BadInput { .. }),
        ),
        (
            format!("{head}v0 = load 1 0\noutput \"y\" [1] = v0\n"),
            |e| matches!(e, BadInput { .. }),
        ),
        (
            format!("{head}v0 = const inf\noutput \"y\" [1] = v0\n"),
            |e| matches!(e, NonFinite { .. }),
        ),
        (
            format!("{head}v0 = const NaN\noutput \"y\" [1] = v0\n"),
            |e| matches!(e, NonFinite { .. }),
        ),
        (
            format!("{head}v0 = load 0 0\nv1 = load 0 1\nv2 = mul v1 v0\noutput \"y\" [1] = v2\n"),
            |e| matches!(e, Unordered { .. }),
        ),
        (
            format!("{head}v0 = load 0 0\nv1 = load 0 0\noutput \"y\" [1] = v1\n"),
            |e| matches!(e, Duplicate { .. }),
        ),
        (
            format!("{head}v0 = load 0 0\noutput \"y\" [2] = v0\n"),
            |e| matches!(e, OutputShape { .. }),
        ),
        (
            format!("{head}v0 = load 0 0\noutput \"y\" [1 1 1] = v0\n"),
            |e| matches!(e, OutputShape { .. }),
        ),
        (
            format!("{head}v0 = load 0 0\noutput \"y\" [1] = v7\n"),
            |e| matches!(e, OutputHandle { .. }),
        ),
        (
            format!("{head}v0 = load 0 0\noutput \"y\" [1 2] symmetric = v0 v0\n"),
            |e| matches!(e, NotSquare { .. }),
        ),
        (
            format!("{head}v0 = load 0 0\noutput \"q\" [1] = v0\n"),
            |e| matches!(e, Name { .. }),
        ),
        (
            format!("{head}v0 = load 0 0\noutput \"\" [1] = v0\n"),
            |e| matches!(e, Name { .. }),
        ),
    ];
    for (src, expect) in cases {
        let e = rejects(&src);
        assert!(expect(&e), "wrong error {e:?} for\n{src}");
    }
}

#[test]
fn evaluator_checks_array_sizes() {
    let p = parse("program \"p\"\ninput \"q\" 2\nv0 = load 0 1\noutput \"y\" [1] = v0\n").unwrap();
    let mut ev = Evaluator::new(&p).unwrap();
    let mut out = [0.0];
    assert!(ev.eval(&[&[1.0]], &mut [&mut out]).is_err());
    assert!(ev.eval(&[&[1.0, 2.0]], &mut [&mut []]).is_err());
    ev.eval(&[&[1.0, 2.0]], &mut [&mut out]).unwrap();
    assert_eq!(out, [2.0]);
}

#[test]
fn solve_lowers_a_sparse_spd_system() {
    // M = A·Aᵀ + 3·I from random polynomials, with a tree's zero pattern:
    // joints 1 and 2 both children of joint 0 (M12 = 0).
    let case = random_case(11, 3, 6);
    let a = &case.f.outputs[1].polys;
    let n = 3;
    let mut m = vec![Poly::zero(); n * n];
    for i in 0..n {
        for j in 0..n {
            if (i, j) == (1, 2) || (i, j) == (2, 1) {
                continue;
            }
            let mut p = if i == j {
                Poly::constant(3.0)
            } else {
                Poly::zero()
            };
            for k in 0..n {
                p.add_product(&a[i * n + k], &a[j * n + k]);
            }
            m[i * n + j] = p.scale(if i == j { 1.0 } else { 0.1 });
        }
    }
    let b = case.f.outputs[0].polys.clone();
    let f = Function {
        name: "fd".into(),
        inputs: vec![
            Input::new("q", n),
            Input::outer("qd", n),
            Input::outer("tau", n),
        ],
        outputs: vec![
            Output::matrix("M", n, n, m).symmetric(),
            Output::vector("b", b),
        ],
        solve: Some(Solve {
            matrix: "M".into(),
            bias: "b".into(),
            forces: "tau".into(),
            result: "x".into(),
        }),
    };
    let sop = f.to_sop(&case.vars).unwrap();
    let plain = Function {
        solve: None,
        ..f.clone()
    }
    .to_sop(&case.vars)
    .unwrap();
    let mut rng = Rng(5);
    for level in [OptLevel::O0, OptLevel::O2] {
        let (p, _) = Pipeline::new(level).run(&sop).unwrap();
        assert_eq!(p.outputs.len(), 1);
        let mut ev = Evaluator::new(&p).unwrap();
        for _ in 0..10 {
            let mut x = random_inputs(&mut rng, n);
            x.push((0..n).map(|_| rng.unit() * 5.0).collect());
            let refs: Vec<&[f64]> = x.iter().map(|v| v.as_slice()).collect();
            let sol = &ev.eval_to_vecs(&refs).unwrap()[0];
            let mb = plain.eval(&refs);
            let (mm, bb) = (&mb[0], &mb[1]);
            for i in 0..n {
                let r: f64 = (0..n).map(|j| mm[i * n + j] * sol[j]).sum();
                let want = x[2][i] - bb[i];
                assert!(
                    (r - want).abs() < 1e-9 * (1.0 + want.abs()),
                    "{r} vs {want}"
                );
            }
        }
    }
    // The structural zero costs nothing: no fill-in, so one division per pivot.
    let p = lower(&sop, Strategy::Horner).unwrap();
    assert_eq!(p.op_counts().div, n);
}

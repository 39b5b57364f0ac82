//! Every pass alone preserves value on random functions at random points; the
//! pipeline's levels agree; passes do what they claim.

mod common;

use common::{assert_close, random_case, random_inputs, reference, Rng};
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::ir::{text, verify::verify, Program};
use sdem_codegen::lower::{lower, Strategy};
use sdem_codegen::passes::{
    cse, dce, factor, fold, merge, schedule, structure, trig, OptLevel, Pipeline,
};
use sdem_codegen::sop::SopFunction;

const SEEDS: u64 = 24;
const POINTS: usize = 6;
const TOL: f64 = 1e-9;

fn eval_program(p: &Program, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let refs: Vec<&[f64]> = inputs.iter().map(|v| v.as_slice()).collect();
    Evaluator::new(p).unwrap().eval_to_vecs(&refs).unwrap()
}

fn eval_sop(f: &SopFunction, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let refs: Vec<&[f64]> = inputs.iter().map(|v| v.as_slice()).collect();
    f.eval(&refs)
}

#[test]
fn sop_passes_preserve_value() {
    type SopPass = fn(&SopFunction) -> SopFunction;
    let passes: [(&str, SopPass); 3] = [
        ("merge", merge::run),
        ("structure", structure::run),
        ("trig", trig::run),
    ];
    for seed in 0..SEEDS {
        let case = random_case(seed, 4, 12);
        let sop = case.f.to_sop(&case.vars).unwrap();
        let mut rng = Rng(seed + 1000);
        for (name, pass) in passes {
            let g = pass(&sop);
            let lowered = lower(&g, Strategy::Literal).unwrap();
            for _ in 0..POINTS {
                let x = random_inputs(&mut rng, case.n);
                let want = reference(&case, &x);
                assert_close(&eval_sop(&g, &x), &want, TOL, name);
                assert_close(&eval_program(&lowered, &x), &want, TOL, name);
            }
        }
    }
}

#[test]
fn factor_preserves_value() {
    for seed in 0..SEEDS {
        let case = random_case(seed, 5, 16);
        let sop = case.f.to_sop(&case.vars).unwrap();
        let mut rng = Rng(seed + 2000);
        for strategy in [Strategy::Horner]
            .into_iter()
            .chain(factor::ORDERS.map(Strategy::HornerOrdered))
        {
            let horner = lower(&sop, strategy).unwrap();
            for _ in 0..POINTS {
                let x = random_inputs(&mut rng, case.n);
                assert_close(
                    &eval_program(&horner, &x),
                    &reference(&case, &x),
                    TOL,
                    &format!("factor {strategy:?}"),
                );
            }
        }
    }
}

#[test]
fn dag_passes_preserve_value() {
    type DagPass = fn(&Program) -> Program;
    let passes: [(&str, DagPass); 4] = [
        ("fold", fold::run),
        ("cse", cse::run),
        ("dce", dce::run),
        ("schedule", schedule::run),
    ];
    for seed in 0..SEEDS {
        let case = random_case(seed, 4, 12);
        let sop = case.f.to_sop(&case.vars).unwrap();
        let mut rng = Rng(seed + 3000);
        for strategy in [Strategy::Literal, Strategy::Horner] {
            let p = lower(&sop, strategy).unwrap();
            for (name, pass) in passes {
                let q = pass(&p);
                verify(&q).unwrap_or_else(|e| panic!("{name}: {e}"));
                for _ in 0..POINTS {
                    let x = random_inputs(&mut rng, case.n);
                    assert_close(&eval_program(&q, &x), &reference(&case, &x), TOL, name);
                }
            }
        }
    }
}

#[test]
fn levels_agree_and_o2_is_cheaper() {
    for seed in 0..SEEDS {
        let case = random_case(seed, 5, 20);
        let sop = case.f.to_sop(&case.vars).unwrap();
        let mut rng = Rng(seed + 4000);
        let mut costs = Vec::new();
        for level in [OptLevel::O0, OptLevel::O1, OptLevel::O2] {
            let pipeline = Pipeline {
                level,
                verify_each: true,
            };
            let (p, report) = pipeline.run(&sop).unwrap();
            for _ in 0..POINTS {
                let x = random_inputs(&mut rng, case.n);
                assert_close(
                    &eval_program(&p, &x),
                    &reference(&case, &x),
                    TOL,
                    "pipeline",
                );
            }
            for stat in &report.passes {
                assert!(stat.after.ops.cost() <= stat.before.ops.cost());
            }
            costs.push(p.op_counts().cost());
        }
        assert!(costs[1] <= costs[0] && costs[2] <= costs[1], "{costs:?}");
        assert!(
            costs[2] < costs[0],
            "O2 should beat O0 on seed {seed}: {costs:?}"
        );
    }
}

#[test]
fn trig_pass_forms_angle_sums() {
    use sdem_codegen::function::{Function, Input, Output, Source, VarMap};
    use sdem_poly::{Poly, Var};
    let mut vars = VarMap::new();
    for i in 0..3u16 {
        vars.insert(Var::Cos(i), Source::cos("q", i as usize));
        vars.insert(Var::Sin(i), Source::sin("q", i as usize));
    }
    let (c, s) = (Poly::cos, Poly::sin);
    // 0.7·(c1c2 − s1s2)·c0 + (s1c2 + c1s2) and c(1+2)·c3 − s(1+2)·s3-style chains.
    let p = (c(1) * c(2) - s(1) * s(2)) * c(0) * 0.7 + s(1) * c(2) + c(1) * s(2);
    let chain = (c(0) * c(1) - s(0) * s(1)) * c(2) - (s(0) * c(1) + c(0) * s(1)) * s(2);
    let f = Function {
        name: "t".into(),
        inputs: vec![Input::new("q", 3)],
        outputs: vec![Output::vector("y", vec![p, chain])],
        solve: None,
    };
    let sop = f.to_sop(&vars).unwrap();
    let g = trig::run(&sop);
    assert_eq!(g.outputs[0].polys[0].terms.len(), 2, "two sums remain");
    assert_eq!(
        g.outputs[0].polys[1].terms.len(),
        1,
        "cos(q0+q1+q2) is one term"
    );
    let mut rng = Rng(7);
    for _ in 0..20 {
        let q: Vec<f64> = (0..3).map(|_| rng.unit() * 3.0).collect();
        let got = g.eval(&[&q]);
        let want = 0.7 * (q[1] + q[2]).cos() * q[0].cos() + (q[1] + q[2]).sin();
        assert!((got[0][0] - want).abs() < 1e-12);
        assert!((got[0][1] - (q[0] + q[1] + q[2]).cos()).abs() < 1e-12);
    }
}

#[test]
fn structure_shares_the_symmetric_half() {
    let case = random_case(3, 4, 10);
    let sop = case.f.to_sop(&case.vars).unwrap();
    let p = lower(&structure::run(&sop), Strategy::Literal).unwrap();
    let m = p.output("M").unwrap();
    for i in 0..4 {
        for j in 0..4 {
            assert_eq!(m.values[i * 4 + j], m.values[j * 4 + i]);
        }
    }
}

#[test]
fn dce_drops_dead_code_and_schedule_keeps_counts() {
    let p = text::parse(
        "program \"d\"\ninput \"x\" 2\nv0 = load 0 0\nv1 = load 0 1\nv2 = mul v0 v1\n\
         v3 = add v0 v1\nv4 = sin v3\noutput \"y\" [1] = v2\n",
    )
    .unwrap();
    verify(&p).unwrap();
    let q = dce::run(&p);
    assert_eq!(q.exprs.len(), 3);
    let r = schedule::run(&p);
    assert_eq!(r.op_counts(), p.op_counts());
    let x = vec![vec![3.0, 4.0]];
    assert_eq!(eval_program(&q, &x), vec![vec![12.0]]);
    assert_eq!(eval_program(&r, &x), vec![vec![12.0]]);
}

#[test]
fn fold_rules_file_test() {
    let input = "program \"f\"\ninput \"x\" 2\n\
        v0 = load 0 0\nv1 = load 0 1\nv2 = const 0.0\nv3 = const 1.0\nv4 = const -1.0\n\
        v5 = mul v0 v3\n\
        v6 = add v2 v5\n\
        v7 = mul v1 v4\n\
        v8 = add v6 v7\n\
        v9 = mul v1 v2\n\
        v10 = sub v8 v9\n\
        v11 = const 2.0\nv12 = const 3.0\nv13 = mul v11 v12\nv14 = mul v10 v13\n\
        output \"y\" [2] = v10 v14\n";
    let p = text::parse(input).unwrap();
    verify(&p).unwrap();
    let q = dce::run(&fold::run(&p));
    let expected = "program \"f\"\ninput \"x\" 2\n\
        v0 = load 0 0\nv1 = load 0 1\nv2 = sub v0 v1\nv3 = const 6.0\nv4 = mul v2 v3\n\
        output \"y\" [2] = v2 v4\n";
    assert_eq!(text::print(&q), expected);
}

#[test]
fn cse_shares_reassociated_products() {
    // (a·b)·c and (a·c)·d share a·c after the pass.
    let p = text::parse(
        "program \"c\"\ninput \"x\" 4\nv0 = load 0 0\nv1 = load 0 1\nv2 = load 0 2\n\
         v3 = load 0 3\nv4 = mul v0 v1\nv5 = mul v2 v4\nv6 = mul v0 v2\nv7 = mul v3 v6\n\
         v8 = mul v1 v2\nv9 = mul v0 v8\noutput \"y\" [3] = v5 v7 v9\n",
    )
    .unwrap();
    verify(&p).unwrap();
    assert_eq!(p.op_counts().mul, 6);
    let q = cse::run(&p);
    assert!(q.op_counts().mul < 6, "{}", text::print(&q));
    let x = vec![vec![2.0, 3.0, 5.0, 7.0]];
    assert_eq!(eval_program(&q, &x), vec![vec![30.0, 70.0, 30.0]]);
}

//! Programs the JIT must refuse, and calls that do not fit: typed errors, never a
//! crash.

use sdem_codegen::ir::{Arena, Builder, Expr, Handle, InputArray, OutputArray};
use sdem_codegen::Program;
use sdem_jit::{compile, Error, Options};

fn output(values: Vec<Handle<Expr>>) -> OutputArray {
    OutputArray {
        name: "y".into(),
        shape: vec![values.len()],
        values,
        symmetric: false,
    }
}

fn raw(exprs: Vec<Expr>, out: usize) -> Program {
    let mut arena = Arena::new();
    for e in exprs {
        arena.append(e);
    }
    Program {
        name: "bad".into(),
        inputs: vec![InputArray {
            name: "x".into(),
            len: 2,
        }],
        exprs: arena,
        outputs: vec![output(vec![Handle::new(out)])],
    }
}

#[test]
fn invalid_programs_are_refused_with_the_broken_invariant() {
    let x = Expr::Input { array: 0, index: 0 };
    let cases = [
        // An operand after its user.
        raw(
            vec![x, Expr::Neg(Handle::new(2)), Expr::Neg(Handle::new(0))],
            1,
        ),
        // An input element out of range.
        raw(vec![Expr::Input { array: 0, index: 5 }], 0),
        // An input array that does not exist.
        raw(vec![Expr::Input { array: 3, index: 0 }], 0),
        // A non-finite constant.
        raw(vec![Expr::Const(f64::INFINITY)], 0),
        // An output naming no expression.
        raw(vec![x], 7),
    ];
    for p in &cases {
        match compile::<f64>(&[p], &Options::default()) {
            Err(Error::Invalid { name, .. }) => assert_eq!(name, "bad"),
            other => panic!("{p:?}: {other:?}"),
        }
    }
}

#[test]
fn a_constant_beyond_f32_is_refused_in_f32_only() {
    let mut b = Builder::new(
        "big",
        vec![InputArray {
            name: "x".into(),
            len: 1,
        }],
    );
    let x = b.input(0, 0);
    let c = b.constant(1e300);
    let y = b.product(x, c);
    b.output(output(vec![y]));
    let p = b.finish();
    assert!(matches!(
        compile::<f32>(&[&p], &Options::default()),
        Err(Error::Constant { value, .. }) if value == 1e300
    ));
    let f = compile::<f64>(&[&p], &Options::default())
        .unwrap()
        .remove(0);
    let mut y = [0.0];
    f.eval(&[&[2.0]], &mut [&mut y]).unwrap();
    assert_eq!(y[0], 2e300);
}

#[test]
fn calls_with_arrays_that_do_not_fit_are_refused() {
    let mut b = Builder::new(
        "f",
        vec![InputArray {
            name: "x".into(),
            len: 2,
        }],
    );
    let (x0, x1) = (b.input(0, 0), b.input(0, 1));
    let s = b.sum(x0, x1);
    b.output(output(vec![s, x0]));
    let f = compile::<f64>(&[&b.finish()], &Options::default())
        .unwrap()
        .remove(0);
    let mut y = [0.0; 2];
    let mut short = [0.0; 1];
    let arrays = |r: sdem_jit::Result<()>| matches!(r, Err(Error::Arrays { .. }));
    assert!(arrays(f.eval(&[&[1.0]], &mut [&mut y])));
    assert!(arrays(f.eval(&[&[1.0, 2.0]], &mut [&mut short])));
    assert!(arrays(f.eval(&[], &mut [&mut y])));
    assert!(arrays(f.eval(&[&[1.0, 2.0], &[3.0]], &mut [&mut y])));
    assert!(arrays(f.eval_batch(2, &[&[1.0, 2.0]], &mut [&mut y])));
    f.eval(&[&[1.0, 2.0]], &mut [&mut y]).unwrap();
    assert_eq!(y, [3.0, 1.0]);
    // No states: nothing read or written.
    f.eval_batch(0, &[&[]], &mut [&mut []]).unwrap();
}

#[test]
fn a_program_without_outputs_or_inputs_compiles() {
    let p = Program {
        name: "empty".into(),
        ..Program::default()
    };
    let f = compile::<f64>(&[&p], &Options::default())
        .unwrap()
        .remove(0);
    f.eval(&[], &mut []).unwrap();
}

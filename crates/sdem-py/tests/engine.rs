//! The shared engine without Python: the interpreter and the JIT on one state, on a
//! batch, on a batch split over threads, from arrays of any layout, and from two
//! threads at once, against the IR evaluator (the interpreter exactly, the JIT to the
//! rounding of its fused multiply-adds and inline sin/cos).

use numpy::ndarray::{Array2, ShapeBuilder};
use sdem_codegen::ir::eval::Evaluator;
use sdem_py::engine::{Engine, Shared, Threads};
use sdem_py::generate::{generate, Options};

fn puma() -> sdem_py::generate::Generated {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/puma560.toml");
    let robot = sdem_dynamics::model::load(path).expect("the PUMA 560 loads");
    let options = Options {
        functions: vec!["inverse_dynamics".into(), "mass_matrix".into()],
        ..Options::default()
    };
    generate(&robot, &options).expect("generates")
}

/// Deterministic states: `count × n`, row-major.
fn states(count: usize, n: usize, seed: f64) -> Vec<f64> {
    (0..count * n)
        .map(|i| ((i as f64 + 1.0) * seed).sin() * 2.5)
        .collect()
}

/// `got` equals `want` exactly for the interpreter, within 1e-12 relative for the JIT.
fn agrees(engine: Engine, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len());
    if engine == Engine::Interp {
        assert_eq!(got, want);
        return;
    }
    let scale = want.iter().fold(1.0f64, |m, w| m.max(w.abs()));
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 1e-12 * scale, "{g} vs {w}");
    }
}

#[test]
fn batch_and_single_calls_give_the_evaluators_values() {
    let g = puma();
    let program = &g.unit.functions[0].program;
    assert_eq!(program.name, "inverse_dynamics");
    for kind in [Engine::Interp, Engine::Jit] {
        let engine = Shared::compile(kind, program).unwrap();
        assert_eq!(engine.engine(), kind.resolve());
        let n = 6;
        let count = 300;
        let (q, qd, qdd) = (
            states(count, n, 0.7),
            states(count, n, 1.3),
            states(count, n, 2.1),
        );
        let mut tau = vec![0.0; count * n];
        engine
            .eval_batch(count, &[&q, &qd, &qdd], &mut [&mut tau])
            .unwrap();
        let mut reference = Evaluator::new(program).unwrap();
        for i in 0..count {
            let s = i * n..(i + 1) * n;
            let want = reference
                .eval_to_vecs(&[&q[s.clone()], &qd[s.clone()], &qdd[s.clone()]])
                .unwrap();
            agrees(kind, &tau[s.clone()], &want[0]);
            let mut one = vec![0.0; n];
            engine
                .eval(
                    &[&q[s.clone()], &qd[s.clone()], &qdd[s.clone()]],
                    &mut [&mut one],
                )
                .unwrap();
            agrees(kind, &one, &want[0]);
            assert_eq!(one, tau[s.clone()], "one state as in the batch");
        }
    }
}

/// Cranelift has a backend for these hosts.
#[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
#[test]
fn auto_is_the_jit_here() {
    let g = puma();
    let programs: Vec<_> = g.unit.functions.iter().map(|f| &f.program).collect();
    let built = Shared::compile_all(Engine::Jit, &programs, Threads::Auto).unwrap();
    assert_eq!(built.len(), programs.len());
    assert!(built.iter().all(|e| e.engine() == Engine::Jit));
}

#[test]
fn wrong_buffers_are_an_error_not_a_panic() {
    let g = puma();
    for kind in [Engine::Interp, Engine::Jit] {
        let engine = Shared::compile(kind, &g.unit.functions[1].program).unwrap();
        let q = vec![0.0; 12];
        let mut m = vec![0.0; 36];
        assert!(engine.eval_batch(2, &[&q], &mut [&mut m]).is_err());
        assert!(engine.eval_batch(3, &[&q], &mut [&mut m]).is_err());
        assert!(engine.eval_batch(2, &[], &mut [&mut m]).is_err());
        assert!(engine.eval(&[&q[..5]], &mut [&mut m[..36]]).is_err());
    }
}

#[test]
fn any_layout_gives_the_row_major_values() {
    let g = puma();
    let engine = Shared::compile(Engine::Jit, &g.unit.functions[1].program).unwrap();
    let (count, n) = (600, 6);
    let q = states(count, n, 0.37);
    let c_order = Array2::from_shape_vec((count, n), q.clone()).unwrap();
    let mut f_order = Array2::<f64>::zeros((count, n).f());
    f_order.assign(&c_order);
    assert!(f_order.as_slice().is_none());
    let mut want = vec![0.0; count * n * n];
    sdem_py::batch::run(&engine, count, &[c_order.view()], &mut [&mut want]).unwrap();
    let mut got = vec![0.0; count * n * n];
    sdem_py::batch::run(&engine, count, &[f_order.view()], &mut [&mut got]).unwrap();
    assert_eq!(got, want);
    let mut direct = vec![0.0; count * n * n];
    engine.eval_batch(count, &[&q], &mut [&mut direct]).unwrap();
    assert_eq!(direct, want);
}

#[test]
fn two_threads_share_one_engine() {
    let g = puma();
    let engine = Shared::compile(Engine::Interp, &g.unit.functions[1].program).unwrap();
    let (count, n) = (400, 6);
    let inputs = [states(count, n, 0.11), states(count, n, 0.57)];
    let serial: Vec<Vec<f64>> = inputs
        .iter()
        .map(|q| {
            let mut m = vec![0.0; count * n * n];
            engine.eval_batch(count, &[q], &mut [&mut m]).unwrap();
            m
        })
        .collect();
    std::thread::scope(|s| {
        let handles: Vec<_> = inputs
            .iter()
            .map(|q| {
                let engine = &engine;
                s.spawn(move || {
                    let mut last = Vec::new();
                    for _ in 0..20 {
                        let mut m = vec![0.0; count * n * n];
                        engine.eval_batch(count, &[q], &mut [&mut m]).unwrap();
                        last = m;
                    }
                    last
                })
            })
            .collect();
        for (h, want) in handles.into_iter().zip(&serial) {
            assert_eq!(&h.join().unwrap(), want);
        }
    });
}

#[test]
fn batches_split_over_threads_give_the_one_thread_values() {
    let g = puma();
    let programs: Vec<_> = g.unit.functions.iter().map(|f| &f.program).collect();
    let (count, n) = (301, 6);
    let q = states(count, n, 0.23);
    let qd = states(count, n, 0.91);
    let qdd = states(count, n, 1.7);
    for kind in [Engine::Interp, Engine::Jit] {
        let one = Shared::compile_all(kind, &programs, Threads::Fixed(1)).unwrap();
        let three = Shared::compile_all(kind, &programs, Threads::Fixed(3)).unwrap();
        let mut want = vec![0.0; count * n];
        one[0]
            .eval_batch(count, &[&q, &qd, &qdd], &mut [&mut want])
            .unwrap();
        let mut got = vec![0.0; count * n];
        three[0]
            .eval_batch(count, &[&q, &qd, &qdd], &mut [&mut got])
            .unwrap();
        assert_eq!(got, want, "{kind}");
        let mut short = vec![0.0; count * n - 1];
        assert!(three[0]
            .eval_batch(count, &[&q, &qd, &qdd], &mut [&mut short])
            .is_err());
        let mut none: Vec<f64> = Vec::new();
        three[0]
            .eval_batch(0, &[&[], &[], &[]], &mut [&mut none])
            .unwrap();
    }
}

//! What runs an optimised program in process: native code from the JIT
//! ([`sdem_jit`], the default) or the IR interpreter
//! ([`sdem_codegen::ir::eval::Evaluator`], the reference).
//!
//! Every in-process caller (the [`crate::compiled::CompiledModel`], `sdem
//! simulate`, `sdem eval`, `sdem verify`, `sdem view`) compiles its programs
//! with [`Engine::compile`] and calls the resulting [`Executable`]s, so the
//! choice is made in one place. Where Cranelift has no backend for the machine
//! ([`sdem_jit::Error::Unsupported`]), [`Engine::Jit`] falls back to the
//! interpreter; [`Executable::engine`] says which one runs.
//!
//! ```
//! use sdem::engine::Engine;
//! use sdem_codegen::ir::{Builder, Expr, InputArray, OutputArray};
//!
//! let mut b = Builder::new("f", vec![InputArray { name: "x".into(), len: 1 }]);
//! let x = b.input(0, 0);
//! let y = b.add(Expr::Sqrt(x));
//! b.output(OutputArray { name: "y".into(), shape: vec![1], values: vec![y], symmetric: false });
//! let program = b.finish();
//! for engine in [Engine::Jit, Engine::Interp] {
//!     let mut f = engine.compile(&[&program]).unwrap().remove(0);
//!     assert_eq!(f.eval_to_vecs(&[&[4.0]]).unwrap(), vec![vec![2.0]]);
//! }
//! ```

use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::Program;

/// Which engine runs programs in process.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Engine {
    /// Native code compiled by Cranelift (the interpreter where Cranelift has no
    /// backend for this machine).
    #[default]
    Jit,
    /// The IR interpreter, node by node: the reference.
    Interp,
}

impl Engine {
    /// The engine's name as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Jit => "jit",
            Engine::Interp => "interp",
        }
    }

    /// The engine that runs programs on this machine: [`Engine::Interp`] for
    /// [`Engine::Jit`] where Cranelift has no backend for it.
    pub fn resolve(self) -> Engine {
        match self {
            Engine::Jit if sdem_jit::host_has_fma().is_err() => Engine::Interp,
            e => e,
        }
    }

    /// Prepares `programs` for evaluation in `f64`, in order. [`Engine::Jit`]
    /// compiles them together into one block of native code; where the JIT is
    /// unsupported on this machine it returns interpreters instead.
    pub fn compile(self, programs: &[&Program]) -> Result<Vec<Executable>> {
        self.compile_with(programs, &sdem_jit::Options::default())
    }

    /// [`Engine::compile`] for callers that evaluate batches: the JIT also
    /// compiles its code for two states at a time ([`sdem_jit::Options::pairs`]),
    /// which [`Executable::eval_batch`] then uses, for about twice the compile
    /// time. The results are the same bit for bit.
    pub fn compile_for_batches(self, programs: &[&Program]) -> Result<Vec<Executable>> {
        let options = sdem_jit::Options {
            pairs: true,
            ..sdem_jit::Options::default()
        };
        self.compile_with(programs, &options)
    }

    fn compile_with(
        self,
        programs: &[&Program],
        options: &sdem_jit::Options,
    ) -> Result<Vec<Executable>> {
        let inners: Vec<Inner> = match self {
            Engine::Jit => match sdem_jit::compile::<f64>(programs, options) {
                Ok(functions) => functions.into_iter().map(Inner::Jit).collect(),
                Err(sdem_jit::Error::Unsupported(_)) => interpreters(programs)?,
                Err(e) => return Err(Error::Jit(e)),
            },
            Engine::Interp => interpreters(programs)?,
        };
        Ok(programs
            .iter()
            .zip(inners)
            .map(|(p, inner)| Executable {
                inner,
                outputs: p.outputs.iter().map(|o| o.len()).collect(),
            })
            .collect())
    }
}

impl std::fmt::Display for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What can go wrong preparing or calling a program.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The JIT rejected the program or the call.
    #[error(transparent)]
    Jit(#[from] sdem_jit::Error),
    /// The interpreter rejected the program or the call.
    #[error(transparent)]
    Interp(#[from] sdem_codegen::Error),
}

/// The result of this module's operations.
pub type Result<T> = std::result::Result<T, Error>;

/// One program, ready to be evaluated by its engine. Evaluation allocates nothing.
#[derive(Clone, Debug)]
pub struct Executable {
    inner: Inner,
    /// The output arrays' lengths.
    outputs: Vec<usize>,
}

#[derive(Clone, Debug)]
enum Inner {
    Jit(sdem_jit::Function<f64>),
    Interp(Box<Evaluator>),
}

fn interpreters(programs: &[&Program]) -> Result<Vec<Inner>> {
    programs
        .iter()
        .map(|p| Ok(Inner::Interp(Box::new(Evaluator::new(p)?))))
        .collect()
}

impl Executable {
    /// The engine that runs this program (the interpreter when the JIT fell back).
    pub fn engine(&self) -> Engine {
        match self.inner {
            Inner::Jit(_) => Engine::Jit,
            Inner::Interp(_) => Engine::Interp,
        }
    }

    /// Evaluates one state: `inputs[k]` is input array k, `outputs[j]` receives
    /// output array j (row-major), as the generated C's parameters.
    pub fn eval(&mut self, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> Result<()> {
        match &mut self.inner {
            Inner::Jit(f) => Ok(f.eval(inputs, outputs)?),
            Inner::Interp(e) => Ok(e.eval(inputs, outputs)?),
        }
    }

    /// Evaluates `states` states stored back to back: each array holds `states`
    /// copies of its one-state layout, state `s` of an array of length `len` at
    /// `s · len`. The JIT runs the whole batch in one native call; the interpreter
    /// state by state. Allocates nothing on the JIT (up to 16 arrays).
    pub fn eval_batch(
        &mut self,
        states: usize,
        inputs: &[&[f64]],
        outputs: &mut [&mut [f64]],
    ) -> Result<()> {
        match &mut self.inner {
            Inner::Jit(f) => Ok(f.eval_batch(states, inputs, outputs)?),
            Inner::Interp(e) => interp_batch(e, states, inputs, outputs),
        }
    }

    /// Evaluates one state into fresh vectors, one per output array (allocates).
    pub fn eval_to_vecs(&mut self, inputs: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
        let mut out: Vec<Vec<f64>> = self.outputs.iter().map(|&n| vec![0.0; n]).collect();
        let mut refs: Vec<&mut [f64]> = out.iter_mut().map(Vec::as_mut_slice).collect();
        self.eval(inputs, &mut refs)?;
        Ok(out)
    }
}

/// [`Executable::eval_batch`] on the interpreter: each array's one-state length is
/// its length over `states` (the evaluator checks it against the program), and the
/// states are evaluated one after another.
fn interp_batch(
    e: &mut Evaluator,
    states: usize,
    inputs: &[&[f64]],
    outputs: &mut [&mut [f64]],
) -> Result<()> {
    let uneven = |n: usize| !n.is_multiple_of(states.max(1)) || (states == 0 && n != 0);
    if inputs.iter().any(|a| uneven(a.len())) || outputs.iter().any(|a| uneven(a.len())) {
        return Err(Error::Interp(sdem_codegen::Error::Eval(format!(
            "the arrays do not hold {states} states each"
        ))));
    }
    let per = |n: usize| n / states.max(1);
    let out_lens: Vec<usize> = outputs.iter().map(|o| per(o.len())).collect();
    let mut ins: Vec<&[f64]> = Vec::with_capacity(inputs.len());
    let mut rest: Vec<&mut [f64]> = outputs.iter_mut().map(|o| &mut **o).collect();
    let mut outs: Vec<&mut [f64]> = Vec::with_capacity(rest.len());
    for s in 0..states {
        ins.clear();
        ins.extend(
            inputs
                .iter()
                .map(|a| &a[s * per(a.len())..][..per(a.len())]),
        );
        outs.clear();
        for (r, &n) in rest.iter_mut().zip(&out_lens) {
            let (head, tail) = std::mem::take(r).split_at_mut(n);
            outs.push(head);
            *r = tail;
        }
        e.eval(&ins, &mut outs)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sdem_codegen::ir::{Arena, Builder, Expr, Handle, InputArray, OutputArray};

    fn output(values: Vec<Handle<Expr>>) -> OutputArray {
        OutputArray {
            name: "y".into(),
            shape: vec![values.len()],
            values,
            symmetric: false,
        }
    }

    /// `y = [x0 / x1, sign(x0) · sqrt(x1), sin(x0) + cos(x1)]`.
    fn program() -> Program {
        let mut b = Builder::new(
            "f",
            vec![InputArray {
                name: "x".into(),
                len: 2,
            }],
        );
        let (x0, x1) = (b.input(0, 0), b.input(0, 1));
        let q = b.add(Expr::Div(x0, x1));
        let s = b.add(Expr::Sign(x0));
        let r = b.add(Expr::Sqrt(x1));
        let sr = b.product(s, r);
        let (sin, cos) = (b.add(Expr::Sin(x0)), b.add(Expr::Cos(x1)));
        let t = b.add(Expr::Add(sin, cos));
        b.output(output(vec![q, sr, t]));
        b.finish()
    }

    #[test]
    fn both_engines_compute_the_program() {
        let p = program();
        for engine in [Engine::Jit, Engine::Interp] {
            let mut f = engine.compile(&[&p]).unwrap().remove(0);
            assert_eq!(f.engine(), engine.resolve());
            for x in [[0.3, 2.0], [-1.5, 0.25], [0.0, 4.0]] {
                let y = f.eval_to_vecs(&[&x]).unwrap().concat();
                let want = [
                    x[0] / x[1],
                    x[0].signum() * f64::from(x[0] != 0.0) * x[1].sqrt(),
                    x[0].sin() + x[1].cos(),
                ];
                for (g, w) in y.iter().zip(want) {
                    assert!(
                        (g - w).abs() <= 1e-15 * w.abs().max(1.0),
                        "{engine}: {g} vs {w}"
                    );
                }
            }
        }
    }

    #[test]
    fn bad_programs_and_calls_are_typed_errors_on_both_engines() {
        let mut exprs = Arena::new();
        exprs.append(Expr::Input { array: 0, index: 5 });
        let bad = Program {
            name: "bad".into(),
            inputs: vec![InputArray {
                name: "x".into(),
                len: 2,
            }],
            exprs,
            outputs: vec![output(vec![Handle::new(0)])],
        };
        assert!(matches!(
            Engine::Interp.compile(&[&bad]),
            Err(Error::Interp(_))
        ));
        if Engine::Jit.resolve() == Engine::Jit {
            assert!(matches!(
                Engine::Jit.compile(&[&bad]),
                Err(Error::Jit(sdem_jit::Error::Invalid { .. }))
            ));
        }
        let p = program();
        for engine in [Engine::Jit, Engine::Interp] {
            let mut f = engine.compile(&[&p]).unwrap().remove(0);
            assert!(f.eval_to_vecs(&[&[1.0]]).is_err(), "{engine}: short input");
            assert!(f.eval_to_vecs(&[]).is_err(), "{engine}: no input");
            let mut short = [0.0; 2];
            assert!(
                f.eval(&[&[1.0, 2.0]], &mut [&mut short]).is_err(),
                "{engine}"
            );
        }
    }

    #[test]
    fn batches_match_single_states_on_both_engines() {
        let p = program();
        let xs = [0.3, 2.0, -1.5, 0.25, 0.0, 4.0];
        let both = [Engine::Jit, Engine::Interp].map(|e| {
            [e.compile(&[&p]), e.compile_for_batches(&[&p])].map(|f| (e, f.unwrap().remove(0)))
        });
        for (engine, mut f) in both.into_iter().flatten() {
            let mut batch = [0.0; 9];
            f.eval_batch(3, &[&xs], &mut [&mut batch]).unwrap();
            for s in 0..3 {
                let one = f.eval_to_vecs(&[&xs[2 * s..2 * s + 2]]).unwrap().concat();
                assert_eq!(one, batch[3 * s..3 * s + 3], "{engine}: state {s}");
            }
            let mut short = [0.0; 8];
            assert!(
                f.eval_batch(3, &[&xs], &mut [&mut short]).is_err(),
                "{engine}"
            );
            assert!(
                f.eval_batch(2, &[&xs], &mut [&mut batch]).is_err(),
                "{engine}"
            );
            f.eval_batch(0, &[&[]], &mut [&mut []]).unwrap();
        }
    }
}

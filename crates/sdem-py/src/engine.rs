//! Engines: what runs one optimised program in process, on one state or on many.
//!
//! [`Engine`] is the whole contract the Python layer
//! relies on: a program's arrays as the generated C API lays them out (flat,
//! row-major), one state per call or `count` states stored contiguously (state `i`
//! of input `k` at `inputs[k][i * len_k ..]`, likewise for outputs). [`Interpreter`]
//! implements it with the IR evaluator, [`Jit`] with native code compiled in
//! process by sdem-jit; [`EngineKind::build_all`] chooses.
//!
//! Engines are shared between Python threads, so they evaluate through `&self`.

use std::sync::Mutex;

use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::Program;
pub use sdem_jit::Threads;

use crate::error::{Error, Result};

/// Runs one program on caller-owned buffers.
pub trait Engine: Send + Sync {
    /// The length of each input array, in parameter order.
    fn input_lens(&self) -> &[usize];
    /// The length of each output array, in parameter order.
    fn output_lens(&self) -> &[usize];
    /// Evaluates one state: `inputs[k]` is input k, `outputs[k]` receives output k.
    fn eval(&self, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> Result<()>;
    /// Evaluates `count` states stored contiguously, each array holding `count`
    /// copies of its one-state layout back to back.
    fn eval_batch(&self, count: usize, inputs: &[&[f64]], outputs: &mut [&mut [f64]])
        -> Result<()>;
}

/// The engines there are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EngineKind {
    /// The fastest engine this machine has: the JIT, or the interpreter where
    /// Cranelift has no backend for the host.
    Auto,
    /// Native code compiled in process by sdem-jit (Cranelift).
    Jit,
    /// The IR interpreter, the reference.
    Interpreter,
}

impl std::str::FromStr for EngineKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<EngineKind> {
        match s {
            "auto" => Ok(EngineKind::Auto),
            "jit" => Ok(EngineKind::Jit),
            "interp" => Ok(EngineKind::Interpreter),
            other => Err(Error::Option {
                name: "engine".into(),
                message: format!("unknown engine {other:?} (auto, jit, interp)"),
            }),
        }
    }
}

/// Engines for a set of programs, and the kind that made them.
pub struct Engines {
    /// One engine per program, in the programs' order.
    pub engines: Vec<Box<dyn Engine>>,
    /// The kind used ([`EngineKind::Auto`] resolved).
    pub kind: EngineKind,
}

impl EngineKind {
    /// Engines of this kind for `programs` (one block of native code for the JIT);
    /// `threads` bounds how many threads a JIT batch uses. [`EngineKind::Auto`]
    /// falls back to the interpreter only when the JIT reports
    /// [`sdem_jit::Error::Unsupported`]; any other JIT error is returned.
    pub fn build_all(self, programs: &[&Program], threads: Threads) -> Result<Engines> {
        let interpreted = || -> Result<Engines> {
            Ok(Engines {
                engines: programs
                    .iter()
                    .map(|p| Ok(Box::new(Interpreter::new(p)?) as Box<dyn Engine>))
                    .collect::<Result<_>>()?,
                kind: EngineKind::Interpreter,
            })
        };
        match self {
            EngineKind::Interpreter => interpreted(),
            EngineKind::Jit | EngineKind::Auto => match Jit::compile(programs, threads) {
                Ok(engines) => Ok(Engines {
                    engines,
                    kind: EngineKind::Jit,
                }),
                Err(sdem_jit::Error::Unsupported(_)) if self == EngineKind::Auto => interpreted(),
                Err(e) => Err(e.into()),
            },
        }
    }

    /// An engine of this kind for one program (batches on one thread).
    pub fn build(self, program: &Program) -> Result<Box<dyn Engine>> {
        let mut all = self.build_all(&[program], Threads::Fixed(1))?;
        Ok(all.engines.remove(0))
    }

    /// The engine's name, as `Model.engine` reports it.
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Auto => "auto",
            EngineKind::Jit => "jit",
            EngineKind::Interpreter => "interp",
        }
    }
}

/// A program compiled to native code by sdem-jit: the arithmetic of the generated
/// C, no allocation per call; batches may be spread over threads.
#[derive(Debug)]
pub struct Jit {
    function: sdem_jit::Function<f64>,
    threads: Threads,
}

impl Jit {
    /// Compiles `programs` into one block of native code, one engine per program.
    pub fn compile(
        programs: &[&Program],
        threads: Threads,
    ) -> std::result::Result<Vec<Box<dyn Engine>>, sdem_jit::Error> {
        let functions = sdem_jit::compile::<f64>(programs, &sdem_jit::Options::default())?;
        Ok(functions
            .into_iter()
            .map(|function| Box::new(Jit { function, threads }) as Box<dyn Engine>)
            .collect())
    }
}

impl Engine for Jit {
    fn input_lens(&self) -> &[usize] {
        self.function.input_lens()
    }

    fn output_lens(&self) -> &[usize] {
        self.function.output_lens()
    }

    fn eval(&self, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> Result<()> {
        Ok(self.function.eval(inputs, outputs)?)
    }

    fn eval_batch(
        &self,
        count: usize,
        inputs: &[&[f64]],
        outputs: &mut [&mut [f64]],
    ) -> Result<()> {
        Ok(self
            .function
            .eval_batch_threads(count, inputs, outputs, self.threads)?)
    }
}

/// The IR interpreter ([`Evaluator`]) behind [`Engine`]: each call borrows a
/// scratch evaluator from a pool (one per thread evaluating at once), so calls
/// from several threads run side by side and nothing is allocated once the pool
/// is warm.
#[derive(Debug)]
pub struct Interpreter {
    prototype: Evaluator,
    pool: Mutex<Vec<Evaluator>>,
    input_lens: Vec<usize>,
    output_lens: Vec<usize>,
}

impl Interpreter {
    /// Prepares `program` (verified first).
    pub fn new(program: &Program) -> Result<Interpreter> {
        Ok(Interpreter {
            prototype: Evaluator::new(program)?,
            pool: Mutex::new(Vec::new()),
            input_lens: program.inputs.iter().map(|i| i.len).collect(),
            output_lens: program.outputs.iter().map(|o| o.len()).collect(),
        })
    }

    /// Runs `f` with a scratch evaluator, returned to the pool afterwards.
    fn with_evaluator<T>(&self, f: impl FnOnce(&mut Evaluator) -> T) -> T {
        let taken = self.pool.lock().map(|mut p| p.pop()).unwrap_or(None);
        let mut evaluator = taken.unwrap_or_else(|| self.prototype.clone());
        let result = f(&mut evaluator);
        if let Ok(mut p) = self.pool.lock() {
            p.push(evaluator);
        }
        result
    }
}

/// Checks that each of `arrays` holds `count` states of its length.
fn check(what: &str, arrays: usize, lens: &[usize], count: usize, got: &[usize]) -> Result<()> {
    if arrays != lens.len() || lens.iter().zip(got).any(|(&n, &g)| n * count != g) {
        return Err(Error::Codegen(sdem_codegen::Error::Eval(format!(
            "{what} arrays do not hold {count} states of lengths {lens:?}"
        ))));
    }
    Ok(())
}

impl Engine for Interpreter {
    fn input_lens(&self) -> &[usize] {
        &self.input_lens
    }

    fn output_lens(&self) -> &[usize] {
        &self.output_lens
    }

    fn eval(&self, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> Result<()> {
        self.with_evaluator(|e| e.eval(inputs, outputs))?;
        Ok(())
    }

    fn eval_batch(
        &self,
        count: usize,
        inputs: &[&[f64]],
        outputs: &mut [&mut [f64]],
    ) -> Result<()> {
        let in_lens: Vec<usize> = inputs.iter().map(|a| a.len()).collect();
        let out_lens: Vec<usize> = outputs.iter().map(|a| a.len()).collect();
        check("input", inputs.len(), &self.input_lens, count, &in_lens)?;
        check("output", outputs.len(), &self.output_lens, count, &out_lens)?;
        self.with_evaluator(|e| {
            let mut ins: Vec<&[f64]> = Vec::with_capacity(inputs.len());
            let mut outs: Vec<&mut [f64]> = Vec::with_capacity(outputs.len());
            let mut rest: Vec<&mut [f64]> = outputs.iter_mut().map(|o| &mut **o).collect();
            for i in 0..count {
                ins.clear();
                ins.extend(
                    inputs
                        .iter()
                        .zip(&self.input_lens)
                        .map(|(a, &n)| &a[i * n..(i + 1) * n]),
                );
                outs.clear();
                for (r, &n) in rest.iter_mut().zip(&self.output_lens) {
                    let (head, tail) = std::mem::take(r).split_at_mut(n);
                    outs.push(head);
                    *r = tail;
                }
                e.eval(&ins, &mut outs)?;
            }
            Ok(())
        })
    }
}

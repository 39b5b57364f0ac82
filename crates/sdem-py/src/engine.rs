//! Engines: sdem's one in-process engine ([`sdem::engine`]: the JIT, or the IR
//! interpreter) behind a model that Python threads share.
//!
//! An [`Executable`] evaluates through `&mut self` (the interpreter keeps its
//! scratch values in it); a model's functions are called from any thread, with the
//! GIL released during batches. A [`Shared`] therefore holds one executable for the
//! usual case of one caller at a time (taken with `try_lock`, never waited for) and
//! a pool of copies for callers that meet; a copy of a JIT executable shares its
//! native code. Arrays are laid out as the generated C API lays them out (flat,
//! row-major), one state per call or `count` states back to back (state `i` of an
//! array of length `len` at `i · len`). A batch large enough to pay for threads is
//! spread over them in chunks ([`sdem::jit::batch::spread`]), one executable per
//! thread; the result does not depend on the number of threads.

use std::sync::Mutex;

use sdem::engine::Executable;
use sdem_codegen::Program;

pub use sdem::engine::Engine;
use sdem::jit::batch::{spread, Layout};
pub use sdem::jit::Threads;

use crate::error::{Error, Result};

/// The engine named by `compile(engine=...)`: `"auto"` is the JIT (which runs on
/// the interpreter where Cranelift has no backend for the machine), `"jit"` the JIT
/// or an error where it has none, `"interp"` the interpreter.
pub fn parse(name: &str) -> Result<Engine> {
    match name {
        "auto" => Ok(Engine::Jit),
        "jit" if Engine::Jit.resolve() == Engine::Jit => Ok(Engine::Jit),
        "jit" => Err(Error::Option {
            name: "engine".into(),
            message: "the JIT has no native code generator for this machine (auto, interp)".into(),
        }),
        "interp" => Ok(Engine::Interp),
        other => Err(Error::Option {
            name: "engine".into(),
            message: format!("unknown engine {other:?} (auto, jit, interp)"),
        }),
    }
}

/// One program, ready to be evaluated from several threads at once.
#[derive(Debug)]
pub struct Shared {
    /// Never evaluated: what the pool's copies are made from.
    prototype: Executable,
    first: Mutex<Executable>,
    spare: Mutex<Vec<Executable>>,
    engine: Engine,
    input_lens: Vec<usize>,
    output_lens: Vec<usize>,
    /// Operations per state (a sine or cosine counted as 20), for the thread count.
    ops: usize,
    threads: Threads,
}

impl Shared {
    /// Prepares `programs` with `engine` (the JIT compiles them into one block of
    /// native code); batches use at most `threads` threads.
    pub fn compile_all(
        engine: Engine,
        programs: &[&Program],
        threads: Threads,
    ) -> Result<Vec<Shared>> {
        let executables = engine.compile_for_batches(programs)?;
        Ok(programs
            .iter()
            .zip(executables)
            .map(|(p, e)| {
                let c = p.op_counts();
                Shared {
                    engine: e.engine(),
                    first: Mutex::new(e.clone()),
                    prototype: e,
                    spare: Mutex::new(Vec::new()),
                    input_lens: p.inputs.iter().map(|i| i.len).collect(),
                    output_lens: p.outputs.iter().map(|o| o.len()).collect(),
                    ops: c.mul + c.add + c.div + c.neg + c.sqrt + c.sign + 20 * c.trig,
                    threads,
                }
            })
            .collect())
    }

    /// One program with `engine`, batches on one thread.
    pub fn compile(engine: Engine, program: &Program) -> Result<Shared> {
        let mut all = Shared::compile_all(engine, &[program], Threads::Fixed(1))?;
        Ok(all.remove(0))
    }

    /// The engine that runs the program (the interpreter where the JIT fell back).
    pub fn engine(&self) -> Engine {
        self.engine
    }

    /// The length of each input array, in parameter order.
    pub fn input_lens(&self) -> &[usize] {
        &self.input_lens
    }

    /// The length of each output array, in parameter order.
    pub fn output_lens(&self) -> &[usize] {
        &self.output_lens
    }

    /// Runs `f` with an executable of its own: the first one if no other caller
    /// holds it, else one from the pool (a copy made when the pool is empty).
    fn with<T>(&self, f: impl FnOnce(&mut Executable) -> T) -> T {
        if let Ok(mut first) = self.first.try_lock() {
            return f(&mut first);
        }
        let taken = self.spare.lock().map(|mut p| p.pop()).unwrap_or(None);
        let mut e = taken.unwrap_or_else(|| self.prototype.clone());
        let result = f(&mut e);
        if let Ok(mut p) = self.spare.lock() {
            p.push(e);
        }
        result
    }

    /// Evaluates one state: `inputs[k]` is input k, `outputs[k]` receives output k.
    pub fn eval(&self, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> Result<()> {
        Ok(self.with(|e| e.eval(inputs, outputs))?)
    }

    /// Evaluates `count` states stored back to back, on as many threads as pay off
    /// (at most the bound it was compiled with), each with an executable of its own.
    pub fn eval_batch(
        &self,
        count: usize,
        inputs: &[&[f64]],
        outputs: &mut [&mut [f64]],
    ) -> Result<()> {
        self.check(count, inputs, outputs)?;
        let threads = self.threads_for(count);
        let layout = Layout {
            inputs: &self.input_lens,
            outputs: &self.output_lens,
        };
        spread(
            count,
            threads,
            layout,
            inputs,
            outputs,
            |_, n, ins, outs| self.eval_on_this_thread(n, ins, outs),
        )
    }

    /// [`Shared::eval_batch`] on the calling thread alone.
    pub fn eval_on_this_thread(
        &self,
        count: usize,
        inputs: &[&[f64]],
        outputs: &mut [&mut [f64]],
    ) -> Result<()> {
        Ok(self.with(|e| e.eval_batch(count, inputs, outputs))?)
    }

    /// The threads a batch of `count` states runs on.
    pub fn threads_for(&self, count: usize) -> usize {
        self.threads.for_batch(count, self.ops)
    }

    /// Checks that each array holds `count` states of its program's length.
    fn check(&self, count: usize, inputs: &[&[f64]], outputs: &[&mut [f64]]) -> Result<()> {
        let holds = |lens: &[usize], got: &mut dyn ExactSizeIterator<Item = usize>| {
            got.len() == lens.len() && got.zip(lens).all(|(g, &n)| Some(g) == n.checked_mul(count))
        };
        if !holds(&self.input_lens, &mut inputs.iter().map(|a| a.len()))
            || !holds(&self.output_lens, &mut outputs.iter().map(|a| a.len()))
        {
            return Err(Error::Codegen(sdem_codegen::Error::Eval(format!(
                "the arrays do not hold {count} states of lengths {:?} (inputs) and {:?} \
                 (outputs)",
                self.input_lens, self.output_lens
            ))));
        }
        Ok(())
    }
}

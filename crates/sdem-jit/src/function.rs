//! Compiled functions: the native code's memory, and calls over arrays and
//! batches of states.

use std::marker::PhantomData;
use std::sync::Arc;
use std::time::{Duration, Instant};

use cranelift_codegen::control::ControlPlane;
use cranelift_codegen::ir::{AbiParam, Signature, UserFuncName};
use cranelift_codegen::isa::TargetIsa;
use cranelift_frontend::FunctionBuilderContext;
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, FuncId, Linkage, Module, ModuleReloc};
use sdem_codegen::Program;

use crate::batch::{parallelism, spread, Layout, Threads};
use crate::emit::{self, Lanes, Pairs, Plan, Pool};
use crate::trig::{self, Libm};
use crate::{isa, sincos, Error, Options, Precision, Real, Result, Timings, Trig};

/// The entry point: the caller's array pointers (inputs, then outputs) and the
/// number of states.
type Entry = unsafe extern "C" fn(*const *mut u8, usize);

/// The native code of one [`crate::compile`] call, freed when its last
/// [`Function`] is dropped.
struct Code {
    module: Option<JITModule>,
    /// The constants the functions read.
    _pools: Vec<(Pool, Pairs)>,
}

// The module is only touched again to free it, when no function can run.
unsafe impl Send for Code {}
unsafe impl Sync for Code {}

impl Drop for Code {
    fn drop(&mut self) {
        if let Some(module) = self.module.take() {
            // SAFETY: every `Function` holds an `Arc<Code>`; this runs after the
            // last one is gone, so no pointer into the code is left.
            unsafe { module.free_memory() };
        }
    }
}

/// One compiled program: call it with arrays shaped as the program's.
#[derive(Clone)]
pub struct Function<T> {
    /// Keeps the code alive.
    _code: Arc<Code>,
    entry: Entry,
    /// The code for two states at a time ([`Options::pairs`]), which evaluates
    /// the pairs of a batch and leaves an odd last state to `entry`.
    pairs: Option<Entry>,
    name: String,
    inputs: Vec<usize>,
    outputs: Vec<usize>,
    /// Operations per state (for the thread count of [`Threads::Auto`]).
    ops: usize,
    /// Bytes of machine code.
    code_size: usize,
    marker: PhantomData<fn(T) -> T>,
}

impl<T> std::fmt::Debug for Function<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Function")
            .field("name", &self.name)
            .field("inputs", &self.inputs)
            .field("outputs", &self.outputs)
            .finish_non_exhaustive()
    }
}

/// Array pointers passed without allocating, up to this many arrays per call.
const INLINE_ARRAYS: usize = 16;

impl<T: Real> Function<T> {
    /// The program's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The lengths of the input arrays, in parameter order.
    pub fn input_lens(&self) -> &[usize] {
        &self.inputs
    }

    /// The lengths (element counts) of the output arrays, in parameter order.
    pub fn output_lens(&self) -> &[usize] {
        &self.outputs
    }

    /// The size of the function's machine code for one state at a time, in
    /// bytes (its constants, read from memory, not included).
    pub fn code_size(&self) -> usize {
        self.code_size
    }

    /// Evaluates one state: `inputs[k]` is input array `k`, `outputs[j]` receives
    /// output array `j` (row-major). Allocates nothing (up to 16 arrays).
    pub fn eval(&self, inputs: &[&[T]], outputs: &mut [&mut [T]]) -> Result<()> {
        self.eval_batch(1, inputs, outputs)
    }

    /// Evaluates `states` states in one call: every array holds `states`
    /// consecutive blocks of its length, state `s` at `s·len`. Compiled with
    /// [`Options::pairs`], it evaluates them two at a time, and an odd last state
    /// by the one-state code; the results are the same bit for bit.
    pub fn eval_batch(
        &self,
        states: usize,
        inputs: &[&[T]],
        outputs: &mut [&mut [T]],
    ) -> Result<()> {
        self.check(states, inputs, outputs)?;
        let total = inputs.len() + outputs.len();
        let mut inline = [std::ptr::null_mut::<u8>(); INLINE_ARRAYS];
        let mut heap = Vec::new();
        let pointers: &mut [*mut u8] = if total <= INLINE_ARRAYS {
            &mut inline[..total]
        } else {
            heap.resize(total, std::ptr::null_mut());
            &mut heap
        };
        let (ins, outs) = pointers.split_at_mut(inputs.len());
        for (p, a) in ins.iter_mut().zip(inputs) {
            *p = a.as_ptr() as *mut u8;
        }
        for (p, a) in outs.iter_mut().zip(outputs.iter_mut()) {
            *p = a.as_mut_ptr().cast();
        }
        // SAFETY: the code reads `states · len` elements of each input array and
        // writes as many of each output array, whose lengths `check` verified; the
        // code lives as long as `self._code`.
        match self.pairs {
            Some(pairs) if states >= 2 => unsafe {
                pairs(pointers.as_ptr(), states);
                if states % 2 == 1 {
                    // The last state: each array from its state `states - 1`.
                    let lens = self.inputs.iter().chain(&self.outputs);
                    for (p, &len) in pointers.iter_mut().zip(lens) {
                        *p = p.add((states - 1) * len * std::mem::size_of::<T>());
                    }
                    (self.entry)(pointers.as_ptr(), 1);
                }
            },
            _ => unsafe { (self.entry)(pointers.as_ptr(), states) },
        }
        Ok(())
    }

    /// [`Function::eval_batch`] spread over threads, which take chunks of
    /// consecutive states in turn ([`crate::batch::spread`]); the result does not
    /// depend on the number of threads.
    pub fn eval_batch_threads(
        &self,
        states: usize,
        inputs: &[&[T]],
        outputs: &mut [&mut [T]],
        threads: Threads,
    ) -> Result<()> {
        self.check(states, inputs, outputs)?;
        let threads = threads.for_batch(states, self.ops);
        let layout = Layout {
            inputs: &self.inputs,
            outputs: &self.outputs,
        };
        spread(
            states,
            threads,
            layout,
            inputs,
            outputs,
            |_, n, ins, outs| self.eval_batch(n, ins, outs),
        )
    }

    fn check(&self, states: usize, inputs: &[&[T]], outputs: &mut [&mut [T]]) -> Result<()> {
        let fits = |got: usize, len: usize| Some(got) == len.checked_mul(states);
        if inputs.len() == self.inputs.len()
            && outputs.len() == self.outputs.len()
            && inputs
                .iter()
                .zip(&self.inputs)
                .all(|(a, &len)| fits(a.len(), len))
            && outputs
                .iter()
                .zip(&self.outputs)
                .all(|(a, &len)| fits(a.len(), len))
        {
            return Ok(());
        }
        self.mismatch(states, inputs, outputs)
    }

    /// The error of a call whose arrays [`Function::check`] refused.
    #[cold]
    fn mismatch(&self, states: usize, inputs: &[&[T]], outputs: &mut [&mut [T]]) -> Result<()> {
        let error = |message: String| Error::Arrays {
            name: self.name.clone(),
            message,
        };
        if inputs.len() != self.inputs.len() || outputs.len() != self.outputs.len() {
            return Err(error(format!(
                "{} input and {} output arrays given, the function takes {} and {}",
                inputs.len(),
                outputs.len(),
                self.inputs.len(),
                self.outputs.len()
            )));
        }
        let given = inputs
            .iter()
            .map(|a| a.len())
            .zip(&self.inputs)
            .chain(outputs.iter().map(|a| a.len()).zip(&self.outputs));
        for (k, (got, &len)) in given.enumerate() {
            if Some(got) != len.checked_mul(states) {
                return Err(error(format!(
                    "array {k} has {got} elements, {states} states of {len} need {}",
                    len.saturating_mul(states)
                )));
            }
        }
        Ok(())
    }
}

/// One function's machine code, compiled on its own, to be placed in the module.
struct Machine {
    pools: (Pool, Pairs),
    bytes: Vec<u8>,
    alignment: u64,
    relocs: Vec<ModuleReloc>,
}

/// Compiles every program into one module (see [`crate::compile`]). The
/// programs are translated and compiled on up to [`Options::threads`](crate::Options::threads) threads,
/// each function on its own, then placed in the module in order: the code does
/// not depend on the number of threads.
pub(crate) fn compile<T: Real>(
    programs: &[&Program],
    options: &Options,
) -> Result<(Vec<Function<T>>, Timings)> {
    let start = Instant::now();
    let native = isa::native()?;
    let plan = Plan {
        precision: T::PRECISION,
        fma: options.fma && native.fma,
        trig: options.trig,
        pointer: native.isa.pointer_type(),
        frontend: native.isa.frontend_config(),
    };
    let pairs = options.pairs && plan.precision == Precision::F64 && plan.trig == Trig::Inline;
    let widest = if pairs { Lanes::Two } else { Lanes::One };
    for p in programs {
        sdem_codegen::ir::verify::verify(p).map_err(|source| Error::Invalid {
            name: p.name.clone(),
            source,
        })?;
        emit::check(p, &plan, widest)?;
    }
    let (mut module, jobs) = skeletons(native, programs, &plan, pairs)?;
    let ids: Vec<(usize, Lanes, FuncId)> = jobs
        .iter()
        .map(|job| (job.program, job.lanes, job.id))
        .collect();
    let prepared = start.elapsed();
    let threads = compile_threads(options.threads, programs);
    let (machines, translate, codegen_time) = machines(jobs, threads, programs, &plan, native);
    let linking = Instant::now();
    let mut pools = Vec::with_capacity(machines.len());
    let mut sizes = vec![0; programs.len()];
    for (&(k, lanes, id), machine) in ids.iter().zip(machines) {
        let machine = machine?;
        pools.push(machine.pools);
        if lanes == Lanes::One {
            sizes[k] = machine.bytes.len();
        }
        module
            .define_function_bytes(id, machine.alignment, &machine.bytes, &machine.relocs)
            .map_err(|e| codegen(&programs[k].name, &e))?;
    }
    module
        .finalize_definitions()
        .map_err(|e| codegen("the module", &e))?;
    let mut entries: Vec<(Option<Entry>, Option<Entry>)> = vec![(None, None); programs.len()];
    for &(k, lanes, id) in &ids {
        let address = module.get_finalized_function(id);
        // SAFETY: the function was defined with the signature `Entry` describes
        // (two pointer-sized integers, the platform's C calling convention).
        let entry = unsafe { std::mem::transmute::<*const u8, Entry>(address) };
        match lanes {
            Lanes::One => entries[k].0 = Some(entry),
            Lanes::Two => entries[k].1 = Some(entry),
        }
    }
    let code = Arc::new(Code {
        module: Some(module),
        _pools: pools,
    });
    let link = linking.elapsed();
    let functions = programs
        .iter()
        .zip(entries)
        .zip(sizes)
        .map(|((p, (entry, pairs)), code_size)| Function {
            _code: code.clone(),
            entry: entry.expect("every program has its one-state code"),
            pairs,
            name: p.name.clone(),
            inputs: p.inputs.iter().map(|a| a.len).collect(),
            outputs: p.outputs.iter().map(|o| o.len()).collect(),
            ops: operations(p),
            code_size,
            marker: PhantomData,
        })
        .collect();
    let timings = Timings {
        prepare: prepared,
        translate,
        codegen: codegen_time,
        link,
        total: start.elapsed(),
    };
    Ok((functions, timings))
}

/// One function to compile: its program's index, the states it evaluates at a
/// time, its id in the module, its skeleton and the maths imports it calls.
struct Job {
    program: usize,
    lanes: Lanes,
    id: FuncId,
    func: cranelift_codegen::ir::Function,
    libm: Libm,
}

/// The module with the maths routines and one anonymous function a program
/// (two with `pairs`: one state at a time, then two) declared in it, and each
/// function's skeleton (signature, imports), in order.
fn skeletons(
    native: &isa::Native,
    programs: &[&Program],
    plan: &Plan,
    pairs: bool,
) -> Result<(JITModule, Vec<Job>)> {
    let mut builder = JITBuilder::with_isa(native.isa.clone(), default_libcall_names());
    for (name, address) in trig::symbols() {
        builder.symbol(name, address);
    }
    let shared_trig = plan.precision == Precision::F64 && plan.trig == crate::Trig::Inline;
    if shared_trig {
        builder.symbol(sincos::symbol(plan.fma), sincos::address(plan.fma)?);
    }
    let mut module = JITModule::new(builder);
    let ty = match plan.precision {
        Precision::F64 => cranelift_codegen::ir::types::F64,
        Precision::F32 => cranelift_codegen::ir::types::F32,
    };
    let call_conv = native.isa.default_call_conv();
    let mut unary = Signature::new(call_conv);
    unary.params.push(AbiParam::new(ty));
    unary.returns.push(AbiParam::new(ty));
    let (sin, cos) = match plan.precision {
        Precision::F64 => (trig::SIN_F64, trig::COS_F64),
        Precision::F32 => (trig::SIN_F32, trig::COS_F32),
    };
    let declare = |module: &mut JITModule, name: &str| {
        module
            .declare_function(name, Linkage::Import, &unary)
            .map_err(|e| codegen(name, &e))
    };
    let (sin, cos) = (declare(&mut module, sin)?, declare(&mut module, cos)?);
    let routine = match shared_trig {
        true => Some(
            module
                .declare_function(
                    sincos::symbol(plan.fma),
                    Linkage::Import,
                    &sincos::signature(native),
                )
                .map_err(|e| codegen("the sin/cos routine", &e))?,
        ),
        false => None,
    };
    let mut entry = Signature::new(call_conv);
    entry.params.push(AbiParam::new(plan.pointer));
    entry.params.push(AbiParam::new(plan.pointer));
    let mut jobs = Vec::with_capacity(programs.len());
    let widths: &[Lanes] = match pairs {
        true => &[Lanes::One, Lanes::Two],
        false => &[Lanes::One],
    };
    let each = programs
        .iter()
        .enumerate()
        .flat_map(|(k, p)| widths.iter().map(move |&lanes| (k, p, lanes)));
    for (k, p, lanes) in each {
        let id = module
            .declare_anonymous_function(&entry)
            .map_err(|e| codegen(&p.name, &e))?;
        let mut func = cranelift_codegen::ir::Function::with_name_signature(
            UserFuncName::user(0, id.as_u32()),
            entry.clone(),
        );
        let libm = Libm {
            sin: module.declare_func_in_func(sin, &mut func),
            cos: module.declare_func_in_func(cos, &mut func),
            sincos: routine.map(|r| module.declare_func_in_func(r, &mut func)),
        };
        jobs.push(Job {
            program: k,
            lanes,
            id,
            func,
            libm,
        });
    }
    Ok((module, jobs))
}

/// Each job's machine code, in the programs' order, made on `threads` threads
/// (the largest programs first, each to the thread with the least work so
/// far), with the time spent translating and generating code, summed over
/// threads.
fn machines(
    jobs: Vec<Job>,
    threads: usize,
    programs: &[&Program],
    plan: &Plan,
    native: &isa::Native,
) -> (Vec<Result<Machine>>, Duration, Duration) {
    let count = jobs.len();
    let mut jobs: Vec<(usize, Job)> = jobs.into_iter().enumerate().collect();
    jobs.sort_by_key(|(_, job)| std::cmp::Reverse(programs[job.program].exprs.len()));
    let mut shares: Vec<Vec<(usize, Job)>> = (0..threads).map(|_| Vec::new()).collect();
    let mut work = vec![0usize; threads];
    for (slot, job) in jobs {
        let t = (0..threads).min_by_key(|&t| work[t]).unwrap_or(0);
        work[t] += programs[job.program].exprs.len();
        shares[t].push((slot, job));
    }
    let run = |share: Vec<(usize, Job)>| {
        let mut fctx = FunctionBuilderContext::new();
        let mut ctx = cranelift_codegen::Context::new();
        share
            .into_iter()
            .map(|(slot, job)| {
                let p = programs[job.program];
                ctx.clear();
                ctx.func = job.func;
                let t = Instant::now();
                let pools =
                    emit::translate(&mut ctx.func, &mut fctx, p, plan, &job.libm, job.lanes);
                let translated = t.elapsed();
                let m = machine(&mut ctx, &*native.isa, job.id, &p.name, pools);
                (slot, m, translated, t.elapsed() - translated)
            })
            .collect::<Vec<_>>()
    };
    let mut shares = shares.into_iter();
    let first = shares.next().unwrap_or_default();
    let done: Vec<(usize, Result<Machine>, Duration, Duration)> = std::thread::scope(|scope| {
        let others: Vec<_> = shares
            .map(|share| scope.spawn(move || run(share)))
            .collect();
        let mut done = run(first);
        for other in others {
            done.extend(other.join().expect("compiling a function does not panic"));
        }
        done
    });
    let (mut translate, mut codegen) = (Duration::ZERO, Duration::ZERO);
    let mut machines: Vec<Option<Result<Machine>>> = (0..count).map(|_| None).collect();
    for (slot, m, t, c) in done {
        machines[slot] = Some(m);
        translate += t;
        codegen += c;
    }
    let machines = machines
        .into_iter()
        .map(|m| m.expect("every program was compiled"))
        .collect();
    (machines, translate, codegen)
}

fn codegen(name: &str, e: &dyn std::fmt::Display) -> Error {
    Error::Codegen {
        name: name.to_string(),
        message: e.to_string(),
    }
}

/// Compiles the function in `ctx` (translated, named `id` in the module) to
/// machine code.
fn machine(
    ctx: &mut cranelift_codegen::Context,
    isa: &dyn TargetIsa,
    id: FuncId,
    name: &str,
    pools: (Pool, Pairs),
) -> Result<Machine> {
    let alignment = ctx
        .compile(isa, &mut ControlPlane::default())
        .map_err(|e| codegen(name, &e.inner))?
        .buffer
        .alignment;
    let code = ctx.compiled_code().expect("the function was just compiled");
    let bytes = code.code_buffer().to_vec();
    let relocs = code
        .buffer
        .relocs()
        .iter()
        .map(|r| ModuleReloc::from_mach_reloc(r, &ctx.func, id))
        .collect();
    let alignment = u64::from(alignment);
    Ok(Machine {
        pools,
        bytes,
        alignment,
        relocs,
    })
}

/// Threads to compile `programs` on: one per program up to the machine's
/// parallelism (or the fixed count), one for small programs.
fn compile_threads(threads: Threads, programs: &[&Program]) -> usize {
    let exprs: usize = programs.iter().map(|p| p.exprs.len()).sum();
    let wanted = match threads {
        Threads::Fixed(t) => t.max(1),
        Threads::Auto if exprs < EXPRS_PER_COMPILE_THREAD => 1,
        Threads::Auto => parallelism(),
    };
    wanted.min(programs.len()).max(1)
}

/// Expressions below which compiling on one thread is quicker than starting more.
const EXPRS_PER_COMPILE_THREAD: usize = 2000;

/// A program's operations per state, a `sin` or `cos` counted as 20.
fn operations(p: &Program) -> usize {
    let c = p.op_counts();
    c.mul + c.add + c.div + c.neg + c.sqrt + c.sign + 20 * c.trig
}

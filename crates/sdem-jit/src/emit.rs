//! The translation of one verified program into a Cranelift function.
//!
//! The function is `fn(arrays: *const *mut u8, states: usize)`: `arrays[k]` is
//! input array `k`, `arrays[inputs + j]` output array `j`, each holding `states`
//! consecutive states (state `s` of an array of length `len` at element
//! `s·len`). Its body is one loop over the states; the loop body evaluates the
//! live expressions in arena order, each once, in registers (spilled by the
//! register allocator as needed), and stores every output element right after its
//! value is computed, as the generated C does. The `sin` and `cos` of the angles
//! that are inputs are computed first, as the C helper computes all of them at
//! the top of its function: in `f64` with inline trig, by one call of the
//! process's shared routine ([`crate::sincos`]), which writes them to the
//! function's stack area.
//!
//! A program is also translated for two states at a time ([`Lanes::Two`], `f64`
//! with inline trig): the same loop over pairs of states, every value an `f64x2`
//! whose lanes are the two states', so each lane's operations are the scalar
//! code's and its values the same bit for bit. An input is read as its two
//! states' elements, an output stored lane by lane, and the shared routine
//! computes the sines and cosines of both states' angles in one call.
//!
//! Constants, inputs and those sines and cosines are read from memory at each
//! use, right before the instruction that uses them, so the x86-64 lowering
//! folds a read used once into its user as a memory operand, as a C compiler
//! does: each distinct constant of a function sits once in its [`Pool`], and
//! none of them holds a register across the body (rebuilt in registers they
//! cost two instructions per use, kept in registers they are spilled and
//! reloaded around the long straight-line bodies anyway, and their long live
//! ranges cost the register allocator most of its time).

use cranelift_codegen::ir::condcodes::{FloatCC, IntCC};
use std::collections::HashMap;

use cranelift_codegen::ir::{
    types, Endianness, FuncRef, Function, InstBuilder, MemFlagsData, StackSlotData, StackSlotKind,
    Type, Value,
};
use cranelift_codegen::isa::TargetFrontendConfig;
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use sdem_codegen::backend::c::writer::{Fma, Fusion};
use sdem_codegen::ir::{Expr, Handle};
use sdem_codegen::Program;

use crate::sincos;
pub(crate) use crate::trig::Lanes;
use crate::trig::{self, Libm};
use crate::{Error, Precision, Result, Trig};

/// How a program is translated.
pub(crate) struct Plan {
    /// `f64` or `f32`.
    pub precision: Precision,
    /// Fused multiply-adds (where the C backend writes its `FMA` macro).
    pub fma: bool,
    /// The inline `sin`/`cos` (`f64` only) or the maths library.
    pub trig: Trig,
    /// The pointer type.
    pub pointer: Type,
    /// What the frontend needs to know of the target.
    pub frontend: TargetFrontendConfig,
}

impl Plan {
    fn ty(&self) -> Type {
        match self.precision {
            Precision::F64 => types::F64,
            Precision::F32 => types::F32,
        }
    }

    fn size(&self) -> usize {
        match self.precision {
            Precision::F64 => 8,
            Precision::F32 => 4,
        }
    }
}

/// Checks what verification does not: constants that overflow `f32`, arrays too
/// long for the generated addressing (of `lanes` states at a time).
pub(crate) fn check(program: &Program, plan: &Plan, lanes: Lanes) -> Result<()> {
    if plan.precision == Precision::F32 {
        let live = program.live();
        for (h, e) in program.exprs.iter() {
            if let (true, Expr::Const(c)) = (live[h.index()], e) {
                if !(*c as f32).is_finite() {
                    return Err(Error::Constant {
                        name: program.name.clone(),
                        value: *c,
                    });
                }
            }
        }
    }
    let arrays = program
        .inputs
        .iter()
        .map(|a| (&a.name, a.len))
        .chain(program.outputs.iter().map(|o| (&o.name, o.len())));
    for (array, len) in arrays {
        if len
            .checked_mul(plan.size() * lanes.count())
            .is_none_or(|b| b > i32::MAX as usize)
        {
            return Err(Error::TooLong {
                name: program.name.clone(),
                array: array.clone(),
                len,
            });
        }
    }
    Ok(())
}

/// Loads and stores of the caller's arrays: aligned, in bounds.
fn trusted() -> MemFlagsData {
    MemFlagsData::trusted()
}

/// The distinct constants of one function, in the function's precision, in
/// memory that lives as long as its code (8-byte aligned).
pub(crate) type Pool = Box<[u64]>;

/// The constants of a function of [`Lanes::Two`], each in both lanes of a
/// vector (16-byte aligned); empty for [`Lanes::One`].
pub(crate) type Pairs = Box<[u128]>;

/// The constants a function reads, each at its offset in the [`Pool`].
pub(crate) struct Constants {
    /// The pool's address (defined in the entry block).
    base: Value,
    /// Offset in bytes by the constant's bits in the function's precision.
    offsets: HashMap<u64, i32>,
    precision: Precision,
    /// Where the pool also holds each `f64` constant in both lanes of a
    /// vector: the address of that part, by the constant's bits.
    pairs: Option<(Value, HashMap<u64, i32>)>,
}

/// The bits of `c` in `precision` (an `f32` in the low half).
fn bits(c: f64, precision: Precision) -> u64 {
    match precision {
        Precision::F64 => c.to_bits(),
        Precision::F32 => u64::from((c as f32).to_bits()),
    }
}

impl Constants {
    /// Lays out `values` (repeats merged, `+0` left out: it is an instruction of
    /// its own) in a pool.
    fn pool(
        values: impl IntoIterator<Item = f64>,
        precision: Precision,
    ) -> (Pool, HashMap<u64, i32>) {
        let mut offsets = HashMap::new();
        let mut bytes: Vec<u8> = Vec::new();
        for c in values {
            let key = bits(c, precision);
            if key == 0 || offsets.contains_key(&key) {
                continue;
            }
            offsets.insert(key, bytes.len() as i32);
            match precision {
                Precision::F64 => bytes.extend_from_slice(&c.to_ne_bytes()),
                Precision::F32 => bytes.extend_from_slice(&(c as f32).to_ne_bytes()),
            }
        }
        let pool: Pool = bytes
            .chunks(8)
            .map(|w| {
                let mut word = [0u8; 8];
                word[..w.len()].copy_from_slice(w);
                u64::from_ne_bytes(word)
            })
            .collect();
        (pool, offsets)
    }

    /// The pool of `values` in `precision` and its reader, the pool's address
    /// defined in the builder's current block.
    pub(crate) fn new(
        b: &mut FunctionBuilder,
        values: impl IntoIterator<Item = f64>,
        precision: Precision,
        pointer: Type,
    ) -> (Pool, Constants) {
        let (pool, offsets) = Constants::pool(values, precision);
        let base = b.ins().iconst(pointer, pool.as_ptr() as i64);
        let constants = Constants {
            base,
            offsets,
            precision,
            pairs: None,
        };
        (pool, constants)
    }

    /// [`Constants::new`] in `f64`, each constant also in both lanes of an
    /// `f64x2` ([`Constants::pair`]), in a second pool (16-byte aligned).
    pub(crate) fn with_pairs(
        b: &mut FunctionBuilder,
        values: &[f64],
        pointer: Type,
    ) -> (Pool, Box<[u128]>, Constants) {
        let (pool, mut constants) =
            Constants::new(b, values.iter().copied(), Precision::F64, pointer);
        let pairs: Box<[u128]> = pool
            .iter()
            .map(|&w| u128::from(w) | (u128::from(w) << 64))
            .collect();
        let offsets = constants
            .offsets
            .iter()
            .map(|(&k, &o)| (k, 2 * o))
            .collect();
        let base = b.ins().iconst(pointer, pairs.as_ptr() as i64);
        constants.pairs = Some((base, offsets));
        (pool, pairs, constants)
    }

    /// The pools and reader of `values` for code of `lanes` ([`Constants::new`],
    /// or [`Constants::with_pairs`] for two lanes).
    fn for_lanes(
        b: &mut FunctionBuilder,
        values: &[f64],
        plan: &Plan,
        lanes: Lanes,
    ) -> (Pool, Pairs, Constants) {
        match lanes {
            Lanes::One => {
                let (pool, constants) =
                    Constants::new(b, values.iter().copied(), plan.precision, plan.pointer);
                (pool, Pairs::default(), constants)
            }
            Lanes::Two => Constants::with_pairs(b, values, plan.pointer),
        }
    }

    /// The `f64` constant `c` in both lanes of an `f64x2`: read from the pool
    /// of pairs where there is one, otherwise the scalar splatted.
    pub(crate) fn pair(&self, b: &mut FunctionBuilder, c: f64) -> Value {
        let read = self.pairs.as_ref().and_then(|(base, offsets)| {
            let &offset = offsets.get(&c.to_bits())?;
            let flags = trusted().with_readonly();
            Some(b.ins().load(types::F64X2, flags, *base, offset))
        });
        match read {
            Some(v) => v,
            None => {
                let v = self.get(b, c);
                b.ins().splat(types::F64X2, v)
            }
        }
    }

    /// The constant `c`, read from the pool where it is used.
    pub(crate) fn get(&self, b: &mut FunctionBuilder, c: f64) -> Value {
        let key = bits(c, self.precision);
        let ty = match self.precision {
            Precision::F64 => types::F64,
            Precision::F32 => types::F32,
        };
        match self.offsets.get(&key) {
            Some(&offset) => b
                .ins()
                .load(ty, trusted().with_readonly(), self.base, offset),
            // Zero (one instruction), or one the pool was not given (built
            // in registers, correct if slower).
            None => match self.precision {
                Precision::F64 => b.ins().f64const(c),
                Precision::F32 => b.ins().f32const(c as f32),
            },
        }
    }
}

/// What the translation reads off a program before emitting it.
struct Scan {
    /// Whether each expression is live.
    live: Vec<bool>,
    /// The live constants in arena order (repeats included), and those of the
    /// inline `sin`/`cos` where the program has any.
    constants: Vec<f64>,
    /// With the inline `sin`/`cos`, the angles that are inputs, each once, in
    /// the order of their first use: their sines and cosines are computed
    /// together at the top of the body.
    batched: Vec<Handle<Expr>>,
    /// Where each expression is stored: (output array, element).
    stores: Vec<Vec<(usize, usize)>>,
    /// Whether each input array is read.
    used: Vec<bool>,
}

impl Scan {
    fn of(program: &Program, inline_trig: bool) -> Scan {
        let live = program.live();
        let n = program.exprs.len();
        let mut constants = Vec::new();
        let mut has_trig = false;
        let mut batched = Vec::new();
        let mut seen = vec![false; n];
        let mut used = vec![false; program.inputs.len()];
        for (h, e) in program.exprs.iter() {
            if !live[h.index()] {
                continue;
            }
            match *e {
                Expr::Const(c) => constants.push(c),
                Expr::Input { array, .. } => used[array as usize] = true,
                Expr::Sin(x) | Expr::Cos(x) => {
                    has_trig = true;
                    let input = matches!(program.exprs[x], Expr::Input { .. });
                    if inline_trig && input && !seen[x.index()] {
                        seen[x.index()] = true;
                        batched.push(x);
                    }
                }
                _ => {}
            }
        }
        if inline_trig && has_trig {
            constants.extend(trig::CONSTANTS);
        }
        let mut stores = vec![Vec::new(); n];
        for (j, out) in program.outputs.iter().enumerate() {
            for (i, v) in out.values.iter().enumerate() {
                stores[v.index()].push((j, i));
            }
        }
        Scan {
            live,
            constants,
            batched,
            stores,
            used,
        }
    }
}

/// What emitting an operation needs besides its operands.
struct Emitter<'a> {
    plan: &'a Plan,
    constants: &'a Constants,
    libm: &'a Libm,
    inline_trig: bool,
    lanes: Lanes,
}

impl Emitter<'_> {
    /// Emits the operation `e` (neither a constant nor an input), as the
    /// multiply-add `fma` where it is fused; `op` reads an operand, `angles` holds
    /// the sines and cosines computed so far (inline trig), by angle.
    fn operation(
        &self,
        b: &mut FunctionBuilder,
        e: Expr,
        fma: Option<Fma>,
        angles: &mut [Option<(Value, Value)>],
        op: &mut dyn FnMut(&mut FunctionBuilder<'_>, Handle<Expr>) -> Value,
    ) -> Value {
        match e {
            Expr::Const(_) | Expr::Input { .. } => {
                unreachable!("constants and inputs are read at their uses")
            }
            Expr::Sin(x) | Expr::Cos(x) => {
                let sine = matches!(e, Expr::Sin(_));
                let xv = op(b, x);
                if !self.inline_trig {
                    let f = if sine { self.libm.sin } else { self.libm.cos };
                    return trig::call(b, f, xv);
                }
                let (s, c) = *angles[x.index()].get_or_insert_with(|| match self.lanes {
                    Lanes::One => trig::sincos(b, self.plan.fma, self.constants, self.libm, xv),
                    Lanes::Two => trig::pair(b, self.plan.fma, self.constants, self.libm, xv),
                });
                if sine {
                    s
                } else {
                    c
                }
            }
            Expr::Sqrt(x) => {
                let x = op(b, x);
                b.ins().sqrt(x)
            }
            Expr::Sign(x) => {
                let x = op(b, x);
                let zero = self.lanes.constant(b, self.constants, 0.0);
                let gt = b.ins().fcmp(FloatCC::GreaterThan, x, zero);
                let lt = b.ins().fcmp(FloatCC::LessThan, x, zero);
                match self.lanes {
                    Lanes::One => {
                        let d = b.ins().isub(gt, lt);
                        let d = b.ins().sextend(types::I32, d);
                        b.ins().fcvt_from_sint(self.plan.ty(), d)
                    }
                    // Lane masks: 1 where greater, −1 where less, +0 otherwise
                    // (zero and NaN), as the scalar conversion gives.
                    Lanes::Two => {
                        // Lane-type changes of vectors name the byte order.
                        let flags = MemFlagsData::new().with_endianness(Endianness::Little);
                        let gt = b.ins().bitcast(types::F64X2, flags, gt);
                        let lt = b.ins().bitcast(types::F64X2, flags, lt);
                        let one = self.constants.pair(b, 1.0);
                        let minus_one = self.constants.pair(b, -1.0);
                        let below = b.ins().bitselect(lt, minus_one, zero);
                        b.ins().bitselect(gt, one, below)
                    }
                }
            }
            Expr::Neg(x) => {
                let x = op(b, x);
                b.ins().fneg(x)
            }
            Expr::Add(x, y) | Expr::Sub(x, y) | Expr::Mul(x, y) | Expr::Div(x, y) => match fma {
                Some(f) => fused(b, f, op),
                None => {
                    let (x, y) = (op(b, x), op(b, y));
                    match e {
                        Expr::Add(..) => b.ins().fadd(x, y),
                        Expr::Sub(..) => b.ins().fsub(x, y),
                        Expr::Mul(..) => b.ins().fmul(x, y),
                        _ => b.ins().fdiv(x, y),
                    }
                }
            },
        }
    }
}

/// Builds the body of `func` (whose signature is set) for `program`, which has
/// passed verification and [`check`], `lanes` states at a time (two only in
/// `f64` with inline trig); `libm` is declared in `func`. Returns the pools of
/// constants the code reads, which must outlive it.
///
/// A function of [`Lanes::Two`] evaluates states in pairs while two are left,
/// so an odd last state is left to the caller, and none of fewer than two.
pub(crate) fn translate(
    func: &mut Function,
    context: &mut FunctionBuilderContext,
    program: &Program,
    plan: &Plan,
    libm: &Libm,
    lanes: Lanes,
) -> (Pool, Pairs) {
    let inline_trig = plan.precision == Precision::F64 && plan.trig == Trig::Inline;
    debug_assert!(
        lanes == Lanes::One || inline_trig,
        "two lanes need inline f64 trig"
    );
    let scan = Scan::of(program, inline_trig);
    let fusion = plan.fma.then(|| Fusion::of(program, &scan.live));

    let mut b = FunctionBuilder::new(func, context);
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    let body = b.create_block();
    b.append_block_param(body, plan.pointer);
    let exit = b.create_block();
    b.switch_to_block(entry);
    let (arrays, states) = (b.block_params(entry)[0], b.block_params(entry)[1]);
    let (pool, pairs, constants) = Constants::for_lanes(&mut b, &scan.constants, plan, lanes);
    // The stack area: the batched angles, each in as many words as lanes (their
    // count rounded up to even), then their sines and cosines.
    let words_of_angles = (lanes.count() * scan.batched.len()).next_multiple_of(2);
    let words = 3 * words_of_angles;
    let stack = (words > 0).then(|| {
        let bytes = (words * plan.size()) as u32;
        // 16-byte aligned: the routine reads and writes pairs as vectors.
        let slot =
            b.create_sized_stack_slot(StackSlotData::new(StackSlotKind::ExplicitSlot, bytes, 4));
        b.ins().stack_addr(plan.pointer, slot, 0)
    });
    let zero = b.ins().iconst(plan.pointer, 0);
    // The loop runs while `lanes` states are left from `state`: `state < limit`.
    let (enough, limit) = match lanes {
        Lanes::One => (states, states),
        Lanes::Two => {
            let two = b
                .ins()
                .icmp_imm_u(IntCC::UnsignedGreaterThanOrEqual, states, 2);
            (two, b.ins().iadd_imm_s(states, -1))
        }
    };
    b.ins().brif(enough, body, &[zero.into()], exit, &[]);

    b.switch_to_block(body);
    let state = b.block_params(body)[0];
    let arrays = Arrays::of(&mut b, program, plan, &scan, arrays, state, lanes);
    let memory = Memory {
        plan,
        constants: &constants,
        arrays: &arrays,
        stack,
        angle: angle_words(program, &scan.batched, words_of_angles, lanes),
        lanes,
    };
    if !scan.batched.is_empty() {
        let routine = libm.sincos.expect("the sin/cos routine is declared");
        memory.sines_and_cosines(&mut b, program, &scan.batched, words_of_angles, routine);
    }
    let emitter = Emitter {
        plan,
        constants: &constants,
        libm,
        inline_trig,
        lanes,
    };
    let mut vals: Vec<Option<Value>> = vec![None; program.exprs.len()];
    // sin and cos of an angle that is not an input, by the angle's handle.
    let mut angles: Vec<Option<(Value, Value)>> = vec![None; program.exprs.len()];
    for (h, e) in program.exprs.iter() {
        let i = h.index();
        if !scan.live[i] {
            continue;
        }
        let v = if memory.holds(program, h) {
            if scan.stores[i].is_empty() {
                continue;
            }
            memory.read(&mut b, program, h)
        } else if fusion.as_ref().is_some_and(|f| f.absorbed[i]) {
            continue;
        } else {
            let fma = fusion.as_ref().and_then(|f| f.fma[i]);
            let v = emitter.operation(&mut b, *e, fma, &mut angles, &mut |b, x| match memory
                .holds(program, x)
            {
                true => memory.read(b, program, x),
                false => vals[x.index()].expect("operands precede their users"),
            });
            vals[i] = Some(v);
            v
        };
        arrays.store(&mut b, v, &scan.stores[i]);
    }
    let next = b.ins().iadd_imm_s(state, lanes.count() as i64);
    let more = b.ins().icmp(IntCC::UnsignedLessThan, next, limit);
    b.ins().brif(more, body, &[next.into()], exit, &[]);

    b.switch_to_block(exit);
    b.ins().return_(&[]);
    b.seal_all_blocks();
    b.finalize(plan.frontend);
    (pool, pairs)
}

/// For each expression, the stack word of its value where it is the `sin` or
/// `cos` of a batched angle (the `k`th at `from` + the routine's
/// [`sincos::sine_word`] or [`sincos::cosine_word`] of its first lane's word,
/// `lanes · k`, where the other lane's value follows).
fn angle_words(
    program: &Program,
    batched: &[Handle<Expr>],
    from: usize,
    lanes: Lanes,
) -> Vec<Option<usize>> {
    let mut at = vec![None; program.exprs.len()];
    for (k, x) in batched.iter().enumerate() {
        at[x.index()] = Some(lanes.count() * k);
    }
    program
        .exprs
        .iter()
        .map(|(_, e)| match *e {
            Expr::Sin(x) => at[x.index()].map(|w| from + sincos::sine_word(w)),
            Expr::Cos(x) => at[x.index()].map(|w| from + sincos::cosine_word(w)),
            _ => None,
        })
        .collect()
}

/// The start of the current state in each array the body reads or writes.
struct Arrays {
    /// By input array: its start, and its length (the offset of the next state).
    inputs: Vec<Option<(Value, i64)>>,
    /// By output array, as `inputs`.
    outputs: Vec<Option<(Value, i64)>>,
    /// The element size in bytes.
    size: i64,
    ty: Type,
    lanes: Lanes,
}

impl Arrays {
    fn of(
        b: &mut FunctionBuilder,
        program: &Program,
        plan: &Plan,
        scan: &Scan,
        arrays: Value,
        state: Value,
        lanes: Lanes,
    ) -> Arrays {
        let size = plan.size() as i64;
        // The start of state `state` in array `k` of `len` elements.
        let mut base = |k: usize, len: usize| {
            let p = b
                .ins()
                .load(plan.pointer, trusted(), arrays, (k * 8) as i32);
            let offset = b.ins().imul_imm_s(state, len as i64 * size);
            (b.ins().iadd(p, offset), len as i64)
        };
        let inputs = program
            .inputs
            .iter()
            .enumerate()
            .map(|(k, a)| scan.used[k].then(|| base(k, a.len)))
            .collect();
        let outputs = program
            .outputs
            .iter()
            .enumerate()
            .map(|(j, o)| (!o.is_empty()).then(|| base(program.inputs.len() + j, o.len())))
            .collect();
        Arrays {
            inputs,
            outputs,
            size,
            ty: plan.ty(),
            lanes,
        }
    }

    /// The byte offset of element `index` of the state `lane` after the
    /// current one, in an array of `len` elements.
    fn offset(&self, len: i64, lane: u8, index: i64) -> i32 {
        ((i64::from(lane) * len + index) * self.size) as i32
    }

    /// Stores `v` at each of the output elements `at` (output array, element),
    /// each lane in its state's array.
    fn store(&self, b: &mut FunctionBuilder, v: Value, at: &[(usize, usize)]) {
        for &(j, i) in at {
            let (p, len) = self.outputs[j].expect("a non-empty output has a base");
            match self.lanes {
                Lanes::One => {
                    b.ins()
                        .store(trusted(), v, p, self.offset(len, 0, i as i64));
                }
                Lanes::Two => {
                    for lane in 0..2u8 {
                        let x = b.ins().extractlane(v, lane);
                        b.ins()
                            .store(trusted(), x, p, self.offset(len, lane, i as i64));
                    }
                }
            }
        }
    }

    /// An input element, read where it is used: each lane from its state.
    fn input(&self, b: &mut FunctionBuilder, array: u32, index: u32) -> Value {
        let (p, len) = self.inputs[array as usize].expect("a read array has a base");
        let flags = trusted().with_readonly();
        let lane = |b: &mut FunctionBuilder, lane: u8| {
            let offset = self.offset(len, lane, i64::from(index));
            b.ins().load(self.ty, flags, p, offset)
        };
        match self.lanes {
            Lanes::One => lane(b, 0),
            Lanes::Two => {
                let (first, second) = (lane(b, 0), lane(b, 1));
                let v = b.ins().scalar_to_vector(types::F64X2, first);
                b.ins().insertlane(v, second, 1)
            }
        }
    }
}

/// The values the body reads from memory at each use instead of keeping them
/// in registers: constants (the pool), inputs, and the sines and cosines of
/// the batched angles (which the shared routine writes to the stack).
struct Memory<'a> {
    plan: &'a Plan,
    constants: &'a Constants,
    arrays: &'a Arrays,
    /// The stack area's address.
    stack: Option<Value>,
    /// By expression, the word of a batched angle's sine or cosine.
    angle: Vec<Option<usize>>,
    lanes: Lanes,
}

impl Memory<'_> {
    /// Whether `h` is read from memory at every use (it is never computed in
    /// the loop body): a constant, an input, a batched angle's sine or cosine.
    fn holds(&self, program: &Program, h: Handle<Expr>) -> bool {
        matches!(program.exprs[h], Expr::Const(_) | Expr::Input { .. })
            || self.angle[h.index()].is_some()
    }

    /// Reads `h`, which [`Memory::holds`].
    fn read(&self, b: &mut FunctionBuilder, program: &Program, h: Handle<Expr>) -> Value {
        match program.exprs[h] {
            Expr::Const(c) => self.lanes.constant(b, self.constants, c),
            Expr::Input { array, index } => self.arrays.input(b, array, index),
            _ => {
                let word = self.angle[h.index()].expect("only values kept in memory are read");
                let base = self.stack.expect("a stack area for the words");
                let offset = (word * self.plan.size()) as i32;
                let ty = match self.lanes {
                    Lanes::One => self.plan.ty(),
                    Lanes::Two => types::F64X2,
                };
                b.ins().load(ty, trusted(), base, offset)
            }
        }
    }

    /// Calls the shared `routine` on the `batched` angles, written to the stack
    /// words `0..words` (each in as many words as lanes, an odd count padded
    /// with zero), which leaves their sines and cosines in the words after them.
    fn sines_and_cosines(
        &self,
        b: &mut FunctionBuilder,
        program: &Program,
        batched: &[Handle<Expr>],
        words: usize,
        routine: FuncRef,
    ) {
        for (k, &x) in batched.iter().enumerate() {
            let v = self.read(b, program, x);
            self.store_word(b, v, self.lanes.count() * k);
        }
        let angles = self.lanes.count() * batched.len();
        if angles < words {
            let pad = b.ins().f64const(0.0);
            self.store_word(b, pad, angles);
        }
        let area = self.stack.expect("a stack area for the angles");
        let into = b.ins().iadd_imm_s(area, (words * self.plan.size()) as i64);
        let n = b.ins().iconst(self.plan.pointer, angles as i64);
        b.ins().call(routine, &[area, n, into]);
    }

    /// Stores `v` in the stack word `word` (and the next, for a vector).
    fn store_word(&self, b: &mut FunctionBuilder, v: Value, word: usize) {
        let base = self.stack.expect("a stack area for the words");
        let offset = (word * self.plan.size()) as i32;
        b.ins().store(trusted(), v, base, offset);
    }
}

/// `±x·y ± z` for a fused sum or difference, as one multiply-add.
fn fused(
    b: &mut FunctionBuilder,
    f: Fma,
    op: &mut dyn FnMut(&mut FunctionBuilder<'_>, Handle<Expr>) -> Value,
) -> Value {
    let mut signed = |b: &mut FunctionBuilder, h: Handle<Expr>, negate: bool| {
        let v = op(b, h);
        if negate {
            b.ins().fneg(v)
        } else {
            v
        }
    };
    let x = signed(b, f.x, f.negate_product);
    let y = signed(b, f.y, false);
    let z = signed(b, f.z, f.negate_addend);
    b.ins().fma(x, y, z)
}

//! The translation of one verified program into a Cranelift function.
//!
//! The function is `fn(arrays: *const *mut u8, states: usize)`: `arrays[k]` is
//! input array `k`, `arrays[inputs + j]` output array `j`, each holding `states`
//! consecutive states (state `s` of an array of length `len` at element
//! `s·len`). Its body is one loop over the states; the loop body evaluates the
//! live expressions in arena order, each once, in registers (spilled by the
//! register allocator as needed), and stores every output element right after its
//! value is computed, as the generated C does. Constants are materialised at each
//! use; inputs are loaded once, where the arena reads them.

use cranelift_codegen::ir::condcodes::{FloatCC, IntCC};
use cranelift_codegen::ir::{types, Function, InstBuilder, MemFlagsData, Type, Value};
use cranelift_codegen::isa::TargetFrontendConfig;
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use sdem_codegen::backend::c::writer::{Fma, Fusion};
use sdem_codegen::ir::{Expr, Handle};
use sdem_codegen::Program;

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
/// long for the generated addressing.
pub(crate) fn check(program: &Program, plan: &Plan) -> Result<()> {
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
            .checked_mul(plan.size())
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

/// Builds the body of `func` (whose signature is set) for `program`, which has
/// passed verification and [`check`]; `libm` is declared in `func`.
pub(crate) fn translate(
    func: &mut Function,
    context: &mut FunctionBuilderContext,
    program: &Program,
    plan: &Plan,
    libm: &Libm,
) {
    let ty = plan.ty();
    let size = plan.size() as i64;
    let live = program.live();
    let n = program.exprs.len();
    let fusion = plan.fma.then(|| Fusion::of(program, &live));
    let mut stores: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (j, out) in program.outputs.iter().enumerate() {
        for (i, v) in out.values.iter().enumerate() {
            stores[v.index()].push((j, i));
        }
    }
    let mut used = vec![false; program.inputs.len()];
    for (h, e) in program.exprs.iter() {
        if let (true, Expr::Input { array, .. }) = (live[h.index()], e) {
            used[*array as usize] = true;
        }
    }

    let mut b = FunctionBuilder::new(func, context);
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    let body = b.create_block();
    b.append_block_param(body, plan.pointer);
    let exit = b.create_block();
    b.switch_to_block(entry);
    let (arrays, states) = (b.block_params(entry)[0], b.block_params(entry)[1]);
    let zero = b.ins().iconst(plan.pointer, 0);
    b.ins().brif(states, body, &[zero.into()], exit, &[]);

    b.switch_to_block(body);
    let state = b.block_params(body)[0];
    // The start of state `state` in array `k` of `len` elements.
    let base = |b: &mut FunctionBuilder, k: usize, len: usize| {
        let p = b
            .ins()
            .load(plan.pointer, trusted(), arrays, (k * 8) as i32);
        let offset = b.ins().imul_imm_s(state, len as i64 * size);
        b.ins().iadd(p, offset)
    };
    let inputs: Vec<Option<Value>> = program
        .inputs
        .iter()
        .enumerate()
        .map(|(k, a)| used[k].then(|| base(&mut b, k, a.len)))
        .collect();
    let outputs: Vec<Option<Value>> = program
        .outputs
        .iter()
        .enumerate()
        .map(|(j, o)| (!o.is_empty()).then(|| base(&mut b, program.inputs.len() + j, o.len())))
        .collect();
    let store = |b: &mut FunctionBuilder, v: Value, at: &[(usize, usize)]| {
        for &(j, i) in at {
            let p = outputs[j].expect("a non-empty output has a base");
            b.ins().store(trusted(), v, p, (i as i64 * size) as i32);
        }
    };

    let mut vals: Vec<Option<Value>> = vec![None; n];
    // sin and cos of an angle, by the angle's handle (inline f64 trig).
    let mut angles: Vec<Option<(Value, Value)>> = vec![None; n];
    let constant = |b: &mut FunctionBuilder, c: f64| match plan.precision {
        Precision::F64 => b.ins().f64const(c),
        Precision::F32 => b.ins().f32const(c as f32),
    };
    for (h, e) in program.exprs.iter() {
        let i = h.index();
        if !live[i] {
            continue;
        }
        if let Expr::Const(c) = e {
            if !stores[i].is_empty() {
                let v = constant(&mut b, *c);
                store(&mut b, v, &stores[i]);
            }
            continue;
        }
        if fusion.as_ref().is_some_and(|f| f.absorbed[i]) {
            continue;
        }
        let op = |b: &mut FunctionBuilder, vals: &[Option<Value>], x: Handle<Expr>| match program
            .exprs[x]
        {
            Expr::Const(c) => constant(b, c),
            _ => vals[x.index()].expect("operands precede their users"),
        };
        let v = match *e {
            Expr::Const(_) => unreachable!("constants are materialised at their uses"),
            Expr::Input { array, index } => {
                let p = inputs[array as usize].expect("a read array has a base");
                b.ins().load(
                    ty,
                    trusted().with_readonly(),
                    p,
                    (index as i64 * size) as i32,
                )
            }
            Expr::Sin(x) | Expr::Cos(x) => {
                let sine = matches!(e, Expr::Sin(_));
                let xv = op(&mut b, &vals, x);
                if plan.precision == Precision::F64 && plan.trig == Trig::Inline {
                    let (s, c) = match angles[x.index()] {
                        Some(sc) => sc,
                        None => {
                            let sc = trig::sincos(&mut b, plan.fma, libm, xv);
                            angles[x.index()] = Some(sc);
                            sc
                        }
                    };
                    if sine {
                        s
                    } else {
                        c
                    }
                } else {
                    trig::call(&mut b, if sine { libm.sin } else { libm.cos }, xv)
                }
            }
            Expr::Sqrt(x) => {
                let x = op(&mut b, &vals, x);
                b.ins().sqrt(x)
            }
            Expr::Sign(x) => {
                let x = op(&mut b, &vals, x);
                let zero = constant(&mut b, 0.0);
                let gt = b.ins().fcmp(FloatCC::GreaterThan, x, zero);
                let lt = b.ins().fcmp(FloatCC::LessThan, x, zero);
                let d = b.ins().isub(gt, lt);
                let d = b.ins().sextend(types::I32, d);
                b.ins().fcvt_from_sint(ty, d)
            }
            Expr::Neg(x) => {
                let x = op(&mut b, &vals, x);
                b.ins().fneg(x)
            }
            Expr::Add(x, y) | Expr::Sub(x, y) | Expr::Mul(x, y) | Expr::Div(x, y) => {
                match fusion.as_ref().and_then(|f| f.fma[i]) {
                    Some(f) => fused(&mut b, f, |b, h| op(b, &vals, h)),
                    None => {
                        let (x, y) = (op(&mut b, &vals, x), op(&mut b, &vals, y));
                        match e {
                            Expr::Add(..) => b.ins().fadd(x, y),
                            Expr::Sub(..) => b.ins().fsub(x, y),
                            Expr::Mul(..) => b.ins().fmul(x, y),
                            _ => b.ins().fdiv(x, y),
                        }
                    }
                }
            }
        };
        store(&mut b, v, &stores[i]);
        vals[i] = Some(v);
    }
    let next = b.ins().iadd_imm_s(state, 1);
    let more = b.ins().icmp(IntCC::UnsignedLessThan, next, states);
    b.ins().brif(more, body, &[next.into()], exit, &[]);

    b.switch_to_block(exit);
    b.ins().return_(&[]);
    b.seal_all_blocks();
    b.finalize(plan.frontend);
}

/// `±x·y ± z` for a fused sum or difference, as one multiply-add.
fn fused(
    b: &mut FunctionBuilder,
    f: Fma,
    mut op: impl FnMut(&mut FunctionBuilder, Handle<Expr>) -> Value,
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

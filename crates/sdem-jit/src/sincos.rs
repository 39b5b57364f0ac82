//! The batched `sin`/`cos` routine that every `f64` function with inline trig
//! calls at the top of its body: compiled once per process (for each of
//! fused and unfused multiply-adds) instead of into every function, where it
//! cost each compilation more than a millisecond of register allocation.
//!
//! `fn(x: *const f64, n: usize, out: *mut f64)`: the angles two at a time by
//! [`trig::pair`] (so the values are those of the generated C's helper), the
//! pair `p` (angles `2p`, `2p + 1`) written as `out[4p..4p + 2]` = their sines
//! and `out[4p + 2..4p + 4]` = their cosines ([`sine_word`], [`cosine_word`]).
//! `x` holds `n` rounded up to even angles (an odd count is padded with any
//! finite value) and `out` twice as many values, both 16-byte aligned.

use std::sync::OnceLock;

use cranelift_codegen::control::ControlPlane;
use cranelift_codegen::ir::condcodes::IntCC;
use cranelift_codegen::ir::{types, AbiParam, InstBuilder, MemFlagsData, Signature, UserFuncName};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, Linkage, Module};

use crate::emit::Constants;
use crate::trig::{self, Libm};
use crate::{isa, Error, Result};

/// The routine's symbol in the modules that call it.
pub(crate) fn symbol(fma: bool) -> &'static str {
    match fma {
        true => "sdem_jit_sincos_fma",
        false => "sdem_jit_sincos",
    }
}

/// The routine's signature: two pointers and a count.
pub(crate) fn signature(native: &isa::Native) -> Signature {
    let pointer = native.isa.pointer_type();
    let mut s = Signature::new(native.isa.default_call_conv());
    for _ in 0..3 {
        s.params.push(AbiParam::new(pointer));
    }
    s
}

/// Where the routine writes the sine of angle `k`.
pub(crate) fn sine_word(k: usize) -> usize {
    4 * (k / 2) + k % 2
}

/// Where the routine writes the cosine of angle `k`.
pub(crate) fn cosine_word(k: usize) -> usize {
    sine_word(k) + 2
}

/// The address of the routine for `fma`, compiled on first use.
pub(crate) fn address(fma: bool) -> Result<*const u8> {
    static ROUTINES: [OnceLock<std::result::Result<usize, String>>; 2] =
        [OnceLock::new(), OnceLock::new()];
    ROUTINES[usize::from(fma)]
        .get_or_init(|| build(fma).map_err(|e| e.to_string()))
        .as_ref()
        .map(|&a| a as *const u8)
        .map_err(|m| Error::Unsupported(m.clone()))
}

fn codegen(e: &dyn std::fmt::Display) -> Error {
    Error::Codegen {
        name: "the sin/cos routine".into(),
        message: e.to_string(),
    }
}

/// Compiles the routine into a module of its own that lives as long as the
/// process (its code and constants are never freed).
fn build(fma: bool) -> Result<usize> {
    let native = isa::native()?;
    let mut builder = JITBuilder::with_isa(native.isa.clone(), default_libcall_names());
    for (name, address) in trig::symbols() {
        builder.symbol(name, address);
    }
    let mut module = JITModule::new(builder);
    let mut unary = Signature::new(native.isa.default_call_conv());
    unary.params.push(AbiParam::new(types::F64));
    unary.returns.push(AbiParam::new(types::F64));
    let sin = module
        .declare_function(trig::SIN_F64, Linkage::Import, &unary)
        .map_err(|e| codegen(&e))?;
    let cos = module
        .declare_function(trig::COS_F64, Linkage::Import, &unary)
        .map_err(|e| codegen(&e))?;
    let id = module
        .declare_anonymous_function(&signature(native))
        .map_err(|e| codegen(&e))?;
    let mut ctx = module.make_context();
    ctx.func.signature = signature(native);
    ctx.func.name = UserFuncName::user(0, id.as_u32());
    let libm = Libm {
        sin: module.declare_func_in_func(sin, &mut ctx.func),
        cos: module.declare_func_in_func(cos, &mut ctx.func),
        sincos: None,
    };
    let (pool, pairs) = body(&mut ctx.func, fma, native, &libm);
    ctx.compile(&*native.isa, &mut ControlPlane::default())
        .map_err(|e| codegen(&e.inner))?;
    module
        .define_function(id, &mut ctx)
        .map_err(|e| codegen(&e))?;
    module.finalize_definitions().map_err(|e| codegen(&e))?;
    let address = module.get_finalized_function(id) as usize;
    // The routine is the process's: its code and constants stay.
    std::mem::forget(module);
    Box::leak(pool);
    Box::leak(pairs);
    Ok(address)
}

/// The loop over pairs of angles; returns the constants it reads, as scalars
/// and as pairs.
fn body(
    func: &mut cranelift_codegen::ir::Function,
    fma: bool,
    native: &isa::Native,
    libm: &Libm,
) -> (crate::emit::Pool, Box<[u128]>) {
    let pointer = native.isa.pointer_type();
    let mut context = FunctionBuilderContext::new();
    let mut b = FunctionBuilder::new(func, &mut context);
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    let pair = b.create_block();
    b.append_block_param(pair, pointer);
    let exit = b.create_block();
    b.switch_to_block(entry);
    let [x, n, out] = [0, 1, 2].map(|k| b.block_params(entry)[k]);
    let (pool, pairs, constants) = Constants::with_pairs(&mut b, &trig::CONSTANTS, pointer);
    let zero = b.ins().iconst(pointer, 0);
    b.ins().brif(n, pair, &[zero.into()], exit, &[]);

    // Pair `i / 2`: angles i and i + 1, 16-byte aligned in the caller's area.
    b.switch_to_block(pair);
    let i = b.block_params(pair)[0];
    let flags = MemFlagsData::trusted();
    let offset = b.ins().imul_imm_s(i, 8);
    let from = b.ins().iadd(x, offset);
    let angles = b.ins().load(types::F64X2, flags, from, 0);
    let (s, c) = trig::pair(&mut b, fma, &constants, libm, angles);
    let offset = b.ins().imul_imm_s(i, 16);
    let to = b.ins().iadd(out, offset);
    b.ins().store(flags, s, to, 0);
    b.ins().store(flags, c, to, 16);
    let i2 = b.ins().iadd_imm_s(i, 2);
    let more = b.ins().icmp(IntCC::UnsignedLessThan, i2, n);
    b.ins().brif(more, pair, &[i2.into()], exit, &[]);

    b.switch_to_block(exit);
    b.ins().return_(&[]);
    b.seal_all_blocks();
    b.finalize(native.isa.frontend_config());
    (pool, pairs)
}

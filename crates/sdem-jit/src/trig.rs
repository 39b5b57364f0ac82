//! `sin` and `cos` in generated code.
//!
//! In `f64` with [`crate::Trig::Inline`], [`sincos`] emits, for one angle, the
//! operations of the C backend's batched helper
//! ([`sdem_codegen::backend::trig`]) in the same order with the same
//! multiply-adds, so its results are those of the generated C bit for bit: the
//! reduction by `k = round(x·2/π)` with π/2 in three parts, the Taylor
//! polynomials of `sin` and `cos` by Estrin's scheme, and the quadrant chosen by
//! bit operations. Angles with `|x| > LIMIT`, NaN and ±∞ branch to the maths
//! library. [`pair`] computes two angles in the lanes of an `f64` vector, lane
//! for lane the same operations (so the same values), with one branch to the
//! maths library for both; the shared routine ([`crate::sincos`]) runs it on
//! the angles that are a function's inputs. Otherwise (`f32`,
//! [`crate::Trig::Libm`]) every `sin` and `cos` is a call of the maths library,
//! which [`Libm`] names.
//!
//! One deviation from the helper's text, exact: the helper reads `k` from the
//! low bits of `y = x·2/π + ROUND`; here `k = y − ROUND`, the same integer
//! (`y` is `ROUND + k` exactly for `|k| < 2³⁰`) without leaving the float unit.

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{types, Endianness, FuncRef, InstBuilder, MemFlagsData, Type, Value};
use cranelift_frontend::FunctionBuilder;
use sdem_codegen::backend::trig::{COS, LIMIT, PIO2_1, PIO2_2, PIO2_3, ROUND, SIN, TWO_OVER_PI};

use crate::emit::Constants;

/// The maths-library functions of one precision, declared in the function being built.
pub(crate) struct Libm {
    /// `sin`.
    pub sin: FuncRef,
    /// `cos`.
    pub cos: FuncRef,
    /// The shared batched routine ([`crate::sincos`]), in `f64` functions with
    /// inline trig.
    pub sincos: Option<FuncRef>,
}

extern "C" fn sin_f64(x: f64) -> f64 {
    x.sin()
}

extern "C" fn cos_f64(x: f64) -> f64 {
    x.cos()
}

extern "C" fn sin_f32(x: f32) -> f32 {
    x.sin()
}

extern "C" fn cos_f32(x: f32) -> f32 {
    x.cos()
}

/// The symbol of `sin` in `f64`, as generated code imports it.
pub(crate) const SIN_F64: &str = "sdem_jit_sin";
/// The symbol of `cos` in `f64`.
pub(crate) const COS_F64: &str = "sdem_jit_cos";
/// The symbol of `sin` in `f32`.
pub(crate) const SIN_F32: &str = "sdem_jit_sinf";
/// The symbol of `cos` in `f32`.
pub(crate) const COS_F32: &str = "sdem_jit_cosf";

/// Every maths symbol with its address, for the JIT's symbol table.
pub(crate) fn symbols() -> [(&'static str, *const u8); 4] {
    [
        (SIN_F64, sin_f64 as extern "C" fn(f64) -> f64 as *const u8),
        (COS_F64, cos_f64 as extern "C" fn(f64) -> f64 as *const u8),
        (SIN_F32, sin_f32 as extern "C" fn(f32) -> f32 as *const u8),
        (COS_F32, cos_f32 as extern "C" fn(f32) -> f32 as *const u8),
    ]
}

/// Every constant [`sincos`] reads.
pub(crate) const CONSTANTS: [f64; 23] = [
    TWO_OVER_PI,
    ROUND,
    PIO2_1,
    PIO2_2,
    PIO2_3,
    SIN[0],
    SIN[1],
    SIN[2],
    SIN[3],
    SIN[4],
    SIN[5],
    SIN[6],
    SIN[7],
    COS[0],
    COS[1],
    COS[2],
    COS[3],
    COS[4],
    COS[5],
    COS[6],
    0.5,
    1.0,
    LIMIT,
];

/// `a·b + c`: fused, or a product and a sum.
fn madd(b: &mut FunctionBuilder, fma: bool, x: Value, y: Value, z: Value) -> Value {
    if fma {
        b.ins().fma(x, y, z)
    } else {
        let p = b.ins().fmul(x, y);
        b.ins().fadd(z, p)
    }
}

/// Emits `(sin x, cos x)` for an `f64` angle, as the C helper computes them;
/// leaves the builder in a new block after the maths-library branch.
pub(crate) fn sincos(
    b: &mut FunctionBuilder,
    fma: bool,
    constants: &Constants,
    libm: &Libm,
    x: Value,
) -> (Value, Value) {
    let (s, c) = kernel(b, fma, constants, Lanes::One, x);
    // |x| > LIMIT, NaN, ±∞: the maths library.
    let ax = b.ins().fabs(x);
    let limit = constants.get(b, LIMIT);
    let outside = b.ins().fcmp(FloatCC::UnorderedOrGreaterThan, ax, limit);
    let slow = b.create_block();
    let done = b.create_block();
    b.append_block_param(done, types::F64);
    b.append_block_param(done, types::F64);
    b.set_cold_block(slow);
    b.ins()
        .brif(outside, slow, &[], done, &[s.into(), c.into()]);
    b.switch_to_block(slow);
    let s = call(b, libm.sin, x);
    let c = call(b, libm.cos, x);
    b.ins().jump(done, &[s.into(), c.into()]);
    b.switch_to_block(done);
    let params = b.block_params(done);
    (params[0], params[1])
}

/// Emits `(sin x, cos x)` for the two `f64` angles in the lanes of the `f64x2`
/// `x`, as two `f64x2`: lane for lane the operations of [`sincos`], so the same
/// values. A cold branch goes to the maths library when either angle is beyond
/// `LIMIT`, NaN or ±∞; there the library's values replace those of such
/// angles. Leaves the builder in a new block after that branch.
pub(crate) fn pair(
    b: &mut FunctionBuilder,
    fma: bool,
    constants: &Constants,
    libm: &Libm,
    x: Value,
) -> (Value, Value) {
    let (s, c) = kernel(b, fma, constants, Lanes::Two, x);
    let ax = b.ins().fabs(x);
    let limit = Lanes::Two.constant(b, constants, LIMIT);
    let outside = b.ins().fcmp(FloatCC::UnorderedOrGreaterThan, ax, limit);
    let any = b.ins().vany_true(outside);
    let slow = b.create_block();
    let done = b.create_block();
    b.append_block_param(done, types::F64X2);
    b.append_block_param(done, types::F64X2);
    b.set_cold_block(slow);
    b.ins().brif(any, slow, &[], done, &[s.into(), c.into()]);
    b.switch_to_block(slow);
    let limit = constants.get(b, LIMIT);
    let (mut fixed_s, mut fixed_c) = (s, c);
    for lane in 0..2u8 {
        let xl = b.ins().extractlane(x, lane);
        let axl = b.ins().fabs(xl);
        let out = b.ins().fcmp(FloatCC::UnorderedOrGreaterThan, axl, limit);
        let (sl, cl) = (call(b, libm.sin, xl), call(b, libm.cos, xl));
        let (si, ci) = (b.ins().extractlane(s, lane), b.ins().extractlane(c, lane));
        let sl = b.ins().select(out, sl, si);
        let cl = b.ins().select(out, cl, ci);
        fixed_s = b.ins().insertlane(fixed_s, sl, lane);
        fixed_c = b.ins().insertlane(fixed_c, cl, lane);
    }
    b.ins().jump(done, &[fixed_s.into(), fixed_c.into()]);
    b.switch_to_block(done);
    let params = b.block_params(done);
    (params[0], params[1])
}

/// Scalars, or vectors of two `f64` lanes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Lanes {
    /// One value per register.
    One,
    /// Two `f64` values per register, in the lanes of an `f64x2`.
    Two,
}

impl Lanes {
    /// The values per register.
    pub(crate) fn count(self) -> usize {
        match self {
            Lanes::One => 1,
            Lanes::Two => 2,
        }
    }

    /// The float constant `c` in every lane.
    pub(crate) fn constant(self, b: &mut FunctionBuilder, constants: &Constants, c: f64) -> Value {
        match self {
            Lanes::One => constants.get(b, c),
            Lanes::Two => constants.pair(b, c),
        }
    }

    /// The integer `k` in every (64-bit) lane.
    fn int(self, b: &mut FunctionBuilder, k: i64) -> Value {
        let v = b.ins().iconst(types::I64, k);
        match self {
            Lanes::One => v,
            Lanes::Two => b.ins().splat(types::I64X2, v),
        }
    }

    /// The integer type of the same lanes.
    fn int_type(self) -> Type {
        match self {
            Lanes::One => types::I64,
            Lanes::Two => types::I64X2,
        }
    }

    /// The float type.
    fn float_type(self) -> Type {
        match self {
            Lanes::One => types::F64,
            Lanes::Two => types::F64X2,
        }
    }
}

/// `(sin x, cos x)` of every lane of `x` by the C helper's operations, valid for
/// `|x| <= LIMIT` (the caller handles the others).
fn kernel(
    b: &mut FunctionBuilder,
    fma: bool,
    constants: &Constants,
    lanes: Lanes,
    x: Value,
) -> (Value, Value) {
    let f = |b: &mut FunctionBuilder, c: f64| lanes.constant(b, constants, c);
    // k = round(x·2/π), r = x − k·π/2 = h + l.
    let (two_over_pi, round) = (f(b, TWO_OVER_PI), f(b, ROUND));
    let y = madd(b, fma, x, two_over_pi, round);
    let k = b.ins().fsub(y, round);
    let mk = b.ins().fneg(k);
    let p1 = f(b, PIO2_1);
    let t = madd(b, fma, mk, p1, x);
    let p2 = f(b, PIO2_2);
    let a = b.ins().fmul(k, p2);
    let h = b.ins().fsub(t, a);
    let e = b.ins().fsub(h, t);
    let he = b.ins().fsub(h, e);
    let the = b.ins().fsub(t, he);
    let ma = b.ins().fneg(a);
    let mae = b.ins().fsub(ma, e);
    let low = b.ins().fadd(the, mae);
    let p3 = f(b, PIO2_3);
    let l = madd(b, fma, mk, p3, low);
    let z = b.ins().fmul(h, h);
    let z2 = b.ins().fmul(z, z);
    let z4 = b.ins().fmul(z2, z2);
    // Pairs c[i] + z·c[i+1] of a coefficient list.
    let pair = |b: &mut FunctionBuilder, c: &[f64], i: usize| {
        let (hi, lo) = (f(b, c[i + 1]), f(b, c[i]));
        madd(b, fma, z, hi, lo)
    };
    let (s0, s1, s2, s3) = (
        pair(b, &SIN, 0),
        pair(b, &SIN, 2),
        pair(b, &SIN, 4),
        pair(b, &SIN, 6),
    );
    let hi = madd(b, fma, z2, s3, s2);
    let lo = madd(b, fma, z2, s1, s0);
    let ps = madd(b, fma, z4, hi, lo);
    let hz3 = b.ins().fmul(h, z);
    let tail = madd(b, fma, hz3, ps, l);
    let ps = b.ins().fadd(h, tail);
    let (c0, c1, c2) = (pair(b, &COS, 0), pair(b, &COS, 2), pair(b, &COS, 4));
    let c6 = f(b, COS[6]);
    let hi = madd(b, fma, z2, c6, c2);
    let lo = madd(b, fma, z2, c1, c0);
    let pc = madd(b, fma, z4, hi, lo);
    let half = f(b, 0.5);
    let hz = b.ins().fmul(half, z);
    let one = f(b, 1.0);
    let w = b.ins().fsub(one, hz);
    let ow = b.ins().fsub(one, w);
    let owh = b.ins().fsub(ow, hz);
    let hl = b.ins().fmul(h, l);
    let mhl = b.ins().fneg(hl);
    let corr = madd(b, fma, z2, pc, mhl);
    let sum = b.ins().fadd(owh, corr);
    let pc = b.ins().fadd(w, sum);
    // The quadrant: odd k swaps the two, bit 1 of k (of k + 1) negates sin (cos).
    let flags = match lanes {
        Lanes::One => MemFlagsData::new(),
        // Lane-type changes of vectors name the byte order.
        Lanes::Two => MemFlagsData::new().with_endianness(Endianness::Little),
    };
    let (ity, fty) = (lanes.int_type(), lanes.float_type());
    let bits = b.ins().bitcast(ity, flags, y);
    let bs = b.ins().bitcast(ity, flags, ps);
    let bc = b.ins().bitcast(ity, flags, pc);
    let one = lanes.int(b, 1);
    let parity = b.ins().band(bits, one);
    let odd = b.ins().ineg(parity);
    let shift = b.ins().iconst(types::I64, 62);
    let quadrant = |b: &mut FunctionBuilder, keep: Value, swap: Value, sign: Value| {
        let kept = b.ins().band_not(keep, odd);
        let swapped = b.ins().band(swap, odd);
        let v = b.ins().bor(kept, swapped);
        let two = lanes.int(b, 2);
        let bit = b.ins().band(sign, two);
        let sign = b.ins().ishl(bit, shift);
        let v = b.ins().bxor(v, sign);
        b.ins().bitcast(fty, flags, v)
    };
    let s = quadrant(b, bs, bc, bits);
    let next = b.ins().iadd(bits, one);
    let c = quadrant(b, bc, bs, next);
    (s, c)
}

/// `f(x)` for a maths-library function `f`.
pub(crate) fn call(b: &mut FunctionBuilder, f: FuncRef, x: Value) -> Value {
    let inst = b.ins().call(f, &[x]);
    b.inst_results(inst)[0]
}

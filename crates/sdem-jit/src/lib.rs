//! In-process native code for sdem's optimised programs, by Cranelift.
//!
//! [`compile`] turns verified IR [`Program`]s into machine code in memory; each
//! becomes a [`Function`] that evaluates it over flat arrays, as the generated C
//! function does, at the speed of compiled code and without a C compiler.
//!
//! # What the code computes
//!
//! The arithmetic of the generated C (`sdem build --target c`) of the same
//! program at the same precision, operation for operation:
//!
//! - every IR operation as IEEE arithmetic in `f64` or `f32` (constants rounded to
//!   nearest for `f32`; one that overflows is an error, as in the C backend);
//!   `sign` is `1`, `−1` or `0` (zero and NaN);
//! - fused multiply-adds where the C backend writes its `FMA` macro (a sum or
//!   difference whose product has no other use,
//!   [`sdem_codegen::backend::c::writer::Fusion`]), when the host has a fused
//!   instruction and [`Options::fma`] is on; a product and a sum otherwise;
//! - `sin` and `cos`: in `f64` with [`Trig::Inline`], the reduction and
//!   polynomials of the C backend's batched helper
//!   ([`sdem_codegen::backend::trig`]) inline, with the same multiply-adds, and
//!   the maths library for `|x| > LIMIT`, NaN and ±∞; in `f32`, and with
//!   [`Trig::Libm`], the maths library for every angle. The C helper sends the
//!   few angles that depend on another `sin`/`cos` to the maths library; here they
//!   go through the inline path too (within 1 ulp of it).
//!
//! So on the same machine the results equal the generated C's to the last few
//! ulps (bit for bit in the tests), and the IR evaluator's
//! ([`sdem_codegen::ir::eval`]) to within the rounding of multiply-adds and the
//! ulp of the inline `sin`/`cos`.
//!
//! # Calls
//!
//! A [`Function`] takes its input arrays and output arrays in the program's
//! order, row-major, exactly as the generated C's parameters; it allocates
//! nothing. [`Function::eval_batch`] evaluates `n` states laid out contiguously
//! (state `s` of an array of length `len` at `s·len`) in one call, and
//! [`Function::eval_batch_threads`] spreads a batch over threads; each state's
//! result is the same however the batch is split.
//!
//! ```
//! use sdem_codegen::ir::{Builder, Expr, InputArray, OutputArray};
//!
//! let mut b = Builder::new("f", vec![InputArray { name: "x".into(), len: 1 }]);
//! let x = b.input(0, 0);
//! let s = b.add(Expr::Sin(x));
//! let y = b.product(s, x);
//! b.output(OutputArray { name: "y".into(), shape: vec![1], values: vec![y], symmetric: false });
//! let program = b.finish();
//! let f = &sdem_jit::compile::<f64>(&[&program], &sdem_jit::Options::default()).unwrap()[0];
//! let mut out = [0.0];
//! f.eval(&[&[0.5]], &mut [&mut out]).unwrap();
//! assert!((out[0] - 0.5f64.sin() * 0.5).abs() < 1e-16);
//! ```
//!
//! # Why a crate of its own
//!
//! Cranelift is a large dependency; `sdem-codegen` is what `build.rs` scripts
//! depend on, and must stay quick to compile. Only the in-process callers (the
//! `sdem` command, bindings) depend on this crate.

#![deny(missing_docs)]

pub mod batch;
mod emit;
mod function;
mod isa;
mod pool;
mod sincos;
mod trig;

use sdem_codegen::Program;

pub use batch::Threads;
pub use function::Function;
pub use sdem_codegen::backend::{Precision, Trig};

/// What can go wrong compiling or calling a program.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Cranelift has no backend for this machine, or rejected its features.
    #[error("no native code generator for this machine: {0}")]
    Unsupported(String),
    /// The program breaks an IR invariant.
    #[error("program `{name}` is invalid: {source}")]
    Invalid {
        /// The program's name.
        name: String,
        /// The broken invariant.
        source: sdem_codegen::ir::verify::VerifyError,
    },
    /// A constant does not fit in the chosen precision.
    #[error("program `{name}`: constant {value:?} does not fit in an f32")]
    Constant {
        /// The program's name.
        name: String,
        /// The constant.
        value: f64,
    },
    /// An array is too long to be addressed by the generated code.
    #[error("program `{name}`: array `{array}` of {len} elements is too long")]
    TooLong {
        /// The program's name.
        name: String,
        /// The array's name.
        array: String,
        /// Its length.
        len: usize,
    },
    /// Cranelift failed to compile or link the function.
    #[error("program `{name}`: code generation failed: {message}")]
    Codegen {
        /// The program's name.
        name: String,
        /// Cranelift's message.
        message: String,
    },
    /// A call's arrays do not fit the function.
    #[error("`{name}`: {message}")]
    Arrays {
        /// The function's name.
        name: String,
        /// What does not fit.
        message: String,
    },
}

/// The result of this crate's operations.
pub type Result<T> = std::result::Result<T, Error>;

/// How programs are compiled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// How `sin` and `cos` are computed in `f64` (as the C backend's option).
    pub trig: Trig,
    /// Fused multiply-adds where the host has them (as the generated C does
    /// unless `SDEM_NO_FMA` is defined); `false`: products and sums.
    pub fma: bool,
    /// Threads that compile the programs of one [`compile`] call, each program
    /// on its own ([`Threads::Auto`]: the machine's parallelism, for programs
    /// large enough). The code is the same for any number.
    pub threads: Threads,
    /// Also compile each `f64` program with inline trig for two states at a
    /// time, every value an `f64x2` whose lanes are the two states' (the same
    /// operations lane for lane, so the same results bit for bit), which
    /// batches of two or more states then use: 1.6–2.0× their throughput on the
    /// example arms, for about twice the compile time. Ignored for `f32` and
    /// [`Trig::Libm`].
    pub pairs: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            trig: Trig::Inline,
            fma: true,
            threads: Threads::Auto,
            pairs: false,
        }
    }
}

/// A floating-point type generated code computes in: `f64` or `f32`.
pub trait Real: sealed::Sealed + Copy + Default + Send + Sync + 'static {
    /// The precision of generated code for this type.
    const PRECISION: Precision;
}

impl Real for f64 {
    const PRECISION: Precision = Precision::F64;
}

impl Real for f32 {
    const PRECISION: Precision = Precision::F32;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for f32 {}
}

/// Compiles `programs` in `T` arithmetic into one block of native code; the
/// functions come back in the same order. Each program is verified first.
pub fn compile<T: Real>(programs: &[&Program], options: &Options) -> Result<Vec<Function<T>>> {
    Ok(function::compile(programs, options)?.0)
}

/// [`compile`], and where its time went.
pub fn compile_timed<T: Real>(
    programs: &[&Program],
    options: &Options,
) -> Result<(Vec<Function<T>>, Timings)> {
    function::compile(programs, options)
}

/// Where the time of one [`compile_timed`] call went. `translate` and `codegen`
/// add up the functions' times over every compiling thread, so with several
/// threads they can exceed the wall time `total`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Verifying the programs, setting up the module, declaring the functions.
    pub prepare: std::time::Duration,
    /// Building Cranelift's IR from the programs.
    pub translate: std::time::Duration,
    /// Cranelift's code generation (lowering, register allocation, emission).
    pub codegen: std::time::Duration,
    /// Placing the machine code in memory and resolving its calls.
    pub link: std::time::Duration,
    /// The whole call, wall time.
    pub total: std::time::Duration,
}

/// Whether the host's code uses fused multiply-adds (with [`Options::fma`] on).
pub fn host_has_fma() -> Result<bool> {
    Ok(isa::native()?.fma)
}

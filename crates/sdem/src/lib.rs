//! sdem for library users: everything a Rust program needs besides the `sdem`
//! command line, without its argument parser.
//!
//! - [`base`]: the numeric base parameters (sdem-num) as the code generator's
//!   base map, [`base::NumericBase`] for [`sdem_codegen::Builder::base_parameters`].
//! - [`compiled`]: a [`sdem_num::DynamicsModel`] backed by the code generator's
//!   optimised programs, evaluated in process (what `sdem simulate` runs on by
//!   default).
//! - [`engine`]: what runs optimised programs in process, the JIT
//!   ([`sdem_jit`]) or the IR interpreter, for every in-process caller.
//! - [`error`]: the typed errors of [`verify`] and [`base`].
//! - [`verify`]: generated functions (in process, or compiled C) against the
//!   numeric reference, as `sdem verify` prints them.
//!
//! The crates it joins are re-exported: [`codegen`] (the generator, its one
//! driver [`codegen::generate`] and the build-script `Builder`), [`dynamics`]
//! (robot descriptions and the symbolic deriver), [`num`] (solvers, simulation,
//! identification, the numeric reference) and [`poly`].

#![deny(missing_docs)]

pub mod base;
pub mod compiled;
pub mod engine;
pub mod error;
pub mod verify;

pub use sdem_codegen as codegen;
pub use sdem_dynamics as dynamics;
pub use sdem_jit as jit;
pub use sdem_num as num;
pub use sdem_poly as poly;

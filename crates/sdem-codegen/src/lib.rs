//! The sdem code generator: from symbolic outputs to straight-line code.
//!
//! ```text
//! SopFunction   polynomials in cos/sin/value symbols      sop, passes::{merge, structure, trig}
//!   │ lowering  literal, or Horner-factored               lower, passes::factor
//!   ▼
//! Program       hash-consed expression DAG               ir, passes::{fold, cse, dce, schedule}
//!   │ backend
//!   ▼
//! robot.h + robot.c                                      backend::c
//! ```
//!
//! The IR's meaning is written once, in [`ir`]. [`passes::Pipeline`] runs the
//! optimiser; every pass preserves value and never makes code worse.
//! [`function`] is the input interface (outputs of `Poly`s and a variable map),
//! [`robot`] the standard robot API built from a derived model, [`rnea`] a second
//! lowering of inverse dynamics (the Newton–Euler recursion over the tree) that is
//! kept when it is cheaper, and [`backend`] the code writers.
#![deny(missing_docs)]

pub mod backend;
pub mod function;
pub mod ir;
pub mod lower;
pub mod passes;
pub mod rnea;
pub mod robot;
pub mod sop;

pub use ir::{Expr, Handle, OpCounts, Program};
pub use passes::{OptLevel, Pipeline};

/// Errors of the code generator.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A program broke an IR invariant.
    #[error("invalid program: {0}")]
    Verify(#[from] ir::verify::VerifyError),
    /// The IR text form could not be read.
    #[error("IR text, line {line}: {message}")]
    Parse {
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// Evaluation was called with arrays that do not fit the program.
    #[error("evaluation: {0}")]
    Eval(String),
    /// A function description is inconsistent.
    #[error("function: {0}")]
    Function(String),
    /// Writing output failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// Results of the code generator.
pub type Result<T> = std::result::Result<T, Error>;

//! Numeric robot dynamics for sdem.
//!
//! - [`reference`](mod@reference): the independent spatial-algebra reference ([`Oracle`]): RNEA, CRBA,
//!   gravity and bias, poses, frame Jacobians, velocities and accelerations, the inertial
//!   regressor, loop-closure equations.
//! - [`fixtures`]: robots built in code (textbook arms, random trees) for tests and benches.
#![deny(missing_docs)]

pub mod fixtures;
pub mod reference;

pub use reference::{Alignment, Oracle, OracleError, PARAMETERS_PER_BODY};

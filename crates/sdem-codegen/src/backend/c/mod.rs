//! The C backend: one header and one C99 source per robot.
//!
//! ```c
//! #define PREFIX_DOF 6
//! extern const char *const PREFIX_JOINT_NAMES[PREFIX_DOF];
//! void PREFIX_inverse_dynamics(const double *q, const double *qd, const double *qdd, double *tau);
//! ```
//!
//! Inputs are `const` pointers, outputs caller-owned arrays; nothing is
//! allocated and the only global is the joint-name table. Matrices are
//! row-major. Every name taken from the input (robot, joints, frames) passes
//! through the [`super::namer::Namer`] before it reaches an identifier, and
//! through [`writer::c_string`] before it reaches the joint-name table;
//! comments only ever contain generated text and mangled names.

pub mod harness;
pub mod keywords;
pub mod writer;

pub use writer::write;

use super::{Precision, Trig};

/// Options of the C backend.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// `double` (default) or `float`.
    pub precision: Precision,
    /// The symbol prefix; default: the robot's name. Mangled either way.
    pub prefix: Option<String>,
    /// How `sin` and `cos` are computed (default: batched inline, for `double`).
    pub trig: Trig,
}

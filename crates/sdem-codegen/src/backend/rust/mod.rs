//! The Rust backend: one plain module per robot, meant for `include!`.
//!
//! ```rust,ignore
//! pub const DOF: usize = 6;
//! pub const JOINT_NAMES: [&str; DOF] = ["j1", "j2", "j3", "j4", "j5", "j6"];
//! pub fn inverse_dynamics(q: &[f64; DOF], qd: &[f64; DOF], qdd: &[f64; DOF], tau: &mut [f64; DOF]);
//! pub fn mass_matrix(q: &[f64; DOF], m: &mut [[f64; DOF]; DOF]);
//! pub fn fk_tool(q: &[f64; DOF], t: &mut [[f64; 4]; 4]);
//! pub fn jacobian_tool(q: &[f64; DOF], j: &mut [[f64; DOF]; 6]);
//! ```
//!
//! Inputs are shared references to fixed-size arrays, outputs exclusive
//! references the caller owns; matrices are arrays of rows. The file has no
//! inner attributes, no `unsafe`, no `use` and no dependencies: with
//! [`Options::no_std`] the maths goes through `libm` (which the including crate
//! must then depend on), otherwise through `f64::sin` and friends of `std`.
//!
//! Every name from the input passes through the [`super::namer::Namer`] (and is
//! lowercased, so the rustc `non_snake_case` lint stays quiet) before it reaches
//! an identifier, and through [`writer::rust_string`] before it reaches
//! `JOINT_NAMES`; doc comments only hold generated text and mangled names.
//!
//! The writer lays the file out exactly as rustfmt would (line width 100,
//! default options), so `rustfmt --check` accepts it unchanged.

pub mod keywords;
pub mod writer;

pub use writer::write;

use super::{Precision, Trig};

/// Options of the Rust backend.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// `f64` (default) or `f32`.
    pub precision: Precision,
    /// The file stem; default: the robot's name. Mangled and lowercased either way.
    pub name: Option<String>,
    /// Use `libm` instead of `std` for `sin`, `cos` and `sqrt`, so the module
    /// builds in `#![no_std]` crates (which then depend on `libm`).
    pub no_std: bool,
    /// Also emit `pub struct Model` and an `impl sdem_num::DynamicsModel for Model`
    /// over the generated functions (which must include `mass_matrix`, and
    /// `coriolis` + `gravity` or `inverse_dynamics`), so sdem-num simulates on
    /// generated code; the including crate then depends on `sdem-num`. With
    /// `potential_energy` and the `loop_` functions among them, the impl has the
    /// potential energy and the loop closures (otherwise an error, and none).
    pub model_impl: bool,
    /// How `sin` and `cos` are computed (default: batched inline, for `f64`).
    pub trig: Trig,
}

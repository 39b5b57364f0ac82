//! The library side of the `sdem` command: what the subcommands share with
//! benchmarks and tests.
//!
//! - [`base`]: the numeric base parameters as the code generator's base map.
//! - [`compiled`]: a [`sdem_num::DynamicsModel`] backed by the code generator's
//!   optimised programs, evaluated in process (what `sdem simulate` runs on by
//!   default).
//! - [`verify`]: generated functions (in process, or compiled C) against the
//!   numeric reference, as `sdem verify` prints them.
//! - [`view`]: drawings of a robot at a configuration (SVG views, an interactive
//!   HTML page), as `sdem view` writes them.

#![deny(missing_docs)]

pub mod base;
pub mod compiled;
pub mod verify;
pub mod view;

//! The library side of the `sdem` command: its rendering.
//!
//! - [`base`], [`compiled`], [`engine`], [`verify`]: re-exported from the `sdem` library
//!   crate, where library users find them without this crate's argument parser.
//! - [`view`]: drawings of a robot at a configuration (SVG views, an interactive
//!   HTML page), as `sdem view` writes them.

#![deny(missing_docs)]

pub use sdem::{base, compiled, engine, verify};
pub mod view;

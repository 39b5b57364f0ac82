//! The sdem code generator.
//!
//! This crate will own the expression DAG and straight-line `Program` IR, the
//! optimiser pass pipeline and the C, Rust and WGSL backends, and the `Builder`
//! used from `build.rs`. It has no content yet.
#![deny(missing_docs)]

//! One module per `sdem` subcommand.

pub mod build;
pub mod check;
pub mod import;

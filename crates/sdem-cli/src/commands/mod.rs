//! One module per `sdem` subcommand.

pub mod check;
pub mod import;

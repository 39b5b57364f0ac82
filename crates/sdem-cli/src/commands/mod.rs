//! One module per `sdem` subcommand.

pub mod check;

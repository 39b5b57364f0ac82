//! `sdem`: a compiler for robot dynamics.

mod commands;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A compiler for robot dynamics: robot.toml or URDF in, fast C/Rust/WGSL out.
#[derive(Parser)]
#[command(name = "sdem", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Derive a robot's dynamics and generate code for it.
    Build(commands::build::Args),
    /// Validate a robot description and print what sdem understood.
    Check(commands::check::Args),
    /// Convert a URDF file to robot.toml.
    Import(commands::import::Args),
    /// Evaluate the symbolic model (τ, D, h, g, FK, Jacobians) at states from a CSV file.
    Eval(commands::eval::Args),
    /// Design an excitation trajectory (Fourier series) for identification.
    Excite(commands::excite::Args),
    /// Identify inertial parameters from measured motion and torques (CSV).
    Identify(commands::identify::Args),
    /// Simulate the robot's motion and write a CSV trajectory (and an SVG plot).
    Simulate(commands::simulate::Args),
    /// Check every generated function (and generated C) against the numeric reference.
    Verify(commands::verify::Args),
    /// Draw the robot at a configuration: SVG views, or an interactive HTML page.
    View(commands::view::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Build(args) => commands::build::run(&args),
        Command::Check(args) => commands::check::run(&args),
        Command::Import(args) => commands::import::run(&args),
        Command::Eval(args) => commands::eval::run(&args),
        Command::Excite(args) => commands::excite::run(&args),
        Command::Identify(args) => commands::identify::run(&args),
        Command::Simulate(args) => commands::simulate::run(&args),
        Command::Verify(args) => commands::verify::run(&args),
        Command::View(args) => commands::view::run(&args),
    }
}

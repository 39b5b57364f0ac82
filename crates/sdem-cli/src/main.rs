//! `sdem`: a compiler for robot dynamics.

use clap::Parser;

/// A compiler for robot dynamics: robot.toml or URDF in, fast C/Rust/WGSL out.
#[derive(Parser)]
#[command(name = "sdem", version, about)]
struct Cli {}

fn main() {
    let _cli = Cli::parse();
}

//! One module per `sdem` subcommand.

pub mod build;
pub mod check;
pub mod eval;
pub mod excite;
pub mod failure;
pub mod generate_args;
pub mod identify;
pub mod import;
pub mod progress;
pub mod simulate;
pub mod verify;
pub mod view;

use std::io::IsTerminal;
use std::path::Path;

use sdem_dynamics::model::{self, LoadOptions, RenderOptions};
use sdem_dynamics::Robot;

/// How every command that reads a robot description loads it (flattened into each
/// command's arguments): the loading policy of docs/urdf.md, optionally strict, and
/// optionally snapping near-right angles.
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct LoadArgs {
    /// Reject the description on any warning (an inertia breaking the triangle
    /// inequality, a tiny mass, an ignored mimic, …) instead of loading it.
    #[arg(long)]
    pub strict: bool,
    /// Snap every rotation angle within TOL radians of a multiple of π/2 to it (e.g.
    /// 1.5708 to π/2 with TOL 1e-4); each change is listed. Default: angles as written.
    #[arg(long, value_name = "TOL", value_parser = tolerance)]
    pub snap_angles: Option<f64>,
}

impl LoadArgs {
    /// The library's options for these arguments.
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            strict: self.strict,
            snap_angles: self.snap_angles,
        }
    }
}

/// `--engine` of the commands that run optimised programs in process (`eval`,
/// `verify`, `view`): the command line's names of [`sdem_cli::engine::Engine`].
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EngineArg {
    /// Native code compiled in process by the JIT (the interpreter where the JIT
    /// has no backend for this machine).
    #[default]
    Jit,
    /// The IR interpreter, node by node (the reference).
    Interp,
}

impl From<EngineArg> for sdem_cli::engine::Engine {
    fn from(e: EngineArg) -> Self {
        match e {
            EngineArg::Jit => sdem_cli::engine::Engine::Jit,
            EngineArg::Interp => sdem_cli::engine::Engine::Interp,
        }
    }
}

/// Parses `--snap-angles`: a finite, non-negative number of radians.
fn tolerance(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!(
            "`{text}` is not a tolerance: give a non-negative number of radians, e.g. 1e-6"
        )),
    }
}

/// Loads a robot description under `load`, printing its warnings, or its rendered
/// diagnostics and an error naming the file.
pub fn load_robot(path: &Path, load: &LoadArgs) -> Result<Robot, String> {
    let options = RenderOptions {
        color: std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
        width: 100,
    };
    match model::load_with(path, &load.options()) {
        Ok(loaded) => {
            if !loaded.warnings.items.is_empty() {
                eprint!("{}", loaded.warnings.render(options));
            }
            Ok(loaded.robot)
        }
        Err(diagnostics) => {
            eprint!("{}", diagnostics.render(options));
            Err(format!(
                "`{}` is not a valid robot description",
                path.display()
            ))
        }
    }
}

//! The options of every command that generates programs (`build`, `eval`,
//! `verify`, `simulate`), one clap struct flattened into each, so that the
//! same flags mean the same programs everywhere.

use super::failure::Failure;
use sdem_codegen::api::{Budget, Method, Options};
use sdem_codegen::OptLevel;

/// How programs are generated.
#[derive(clap::Args, Clone, Debug)]
pub struct GenerateArgs {
    /// Optimisation level: -O0 (none), -O1 (cleanups), -O2 (everything).
    #[arg(short = 'O', default_value = "2", value_name = "LEVEL")]
    pub opt: OptLevel,
    /// Derivation of inverse_dynamics, mass_matrix, coriolis, gravity and
    /// forward_dynamics: le (Lagrange-Euler polynomials), ne (recursive Newton-Euler
    /// and composite rigid body over the tree; the polynomials are then not derived at
    /// all, so large trees build quickly), aba (as ne, and forward_dynamics by the
    /// articulated-body algorithm), auto (every route at -O2 within the budget, the
    /// cheapest kept).
    #[arg(long, default_value = "auto", value_name = "le|ne|aba|auto")]
    pub method: Method,
    /// Expression-size budget: the most polynomial terms a function's Lagrange-Euler
    /// form may have; larger ones take the recursive route (auto) or fail with a message.
    #[arg(long, value_name = "N")]
    pub max_terms: Option<usize>,
    /// Include the joint friction of the description (URDF <dynamics>, robot.toml
    /// friction) in the dynamics functions. Without it they are the rigid-body
    /// equations, as Pinocchio's rnea/aba/crba; the function `friction` is generated
    /// either way.
    #[arg(long)]
    pub friction: bool,
}

impl GenerateArgs {
    /// The generation options for `functions` (empty: the default selection).
    pub fn options(&self, functions: &[String]) -> Options {
        Options {
            functions: functions.to_vec(),
            level: self.opt,
            method: self.method,
            friction: self.friction,
            budget: Budget {
                max_terms: self.max_terms,
                ..Budget::default()
            },
            ..Options::default()
        }
    }
}

/// Writes the IR text of every program of `unit` into `dir` as `FUNCTION.ir`
/// (`--emit-ir` of `eval` and `verify`: the programs they ran, to compare with
/// what `sdem build --emit ir` writes).
pub fn emit_ir(dir: &std::path::Path, unit: &sdem_codegen::backend::Unit) -> Result<(), Failure> {
    use sdem_codegen::backend::namer::Namer;
    let files: Vec<sdem_codegen::backend::File> = unit
        .functions
        .iter()
        .map(|f| sdem_codegen::backend::File {
            name: format!("{}.ir", Namer::mangle(&f.program.name)),
            content: sdem_codegen::ir::text::print(&f.program),
        })
        .collect();
    Ok(sdem_codegen::backend::write_files(dir, &files)?)
}

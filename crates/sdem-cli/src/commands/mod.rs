//! One module per `sdem` subcommand.

pub mod build;
pub mod check;
pub mod eval;
pub mod excite;
pub mod generate_args;
pub mod identify;
pub mod import;
pub mod progress;
pub mod simulate;
pub mod verify;
pub mod view;

use std::io::IsTerminal;
use std::path::Path;

use sdem_dynamics::model::{self, RenderOptions};
use sdem_dynamics::Robot;

/// Loads a robot description, printing its warnings, or its rendered diagnostics
/// and an error naming the file.
pub fn load_robot(path: &Path) -> Result<Robot, String> {
    let options = RenderOptions {
        color: std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
        width: 100,
    };
    match model::load_with_warnings(path) {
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

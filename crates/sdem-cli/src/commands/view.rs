//! `sdem view robot.toml|robot.urdf [--q joint=value,…] -o robot.svg|robot.html`:
//! draws the robot at a configuration.
//!
//! `.svg`: front, side, top and isometric views at one scale and the kinematic
//! tree ([`sdem_cli::view::svg`]). `.html`: a self-contained page with a slider per
//! joint, mouse rotation and the gravity torques and cond M of the configuration
//! drawn ([`sdem_cli::view::html`]). The file is written atomically. Errors print a
//! message on stderr and exit with status 1.

use super::failure::Failure;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use sdem_cli::view::dynamics::Dynamics;
use sdem_cli::view::scene::Scene;
use sdem_cli::view::{config, html, svg};

/// Arguments of `sdem view`.
#[derive(clap::Args)]
pub struct Args {
    /// The robot description (robot.toml or .urdf).
    pub path: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
    /// The configuration: `joint=value,…` (radians, metres); joints not named are at 0.
    #[arg(long, default_value = "", allow_hyphen_values = true)]
    pub q: String,
    /// The output file: `.svg` (static views) or `.html` (interactive page).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

/// What to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Svg,
    Html,
}

fn format_of(path: &Path) -> Result<Format, String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("html") | Some("htm") => Ok(Format::Html),
        _ => Err(format!(
            "cannot tell what to write to `{}`: the output must end in .svg or .html",
            path.display()
        )),
    }
}

/// Runs the command.
pub fn run(args: &Args) -> ExitCode {
    match view(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => failure.report(),
    }
}

fn view(args: &Args) -> Result<(), Failure> {
    let format = format_of(&args.output)?;
    let robot = super::load_robot(&args.path, &args.load)?;
    let configuration = config::parse(&robot, &args.q)?;
    for w in &configuration.warnings {
        eprintln!("warning: {w}");
    }
    let scene = Scene::at(&robot, &configuration.q)?;
    let text = match format {
        Format::Svg => svg::render(&robot, &scene),
        Format::Html => {
            let dynamics = Dynamics::at(&robot, &configuration.q)?;
            html::render(&robot, &scene, &dynamics)?
        }
    };
    super::import::write_atomically(&args.output, text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
    println!("wrote {}", args.output.display());
    Ok(())
}

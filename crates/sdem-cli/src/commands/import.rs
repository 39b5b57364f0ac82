//! `sdem import robot.urdf -o robot.toml`: converts a URDF file to robot.toml.
//!
//! The URDF is read and validated exactly as `sdem check` would; only a valid
//! robot is written. The output is deterministic and written atomically: into a
//! temporary file beside the target, then renamed over it, so a reader never
//! sees half a file and a failed run leaves any existing file untouched.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use sdem_dynamics::model::{self, toml_writer, urdf, RenderOptions, SourceFile};

/// Arguments of `sdem import`.
#[derive(clap::Args)]
pub struct Args {
    /// The URDF file to read.
    pub input: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
    /// Where to write robot.toml (default: the input's name with `.toml`).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: &Args) -> ExitCode {
    let options = RenderOptions {
        color: std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
        width: 100,
    };
    let name = args.input.display().to_string();
    let text = match std::fs::read_to_string(&args.input) {
        Ok(text) => text,
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return ExitCode::from(1);
        }
    };
    let load = args.load.options();
    let read = urdf::read_with(&text, &load);
    let description = read.description.clone();
    let source = SourceFile {
        name: name.clone(),
        text,
    };
    let loaded = match model::finish(
        source,
        read.description,
        read.diagnostics,
        read.complete,
        &load,
    ) {
        Ok(loaded) => loaded,
        Err(diagnostics) => {
            eprint!("{}", diagnostics.render(options));
            return ExitCode::from(1);
        }
    };
    if !loaded.warnings.items.is_empty() {
        eprint!("{}", loaded.warnings.render(options));
    }
    let Some(description) = description else {
        // `finish` accepts no robot without a description; this is unreachable in practice.
        eprintln!("error: `{name}` gave no robot");
        return ExitCode::from(1);
    };
    let origin = args
        .input
        .file_name()
        .map_or_else(|| name.clone(), |f| f.to_string_lossy().into_owned());
    let toml = toml_writer::write(&description, Some(&origin));
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| args.input.with_extension("toml"));
    if let Err(e) = write_atomically(&output, toml.as_bytes()) {
        eprintln!("error: cannot write `{}`: {e}", output.display());
        return ExitCode::from(1);
    }
    let robot = &loaded.robot;
    println!(
        "wrote {} ({} links, {} joints, {} DOF)",
        output.display(),
        description.links.len(),
        description.joints.len(),
        robot.dof()
    );
    ExitCode::SUCCESS
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a
/// rename, so `path` holds either its old content or all of the new.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"))?;
    let temp = dir.join(format!(
        ".{}.{}.tmp",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

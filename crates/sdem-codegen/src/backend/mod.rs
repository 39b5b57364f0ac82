//! Backends: from [`Program`]s to source files.
//!
//! A [`Unit`] is what one robot becomes: its name, its joints and one program
//! per generated function. Each backend is one module with its `Options` and a
//! writer; [`Target`] lists them. [`write_files`] writes the results atomically
//! and only when their content changed.

pub mod c;
mod expr;
pub mod namer;
pub mod rust;
pub mod trig;
pub mod wgsl;

pub use trig::Trig;

use std::path::Path;

use crate::ir::Program;
use crate::{Error, Result};

/// The targets a unit can be written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// C99: one header and one source.
    C,
    /// Rust: one `include!`-able module.
    Rust,
    /// WGSL: one module of compute kernels (f32 only).
    Wgsl,
}

impl Target {
    /// The precision code for this target is generated in when `asked` (`None`:
    /// the target's default, f64 for C and Rust, f32 for WGSL); `None` when the
    /// target cannot generate it (WGSL has no portable f64).
    pub fn precision(self, asked: Option<Precision>) -> Option<Precision> {
        match (self, asked) {
            (Target::Wgsl, Some(Precision::F64)) => None,
            (Target::Wgsl, _) => Some(Precision::F32),
            (_, p) => Some(p.unwrap_or_default()),
        }
    }
}

impl std::str::FromStr for Target {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "c" | "C" => Ok(Target::C),
            "rust" | "rs" => Ok(Target::Rust),
            "wgsl" | "WGSL" => Ok(Target::Wgsl),
            other => Err(format!(
                "unknown target {other:?} (available: c, rust, wgsl)"
            )),
        }
    }
}

/// Floating-point precision of generated code.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Precision {
    /// `double`.
    #[default]
    F64,
    /// `float`.
    F32,
}

impl std::str::FromStr for Precision {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "f64" | "double" => Ok(Precision::F64),
            "f32" | "float" => Ok(Precision::F32),
            other => Err(format!("unknown precision {other:?} (f64, f32)")),
        }
    }
}

/// Whether a joint rotates or slides (for documentation and units).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Coordinate in radians.
    Revolute,
    /// Coordinate in metres.
    Prismatic,
}

/// One coordinate of the generated API.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnitJoint {
    /// The joint's name (any text).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
}

/// One generated function.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitFunction {
    /// The program; its name (mangled) follows the prefix in the function's name.
    pub program: Program,
    /// One line saying what the function computes (documentation; sanitised).
    pub summary: String,
}

/// Everything generated for one robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// The robot's name (any text; mangled into the symbol prefix).
    pub robot: String,
    /// The independent coordinates, in order.
    pub joints: Vec<UnitJoint>,
    /// The functions, in output order.
    pub functions: Vec<UnitFunction>,
}

/// A generated file: its name and content.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct File {
    /// File name (no directory).
    pub name: String,
    /// Content.
    pub content: String,
}

/// Writes `files` into `dir` (created if missing): each through a temporary file
/// and a rename, and only if the content differs from what is there.
pub fn write_files(dir: &Path, files: &[File]) -> Result<()> {
    let io = |path: &Path, source: std::io::Error| Error::Io {
        path: path.display().to_string(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    for f in files {
        let path = dir.join(&f.name);
        if std::fs::read(&path).is_ok_and(|old| old == f.content.as_bytes()) {
            continue;
        }
        let tmp = dir.join(format!(".{}.tmp-{}", f.name, std::process::id()));
        std::fs::write(&tmp, &f.content).map_err(|e| io(&tmp, e))?;
        std::fs::rename(&tmp, &path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(&path, e)
        })?;
    }
    Ok(())
}

//! Front ends: robot descriptions in, a validated [`Robot`] or diagnostics out.
//!
//! ```text
//! robot.toml ──toml_format::decode──┐
//!                                   ├─▶ Description ──validate──▶ lower ──▶ Robot
//! robot.urdf ──urdf::read──────────┘        (diagnostics with spans at every step)
//! ```
//!
//! [`load`] reads a file and dispatches on its extension; [`from_toml_str`] reads
//! robot.toml text and [`urdf::from_str`] URDF text; [`finish`] is the shared tail
//! every front end ends with. The `_with` forms take [`LoadOptions`] (strict
//! loading, snapping angles). Errors come back as [`Diagnostics`], which the caller
//! renders with [`Diagnostics::render`]. [`toml_writer`] writes a description back
//! out as robot.toml (`sdem import`).
//!
//! The loading policy, the same for both front ends (docs/urdf.md): what can be
//! computed is loaded; what is physically questionable (an inertia breaking the
//! triangle inequality or negligibly indefinite, a tiny mass, a joint that moves
//! only massless links, a mimic that cannot apply, friction where it has no
//! coordinate) is loaded with a located warning; what cannot be computed (NaN, a
//! negative mass, a significantly indefinite inertia, cycles, unknown links,
//! malformed text) is an error. Strict loading makes every warning an error.
//!
//! ```
//! use sdem_dynamics::model;
//! let text = r#"
//! name = "pendulum"
//! [[link]]
//! name = "base"
//! [[link]]
//! name = "bob"
//! mass = 1.0
//! com = [0.0, 0.0, -0.5]
//! [[joint]]
//! name = "pivot"
//! type = "revolute"
//! parent = "base"
//! child = "bob"
//! axis = [1, 0, 0]
//! "#;
//! let loaded = model::from_toml_str("pendulum.toml", text).unwrap();
//! assert_eq!(loaded.robot.dof(), 1);
//! assert!(loaded.warnings.items.is_empty());
//! ```

pub mod description;
pub mod diagnostic;
pub mod lower;
pub mod options;
pub mod snap;
pub mod toml_format;
pub mod toml_writer;
pub mod urdf;
pub mod validate;

use std::path::Path;

pub use description::{
    CouplingDesc, Description, DhParams, FrameDesc, Geometry, InertialDesc, JointDesc, JointType,
    LinkDesc, Located, LoopDesc,
};
pub use diagnostic::{Diagnostic, Diagnostics, Label, RenderOptions, Severity, SourceFile, Span};
pub use options::LoadOptions;

use crate::robot::Robot;

/// A successfully loaded model and the warnings met on the way.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The validated robot.
    pub robot: Robot,
    /// Warnings and notes (no errors); render them with [`Diagnostics::render`].
    pub warnings: Diagnostics,
}

/// The description formats sdem reads, chosen by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// sdem's own robot.toml (`.toml`).
    Toml,
    /// URDF (`.urdf`).
    Urdf,
}

impl Format {
    /// The format of a path, by its extension.
    pub fn of(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()? {
            "toml" => Some(Format::Toml),
            "urdf" => Some(Format::Urdf),
            _ => None,
        }
    }
}

/// Loads a robot description file, discarding warnings.
pub fn load(path: impl AsRef<Path>) -> Result<Robot, Diagnostics> {
    load_with_warnings(path).map(|loaded| loaded.robot)
}

/// Loads a robot description file with the default options; the extension selects
/// the front end.
pub fn load_with_warnings(path: impl AsRef<Path>) -> Result<Loaded, Diagnostics> {
    load_with(path, &LoadOptions::default())
}

/// Loads a robot description file under `options`; the extension selects the front
/// end.
pub fn load_with(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Loaded, Diagnostics> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let fail = |message: String, help: &str| {
        let mut diagnostics = Diagnostics::new(SourceFile {
            name: name.clone(),
            text: String::new(),
        });
        diagnostics.extend([Diagnostic::error(message).help(help)]);
        diagnostics
    };
    let Some(format) = Format::of(path) else {
        return Err(fail(
            format!("`{name}`: unknown description format"),
            "sdem reads robot.toml (`.toml`) and URDF (`.urdf`) files",
        ));
    };
    let text = std::fs::read_to_string(path).map_err(|e| {
        fail(
            format!("cannot read `{name}`: {e}"),
            "check the path and its permissions",
        )
    })?;
    match format {
        Format::Toml => from_toml_str_with(&name, &text, options),
        Format::Urdf => urdf::from_str_with(&name, &text, options),
    }
}

/// Reads robot.toml text with the default options; `name` is the file name shown in
/// diagnostics.
pub fn from_toml_str(name: &str, text: &str) -> Result<Loaded, Diagnostics> {
    from_toml_str_with(name, text, &LoadOptions::default())
}

/// Reads robot.toml text under `options`.
pub fn from_toml_str_with(
    name: &str,
    text: &str,
    options: &LoadOptions,
) -> Result<Loaded, Diagnostics> {
    let mut decoded = toml_format::decode(text);
    if let (Some(tolerance), Some(description)) =
        (options.snap_angles, decoded.description.as_mut())
    {
        decoded
            .diagnostics
            .extend(snap::description(description, tolerance));
    }
    let source = SourceFile {
        name: name.to_string(),
        text: text.to_string(),
    };
    finish(
        source,
        decoded.description,
        decoded.diagnostics,
        decoded.complete,
        options,
    )
}

/// The tail every front end shares: validates the description (when there is one),
/// lowers it if no error was found, and returns the robot with its warnings or all the
/// diagnostics. `complete` is false when the front end left items out. Under
/// `options.strict` any warning rejects the description (as an error). Angles are
/// snapped by the front ends, where they are as written, not here.
pub fn finish(
    source: SourceFile,
    description: Option<Description>,
    front_end: Vec<Diagnostic>,
    complete: bool,
    options: &LoadOptions,
) -> Result<Loaded, Diagnostics> {
    let mut diagnostics = Diagnostics::new(source);
    diagnostics.extend(front_end);
    let Some(description) = description else {
        return Err(diagnostics);
    };
    diagnostics.extend(validate::validate(&description, complete));
    if !diagnostics.has_errors() {
        diagnostics.extend(validate::lint(&description));
    }
    if options.strict {
        diagnostics.make_warnings_errors();
    }
    if diagnostics.has_errors() {
        return Err(diagnostics);
    }
    match lower::lower(&description) {
        Ok(robot) => Ok(Loaded {
            robot,
            warnings: diagnostics,
        }),
        Err(error) => {
            diagnostics.extend([error]);
            Err(diagnostics)
        }
    }
}

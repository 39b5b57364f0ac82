//! Code generation from `build.rs`: [`compile`] for the common case, [`Builder`]
//! for the rest.
//!
//! A build reads the description, derives what the selected functions need,
//! optimises, and writes the files into `OUT_DIR` (or [`Builder::out_dir`]),
//! each only when its content changed, so cargo does not rebuild the including
//! crate for nothing. It prints `cargo:rerun-if-changed=` for the description
//! file (the only file the front ends read; URDF meshes are never opened) to
//! standard output, or to any writer through [`Builder::compile_with_metadata`];
//! it reads no environment variable other than `OUT_DIR`, which cargo sets and
//! tracks itself, so it prints no `rerun-if-env-changed`.
//!
//! Errors are values: [`BuildError`]'s `Display` of a bad description is the
//! rendered diagnostic (the same text `sdem check` prints), so `.unwrap()` in a
//! build script fails with a readable message.

use std::path::{Path, PathBuf};

use sdem_dynamics::model::{self, Diagnostics};

use crate::api::{generate, Budget, Method, Options, Parameters};
use crate::backend::{c, rust, wgsl, write_files, Precision, Target, Trig};
use crate::base::BaseParameterSource;
use crate::passes::OptLevel;

/// Why a build failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The description is invalid; shows the rendered diagnostics.
    #[error("{0}")]
    Description(Diagnostics),
    /// The base parameters could not be computed.
    #[error("{path}: base parameters: {source}")]
    BaseParameters {
        /// The description.
        path: String,
        /// What the source said.
        source: crate::base::SourceError,
    },
    /// Optimising or writing failed.
    #[error("{path}: {source}")]
    Codegen {
        /// The description.
        path: String,
        /// The cause.
        source: crate::Error,
    },
    /// The target cannot generate code at the requested precision.
    #[error("the {target:?} target does not support {precision:?}: {reason}")]
    Unsupported {
        /// The target.
        target: Target,
        /// The precision asked for.
        precision: Precision,
        /// Why, and what to do instead.
        reason: &'static str,
    },
    /// No output directory: `OUT_DIR` is unset (not run by cargo) and none was given.
    #[error("OUT_DIR is not set: run from a build script or call Builder::out_dir")]
    NoOutDir,
    /// Writing the cargo directives failed.
    #[error("writing cargo directives: {0}")]
    Metadata(std::io::Error),
    /// [`Builder::model_impl`] was asked for a closed chain without its loop functions.
    #[error(
        "{path}: the DynamicsModel impl of a closed chain needs loop_residual, loop_jacobian \
         and loop_gamma among the functions"
    )]
    ModelImplNeedsLoops {
        /// The description.
        path: String,
    },
    /// [`Builder::model_impl`] was asked for together with runtime parameters.
    #[error("{path}: the DynamicsModel impl needs constant parameters (not --params runtime)")]
    ModelImplNeedsConstantParameters {
        /// The description.
        path: String,
    },
}

/// Generates the Rust module for the description at `path` (robot.toml or URDF)
/// with the defaults of [`Builder::new`]: every function, `f64`, `-O2`, into
/// `OUT_DIR/NAME.rs` with `NAME` the robot's name.
///
/// ```no_run
/// // build.rs
/// sdem_codegen::compile("robot.toml").unwrap();
/// ```
pub fn compile(path: impl AsRef<Path>) -> Result<Vec<PathBuf>, BuildError> {
    Builder::new().compile(path)
}

/// Configures a code generation run (see the crate documentation for a walkthrough).
#[derive(Clone)]
pub struct Builder {
    target: Target,
    functions: Vec<String>,
    precision: Option<Precision>,
    opt: OptLevel,
    out_dir: Option<PathBuf>,
    file_name: Option<String>,
    no_std: bool,
    trig: Trig,
    model_impl: bool,
    workgroup_size: u32,
    cargo_metadata: bool,
    method: Method,
    max_terms: Option<usize>,
    friction: bool,
    parameters: Parameters,
    base: Option<std::sync::Arc<dyn BaseParameterSource>>,
    load: model::LoadOptions,
}

impl std::fmt::Debug for Builder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Builder")
            .field("target", &self.target)
            .field("functions", &self.functions)
            .field("precision", &self.precision)
            .field("opt", &self.opt)
            .field("out_dir", &self.out_dir)
            .field("file_name", &self.file_name)
            .field("no_std", &self.no_std)
            .field("trig", &self.trig)
            .field("model_impl", &self.model_impl)
            .field("workgroup_size", &self.workgroup_size)
            .field("cargo_metadata", &self.cargo_metadata)
            .field("method", &self.method)
            .field("max_terms", &self.max_terms)
            .field("friction", &self.friction)
            .field("parameters", &self.parameters)
            .field("base", &self.base.is_some())
            .field("load", &self.load)
            .finish()
    }
}

impl Default for Builder {
    fn default() -> Self {
        Builder::new()
    }
}

impl Builder {
    /// Rust, every function, `f64`, `-O2`, into `OUT_DIR`, named after the robot,
    /// printing cargo directives.
    pub fn new() -> Self {
        Builder {
            target: Target::Rust,
            functions: Vec::new(),
            precision: None,
            opt: OptLevel::O2,
            out_dir: None,
            file_name: None,
            no_std: false,
            trig: Trig::Inline,
            model_impl: false,
            workgroup_size: wgsl::DEFAULT_WORKGROUP_SIZE,
            cargo_metadata: true,
            method: Method::Auto,
            max_terms: None,
            friction: false,
            parameters: Parameters::Constant,
            base: None,
            load: model::LoadOptions::default(),
        }
    }

    /// The language to generate (default Rust).
    pub fn target(&mut self, target: Target) -> &mut Self {
        self.target = target;
        self
    }

    /// The functions to generate, by name as in `sdem build --functions`
    /// (`inverse_dynamics` or `inverse-dynamics`, `mass_matrix`, …, `fk`,
    /// `jacobian`, `fk_FRAME`, …; see [`crate::api::catalogue`]), checked against
    /// the robot before anything is derived; empty (the default) means all.
    pub fn functions<S: Into<String>>(&mut self, names: impl IntoIterator<Item = S>) -> &mut Self {
        self.functions = names.into_iter().map(Into::into).collect();
        self
    }

    /// `f64` or `f32`; default `f64` for C and Rust and `f32` for WGSL, whose only
    /// precision it is (asking WGSL for `f64` fails with [`BuildError::Unsupported`]).
    pub fn precision(&mut self, precision: Precision) -> &mut Self {
        self.precision = Some(precision);
        self
    }

    /// The optimisation level (default `-O2`).
    pub fn opt_level(&mut self, level: OptLevel) -> &mut Self {
        self.opt = level;
        self
    }

    /// Where to write (default: `OUT_DIR`).
    pub fn out_dir(&mut self, dir: impl Into<PathBuf>) -> &mut Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// The file stem (default: the robot's name): `NAME.rs` for Rust, `NAME.h` and
    /// `NAME.c` for C (where it is also the symbol prefix). Mangled into an identifier.
    pub fn file_name(&mut self, name: impl Into<String>) -> &mut Self {
        self.file_name = Some(name.into());
        self
    }

    /// Rust only: use `libm` instead of `std` maths, for `#![no_std]` crates.
    pub fn no_std(&mut self, no_std: bool) -> &mut Self {
        self.no_std = no_std;
        self
    }

    /// C and Rust: how `sin` and `cos` are computed (default [`Trig::Inline`]: every
    /// angle of a function at once, by a batched helper within 1 ulp of the maths
    /// library, in f64; [`Trig::Libm`]: the maths library); `sdem build --trig`.
    pub fn trig(&mut self, trig: Trig) -> &mut Self {
        self.trig = trig;
        self
    }

    /// Which derivation the dynamics functions come from (default [`Method::Auto`]:
    /// the cheapest of Lagrange–Euler, the recursions and, for forward dynamics,
    /// the articulated-body algorithm); `sdem build --method`.
    pub fn method(&mut self, method: Method) -> &mut Self {
        self.method = method;
        self
    }

    /// The expression-size budget (default none): the most polynomial terms a
    /// function's Lagrange–Euler form may have; `sdem build --max-terms`. See
    /// [`Budget`].
    pub fn max_terms(&mut self, max: usize) -> &mut Self {
        self.max_terms = Some(max);
        self
    }

    /// Whether joint friction enters the dynamics functions (default false: the
    /// rigid-body equations, as Pinocchio's `rnea`/`aba`/`crba`); the function
    /// `friction(qd)` is generated either way. `sdem build --friction`.
    pub fn friction(&mut self, friction: bool) -> &mut Self {
        self.friction = friction;
        self
    }

    /// Constant-folded inertial parameters (the default) or the runtime input `pi`
    /// of every dynamics function; `sdem build --params`. See
    /// [`crate::robot::RobotOutputs::with_runtime_parameters`].
    pub fn parameters(&mut self, parameters: Parameters) -> &mut Self {
        self.parameters = parameters;
        self
    }

    /// Where the base parameters come from: with a source, the robot's
    /// `base_regressor` is generated too (and [`Parameters::RuntimeBase`] is
    /// possible). sdem-codegen does not compute them itself (that is numeric linear
    /// algebra, in sdem-num): pass `sdem::base::NumericBase`, or a closure over
    /// `sdem_num::identify::BaseParameters` (see [`crate::base`]).
    pub fn base_parameters(&mut self, source: impl BaseParameterSource + 'static) -> &mut Self {
        self.base = Some(std::sync::Arc::new(source));
        self
    }

    /// Rust only: also emit `pub struct Model` with an `impl sdem_num::DynamicsModel`
    /// over the generated functions (the selection must include `mass_matrix`,
    /// and `coriolis` + `gravity` or `inverse_dynamics`; for a closed chain also
    /// the `loop_` functions); the including crate depends on `sdem-num`.
    pub fn model_impl(&mut self, model_impl: bool) -> &mut Self {
        self.model_impl = model_impl;
        self
    }

    /// WGSL only: invocations per workgroup, 1 to 256 (default 64).
    pub fn workgroup_size(&mut self, size: u32) -> &mut Self {
        self.workgroup_size = size;
        self
    }

    /// How the description is loaded (default: the loading policy as documented, not
    /// strict, angles as written); `strict` rejects it on any warning, `snap_angles`
    /// snaps near-right angles (see [`model::LoadOptions`]).
    pub fn load_options(&mut self, options: model::LoadOptions) -> &mut Self {
        self.load = options;
        self
    }

    /// Whether to print `cargo:` directives (default true).
    pub fn cargo_metadata(&mut self, print: bool) -> &mut Self {
        self.cargo_metadata = print;
        self
    }

    /// Generates code for the description at `path`; returns the files written
    /// (or left alone because they were up to date).
    pub fn compile(&self, path: impl AsRef<Path>) -> Result<Vec<PathBuf>, BuildError> {
        self.compile_with_metadata(path, &mut std::io::stdout().lock())
    }

    /// [`Builder::compile`], writing the `cargo:` directives (when
    /// [`Builder::cargo_metadata`] is on) to `metadata` instead of standard output.
    ///
    /// ```no_run
    /// let mut directives = Vec::new();
    /// sdem_codegen::Builder::new()
    ///     .out_dir("out")
    ///     .compile_with_metadata("robot.toml", &mut directives)
    ///     .unwrap();
    /// assert_eq!(String::from_utf8(directives).unwrap(), "cargo:rerun-if-changed=robot.toml\n");
    /// ```
    pub fn compile_with_metadata(
        &self,
        path: impl AsRef<Path>,
        metadata: &mut dyn std::io::Write,
    ) -> Result<Vec<PathBuf>, BuildError> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        if self.cargo_metadata {
            writeln!(metadata, "cargo:rerun-if-changed={shown}").map_err(BuildError::Metadata)?;
            metadata.flush().map_err(BuildError::Metadata)?;
        }
        let precision = self
            .target
            .precision(self.precision)
            .ok_or(BuildError::Unsupported {
                target: self.target,
                precision: Precision::F64,
                reason: "WGSL has no portable f64; use Precision::F32 (the default for WGSL)",
            })?;
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        if self.parameters != Parameters::Constant && self.model_impl {
            return Err(BuildError::ModelImplNeedsConstantParameters { path: shown });
        }
        let robot = model::load_with(path, &self.load)
            .map_err(BuildError::Description)?
            .robot;
        let codegen = |source: crate::Error| BuildError::Codegen {
            path: shown.clone(),
            source,
        };
        let base = match &self.base {
            Some(source) => {
                Some(
                    source
                        .base_map(&robot)
                        .map_err(|source| BuildError::BaseParameters {
                            path: shown.clone(),
                            source,
                        })?,
                )
            }
            None => None,
        };
        let options = Options {
            functions: self.functions.clone(),
            level: self.opt,
            method: self.method,
            friction: self.friction,
            parameters: self.parameters,
            base,
            precision,
            budget: Budget {
                max_terms: self.max_terms,
                ..Budget::default()
            },
            ..Options::default()
        };
        let (unit, report) = generate(&robot, &options).map_err(codegen)?;
        if self.cargo_metadata {
            for note in &report.notes {
                writeln!(metadata, "cargo:warning={note}").map_err(BuildError::Metadata)?;
            }
        }
        let has = |name: &str| unit.functions.iter().any(|f| f.program.name == name);
        let loops = ["loop_residual", "loop_jacobian", "loop_gamma"];
        if self.model_impl && !robot.loops.is_empty() && !loops.iter().all(|l| has(l)) {
            return Err(BuildError::ModelImplNeedsLoops { path: shown });
        }
        let files = match self.target {
            Target::C => c::write(
                &unit,
                &c::Options {
                    precision,
                    prefix: self.file_name.clone(),
                    trig: self.trig,
                },
            ),
            Target::Rust => rust::write(
                &unit,
                &rust::Options {
                    precision,
                    name: self.file_name.clone(),
                    no_std: self.no_std,
                    model_impl: self.model_impl,
                    trig: self.trig,
                },
            ),
            Target::Wgsl => wgsl::write(
                &unit,
                &wgsl::Options {
                    workgroup_size: self.workgroup_size,
                    name: self.file_name.clone(),
                },
            ),
        }
        .map_err(codegen)?;
        write_files(&out_dir, &files).map_err(codegen)?;
        Ok(files.iter().map(|f| out_dir.join(&f.name)).collect())
    }
}

/// What the deriver must produce for a function selection (`[]` = the default
/// selection) by `method`, as [`crate::api::generate`] plans it
/// ([`crate::api::driver::plan`]); fails on names the robot does not have.
pub fn derive_options_for(
    functions: &[String],
    method: Method,
    robot: &sdem_dynamics::Robot,
) -> crate::Result<sdem_dynamics::DeriveOptions> {
    let options = Options {
        functions: functions.to_vec(),
        method,
        ..Options::default()
    };
    let (_, kinds, _) = crate::api::driver::select(robot, &options)?;
    Ok(crate::api::driver::plan(robot, &kinds, &options))
}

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
use sdem_dynamics::{DeriveOptions, FrameSelection, Model, Robot};

use crate::backend::{c, rust, wgsl, write_files, Precision, Target, Trig};
use crate::base::BaseParameterSource;
use crate::passes::{OptLevel, Pipeline};
use crate::robot::{Kind, Method, Parameters, RobotOutputs};

/// Why a build failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The description is invalid; shows the rendered diagnostics.
    #[error("{0}")]
    Description(Diagnostics),
    /// The derivation failed.
    #[error("{path}: deriving the model: {message}")]
    Derive {
        /// The description.
        path: String,
        /// What went wrong.
        message: String,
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
    parameters: Parameters,
    base: Option<std::sync::Arc<dyn BaseParameterSource>>,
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
            .field("parameters", &self.parameters)
            .field("base", &self.base.is_some())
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
            parameters: Parameters::Constant,
            base: None,
        }
    }

    /// The language to generate (default Rust).
    pub fn target(&mut self, target: Target) -> &mut Self {
        self.target = target;
        self
    }

    /// The functions to generate, by name as in `sdem build --functions`
    /// (`inverse_dynamics`, `mass_matrix`, …, `fk`, `jacobian`, `fk_FRAME`, …);
    /// empty (the default) means all.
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
    /// [`RobotOutputs::with_max_terms`].
    pub fn max_terms(&mut self, max: usize) -> &mut Self {
        self.max_terms = Some(max);
        self
    }

    /// Constant-folded inertial parameters (the default) or the runtime input `pi`
    /// of every dynamics function; `sdem build --params`. See
    /// [`RobotOutputs::with_runtime_parameters`].
    pub fn parameters(&mut self, parameters: Parameters) -> &mut Self {
        self.parameters = parameters;
        self
    }

    /// Where the base parameters come from: with a source, the robot's
    /// `base_regressor` is generated too (and [`Parameters::RuntimeBase`] is
    /// possible). sdem-codegen does not compute them itself (that is numeric linear
    /// algebra, in sdem-num): pass `sdem_cli::base::NumericBase`, or a closure over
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
        let precision = match (self.target, self.precision) {
            (Target::Wgsl, Some(Precision::F64)) => {
                return Err(BuildError::Unsupported {
                    target: Target::Wgsl,
                    precision: Precision::F64,
                    reason: "WGSL has no portable f64; use Precision::F32 (the default for WGSL)",
                })
            }
            (Target::Wgsl, _) => Precision::F32,
            (_, p) => p.unwrap_or_default(),
        };
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        let runtime = self.parameters != Parameters::Constant;
        if self.parameters == Parameters::RuntimeBase && self.base.is_none() {
            return Err(BuildError::Codegen {
                path: shown,
                source: crate::Error::Function(
                    "runtime base parameters need a base-parameter source (Builder::base_parameters)"
                        .into(),
                ),
            });
        }
        if runtime && self.model_impl {
            return Err(BuildError::ModelImplNeedsConstantParameters { path: shown });
        }
        let robot = model::load(path).map_err(BuildError::Description)?;
        let codegen = |source: crate::Error| BuildError::Codegen {
            path: shown.clone(),
            source,
        };
        let functions = self.selection(&robot, metadata)?;
        let floating_only = crate::floating::only_floating(&functions)
            && self.parameters == Parameters::Constant
            && self.base.is_none();
        let outputs = if floating_only {
            RobotOutputs::floating_only(&robot).map_err(codegen)?
        } else {
            self.outputs(&robot, &functions, &shown)?
        };
        let kinds = if functions.is_empty() {
            outputs.kinds()
        } else {
            outputs.select(&functions).map_err(codegen)?
        };
        let loops = [Kind::LoopResidual, Kind::LoopJacobian, Kind::LoopGamma];
        if self.model_impl && !robot.loops.is_empty() && !loops.iter().all(|k| kinds.contains(k)) {
            return Err(BuildError::ModelImplNeedsLoops { path: shown });
        }
        let pipeline = Pipeline::new(self.opt);
        let (mut unit, mut reports) = outputs.compile(&kinds, &pipeline).map_err(codegen)?;
        if precision == Precision::F32 {
            let ranges = crate::passes::sum_order::Ranges::for_robot(&robot, &unit.joints);
            crate::passes::sum_order::apply(&mut unit, &mut reports, &ranges, &pipeline);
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

    /// The functions to generate: [`Builder::functions`], or, for a floating-base
    /// robot too large for the Lagrange–Euler derivation (and no
    /// [`Builder::model_impl`], which needs it), its floating functions, said in a
    /// `cargo:warning` with the other cargo metadata (as `sdem build` notes it).
    fn selection(
        &self,
        robot: &Robot,
        metadata: &mut dyn std::io::Write,
    ) -> Result<Vec<String>, BuildError> {
        if !self.functions.is_empty() || self.model_impl {
            return Ok(self.functions.clone());
        }
        match crate::floating::default_selection(robot) {
            Some((names, note)) => {
                if self.cargo_metadata {
                    writeln!(metadata, "cargo:warning={note}").map_err(BuildError::Metadata)?;
                }
                Ok(names)
            }
            None => Ok(Vec::new()),
        }
    }

    /// The symbolic model of `functions` (every function when empty), as outputs
    /// with this builder's parameters.
    fn outputs(
        &self,
        robot: &Robot,
        functions: &[String],
        shown: &str,
    ) -> Result<RobotOutputs, BuildError> {
        let runtime = self.parameters != Parameters::Constant;
        let mut options = derive_options_for(functions, self.method, robot);
        options.regressor |= runtime || self.base.is_some();
        let model = Model::derive(robot, &options).map_err(|e| BuildError::Derive {
            path: shown.to_string(),
            message: e.to_string(),
        })?;
        let codegen = |source: crate::Error| BuildError::Codegen {
            path: shown.to_string(),
            source,
        };
        let mut outputs = RobotOutputs::from_model(&model)
            .map_err(codegen)?
            .with_robot(robot)
            .with_friction(robot)
            .map_err(codegen)?
            .with_method(self.method)
            .with_max_terms(self.max_terms);
        if let Some(source) = &self.base {
            let map = source
                .base_map(robot)
                .map_err(|e| codegen(crate::Error::Function(format!("base parameters: {e}"))))?;
            outputs = outputs.with_base_parameters(&map).map_err(codegen)?;
        }
        outputs = match self.parameters {
            Parameters::Constant => outputs,
            Parameters::Runtime => outputs.with_runtime_parameters().map_err(codegen)?,
            Parameters::RuntimeBase => outputs.with_runtime_base_parameters().map_err(codegen)?,
        };
        Ok(outputs)
    }
}

/// What the deriver must produce for a function selection (`[]` = every
/// function): frames only for `fk_*`/`jacobian_*`, the regressor and the loop
/// equations only when asked for. `sdem build` uses the same rule.
pub fn derive_options(functions: &[String]) -> DeriveOptions {
    let all = functions.is_empty();
    let wants = |p: &dyn Fn(&str) -> bool| all || functions.iter().any(|f| p(f));
    DeriveOptions {
        frames: if wants(&|f| f.starts_with("fk") || f.starts_with("jacobian")) {
            FrameSelection::All
        } else {
            FrameSelection::Named(Vec::new())
        },
        jacobians: wants(&|f| f.starts_with("jacobian")),
        regressor: wants(&|f| f == "regressor" || f == "base_regressor"),
        loops: wants(&|f| f.starts_with("loop")),
        ..DeriveOptions::dynamics()
    }
}

/// [`derive_options`] for a derivation route: with [`Method::Recursive`] (or
/// [`Method::Articulated`]) on a robot
/// the recursions apply to ([`RobotOutputs::recursion_applies`]), the
/// Lagrange–Euler polynomials of M, h, g, τ and the regressor are not derived at
/// all (the recursions make the dynamics functions, their derivatives, the
/// regressor and `potential_energy`, with operation counts polynomial in the
/// tree's size, [`crate::lower`]).
/// `sdem build --method ne` and [`Builder::method`] use it.
pub fn derive_options_for(functions: &[String], method: Method, robot: &Robot) -> DeriveOptions {
    let mut options = derive_options(functions);
    let recursive = matches!(method, Method::Recursive | Method::Articulated);
    if recursive && RobotOutputs::recursion_applies(robot) {
        options.mass_matrix = false;
        options.coriolis = false;
        options.gravity = false;
        options.inverse_dynamics = false;
        options.regressor = false;
    }
    options
}

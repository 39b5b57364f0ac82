//! The sdem code generator: from symbolic outputs to straight-line code.
//!
//! ```text
//! SopFunction   polynomials in cos/sin/value symbols      sop, passes::{merge, structure, trig}
//!   │ lowering  literal, or Horner-factored               lower, lower::factor
//!   ▼
//! Program       hash-consed expression DAG               ir, passes::{fold, cse, dce, schedule}
//!   │ backend
//!   ▼
//! robot.h + robot.c | robot.rs | robot.wgsl              backend::{c, rust, wgsl}
//! ```
//!
//! The IR's meaning is written once, in [`ir`]. [`passes::Pipeline`] runs the
//! optimiser; every pass preserves value and never makes code worse.
//! [`api::generate`] is the one driver: from a robot and [`api::Options`] it
//! selects the functions ([`api::catalogue`]), derives what their routes need,
//! builds the symbolic outputs ([`robot`]) and makes every function by its
//! candidate lowerings ([`api::routes`]: the Lagrange–Euler polynomials, the
//! recursions of [`lower`], the derivatives of [`diff`]), keeping the cheapest.
//! [`function`] is the polynomial interface, [`backend`] the code writers.
//!
//! # From `build.rs`
//!
//! The common use is a build script that turns a robot description into a Rust
//! module in `OUT_DIR`. Add the generator as a build dependency:
//!
//! ```toml
//! [build-dependencies]
//! sdem-codegen = "0.1"
//! ```
//!
//! and call [`compile`] (every function, `f64`, `-O2`) or configure a
//! [`Builder`]:
//!
//! ```no_run
//! // build.rs
//! use sdem_codegen::backend::Precision;
//!
//! fn main() {
//!     sdem_codegen::compile("robot/puma560.toml").unwrap();
//!     sdem_codegen::Builder::new()
//!         .functions(["inverse_dynamics", "mass_matrix", "gravity"])
//!         .precision(Precision::F32)
//!         .file_name("puma560_f32")
//!         .compile("robot/puma560.toml")
//!         .unwrap();
//! }
//! ```
//!
//! `Builder::new().target(Target::Wgsl)` writes `NAME.wgsl` instead: f32 compute
//! kernels evaluating one state per invocation (see [`backend::wgsl`]; the
//! CLI's `sdem build robot.toml --target wgsl`).
//!
//! Files are written only when their content changed and start with an
//! `@generated` line; the build script reruns when the description changes. A
//! bad description fails the build with the rendered diagnostic, pointing at the
//! offending line. The generated module has no dependencies (with
//! [`Builder::no_std`], only `libm`) and is included where it is used:
//!
//! ```ignore
//! // src/lib.rs (OUT_DIR exists only in a cargo build, hence `ignore` here;
//! // examples/downstream in the repository compiles exactly this)
//! pub mod puma560 {
//!     include!(concat!(env!("OUT_DIR"), "/puma560.rs"));
//! }
//!
//! let q = [0.0; puma560::DOF];
//! let mut g = [0.0; puma560::DOF];
//! puma560::gravity(&q, &mut g);
//! ```
//!
//! With [`Builder::model_impl`] the module also has `pub struct Model`, an
//! `impl sdem_num::DynamicsModel` over the generated functions, so sdem-num's
//! integrators run on generated code (the including crate depends on sdem-num).
#![deny(missing_docs)]

pub mod api;
pub mod backend;
pub mod base;
pub mod builder;
pub mod diff;
pub mod friction;
pub mod function;
pub mod ir;
pub mod lower;
pub mod params;
pub mod passes;
pub mod robot;
pub mod sop;

pub use diff::{adjoint, derivatives, tangent};
use lower::chain;
pub use lower::{aba, crba, floating, rnea};

pub use api::{generate, Options};
pub use builder::{compile, BuildError, Builder};
pub use ir::{Expr, Handle, OpCounts, Program};
pub use passes::{OptLevel, Pipeline};

/// Errors of the code generator.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A program broke an IR invariant.
    #[error("invalid program: {0}")]
    Verify(#[from] ir::verify::VerifyError),
    /// The IR text form could not be read.
    #[error("IR text, line {line}: {message}")]
    Parse {
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// Evaluation was called with arrays that do not fit the program.
    #[error("evaluation: {0}")]
    Eval(String),
    /// A symbolic output has the wrong number of entries.
    #[error("{what} has {found} entries, expected {expected}")]
    Size {
        /// The output.
        what: String,
        /// Its number of entries.
        found: usize,
        /// The number it must have (e.g. `6` or `6×10`).
        expected: String,
    },
    /// No ring variable stands for an input element.
    #[error("no ring variable stands for {array}[{index}]")]
    NoRingVariable {
        /// The input array.
        array: String,
        /// The element.
        index: usize,
    },
    /// A function needs a symbolic output that was not derived.
    #[error("{function}: {what} was not derived")]
    NotDerived {
        /// The function (or the configuration step) asking.
        function: String,
        /// The missing output.
        what: String,
    },
    /// A function has no Lagrange–Euler (polynomial) form.
    #[error("{function} has no Lagrange-Euler form (it is composed of compiled programs)")]
    NoPolynomialForm {
        /// The function.
        function: String,
    },
    /// A configuration step of [`robot::RobotOutputs`] came in the wrong order.
    #[error("{0}")]
    Order(#[from] robot::OrderError),
    /// The robot and the symbolic model disagree on the number of coordinates.
    #[error("the robot has {robot} coordinates, the model {model}")]
    Coordinates {
        /// The robot's.
        robot: usize,
        /// The model's.
        model: usize,
    },
    /// A joint with friction is not an independent coordinate.
    #[error("joint `{joint}` has friction but is not an independent coordinate")]
    FrictionOnDependent {
        /// The joint.
        joint: String,
    },
    /// More plain ring variables are needed than the ring has.
    #[error("{what} do not fit the ring's {max} plain variables")]
    PlainVariables {
        /// What needs them (e.g. "the friction of 9 joints").
        what: String,
        /// The ring's number of plain variables.
        max: usize,
    },
    /// A WGSL kernel reads one state per invocation, and a robot without degrees
    /// of freedom has none.
    #[error(
        "the robot has no degrees of freedom: a WGSL kernel reads one state per invocation \
         and there is none (the C and Rust targets generate its frames' constant poses)"
    )]
    WgslWithoutState,
    /// A constant is outside the range of the generated code's precision.
    #[error("constant {value:?} does not fit in {precision}")]
    ConstantRange {
        /// The constant.
        value: f64,
        /// The type, as the target calls it (`an f32`, `a float`).
        precision: &'static str,
    },
    /// A generated item needs a function that was not generated.
    #[error("the {item} needs {function} among the generated functions")]
    NeedsFunction {
        /// The item (e.g. `DynamicsModel impl`).
        item: &'static str,
        /// The function.
        function: String,
    },
    /// An operand reached a backend without a name (a scheduling bug).
    #[error("operand without a name")]
    UnnamedOperand,
    /// The WGSL workgroup size is out of range.
    #[error("workgroup size {size} is outside 1..={max} (WebGPU's default limit)")]
    WorkgroupSize {
        /// The size asked for.
        size: u32,
        /// The largest allowed.
        max: u32,
    },
    /// No candidate lowering makes a function for this robot.
    #[error("{function}: no route makes this function for this robot")]
    NoRoute {
        /// The function.
        function: String,
    },
    /// The name is not one of the floating-base functions.
    #[error("{name} is not a floating function ({})", known.join(", "))]
    NotFloating {
        /// The name as given.
        name: String,
        /// The floating functions.
        known: Vec<String>,
    },
    /// A base-parameter map does not fit.
    #[error("{0}")]
    BaseMap(#[from] base::BaseMapError),
    /// A polynomial function description is inconsistent.
    #[error("function {function:?}: {problem}")]
    Description {
        /// The function.
        function: String,
        /// What is wrong.
        problem: function::Problem,
    },
    /// A linear solve appended to a function does not fit it.
    #[error("solve: {0}")]
    Solve(#[from] lower::solve::SolveError),
    /// A program lacks an input array a transformation needs.
    #[error("{program}: no input {input:?}")]
    NoInput {
        /// The program.
        program: String,
        /// The input array.
        input: String,
    },
    /// A program has an input array a transformation cannot feed.
    #[error("{program}: unexpected input {input:?}")]
    UnexpectedInput {
        /// The program.
        program: String,
        /// The input array.
        input: String,
    },
    /// A program lacks an output array a transformation needs.
    #[error("{program}: no output {output:?}")]
    NoOutput {
        /// The program.
        program: String,
        /// The output array.
        output: String,
    },
    /// A selected function name is not one of the robot's.
    #[error("unknown function {name:?}; this robot has: {}", known.join(", "))]
    UnknownFunction {
        /// The name as given.
        name: String,
        /// The robot's function names.
        known: Vec<String>,
    },
    /// A floating-base function was asked of a robot without a free floating tree.
    #[error(
        "{name} needs a floating base (`base = \"floating\"`) and no couplings (and constant \
         parameters)"
    )]
    NeedsFloatingBase {
        /// The name as given.
        name: String,
    },
    /// Two functions would have one name.
    #[error(
        "two functions would be named {name:?}: {first} and {second}; rename one of the frames"
    )]
    NameClash {
        /// The shared name.
        name: String,
        /// What the first is.
        first: String,
        /// What the second is.
        second: String,
    },
    /// The base regressor or runtime base parameters were asked for without a base map.
    #[error(
        "the base regressor and runtime base parameters need the base parameters \
         (Options::base, Builder::base_parameters)"
    )]
    NeedsBaseMap,
    /// A function other than a frame's pose was asked of a robot without degrees
    /// of freedom (its values would be empty).
    #[error(
        "{function}: the robot has no degrees of freedom, so this function has no values; \
         only the frames' forward kinematics (fk_FRAME, constant) are generated"
    )]
    NoDegreesOfFreedom {
        /// The function's name.
        function: String,
    },
    /// A function that inverts the mass matrix was asked of a robot whose mass
    /// matrix is singular ([`api::driver::massless_coordinates`]).
    #[error(
        "{function}: the mass matrix is singular: {} move only massless links (give a link \
         below them mass and inertia, or make the joints fixed)",
        joints.join(", ")
    )]
    SingularMassMatrix {
        /// The function's name.
        function: String,
        /// The coordinates whose rows and columns of the mass matrix are zero.
        joints: Vec<String>,
    },
    /// The symbolic derivation failed.
    #[error("deriving the model: {0}")]
    Derive(#[from] sdem_dynamics::DeriveError),
    /// A function's Lagrange–Euler form is larger than the expression-size budget.
    #[error(
        "{function}: the Lagrange-Euler form has {terms} terms, over the budget of {limit} \
         (--max-terms); {hint}"
    )]
    Budget {
        /// The function.
        function: String,
        /// Its number of polynomial terms.
        terms: usize,
        /// The budget.
        limit: usize,
        /// What to try instead.
        hint: String,
    },
    /// Writing output failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// Results of the code generator.
pub type Result<T> = std::result::Result<T, Error>;

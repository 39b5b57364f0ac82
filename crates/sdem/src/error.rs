//! The errors of the library's harnesses ([`crate::verify`], [`crate::base`]).

use std::path::PathBuf;

/// What went wrong checking or evaluating generated code.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The numeric reference failed.
    #[error(transparent)]
    Oracle(#[from] sdem_num::OracleError),
    /// The code generator (or its evaluator) failed.
    #[error(transparent)]
    Codegen(#[from] sdem_codegen::Error),
    /// Identifying the base parameters failed.
    #[error(transparent)]
    Identify(#[from] sdem_num::identify::IdentifyError),
    /// The reference's mass matrix is singular at a state.
    #[error("the reference's {}mass matrix is singular", if *.floating { "floating " } else { "" })]
    SingularReference {
        /// Whether it is the floating-base one.
        floating: bool,
    },
    /// A floating-base state has fewer than the base's six coordinates.
    #[error("a floating base has six coordinates first")]
    BaseCoordinates,
    /// The base regressor was checked without its base columns.
    #[error("no base regressor")]
    NoBaseColumns,
    /// The reference has no counterpart of a function.
    #[error("no reference for {0}")]
    NoReference(String),
    /// A function reads an input array no state holds.
    #[error("unknown input array `{0}`")]
    UnknownInput(String),
    /// A state's array is shorter than a function's input.
    #[error("input `{name}` needs {len} values")]
    InputLength {
        /// The input array.
        name: String,
        /// Its length.
        len: usize,
    },
    /// The C files `sdem build` writes are not in the directory.
    #[error(
        "`{}` not found: run `sdem build` for this robot with `-o {}` (and the same --name)",
        .file.display(),
        .dir.display()
    )]
    SourcesMissing {
        /// The missing file.
        file: PathBuf,
        /// The directory searched.
        dir: PathBuf,
    },
    /// No scratch directory could be made.
    #[error("cannot create a scratch directory in `{}`", .0.display())]
    ScratchDir(PathBuf),
    /// A file or process operation failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The C compiler rejected the generated code and its driver.
    #[error("`{compiler}` failed on `{}`:\n{stderr}", .source_file.display())]
    Compile {
        /// The compiler.
        compiler: String,
        /// The generated source.
        source_file: PathBuf,
        /// What it printed.
        stderr: String,
    },
    /// A caller's evaluator of the generated functions (a JIT, an engine) failed.
    #[error("evaluating a generated function: {0}")]
    Evaluate(Box<dyn std::error::Error + Send + Sync>),
    /// The compiled driver failed or printed something else than numbers.
    #[error("the compiled driver {0}")]
    Driver(String),
    /// The compiled driver printed another number of results than calls made.
    #[error(
        "the compiled code printed {printed} results for {calls} calls (functions missing or \
         with other signatures than this robot's?)"
    )]
    ResultCount {
        /// Results printed.
        printed: usize,
        /// Calls made.
        calls: usize,
    },
}

impl Error {
    /// An in-process engine's failure ([`crate::engine`]), as [`Error::Evaluate`].
    pub fn engine(e: crate::engine::Error) -> Error {
        Error::Evaluate(Box::new(e))
    }
}

/// Results of the library's harnesses.
pub type Result<T> = std::result::Result<T, Error>;

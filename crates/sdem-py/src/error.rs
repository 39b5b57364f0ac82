//! The crate's errors, one enum; [`crate::python`] turns each into a Python exception.

/// What can go wrong between a description file and an evaluated function.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The description could not be loaded: the rendered diagnostics (file, line, field).
    #[error("{0}")]
    Description(String),
    /// The symbolic derivation failed.
    #[error("deriving the model: {0}")]
    Derive(#[from] sdem_dynamics::DeriveError),
    /// Lowering, optimising, evaluating or writing the programs failed.
    #[error(transparent)]
    Codegen(#[from] sdem_codegen::Error),
    /// Preparing the programs for the engine (the JIT's native code), or calling
    /// them, failed.
    #[error("engine: {0}")]
    Engine(#[from] sdem::engine::Error),
    /// The numeric side (base parameters, the reference of `verify`) failed.
    #[error("{0}")]
    Numeric(String),
    /// A value given by the caller is not one the option takes.
    #[error("{name}: {message}")]
    Option {
        /// The option (a keyword argument's name).
        name: String,
        /// What is wrong and what is accepted.
        message: String,
    },
    /// An input array does not fit the function.
    #[error("{argument}: {message}")]
    Array {
        /// The argument (the function's input name: `q`, `qd`, …).
        argument: String,
        /// What is wrong with it.
        message: String,
    },
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

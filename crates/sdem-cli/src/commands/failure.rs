//! Why a command failed, and how it is shown: the libraries' typed errors are kept
//! as they are until [`Failure::report`] renders them, once, as `error: …`.

use std::process::ExitCode;

/// A command's failure: a library error, or a message of the command's own.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// The code generator (or its evaluator) failed.
    #[error(transparent)]
    Codegen(#[from] sdem_codegen::Error),
    /// The library's harnesses (verify, base parameters) failed.
    #[error(transparent)]
    Harness(#[from] sdem::error::Error),
    /// An in-process engine (the JIT or the interpreter) failed.
    #[error(transparent)]
    Engine(#[from] sdem::engine::Error),
    /// The numeric reference failed.
    #[error(transparent)]
    Oracle(#[from] sdem_num::OracleError),
    /// Identification failed.
    #[error(transparent)]
    Identify(#[from] sdem_num::identify::IdentifyError),
    /// A solver or the simulation failed.
    #[error(transparent)]
    Solver(#[from] sdem_num::SolverError),
    /// The symbolic derivation failed.
    #[error(transparent)]
    Derive(#[from] sdem_dynamics::DeriveError),
    /// A state does not fit the ring's symbols.
    #[error(transparent)]
    Symbols(#[from] sdem_dynamics::SymbolError),
    /// Drawing the robot failed.
    #[error(transparent)]
    View(#[from] sdem_cli::view::ViewError),
    /// Writing a file failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The command's own message (bad arguments, unreadable input, …).
    #[error("{0}")]
    Message(String),
    /// The diagnostics were printed already (a description that does not load).
    #[error("")]
    Reported,
}

impl From<String> for Failure {
    fn from(message: String) -> Failure {
        Failure::Message(message)
    }
}

impl From<&str> for Failure {
    fn from(message: &str) -> Failure {
        Failure::Message(message.to_string())
    }
}

impl Failure {
    /// Prints the failure as `error: …` (nothing more when it was reported already)
    /// and gives the command's exit code.
    pub fn report(&self) -> ExitCode {
        if !matches!(self, Failure::Reported) {
            eprintln!("error: {self}");
        }
        ExitCode::from(1)
    }
}

//! Errors of the numeric reference.

use thiserror::Error;

/// What can go wrong building an [`Oracle`](super::Oracle) or calling it.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum OracleError {
    /// A vector argument has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    WrongLength {
        /// Which argument.
        what: &'static str,
        /// The length the robot requires.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An output buffer has the wrong shape.
    #[error("{what} has shape {got:?}, expected {expected:?}")]
    WrongShape {
        /// Which buffer.
        what: &'static str,
        /// The shape (rows, columns) the robot requires.
        expected: (usize, usize),
        /// The shape given.
        got: (usize, usize),
    },
    /// No frame has this name.
    #[error("the robot has no frame named `{0}`")]
    UnknownFrame(String),
    /// No body has this index.
    #[error("the robot has no body {0}")]
    UnknownBody(usize),
    /// The robot breaks an invariant of the `Robot` IR (see `sdem_dynamics::robot`).
    #[error("invalid robot: {0}")]
    InvalidRobot(String),
}

/// The result type of the numeric reference.
pub type Result<T> = std::result::Result<T, OracleError>;

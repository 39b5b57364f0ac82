//! Errors of the solvers (forward dynamics, integration, closed chains, simulation).

use thiserror::Error;

/// What can go wrong while solving or simulating.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SolverError {
    /// The dynamics model failed (its message).
    #[error("dynamics model: {0}")]
    Model(String),
    /// A vector or buffer has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    WrongLength {
        /// Which argument.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// The mass matrix is singular (not positive definite): some joints move only
    /// massless links.
    #[error(
        "the mass matrix is singular at this configuration (smallest eigenvalue {min_eigenvalue:.3e}, largest {max_eigenvalue:.3e}); joints involved: {}; give the links they move a mass or inertia, or fix those joints",
        joints.join(", ")
    )]
    SingularMassMatrix {
        /// The coordinates that take part in the near-null directions of `D`.
        joints: Vec<String>,
        /// The smallest eigenvalue of `D`.
        min_eigenvalue: f64,
        /// The largest eigenvalue of `D`.
        max_eigenvalue: f64,
    },
    /// The closed chain is at (or near) a singular configuration: the constraint Jacobian
    /// lost rank, or the chosen independent coordinates no longer determine the others.
    #[error(
        "singular configuration: {reason}; singular values {}",
        fmt_values(singular_values)
    )]
    SingularConfiguration {
        /// What lost rank, in words.
        reason: String,
        /// The singular values of the matrix that lost rank, largest first.
        singular_values: Vec<f64>,
    },
    /// The loop-closure equations could not be satisfied (projection did not converge).
    #[error("cannot assemble the loops: residual {residual:.3e} after {iterations} Gauss–Newton iterations")]
    ProjectionFailed {
        /// The residual norm `‖Φ‖` reached.
        residual: f64,
        /// Iterations used.
        iterations: usize,
    },
    /// The adaptive integrator needed a step smaller than it can take.
    #[error("step size underflow at t = {t}: step {h:.3e} (the problem may be stiff or singular; try --method implicit)")]
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// The rejected step.
        h: f64,
    },
    /// Newton's method of the implicit integrator did not converge.
    #[error("Newton iteration did not converge at t = {t} (step {h:.3e}); reduce the step")]
    NewtonFailed {
        /// Time of the step.
        t: f64,
        /// The step size.
        h: f64,
    },
    /// The state became non-finite.
    #[error("the state became non-finite at t = {0}")]
    NonFinite(f64),
    /// A linear-algebra routine failed (its message).
    #[error("linear algebra: {0}")]
    LinearAlgebra(String),
    /// The torque-distribution problem has no solution within the limits, or the QP solver
    /// failed.
    #[error("torque distribution: {0}")]
    TorqueDistribution(String),
    /// Invalid settings or input.
    #[error("{0}")]
    Invalid(String),
}

fn fmt_values(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.3e}")).collect();
    format!("[{}]", parts.join(", "))
}

/// The result type of the solvers.
pub type SolverResult<T> = std::result::Result<T, SolverError>;

/// Checks a slice length.
pub(crate) fn check_len(what: &'static str, v: &[f64], expected: usize) -> SolverResult<()> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(SolverError::WrongLength {
            what,
            expected,
            got: v.len(),
        })
    }
}

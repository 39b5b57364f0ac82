//! Identification of inertial parameters from measured motion and torque.
//!
//! The joint torques are linear in the standard inertial parameters,
//! `τ = Y(q, q̇, q̈) π` ([`Oracle::regressor`](crate::Oracle::regressor)), but not every
//! parameter moves `τ`: some never do, others only in fixed combinations. The pipeline:
//!
//! 1. [`BaseParameters`]: the identifiable combinations `π_b = K π`, found numerically
//!    from `Y` stacked over random states, with `Y π = Y_b π_b` for the reduced regressor
//!    `Y_b` (the columns of `Y` named by [`BaseParameters::independent`]).
//! 2. [`observe`] stacks `Y_b` and `τ` over measured samples; [`least_squares`] fits
//!    `π_b` with standard deviations, the condition number and the residual RMS;
//!    [`observe_with_friction`] adds viscous and Coulomb friction per joint;
//!    [`weighted_least_squares`] weighs each joint by its estimated noise
//!    ([`noise_weights`]).
//! 3. [`consistent_fit`]: a semidefinite program (clarabel) for standard parameters
//!    whose every body has a positive semi-definite pseudo-inertia, as close to the data
//!    as the least-squares fit allows.
//! 4. [`FourierTrajectory`]: excitation trajectories (finite Fourier series) and the
//!    condition number they give ([`excitation_condition`]).
//! 5. [`savitzky_golay`]: zero-phase estimates of `q̇`, `q̈` from sampled `q`.
//!
//! Robots with loop closures are not supported (their regressor needs the constraint
//! projection): every function here fails with [`IdentifyError::Loops`] for them.
//!
//! ```
//! use sdem_num::{fixtures, identify::BaseParameters};
//!
//! let robot = fixtures::planar_two_link(0.5, 0.8, 2.0, 1.5);
//! let base = BaseParameters::find(&robot).unwrap();
//! // Gravity in the plane: mx1 + l1 m2, my1, Izz1 + l1² m2, mx2, my2, Izz2.
//! assert_eq!(base.count(), 6);
//! assert_eq!(base.expression(0), "mx_b1 + 0.5 m_b2");
//! assert_eq!(base.expression(2), "Izz_b1 + 0.25 m_b2");
//! ```

mod base;
mod consistent;
mod derivative;
mod excitation;
mod least_squares;

use thiserror::Error;

pub use base::{pseudo_inertia, BaseParameters, BASE_TOLERANCE, PARAMETER_NAMES};
pub use consistent::{consistent_fit, ConsistentFit, ConsistentOptions};
pub use derivative::{savitzky_golay, Derivatives, SavitzkyGolay};
pub use excitation::{excitation_condition, FourierTrajectory};
pub use least_squares::{
    least_squares, noise_weights, observe, observe_with_friction, weighted_least_squares, Fit,
    Observation, Sample,
};

use crate::reference::OracleError;

/// What can go wrong during identification.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum IdentifyError {
    /// The numeric reference rejected the robot or a state.
    #[error(transparent)]
    Oracle(#[from] OracleError),
    /// The robot has loop closures.
    #[error("identification of robots with loop closures is not supported ({0} closures)")]
    Loops(usize),
    /// A vector has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    WrongLength {
        /// Which argument.
        what: String,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// Fewer equations than unknowns.
    #[error("{rows} torque equations for {parameters} base parameters: record more samples")]
    TooFewSamples {
        /// Stacked torque equations.
        rows: usize,
        /// Parameters to estimate.
        parameters: usize,
    },
    /// The samples' times do not increase.
    #[error("time does not increase at sample {index} (t = {t})")]
    TimeNotIncreasing {
        /// The sample (0-based) whose time is not after its predecessor's.
        index: usize,
        /// Its time.
        t: f64,
    },
    /// A filter setting is out of range.
    #[error("invalid filter: {0}")]
    Filter(String),
    /// A decomposition failed.
    #[error("linear algebra: {0}")]
    LinearAlgebra(String),
    /// The semidefinite program could not be solved.
    #[error("consistent fit: {0}")]
    Solver(String),
}

/// Results of identification.
pub type Result<T> = std::result::Result<T, IdentifyError>;

fn check_len(what: &str, v: &[f64], expected: usize) -> Result<()> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(IdentifyError::WrongLength {
            what: what.to_string(),
            expected,
            got: v.len(),
        })
    }
}

#[cfg(test)]
mod tests;

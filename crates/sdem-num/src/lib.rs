//! Numeric robot dynamics for sdem.
//!
//! - [`reference`](mod@reference): the independent spatial-algebra reference ([`Oracle`]): RNEA, CRBA,
//!   gravity and bias, poses, frame Jacobians, velocities and accelerations, the inertial
//!   regressor, loop-closure equations.
//! - [`fixtures`]: robots built in code (textbook arms, random trees) for tests and benches.
//! - [`model_trait`]: the [`DynamicsModel`] interface simulation code is written against,
//!   implemented by the reference ([`OracleModel`]).
//! - [`forward`]: tree forward dynamics `q̈ = D⁻¹(τ − h − g)` ([`ForwardDynamics`]).
//! - [`identify`]: inertial-parameter identification: base parameters, least squares,
//!   physically consistent fits (an SDP), excitation trajectories, derivative filters.
//! - [`integrate`]: RK4, semi-implicit Euler, Dormand–Prince 5(4), backward Euler.
//! - [`constrained`]: closed chains (augmentation, reduction, projection, inverse dynamics
//!   and torque distribution).
//! - [`simulate`](mod@simulate): the simulation driver behind `sdem simulate`.
#![deny(missing_docs)]

// clarabel's semidefinite cones call BLAS and LAPACK routines that the final link must
// provide: naming sdem-lapack links its Rust ones (the `openblas` feature links the
// system OpenBLAS instead).
#[cfg(not(feature = "openblas"))]
use sdem_lapack as _;

pub mod constrained;
pub mod error;
pub mod fixtures;
pub mod forward;
pub mod identify;
pub mod integrate;
pub mod linalg;
pub mod model_trait;
pub mod reference;
pub mod simulate;

pub use error::{SolverError, SolverResult};
pub use forward::ForwardDynamics;
pub use model_trait::{DynamicsModel, OracleModel};
pub use reference::{Alignment, Oracle, OracleError, PARAMETERS_PER_BODY};

//! Robot models and the symbolic dynamics deriver of sdem.
//!
//! [`robot`] holds the `Robot` IR that every later stage reads; [`model`] holds the
//! front ends (robot.toml) that produce it, with validation and diagnostics.
#![deny(missing_docs)]

pub mod derive;
pub mod estimate;
pub mod kinematics;
pub mod model;
pub mod poly_matrix;
pub mod report;
pub mod robot;
pub mod symbols;

pub use derive::{
    Christoffel, CoriolisMethod, DeriveError, DeriveOptions, FrameKinematics, FrameSelection,
    LoopEquations, Model, PARAMETERS_PER_BODY,
};
pub use estimate::{estimate_terms, Estimate, FrameEstimate};
pub use poly_matrix::PolyMatrix;
pub use report::{DeriveReport, GroupReport, OutputGroup, Progress};
pub use robot::{
    Base, Body, BodyId, Coupling, Frame, FrameId, Friction, Inertia, Joint, JointId, JointKind,
    Limits, LoopClosure, LoopKind, Robot, Transform,
};
pub use symbols::{JointCoordinate, Symbol, SymbolError, Symbols};

//! Robot models and the symbolic dynamics deriver of sdem.
//!
//! [`robot`] holds the `Robot` IR that every later stage reads.
#![deny(missing_docs)]

pub mod robot;

pub use robot::{
    Base, Body, BodyId, Coupling, Frame, FrameId, Inertia, Joint, JointId, JointKind, Limits,
    LoopClosure, LoopKind, Robot, Transform,
};

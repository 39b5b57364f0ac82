//! The symbolic outputs of one robot ([`RobotOutputs`]): the deriver's
//! polynomials, the tree the recursions run on, the friction, the base map and
//! the parameters, built once ([`RobotOutputs::from_model`] and the `with_`
//! steps, which [`crate::api::generate`] applies from its options), then
//! compiled function by function ([`RobotOutputs::compile`]).
//!
//! Which functions exist, what they take and what they return is the
//! catalogue's ([`crate::api::catalogue`]); how each is made, the routes'
//! ([`crate::api::routes`]). The parts: [`build`] (construction), [`functions`]
//! (each kind's Lagrange–Euler [`Function`]), [`compile`] (the loop over kinds).
//!
//! The floating functions exist for floating-base trees without couplings
//! (see [`crate::floating`]); their `q`, `qd`, `qdd` are the tree joints after
//! the base's six coordinates.
//!
//! A frame named `dot_x` next to a frame `x` would give two functions named
//! `jacobian_dot_x`; selecting that name, or compiling both, fails with an error
//! naming both frames ([`crate::Error::NameClash`]) rather than renaming either.
//!
//! Derivative matrices are row-major: row i is output i, column k is variable k.
//!
//! With runtime parameters ([`RobotOutputs::with_runtime_parameters`]) the five
//! dynamics functions take one more input `pi` (p), after the others: the
//! standard inertial parameters in the regressor's column order ([`crate::params`]).
//!
//! Joint friction ([`crate::friction`]) is always the function `friction`; it
//! enters the dynamics only when switched on ([`RobotOutputs::with_friction`], or
//! [`RobotOutputs::with_friction_switch`] with `true`): then it adds `tau_f` to
//! `inverse_dynamics` (and its derivatives) and to the bias of
//! `forward_dynamics`, and two columns per joint with friction to the regressor.

pub mod build;
pub mod compile;
pub mod functions;

/// A `with_` step of [`RobotOutputs`] that came in the wrong order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum OrderError {
    /// The parameters were made runtime inputs twice.
    #[error("runtime parameters are already set")]
    RuntimeTwice,
    /// The base map came after the runtime parameters.
    #[error("give the base map before making the parameters runtime inputs")]
    BaseAfterRuntime,
    /// Friction came twice, or after the base map or the runtime parameters.
    #[error("friction must be added once, before the base map and runtime parameters")]
    Friction,
}

use sdem_dynamics::Robot;
use sdem_poly::Poly;

use crate::api::catalogue::Catalogue;
pub use crate::api::catalogue::Kind;
pub use crate::api::options::{Method, Parameters};
use crate::backend::UnitJoint;
use crate::base::BaseOutputs;
use crate::friction::FrictionOutputs;
use crate::function::VarMap;
use crate::Result;

/// A frame's kinematics.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameOutputs {
    /// The frame's name (any text).
    pub name: String,
    /// Its world transform, 4×4 row-major (16 polynomials).
    pub transform: Vec<Poly>,
    /// Its world-aligned Jacobian, 6×n row-major (rows: linear, then angular velocity),
    /// if derived.
    pub jacobian: Option<Vec<Poly>>,
}

/// The loop-closure equations of a closed chain, all loops stacked in
/// declaration order.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopOutputs {
    /// `Φ(q)`, m equations.
    pub residual: Vec<Poly>,
    /// `Φ_q(q)`, m×n row-major.
    pub jacobian: Vec<Poly>,
    /// `γ(q, qd) = −(Φ_q qd)_q qd`, m.
    pub gamma: Vec<Poly>,
}
/// The symbolic results for one robot.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotOutputs {
    /// The robot's name (any text).
    pub name: String,
    /// The independent coordinates in order.
    pub joints: Vec<UnitJoint>,
    /// What the ring variables mean, in terms of the arrays `q`, `qd` and `qdd`.
    pub vars: VarMap,
    /// The mass matrix D, n×n row-major.
    pub mass_matrix: Vec<Poly>,
    /// The Coriolis and centrifugal terms h(q, qd), n.
    pub coriolis: Vec<Poly>,
    /// The gravity terms g(q), n.
    pub gravity: Vec<Poly>,
    /// Frames with forward kinematics and Jacobians.
    pub frames: Vec<FrameOutputs>,
    /// The regressor Y, n×p row-major, and p; `None` if not derived.
    pub regressor: Option<(Vec<Poly>, usize)>,
    /// The potential energy of gravity V(q); `None` if not derived.
    pub potential_energy: Option<Poly>,
    /// The loop-closure equations of all loops, stacked; `None` for a tree or
    /// when not derived.
    pub loops: Option<LoopOutputs>,
    /// The robot itself, when inverse dynamics, Coriolis and gravity terms may also
    /// be lowered by the Newton–Euler recursion ([`crate::rnea`]); the cheaper form
    /// of each is kept.
    pub tree: Option<Robot>,
    /// Which derivation to use for the functions that have two (default [`Method::Auto`]).
    pub method: Method,
    /// The most polynomial terms a function's Lagrange–Euler form may have before it
    /// is lowered (`None`: no limit); see [`RobotOutputs::with_max_terms`].
    pub max_terms: Option<usize>,
    /// `Some(p)` when the inertial parameters are the runtime input `pi` (p) of the
    /// dynamics functions; see [`RobotOutputs::with_runtime_parameters`].
    pub runtime_parameters: Option<usize>,
    /// Joint friction as modelled (empty without); see [`crate::friction`].
    pub friction: FrictionOutputs,
    /// Whether the friction enters the dynamics functions (off: rigid-body
    /// dynamics, as Pinocchio's); see [`RobotOutputs::with_friction_switch`].
    pub friction_in_dynamics: bool,
    /// The base regressor, when a base map was given
    /// ([`RobotOutputs::with_base_parameters`]).
    pub base: Option<BaseOutputs>,
    /// Whether `pi` holds the base parameters rather than the standard ones
    /// ([`RobotOutputs::with_runtime_base_parameters`]).
    pub runtime_base: bool,
}

/// No friction, for [`RobotOutputs::dynamics_friction`] when it is switched off.
static NO_FRICTION: FrictionOutputs = FrictionOutputs {
    joints: Vec::new(),
    torque: Vec::new(),
};

impl RobotOutputs {
    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Which kinds these outputs can compile.
    pub fn catalogue(&self) -> Catalogue {
        Catalogue {
            frames: self.frames.iter().map(|f| f.name.clone()).collect(),
            jacobians: self
                .frames
                .iter()
                .map(|f| f.jacobian.is_some() || self.tree.is_some())
                .collect(),
            // The recursive lowerings make these without their polynomials.
            regressor: self.regressor.is_some()
                || self.tree.as_ref().is_some_and(|t| t.couplings.is_empty()),
            base: self.base.is_some(),
            potential_energy: self.potential_energy.is_some()
                || (self.tree.is_some() && self.runtime_parameters.is_none()),
            loops: self.loops.is_some(),
            friction: !self.friction.is_empty(),
            floating: self.tree.as_ref().is_some_and(crate::floating::applies),
        }
    }

    /// Every function of the default selection, in API order.
    pub fn kinds(&self) -> Vec<Kind> {
        self.catalogue().kinds()
    }

    /// The derivative functions (selectable by name, not in [`RobotOutputs::kinds`]).
    pub fn derivative_kinds(&self) -> Vec<Kind> {
        self.catalogue().derivative_kinds()
    }

    /// The number of loop-closure equations (0 for a tree).
    pub fn loop_equations(&self) -> usize {
        self.loops.as_ref().map_or(0, |l| l.residual.len())
    }

    /// The function name of a kind (`fk_` and `jacobian_` followed by the raw frame name).
    pub fn function_name(&self, kind: &Kind) -> String {
        self.catalogue().function_name(kind)
    }

    /// Selects functions by name ([`Catalogue::select`]).
    pub fn select(&self, names: &[String]) -> Result<Vec<Kind>> {
        self.catalogue().select(names)
    }

    /// Whether the recursions over the tree ([`crate::rnea`], [`crate::crba`], the
    /// kinematics) can make `robot`'s functions: trees and the spanning trees of
    /// closed chains, with couplings through [`crate::lower::coupled`] (every
    /// follower's leader an independent joint, as the loader resolves chains).
    pub fn recursion_applies(robot: &Robot) -> bool {
        robot
            .couplings
            .iter()
            .all(|c| robot.couplings.iter().all(|d| d.follower != c.leader))
    }

    /// Whether the Lagrange–Euler polynomials of M, c and g were derived (they are
    /// not when only the recursive route is wanted: [`crate::api::driver::plan`]).
    pub fn has_lagrange_euler_dynamics(&self) -> bool {
        !(self.mass_matrix.is_empty() || self.coriolis.is_empty() || self.gravity.is_empty())
            || self.dof() == 0
    }

    /// The friction that enters the dynamics: the modelled one when switched on,
    /// none otherwise.
    pub fn dynamics_friction(&self) -> &FrictionOutputs {
        if self.friction_in_dynamics {
            &self.friction
        } else {
            &NO_FRICTION
        }
    }
}

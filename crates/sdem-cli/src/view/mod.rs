//! Drawings of a robot at a configuration, as `sdem view` writes them.
//!
//! - [`config`]: the `--q joint=value,…` configuration, checked against the robot.
//! - [`scene`]: what is drawn, in world coordinates, from the numeric reference's
//!   forward kinematics ([`sdem_num::Oracle`]): links, joint axes, named frames,
//!   centres of mass and loop closures.
//! - [`svg`]: the scene in three orthographic views (front, side, top) and an
//!   isometric one at a common scale, with the kinematic tree as a graph beside them.
//! - [`html`]: one self-contained page that recomputes the forward kinematics from
//!   the exported model as sliders move, and evaluates the gravity torques and the
//!   mass matrix with the programs sdem generates for them.
//!
//! ```
//! use sdem_cli::view::{config, scene::Scene, svg};
//! use sdem_num::fixtures;
//!
//! let robot = fixtures::planar_two_link(1.0, 0.8, 2.0, 1.5);
//! let q = config::parse(&robot, "").unwrap().q;
//! let scene = Scene::at(&robot, &q).unwrap();
//! let drawing = svg::render(&robot, &scene);
//! assert!(drawing.starts_with("<svg"));
//! ```

pub mod config;
pub mod dynamics;
pub mod html;
pub mod json;
pub mod scene;
pub mod svg;

/// What can go wrong when drawing a robot.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// An entry of `--q` is not `joint=value`.
    #[error("`{0}` in --q is not of the form joint=value")]
    Malformed(String),
    /// `--q` names a joint the robot does not have.
    #[error("--q names joint `{name}`, which the robot does not have; its joints are: {known}")]
    UnknownJoint {
        /// The name given.
        name: String,
        /// The robot's independent joints, comma-separated.
        known: String,
    },
    /// `--q` sets a joint that follows another one through a coupling.
    #[error(
        "--q sets joint `{name}`, which follows `{leader}` (a coupling); set `{leader}` instead"
    )]
    Follower {
        /// The follower joint.
        name: String,
        /// The joint it follows.
        leader: String,
    },
    /// `--q` sets the same joint twice.
    #[error("--q sets joint `{0}` twice")]
    Duplicate(String),
    /// A value of `--q` is not a finite number.
    #[error("--q: the value `{value}` of joint `{name}` is not a finite number")]
    BadValue {
        /// The joint.
        name: String,
        /// The text given.
        value: String,
    },
    /// The numeric reference rejected the robot or the configuration.
    #[error("forward kinematics: {0}")]
    Kinematics(#[from] sdem_num::OracleError),
    /// Deriving or compiling the dynamics the page evaluates failed.
    #[error("deriving the gravity torques and the mass matrix: {0}")]
    Dynamics(#[from] sdem_codegen::Error),
    /// Evaluating those programs in process failed.
    #[error("evaluating the gravity torques and the mass matrix: {0}")]
    Engine(#[from] crate::engine::Error),
    /// A generated function reads more than `q`, which the page cannot supply.
    #[error(
        "deriving the gravity torques and the mass matrix: `{0}` reads more than q, which \
         the page cannot supply"
    )]
    ReadsMoreThanQ(String),
    /// The code generator made fewer functions than asked for.
    #[error(
        "deriving the gravity torques and the mass matrix: the code generator left out a \
         function"
    )]
    LeftOut,
}

/// The result of the drawing functions.
pub type Result<T> = std::result::Result<T, ViewError>;

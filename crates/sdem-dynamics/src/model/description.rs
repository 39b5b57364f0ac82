//! The front-end-neutral robot description.
//!
//! Every front end (robot.toml, URDF) first builds a [`Description`]: the robot as its
//! author wrote it — links, joints of every kind (composite ones included) with their
//! geometry, named frames, couplings and loop closures — each value remembering where
//! in the source it came from. [`validate`](super::validate) checks a description and
//! [`lower`](super::lower) turns a valid one into a [`Robot`](crate::Robot).
//!
//! Front ends fill in the format's defaults (e.g. a revolute joint's axis `[0, 0, 1]`)
//! and leave `Option`al what the author may omit and what validation needs to know
//! was given (offsets, limits, the actuated flag).

use nalgebra::{Matrix3, Vector3};

use super::diagnostic::Span;
use crate::robot::{Base, Friction, Inertia, Limits, LoopKind};

/// A value and where it was written (`None` when the front end cannot tell).
#[derive(Clone, Debug, PartialEq)]
pub struct Located<T> {
    /// The value.
    pub value: T,
    /// Its byte range in the source.
    pub span: Option<Span>,
}

impl<T> Located<T> {
    /// A value with a place.
    pub fn new(value: T, span: Option<Span>) -> Self {
        Located { value, span }
    }

    /// A value without a place (a default, or a front end without spans).
    pub fn unlocated(value: T) -> Self {
        Located { value, span: None }
    }
}

/// A robot as written by its author.
#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    /// The robot's name.
    pub name: Located<String>,
    /// Gravity in the world frame, m/s².
    pub gravity: Located<[f64; 3]>,
    /// Fixed or floating base.
    pub base: Located<Base>,
    /// Links in declaration order.
    pub links: Vec<LinkDesc>,
    /// Joints in declaration order.
    pub joints: Vec<JointDesc>,
    /// Named frames in declaration order.
    pub frames: Vec<FrameDesc>,
    /// Couplings (mimic joints).
    pub couplings: Vec<CouplingDesc>,
    /// Loop closures.
    pub loops: Vec<LoopDesc>,
}

/// A link: a rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkDesc {
    /// The link's name.
    pub name: Located<String>,
    /// Its inertial data in the link frame.
    pub inertial: InertialDesc,
    /// Where the link is declared (e.g. its table header).
    pub span: Option<Span>,
}

/// Inertial data, in one of the two accepted forms.
#[derive(Clone, Debug, PartialEq)]
pub enum InertialDesc {
    /// Mass, centre of mass and inertia about the centre of mass.
    Parameters {
        /// Mass, kg.
        mass: Located<f64>,
        /// Centre of mass in the link frame, m.
        com: Located<[f64; 3]>,
        /// Inertia about the COM: `[ixx, iyy, izz, ixy, ixz, iyz]` (tensor elements), kg·m².
        inertia: Located<[f64; 6]>,
    },
    /// The 4×4 pseudo-inertia `∫ r̄ r̄ᵀ dm` about the link-frame origin, row-major.
    PseudoInertia(Located<[[f64; 4]; 4]>),
}

impl InertialDesc {
    /// A massless link.
    pub fn massless() -> Self {
        InertialDesc::Parameters {
            mass: Located::unlocated(0.0),
            com: Located::unlocated([0.0; 3]),
            inertia: Located::unlocated([0.0; 6]),
        }
    }
}

/// What a joint allows, as written (composite kinds included).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointType {
    /// One rotation.
    Revolute,
    /// One translation.
    Prismatic,
    /// No motion: the child is merged into the parent.
    Fixed,
    /// Three rotations (x, y, z of the joint frame).
    Spherical,
    /// Two rotations.
    Universal,
    /// A translation and a rotation on one axis.
    Cylindrical,
    /// Translations along x and y, rotation about z.
    Planar,
    /// Three translations, three rotations.
    Free,
}

impl JointType {
    /// Every joint type, in the order the documentation lists them.
    pub const ALL: [JointType; 8] = [
        JointType::Revolute,
        JointType::Prismatic,
        JointType::Fixed,
        JointType::Spherical,
        JointType::Universal,
        JointType::Cylindrical,
        JointType::Planar,
        JointType::Free,
    ];

    /// The keyword robot.toml uses for this type.
    pub fn keyword(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
            JointType::Spherical => "spherical",
            JointType::Universal => "universal",
            JointType::Cylindrical => "cylindrical",
            JointType::Planar => "planar",
            JointType::Free => "free",
        }
    }

    /// The type named by a keyword.
    pub fn from_keyword(word: &str) -> Option<JointType> {
        JointType::ALL.into_iter().find(|t| t.keyword() == word)
    }

    /// Degrees of freedom.
    pub fn dof(self) -> usize {
        match self {
            JointType::Fixed => 0,
            JointType::Revolute | JointType::Prismatic => 1,
            JointType::Universal | JointType::Cylindrical => 2,
            JointType::Spherical | JointType::Planar => 3,
            JointType::Free => 6,
        }
    }

    /// Whether the type is revolute or prismatic.
    pub fn is_single_dof(self) -> bool {
        self.dof() == 1
    }

    /// How many axes origin geometry gives for this type.
    pub fn axis_count(self) -> usize {
        match self {
            JointType::Revolute | JointType::Prismatic | JointType::Cylindrical => 1,
            JointType::Universal => 2,
            _ => 0,
        }
    }

    /// The axes assumed when the author gives none (`z`; `x` then `y` for universal).
    pub fn default_axes(self) -> Vec<[f64; 3]> {
        match self.axis_count() {
            1 => vec![[0.0, 0.0, 1.0]],
            2 => vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            _ => Vec::new(),
        }
    }

    /// Whether the joint's coordinates are actuated unless the author says otherwise.
    pub fn actuated_by_default(self) -> bool {
        self.is_single_dof()
    }
}

/// Denavit–Hartenberg parameters (m, rad). The joint coordinate adds to `theta`
/// (revolute) or `d` (prismatic).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DhParams {
    /// Link length.
    pub a: f64,
    /// Link twist.
    pub alpha: f64,
    /// Link offset.
    pub d: f64,
    /// Joint angle.
    pub theta: f64,
}

/// Where a joint sits and how it moves.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// URDF style: the joint frame `T(xyz)·R(rpy)` in the parent link frame, axes in it.
    Origin {
        /// Joint frame position, m.
        xyz: Located<[f64; 3]>,
        /// Joint frame orientation (roll, pitch, yaw), rad: `Rz(y)·Ry(p)·Rx(r)`.
        rpy: Located<[f64; 3]>,
        /// The joint's axes ([`JointType::axis_count`] of them), not yet normalised.
        axes: Vec<Located<[f64; 3]>>,
    },
    /// Standard DH: child = parent · `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
    Dh(Located<DhParams>),
    /// Modified DH (Khalil–Kleinfinger / Craig): child = parent · `Rx(α)·Tx(a)·Rz(θ)·Tz(d)`.
    ModifiedDh(Located<DhParams>),
}

/// A joint as written.
#[derive(Clone, Debug, PartialEq)]
pub struct JointDesc {
    /// The joint's name.
    pub name: Located<String>,
    /// Its type.
    pub kind: Located<JointType>,
    /// The link it is mounted on.
    pub parent: Located<String>,
    /// The link it moves.
    pub child: Located<String>,
    /// Its geometry.
    pub geometry: Geometry,
    /// Joint offset (rad or m), if given.
    pub offset: Option<Located<f64>>,
    /// Limits, if given.
    pub limits: Option<Located<Limits>>,
    /// The actuated flag, if given.
    pub actuated: Option<Located<bool>>,
    /// Friction, if given (robot.toml `friction`, URDF `<dynamics>`).
    pub friction: Option<Located<Friction>>,
    /// Where the joint is declared.
    pub span: Option<Span>,
}

/// A named frame on a link.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameDesc {
    /// The frame's name.
    pub name: Located<String>,
    /// The link it is attached to.
    pub link: Located<String>,
    /// Position in the link frame, m.
    pub xyz: Located<[f64; 3]>,
    /// Orientation (roll, pitch, yaw), rad.
    pub rpy: Located<[f64; 3]>,
    /// Where the frame is declared.
    pub span: Option<Span>,
}

/// A coupling `q_follower = multiplier · q_leader + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct CouplingDesc {
    /// The determined joint.
    pub follower: Located<String>,
    /// The joint it follows.
    pub leader: Located<String>,
    /// The ratio.
    pub multiplier: Located<f64>,
    /// The offset (rad or m).
    pub offset: Located<f64>,
    /// Where the coupling is declared.
    pub span: Option<Span>,
}

/// A loop closure between two frames.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopDesc {
    /// The closure's name.
    pub name: Located<String>,
    /// First frame's name.
    pub frame_a: Located<String>,
    /// Second frame's name.
    pub frame_b: Located<String>,
    /// What is held together.
    pub kind: Located<LoopKind>,
    /// Where the closure is declared.
    pub span: Option<Span>,
}

impl InertialDesc {
    /// The inertial data as an [`Inertia`] (a pseudo-inertia is converted).
    pub fn inertia(&self) -> Inertia {
        match self {
            InertialDesc::Parameters { mass, com, inertia } => {
                let [xx, yy, zz, xy, xz, yz] = inertia.value;
                Inertia {
                    mass: mass.value,
                    com: Vector3::from(com.value),
                    inertia_com: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
                }
            }
            InertialDesc::PseudoInertia(j) => {
                let j = j.value;
                let mass = j[3][3];
                let first = Vector3::new(j[0][3], j[1][3], j[2][3]);
                let com = if mass > 0.0 {
                    first / mass
                } else {
                    Vector3::zeros()
                };
                let sigma = Matrix3::from_fn(|r, c| j[r][c]);
                let origin = Matrix3::identity() * sigma.trace() - sigma;
                let shift = (Matrix3::identity() * com.dot(&com) - com * com.transpose()) * mass;
                Inertia {
                    mass,
                    com,
                    inertia_com: origin - shift,
                }
            }
        }
    }
}

//! The URDF elements sdem reads, as plain values, taken from the positioned XML
//! index of [`source`](super::source).
//!
//! sdem reads URDF with its own small reader rather than a serde model of the
//! format, because users' files leave out parts that the specification calls
//! optional and that other parsers (urdfdom, Pinocchio's) default: a `<limit>`
//! without `effort` or `velocity`, a `<mimic>` without `multiplier` or `offset`,
//! an `<inertial>` or `<joint>` without `<origin>`, an `<axis>` without `xyz`.
//! Elements sdem does not use (`<visual>`, `<collision>`, `<safety_controller>`,
//! `<calibration>`, `<transmission>`, `<gazebo>`, …) are not read at all. What is
//! required (names, joint types, parents and children, the mass and inertia of an
//! `<inertial>`) and the number syntax of every attribute read here are checked by
//! the index, each at its position, before this module runs; so reading never fails.
//!
//! Defaults, as in the URDF specification: origin `xyz` and `rpy` zero, axis
//! `1 0 0`, absent `<dynamics>` attributes zero.

use super::source::{ChildSpans, ElementSpans, SourceIndex};

/// A pose `xyz` + `rpy` (URDF's `<origin>`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Pose {
    /// Translation, m.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw, rad.
    pub rpy: [f64; 3],
}

/// A link's `<inertial>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Inertial {
    /// The inertial frame in the link frame; its origin is the centre of mass.
    pub pose: Pose,
    /// Mass, kg.
    pub mass: f64,
    /// `ixx, ixy, ixz, iyy, iyz, izz` in the inertial frame, kg·m².
    pub inertia: [f64; 6],
}

/// A `<link>`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Link {
    /// The name, as written.
    pub name: String,
    /// Its inertial data, if it has any.
    pub inertial: Option<Inertial>,
}

/// The joint types of URDF (and `spherical`, an extension some files use).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A rotation with position limits.
    Revolute,
    /// A rotation without position limits.
    Continuous,
    /// A translation.
    Prismatic,
    /// No motion.
    Fixed,
    /// Six degrees of freedom.
    Floating,
    /// Motion in the plane normal to the axis.
    Planar,
    /// Three rotations.
    Spherical,
}

impl Kind {
    fn of(word: &str) -> Kind {
        match word {
            "revolute" => Kind::Revolute,
            "continuous" => Kind::Continuous,
            "prismatic" => Kind::Prismatic,
            "floating" => Kind::Floating,
            "planar" => Kind::Planar,
            "spherical" => Kind::Spherical,
            // The index accepts only the seven known words.
            _ => Kind::Fixed,
        }
    }

    /// Whether the joint has one coordinate.
    pub fn is_single_dof(self) -> bool {
        matches!(self, Kind::Revolute | Kind::Continuous | Kind::Prismatic)
    }
}

/// A `<mimic>`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Mimic {
    /// The leader joint's name.
    pub joint: String,
    /// `multiplier`, if written (URDF's default is 1).
    pub multiplier: Option<f64>,
    /// `offset`, if written (default 0).
    pub offset: Option<f64>,
}

/// A `<joint>`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Joint {
    /// The name, as written.
    pub name: String,
    /// The type.
    pub kind: Kind,
    /// The joint frame in the parent link frame.
    pub origin: Pose,
    /// The parent link's name.
    pub parent: String,
    /// The child link's name.
    pub child: String,
    /// The axis in the joint frame, as written (not normalised).
    pub axis: [f64; 3],
    /// Its `<mimic>`, if any.
    pub mimic: Option<Mimic>,
    /// `<dynamics>` as `(damping, friction)`, if present.
    pub dynamics: Option<(f64, f64)>,
}

/// The links and joints of an indexed document, in file order.
pub(crate) fn read(index: &SourceIndex) -> (Vec<Link>, Vec<Joint>) {
    let links = index.links.iter().map(link).collect();
    let joints = index.joints.iter().map(joint).collect();
    (links, joints)
}

fn name(spans: &ElementSpans) -> String {
    spans.own.value("name").unwrap_or_default().to_string()
}

/// The numbers of an attribute (the index has checked their count and syntax).
fn numbers<const N: usize>(element: Option<&ChildSpans>, attribute: &str) -> Option<[f64; N]> {
    let text = element?.value(attribute)?;
    let parsed: Vec<f64> = text
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    parsed.try_into().ok()
}

fn number(element: Option<&ChildSpans>, attribute: &str) -> Option<f64> {
    numbers::<1>(element, attribute).map(|[x]| x)
}

fn pose(element: Option<&ChildSpans>) -> Pose {
    Pose {
        xyz: numbers(element, "xyz").unwrap_or([0.0; 3]),
        rpy: numbers(element, "rpy").unwrap_or([0.0; 3]),
    }
}

fn link(spans: &ElementSpans) -> Link {
    let inertial = spans.child("inertial").map(|_| {
        let tensor = spans.child("inertial/inertia");
        let entry = |name: &str| number(tensor, name).unwrap_or(0.0);
        Inertial {
            pose: pose(spans.child("inertial/origin")),
            mass: number(spans.child("inertial/mass"), "value").unwrap_or(0.0),
            inertia: [
                entry("ixx"),
                entry("ixy"),
                entry("ixz"),
                entry("iyy"),
                entry("iyz"),
                entry("izz"),
            ],
        }
    });
    Link {
        name: name(spans),
        inertial,
    }
}

fn joint(spans: &ElementSpans) -> Joint {
    let end = |tag: &str| {
        spans
            .child(tag)
            .and_then(|c| c.value("link"))
            .unwrap_or_default()
            .to_string()
    };
    let mimic = spans.child("mimic").map(|m| Mimic {
        joint: m.value("joint").unwrap_or_default().to_string(),
        multiplier: number(Some(m), "multiplier"),
        offset: number(Some(m), "offset"),
    });
    let dynamics = spans.child("dynamics").map(|d| {
        (
            number(Some(d), "damping").unwrap_or(0.0),
            number(Some(d), "friction").unwrap_or(0.0),
        )
    });
    Joint {
        name: name(spans),
        kind: Kind::of(spans.own.value("type").unwrap_or_default()),
        origin: pose(spans.child("origin")),
        parent: end("parent"),
        child: end("child"),
        axis: numbers(spans.child("axis"), "xyz").unwrap_or([1.0, 0.0, 0.0]),
        mimic,
        dynamics,
    }
}

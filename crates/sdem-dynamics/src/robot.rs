//! The `Robot` IR: the validated, canonical description every later stage reads.
//!
//! A front end (robot.toml, URDF) produces a `Robot`; the symbolic deriver and the
//! numeric reference both consume it and share nothing else. Its invariants:
//!
//! - `bodies[0]` is the root (the base). For a fixed base it is fixed to the world
//!   and its frame is the world frame. For a floating base the root is the world
//!   and the six joints of the free joint come first (3 prismatic, 3 revolute).
//! - Every other body `k ≥ 1` is carried by exactly one joint, `joints[k - 1]`,
//!   whose `child` is `k` and whose `parent` is `< k`: joints are listed in a
//!   topological order, and that order is the coordinate order `q_0, q_1, …`.
//! - Every joint has one degree of freedom (revolute or prismatic). Composite
//!   joints (spherical, universal, cylindrical, planar, free) have already been
//!   decomposed into chains of single-DOF joints with massless intermediate
//!   bodies; fixed joints have been merged into their parent body.
//! - A joint's motion is `origin · motion(axis, q) · post`: `origin` places the
//!   joint frame in the parent body frame, the joint rotates about (revolute) or
//!   slides along (prismatic) the unit `axis` expressed in the joint frame, and
//!   `post` places the child body frame in the moved joint frame. URDF geometry
//!   has `post` = identity; standard DH puts its `Tz(d)·Tx(a)·Rx(α)` in `post`.
//!   Joint offsets are already folded into `origin`.
//! - Inertias are as the description wrote them: mass ≥ 0 and all numbers finite;
//!   the loading policy (docs/urdf.md) also admits, with a warning, inertias that
//!   break the triangle inequality or are negligibly indefinite. Without those
//!   warnings (strict loading) inertias are physical (inertia about the COM positive
//!   semi-definite and satisfying the triangle inequality), all numbers finite.
//!
//! Units are SI: metres, radians, kilograms, kg·m², m/s².

use nalgebra::{Matrix3, Matrix4, Vector3};

/// Index of a body in [`Robot::bodies`]; 0 is the root.
pub type BodyId = usize;
/// Index of a joint in [`Robot::joints`]; also its coordinate index.
pub type JointId = usize;
/// Index of a frame in [`Robot::frames`].
pub type FrameId = usize;

/// A rigid transform: `p_parent = rotation · p_child + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotation matrix (orthonormal, determinant +1).
    pub rotation: Matrix3<f64>,
    /// Translation in metres.
    pub translation: Vector3<f64>,
}

impl Transform {
    /// The identity transform.
    pub fn identity() -> Self {
        Transform {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A pure translation.
    pub fn translation(x: f64, y: f64, z: f64) -> Self {
        Transform {
            rotation: Matrix3::identity(),
            translation: Vector3::new(x, y, z),
        }
    }

    /// A rotation by `angle` radians about the unit vector `axis` (Rodrigues).
    pub fn rotation_about(axis: &Vector3<f64>, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        let k = cross_matrix(axis);
        Transform {
            rotation: Matrix3::identity() * c + k * s + axis * axis.transpose() * (1.0 - c),
            translation: Vector3::zeros(),
        }
    }

    /// URDF's `xyz` + `rpy`: rotation `Rz(yaw)·Ry(pitch)·Rx(roll)`, then translation.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rx = Self::rotation_about(&Vector3::x(), rpy[0]).rotation;
        let ry = Self::rotation_about(&Vector3::y(), rpy[1]).rotation;
        let rz = Self::rotation_about(&Vector3::z(), rpy[2]).rotation;
        Transform {
            rotation: rz * ry * rx,
            translation: Vector3::new(xyz[0], xyz[1], xyz[2]),
        }
    }

    /// The composition `self · other` (apply `other` first).
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// The 4×4 homogeneous matrix.
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }
}

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
pub fn cross_matrix(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Inertial data of one body, in the body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass in kg.
    pub mass: f64,
    /// Centre of mass in the body frame, metres.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, axes parallel to the body frame, kg·m².
    pub inertia_com: Matrix3<f64>,
}

impl Inertia {
    /// A massless body.
    pub fn zero() -> Self {
        Inertia {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }

    /// The inertia tensor about the body-frame origin (parallel-axis theorem).
    pub fn inertia_origin(&self) -> Matrix3<f64> {
        let c = self.com;
        self.inertia_com + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * self.mass
    }

    /// The 4×4 pseudo-inertia `J = ∫ r̄ r̄ᵀ dm` (r̄ homogeneous) about the body origin.
    pub fn pseudo_inertia(&self) -> Matrix4<f64> {
        let io = self.inertia_origin();
        let sigma = Matrix3::identity() * (io.trace() / 2.0) - io;
        let mut j = Matrix4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
        let mc = self.com * self.mass;
        j.fixed_view_mut::<3, 1>(0, 3).copy_from(&mc);
        j.fixed_view_mut::<1, 3>(3, 0).copy_from(&mc.transpose());
        j[(3, 3)] = self.mass;
        j
    }

    /// The 10 standard inertial parameters `[m, mcx, mcy, mcz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]`,
    /// the inertia taken about the body-frame origin.
    pub fn standard_parameters(&self) -> [f64; 10] {
        let io = self.inertia_origin();
        let mc = self.com * self.mass;
        [
            self.mass,
            mc.x,
            mc.y,
            mc.z,
            io[(0, 0)],
            io[(0, 1)],
            io[(0, 2)],
            io[(1, 1)],
            io[(1, 2)],
            io[(2, 2)],
        ]
    }
}

/// One rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// The body's name (a link name; generated intermediate bodies get derived names).
    pub name: String,
    /// Inertial data in the body frame.
    pub inertia: Inertia,
}

/// The motion a single-DOF joint allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about the axis; the coordinate is an angle in radians.
    Revolute,
    /// Translation along the axis; the coordinate is a displacement in metres.
    Prismatic,
}

/// Joint limits; any bound may be absent.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Limits {
    /// Lower position bound (rad or m).
    pub lower: Option<f64>,
    /// Upper position bound (rad or m).
    pub upper: Option<f64>,
    /// Maximum velocity magnitude (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Maximum effort magnitude (N·m or N).
    pub effort: Option<f64>,
}

/// Joint friction: the torque (force) `τ_f = viscous · q̇ + coulomb · sign(q̇)` the
/// joint's motor must supply on top of the rigid-body torque, with `sign(0) = 0`.
/// Both coefficients are non-negative (N·m·s/rad and N·m, or N·s/m and N).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Friction {
    /// Viscous coefficient `F_v`.
    pub viscous: f64,
    /// Coulomb coefficient `F_c`.
    pub coulomb: f64,
}

impl Friction {
    /// The friction torque at joint velocity `qd`.
    pub fn torque(&self, qd: f64) -> f64 {
        self.viscous * qd + self.coulomb * sign(qd)
    }
}

/// `sign(x)`: `1`, `-1`, or `0` for `x = 0` (and for NaN).
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// A single-DOF joint connecting `parent` to `child`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name (composite joints get one name per component).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The body the joint is mounted on.
    pub parent: BodyId,
    /// The body the joint moves.
    pub child: BodyId,
    /// Joint frame in the parent body frame at q = 0 (offsets folded in).
    pub origin: Transform,
    /// Unit axis of motion in the joint frame.
    pub axis: Vector3<f64>,
    /// Child body frame in the moved joint frame.
    pub post: Transform,
    /// Position, velocity and effort limits.
    pub limits: Limits,
    /// Whether a motor drives this joint.
    pub actuated: bool,
    /// Friction, when modelled (`None`: none; never on a coupling follower).
    pub friction: Option<Friction>,
}

impl Joint {
    /// The transform from the parent body frame to the child body frame at coordinate `q`.
    pub fn transform(&self, q: f64) -> Transform {
        let motion = match self.kind {
            JointKind::Revolute => Transform::rotation_about(&self.axis, q),
            JointKind::Prismatic => {
                let t = self.axis * q;
                Transform::translation(t.x, t.y, t.z)
            }
        };
        self.origin.compose(&motion).compose(&self.post)
    }
}

/// A named frame rigidly attached to a body (a tool point, a loop-closure site).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The frame's name.
    pub name: String,
    /// The body it is attached to.
    pub body: BodyId,
    /// The frame in the body frame.
    pub transform: Transform,
}

/// A kinematic coupling (URDF `mimic`): `q[follower] = multiplier · q[leader] + offset`.
///
/// A follower joint keeps its place in [`Robot::joints`] but is not an independent
/// coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coupling {
    /// The joint whose coordinate is determined.
    pub follower: JointId,
    /// The joint it follows.
    pub leader: JointId,
    /// The gear ratio `k`.
    pub multiplier: f64,
    /// The offset (rad or m).
    pub offset: f64,
}

/// What a loop closure holds together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LoopKind {
    /// The two frame origins coincide: 3 equations.
    Point,
    /// The origins coincide and the frames' z axes are parallel (a hinge about z): 5 equations.
    Revolute,
    /// The two frames coincide: 6 equations.
    Weld,
}

impl LoopKind {
    /// Number of scalar constraint equations.
    pub fn equations(self) -> usize {
        match self {
            LoopKind::Point => 3,
            LoopKind::Revolute => 5,
            LoopKind::Weld => 6,
        }
    }
}

/// A loop closure: two frames on the tree that the mechanism holds together.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopClosure {
    /// The closure's name.
    pub name: String,
    /// First frame.
    pub frame_a: FrameId,
    /// Second frame (on a different body).
    pub frame_b: FrameId,
    /// What is held together.
    pub kind: LoopKind,
}

/// How the root body is attached to the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Base {
    /// The root is fixed to the world.
    Fixed,
    /// The root moves freely; its six coordinates are the first six joints.
    Floating,
}

/// A robot: a tree of rigid bodies with single-DOF joints, frames, couplings and loops.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The robot's name (any text; backends mangle it).
    pub name: String,
    /// Gravity acceleration in the world frame, m/s² (e.g. `[0, 0, -9.81]`).
    pub gravity: Vector3<f64>,
    /// Fixed or floating base.
    pub base: Base,
    /// Bodies; `bodies[0]` is the root, `bodies[k]` is the child of `joints[k - 1]`.
    pub bodies: Vec<Body>,
    /// Joints in coordinate order.
    pub joints: Vec<Joint>,
    /// Named frames.
    pub frames: Vec<Frame>,
    /// Couplings between joints.
    pub couplings: Vec<Coupling>,
    /// Loop closures.
    pub loops: Vec<LoopClosure>,
}

impl Robot {
    /// The joint that carries body `b`, or `None` for the root.
    pub fn parent_joint(&self, b: BodyId) -> Option<JointId> {
        b.checked_sub(1)
    }

    /// The joints on the path from the root to body `b`, root first.
    pub fn path_to(&self, b: BodyId) -> Vec<JointId> {
        let mut path = Vec::new();
        let mut body = b;
        while let Some(j) = self.parent_joint(body) {
            path.push(j);
            body = self.joints[j].parent;
        }
        path.reverse();
        path
    }

    /// Whether joint `a` lies on the path from the root to the child of joint `b`
    /// (every joint is its own ancestor).
    pub fn is_ancestor(&self, a: JointId, b: JointId) -> bool {
        let mut body = self.joints[b].child;
        while let Some(j) = self.parent_joint(body) {
            if j == a {
                return true;
            }
            body = self.joints[j].parent;
        }
        false
    }

    /// The joints that are independent coordinates (not coupling followers), in order.
    pub fn independent_joints(&self) -> Vec<JointId> {
        (0..self.joints.len())
            .filter(|j| !self.couplings.iter().any(|c| c.follower == *j))
            .collect()
    }

    /// Degrees of freedom of the tree: joints that are not coupling followers.
    pub fn dof(&self) -> usize {
        self.independent_joints().len()
    }

    /// The joints with modelled friction, in coordinate order (all independent).
    pub fn friction_joints(&self) -> Vec<JointId> {
        (0..self.joints.len())
            .filter(|&j| self.joints[j].friction.is_some())
            .collect()
    }

    /// The frame with this name.
    pub fn frame(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_inertia_trace_identity() {
        let inertia = Inertia {
            mass: 2.0,
            com: Vector3::new(0.1, -0.2, 0.3),
            inertia_com: Matrix3::new(0.3, 0.01, 0.0, 0.01, 0.2, 0.02, 0.0, 0.02, 0.25),
        };
        let j = inertia.pseudo_inertia();
        let io = inertia.inertia_origin();
        // I = tr(Σ)·1 − Σ for the 3×3 block Σ of J.
        let sigma = j.fixed_view::<3, 3>(0, 0).into_owned();
        let back = Matrix3::identity() * sigma.trace() - sigma;
        assert!((back - io).norm() < 1e-12);
        assert_eq!(j[(3, 3)], 2.0);
    }

    #[test]
    fn transform_inverse_round_trip() {
        let t = Transform::from_xyz_rpy([0.1, 0.2, 0.3], [0.4, -0.5, 0.6]);
        let id = t.compose(&t.inverse());
        assert!((id.rotation - Matrix3::identity()).norm() < 1e-12);
        assert!(id.translation.norm() < 1e-12);
    }
}

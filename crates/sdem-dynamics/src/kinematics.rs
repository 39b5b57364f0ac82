//! Symbolic kinematics: joint transforms, body poses and joint twists as polynomials.
//!
//! A joint transform `A_k = origin · motion(axis, q_k) · post` is linear in
//! `c_k, s_k` (revolute: `R = c·1 + s·[u]× + (1 − c)·u uᵀ`) or in `q_k`
//! (prismatic). Transforms are kept as a 3×3 rotation and a translation of
//! polynomials: the last row of the homogeneous matrix is the constant
//! `[0 0 0 1]` and is never multiplied.
//!
//! Joint *twists* carry the derivatives: `∂T_j/∂q_k = W_k T_j` where `W_k` is
//! the twist matrix `[[ω]×, v; 0, 0]` of joint `k` in world coordinates (`ω`
//! the axis direction for a revolute joint, `v = p × ω` for a point `p` on the
//! axis; `ω = 0`, `v` the direction for a prismatic one). Expressed in the
//! frame of a body below the joint, a twist depends only on the joints in
//! between, which keeps the polynomials of the derivation small.

// Index loops mirror the component formulas they implement.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix3, Vector3};
use sdem_poly::Poly;

use crate::poly_matrix::PolyMatrix;
use crate::robot::{BodyId, Joint, JointId, JointKind, Robot, Transform};
use crate::symbols::Symbols;

/// A 3-vector of polynomials.
pub type PolyVec3 = [Poly; 3];

/// Numbers below this are rounding residue of rotation products and are dropped
/// from constant geometry.
const GEOMETRY_EPS: f64 = 1e-14;

fn snap(x: f64) -> f64 {
    if x.abs() < GEOMETRY_EPS {
        0.0
    } else {
        x
    }
}

pub(crate) fn zero3() -> PolyVec3 {
    [Poly::zero(), Poly::zero(), Poly::zero()]
}

pub(crate) fn const3(v: &Vector3<f64>) -> PolyVec3 {
    [
        Poly::constant(snap(v.x)),
        Poly::constant(snap(v.y)),
        Poly::constant(snap(v.z)),
    ]
}

/// `acc += a · b`, cheap when either factor is a constant.
pub(crate) fn mac(acc: &mut Poly, a: &Poly, b: &Poly) {
    if a.is_zero() || b.is_zero() {
        return;
    }
    if let Some(k) = a.as_constant() {
        acc.add_scaled(b, k);
    } else if let Some(k) = b.as_constant() {
        acc.add_scaled(a, k);
    } else {
        acc.add_product(a, b);
    }
}

/// `acc −= a · b`.
pub(crate) fn msub(acc: &mut Poly, a: &Poly, b: &Poly) {
    if a.is_zero() || b.is_zero() {
        return;
    }
    if let Some(k) = a.as_constant() {
        acc.add_scaled(b, -k);
    } else if let Some(k) = b.as_constant() {
        acc.add_scaled(a, -k);
    } else if a.len() <= b.len() {
        acc.add_product(&-a, b);
    } else {
        acc.add_product(a, &-b);
    }
}

pub(crate) fn dot(a: &PolyVec3, b: &PolyVec3) -> Poly {
    let mut r = Poly::zero();
    for i in 0..3 {
        mac(&mut r, &a[i], &b[i]);
    }
    r
}

pub(crate) fn cross(a: &PolyVec3, b: &PolyVec3) -> PolyVec3 {
    let mut r = zero3();
    for (i, out) in r.iter_mut().enumerate() {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        mac(out, &a[j], &b[k]);
        msub(out, &a[k], &b[j]);
    }
    r
}

pub(crate) fn add3(a: &mut PolyVec3, b: &PolyVec3) {
    for i in 0..3 {
        a[i] += &b[i];
    }
}

pub(crate) fn scale3(a: &PolyVec3, k: f64) -> PolyVec3 {
    [a[0].scale(k), a[1].scale(k), a[2].scale(k)]
}

/// A rigid transform with polynomial entries: `p_parent = rotation · p_child + translation`.
#[derive(Clone, Debug, PartialEq)]
pub struct PolyTransform {
    /// Rotation, row-major.
    pub rotation: [[Poly; 3]; 3],
    /// Translation.
    pub translation: PolyVec3,
}

impl PolyTransform {
    /// The identity.
    pub fn identity() -> PolyTransform {
        PolyTransform::constant(&Transform::identity())
    }

    /// A constant transform.
    pub fn constant(t: &Transform) -> PolyTransform {
        let r = |i: usize, j: usize| Poly::constant(snap(t.rotation[(i, j)]));
        PolyTransform {
            rotation: [
                [r(0, 0), r(0, 1), r(0, 2)],
                [r(1, 0), r(1, 1), r(1, 2)],
                [r(2, 0), r(2, 1), r(2, 2)],
            ],
            translation: const3(&t.translation),
        }
    }

    /// The parent→child transform of joint `j` as a function of its coordinate
    /// (`c_j, s_j` for a revolute joint, `q_j` for a prismatic one).
    pub fn joint(joint: &Joint, j: JointId, symbols: &Symbols) -> PolyTransform {
        let (o, p) = (&joint.origin, &joint.post);
        let u = joint.axis;
        let mut out = PolyTransform {
            rotation: Default::default(),
            translation: zero3(),
        };
        // Each part is `coefficient matrix (rotation, translation)` times a ring element.
        let mut add_part = |rot: Matrix3<f64>, trans: Vector3<f64>, factor: &Poly| {
            for r in 0..3 {
                for c in 0..3 {
                    let k = snap(rot[(r, c)]);
                    if k != 0.0 {
                        out.rotation[r][c].add_scaled(factor, k);
                    }
                }
                let k = snap(trans[r]);
                if k != 0.0 {
                    out.translation[r].add_scaled(factor, k);
                }
            }
        };
        let one = Poly::one();
        match joint.kind {
            JointKind::Revolute => {
                // M = u uᵀ + c (1 − u uᵀ) + s [u]×, so O·M·P splits into three constant parts.
                let uu = u * u.transpose();
                let parts = [
                    (uu, Poly::one()),
                    (Matrix3::identity() - uu, Poly::cos(j as u16)),
                    (crate::robot::cross_matrix(&u), Poly::sin(j as u16)),
                ];
                for (m, factor) in parts {
                    let rot = o.rotation * m * p.rotation;
                    let mut trans = o.rotation * m * p.translation;
                    if factor == one {
                        trans += o.translation;
                    }
                    add_part(rot, trans, &factor);
                }
            }
            JointKind::Prismatic => {
                let rot = o.rotation * p.rotation;
                let trans = o.rotation * p.translation + o.translation;
                add_part(rot, trans, &one);
                let q = Poly::var(symbols.q(j));
                add_part(Matrix3::zeros(), o.rotation * u, &q);
            }
        }
        out
    }

    /// `self · other`.
    pub fn compose(&self, other: &PolyTransform) -> PolyTransform {
        let mut rotation: [[Poly; 3]; 3] = Default::default();
        for (r, row) in rotation.iter_mut().enumerate() {
            for (c, out) in row.iter_mut().enumerate() {
                for k in 0..3 {
                    mac(out, &self.rotation[r][k], &other.rotation[k][c]);
                }
            }
        }
        let mut translation = self.rotate(&other.translation);
        add3(&mut translation, &self.translation);
        PolyTransform {
            rotation,
            translation,
        }
    }

    /// `R · v`.
    pub fn rotate(&self, v: &PolyVec3) -> PolyVec3 {
        let mut out = zero3();
        for (r, o) in out.iter_mut().enumerate() {
            for k in 0..3 {
                mac(o, &self.rotation[r][k], &v[k]);
            }
        }
        out
    }

    /// `Rᵀ · v`.
    pub fn rotate_back(&self, v: &PolyVec3) -> PolyVec3 {
        let mut out = zero3();
        for (r, o) in out.iter_mut().enumerate() {
            for k in 0..3 {
                mac(o, &self.rotation[k][r], &v[k]);
            }
        }
        out
    }

    /// The 4×4 homogeneous matrix (last row constant `[0 0 0 1]`).
    pub fn to_matrix(&self) -> PolyMatrix {
        let mut m = PolyMatrix::zeros(4, 4);
        for r in 0..3 {
            for c in 0..3 {
                *m.get_mut(r, c) = self.rotation[r][c].clone();
            }
            *m.get_mut(r, 3) = self.translation[r].clone();
        }
        *m.get_mut(3, 3) = Poly::one();
        m
    }

    /// Total number of terms in the entries.
    pub fn term_count(&self) -> usize {
        self.rotation.iter().flatten().map(Poly::len).sum::<usize>()
            + self.translation.iter().map(Poly::len).sum::<usize>()
    }
}

/// A joint twist (Plücker coordinates of its axis) in some frame: the motion
/// of a point `r` per unit joint rate is `angular × r + linear`.
#[derive(Clone, Debug, PartialEq)]
pub struct Twist {
    /// Angular part `ω`.
    pub angular: PolyVec3,
    /// Linear part `v` (velocity of the point at the frame origin).
    pub linear: PolyVec3,
}

impl Twist {
    /// A constant twist.
    pub fn constant(angular: &Vector3<f64>, linear: &Vector3<f64>) -> Twist {
        Twist {
            angular: const3(angular),
            linear: const3(linear),
        }
    }

    /// This twist, given in the child frame of `x`, expressed in its parent frame:
    /// `ω' = R ω`, `v' = R v + p × ω'`.
    pub fn to_parent(&self, x: &PolyTransform) -> Twist {
        let angular = x.rotate(&self.angular);
        let mut linear = x.rotate(&self.linear);
        add3(&mut linear, &cross(&x.translation, &angular));
        Twist { angular, linear }
    }

    /// This twist, given in the parent frame of `x`, expressed in its child frame:
    /// `ω' = Rᵀ ω`, `v' = Rᵀ (v − p × ω)`.
    pub fn to_child(&self, x: &PolyTransform) -> Twist {
        let angular = x.rotate_back(&self.angular);
        let mut v = self.linear.clone();
        let pw = cross(&x.translation, &self.angular);
        for i in 0..3 {
            v[i] -= &pw[i];
        }
        Twist {
            angular,
            linear: x.rotate_back(&v),
        }
    }

    /// The velocity of the point `r` of the moving body: `ω × r + v`.
    pub fn point_velocity(&self, r: &PolyVec3) -> PolyVec3 {
        let mut out = cross(&self.angular, r);
        add3(&mut out, &self.linear);
        out
    }
}

/// The constant twist of joint `j` in its parent body frame and in its child
/// body frame.
pub(crate) fn joint_axis_twists(joint: &Joint) -> (Twist, Twist) {
    let o = &joint.origin;
    let post_inv = joint.post.inverse();
    // In the joint frame: revolute (u, 0) through the origin; prismatic (0, u).
    let (w, v) = match joint.kind {
        JointKind::Revolute => (joint.axis, Vector3::zeros()),
        JointKind::Prismatic => (Vector3::zeros(), joint.axis),
    };
    // frame change with (R, p): ω' = R ω, v' = R v + p × ω'.
    let change = |t: &Transform, w: &Vector3<f64>, v: &Vector3<f64>| {
        let w2 = t.rotation * w;
        let v2 = t.rotation * v + t.translation.cross(&w2);
        (w2, v2)
    };
    let (wp, vp) = change(o, &w, &v);
    // The axis is invariant under the joint's own motion, so the moved joint
    // frame sees it as at q = 0; post⁻¹ maps joint-frame coordinates to the child's.
    let (wc, vc) = change(&post_inv, &w, &v);
    (Twist::constant(&wp, &vp), Twist::constant(&wc, &vc))
}

/// The kinematic tree in polynomial form.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// `A_k`: the parent→child transform of joint `k`, in joint order.
    pub joint_transforms: Vec<PolyTransform>,
    /// For each body `b`, the joints on the path from the root to `b`, root first.
    pub paths: Vec<Vec<JointId>>,
    /// For each body `b`, the twists of the joints of `paths[b]` in body `b`'s frame
    /// (empty lists when built by [`Kinematics::transforms_only`]).
    pub body_twists: Vec<Vec<Twist>>,
    /// Each joint's constant twist in its parent body frame.
    pub parent_twists: Vec<Twist>,
}

impl Kinematics {
    /// Builds joint transforms and body-frame twist tables for `robot`.
    pub fn new(robot: &Robot, symbols: &Symbols) -> Kinematics {
        Self::build(robot, symbols, true)
    }

    /// Builds the joint transforms, paths and parent twists but not the body-frame
    /// twist tables: enough for world poses and world-aligned Jacobians. The tables
    /// hold every ancestor joint's twist in every body, polynomials whose size grows
    /// with the depth of the chain, so derivations that need neither the dynamics,
    /// the regressor nor body-aligned Jacobians skip them.
    pub fn transforms_only(robot: &Robot, symbols: &Symbols) -> Kinematics {
        Self::build(robot, symbols, false)
    }

    fn build(robot: &Robot, symbols: &Symbols, twists: bool) -> Kinematics {
        let joint_transforms: Vec<PolyTransform> = robot
            .joints
            .iter()
            .enumerate()
            .map(|(j, joint)| PolyTransform::joint(joint, j, symbols))
            .collect();
        let nb = robot.bodies.len();
        let mut paths: Vec<Vec<JointId>> = vec![Vec::new(); nb];
        let mut body_twists: Vec<Vec<Twist>> = vec![Vec::new(); nb];
        let mut parent_twists = Vec::with_capacity(robot.joints.len());
        for (k, joint) in robot.joints.iter().enumerate() {
            let (in_parent, in_child) = joint_axis_twists(joint);
            parent_twists.push(in_parent);
            let b = joint.child;
            let p = joint.parent;
            let x = &joint_transforms[k];
            let mut path = paths[p].clone();
            path.push(k);
            paths[b] = path;
            if twists {
                let mut in_body: Vec<Twist> =
                    body_twists[p].iter().map(|t| t.to_child(x)).collect();
                in_body.push(in_child);
                body_twists[b] = in_body;
            }
        }
        Kinematics {
            joint_transforms,
            paths,
            body_twists,
            parent_twists,
        }
    }

    /// The twist of joint `k` in the frame of body `b`, if `k` is on `b`'s path.
    pub fn twist_in_body(&self, k: JointId, b: BodyId) -> Option<&Twist> {
        let pos = self.paths[b].iter().position(|&j| j == k)?;
        Some(&self.body_twists[b][pos])
    }

    /// `U_bk = ∂T_b/∂q_k` of DESIGN.md: the derivative of body `b`'s world pose `poses[b]`
    /// (from [`Kinematics::body_poses`]) by joint `k`'s coordinate, as a 4×4 matrix; `None`
    /// when `k` is not on the path from the root to `b`, where it vanishes (tree sparsity).
    pub fn pose_derivative(
        &self,
        symbols: &Symbols,
        poses: &[PolyTransform],
        b: BodyId,
        k: JointId,
    ) -> Option<PolyMatrix> {
        if !self.paths[b].contains(&k) {
            return None;
        }
        Some(poses[b].to_matrix().map(|p| symbols.diff_joint(p, k)))
    }

    /// `U_bkm = ∂²T_b/∂q_k∂q_m`; `None` unless both joints are on the path to `b`.
    pub fn pose_second_derivative(
        &self,
        symbols: &Symbols,
        poses: &[PolyTransform],
        b: BodyId,
        k: JointId,
        m: JointId,
    ) -> Option<PolyMatrix> {
        if !self.paths[b].contains(&m) {
            return None;
        }
        let u = self.pose_derivative(symbols, poses, b, k)?;
        Some(u.map(|p| symbols.diff_joint(p, m)))
    }

    /// World poses `T_b` of all bodies (root = identity).
    pub fn body_poses(&self, robot: &Robot) -> Vec<PolyTransform> {
        let mut poses = Vec::with_capacity(robot.bodies.len());
        poses.push(PolyTransform::identity());
        for (k, joint) in robot.joints.iter().enumerate() {
            let t = poses[joint.parent].compose(&self.joint_transforms[k]);
            poses.push(t);
        }
        poses
    }
}

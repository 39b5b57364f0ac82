//! Forward kinematics, world-aligned Jacobians and their time derivatives by the
//! chain of frame products, written into the DAG: the recursive route of
//! `fk_FRAME`, `jacobian_FRAME` and `jacobian_dot_FRAME`.
//!
//! The Lagrange–Euler form multiplies the transforms out into polynomials, whose
//! size grows like `3^depth` when no coefficient of the transforms vanishes (URDF
//! angles written to a few digits). Here the products stay products: in the link
//! frames of [`crate::chain`] (joint axis along `z`, placement `(R_k Rot(z, q_k), t_k)`
//! in the parent's frame, prismatic `(R_k, t_k + R_k z q_k)`) the world pose
//! `(W_k, o_k)` of link `k` is
//!
//! ```text
//! P_k = W_p R_k                 (free when R_k is a signed permutation)
//! W_k = P_k Rot(z, q_k)         (prismatic: W_k = P_k; 12 mul: two columns mixed by c, s)
//! o_k = o_p + W_p t_k           (prismatic: t_k + R_k z q_k)
//! ```
//!
//! so a joint costs at most 27 + 12 + 9 products, fewer where constants are 0 or ±1
//! (every operation folds as it is built). A frame on body `b` is the constant
//! placement `G` of the frame in the link frame of `b`'s joint (the body frame,
//! then the frame's own transform), so `T = (W_k G_R, o_k + W_k G_t)`.
//!
//! The Jacobian has the Lagrange–Euler form's convention ([`crate::robot::FrameOutputs`]):
//! 6 × n, rows 0–2 the velocity of the frame's origin `p`, rows 3–5 its angular
//! velocity, in world axes. With `z_k = W_k e_z` (the third column of `P_k`), the
//! column of a joint on the frame's path is
//!
//! ```text
//! revolute: (z_k × (p − o_k), z_k)        prismatic: (z_k, 0)
//! ```
//!
//! and zero for every other joint. `p` is reached as `o_b + P_b (Rot(z, q_b) G_t)`,
//! which spares the first two columns of `W_b` that only the transform needs.
//! `J̇` is the time derivative of that program, one tangent along `q̇` on its DAG
//! ([`crate::tangent::time_derivative`]).

use sdem_dynamics::{BodyId, Robot, Transform};

use crate::chain::{Chain, Motion, Sym, M3, V};
use crate::ir::{OutputArray, Program};
use crate::Result;

/// The table entry of these lowerings in the pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "recursive-kinematics",
    purpose: "fk, jacobian, jacobian_dot by the chain of frame products, when cheaper",
    level: crate::passes::info::OptLevel::O2,
};

/// Where the frame named `name` is fixed: a frame of the robot, else a body (its own
/// frame), as the deriver resolves frame names; `None` when neither has that name.
pub fn frame_of(robot: &Robot, name: &str) -> Option<(BodyId, Transform)> {
    if let Some(f) = robot.frames.iter().find(|f| f.name == name) {
        return Some((f.body, f.transform));
    }
    let b = robot.bodies.iter().position(|b| b.name == name)?;
    Some((b, Transform::identity()))
}

/// The world pose of one link on a path: `P = W_p R`, the joint's motion and `o`.
#[derive(Clone, Copy)]
pub(crate) struct Pose {
    /// `P_k = W_p R_k`.
    pub pre: M3,
    /// `cos q_k`, `sin q_k` (revolute) or `None`.
    pub trig: Option<(crate::chain::H, crate::chain::H)>,
    /// `W_k = P_k Rot(z, q_k)`.
    pub rotation: M3,
    /// `o_k`, the link origin in world coordinates.
    pub origin: V,
}

/// `a · r` for a symbolic matrix `a` and a constant matrix `r`.
fn mat_const(s: &mut Sym, a: &M3, r: &[[f64; 3]; 3]) -> M3 {
    let cols = [0, 1, 2].map(|j| {
        let col = [r[0][j], r[1][j], r[2][j]];
        s.constant_vec(&col.into())
    });
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| s.dot(&a[i], &cols[j])))
}

/// `p · Rot(z)`: the first two columns mixed by `(c, s)`.
fn mat_rot_z(s: &mut Sym, p: &M3, cs: Option<(crate::chain::H, crate::chain::H)>) -> M3 {
    let Some(cs) = cs else { return *p };
    p.map(|row| {
        // A row times Rot(z) is Rot(z)ᵀ times the row as a column.
        let r = s.rot_z_t(cs, &row);
        [r[0], r[1], row[2]]
    })
}

/// The identity rotation as constants.
fn identity(s: &mut Sym) -> M3 {
    let (zero, one) = (s.zero(), s.c(1.0));
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| if i == j { one } else { zero }))
}

impl Pose {
    /// `W_k v` for a vector `v` of the link frame, as `P_k (Rot(z, q_k) v)`.
    pub fn apply(&self, s: &mut Sym, v: &V) -> V {
        let w = match self.trig {
            Some(cs) => s.rot_z(cs, v),
            None => *v,
        };
        s.mat_vec(&self.pre, &w)
    }
}

/// The world poses of the links on the path from the root to body `body`, root
/// first (empty for the root), reading `q` from input array 0.
pub(crate) fn poses_to(s: &mut Sym, chain: &Chain, robot: &Robot, body: BodyId) -> Vec<Pose> {
    let mut out: Vec<Pose> = Vec::new();
    for k in robot.path_to(body) {
        let m: Motion = s.motion(chain, k);
        let (w_p, o_p) = match out.last() {
            Some(p) => (p.rotation, p.origin),
            None => (identity(s), [s.zero(); 3]),
        };
        let pre = mat_const(s, &w_p, &m.rotation);
        let rotation = mat_rot_z(s, &pre, m.trig);
        let t = s.mat_vec(&w_p, &m.origin);
        out.push(Pose {
            pre,
            trig: m.trig,
            rotation,
            origin: s.add_vec(&o_p, &t),
        });
    }
    out
}

/// The constant placement of the frame `local` on body `body` in the link frame
/// of the body's joint (`None` for the root body, whose frame is the world's).
fn in_link(chain: &Chain, body: BodyId, local: &Transform) -> Option<Transform> {
    let k = body.checked_sub(1)?;
    Some(chain.links[k].body.compose(local))
}

fn rows(m: &Transform) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m.rotation[(i, j)]))
}

/// `fk_FRAME` (output `T`, 4×4 row-major) of the frame named `frame` on a tree
/// without couplings, as the program `name`; `None` with couplings or no such frame.
pub fn fk(robot: &Robot, frame: &str, name: &str) -> Option<Program> {
    let chain = Chain::with_root(robot)?;
    let (body, local) = frame_of(robot, frame)?;
    let mut s = Sym::program(name, &["q"], chain.links.len());
    let poses = poses_to(&mut s, &chain, robot, body);
    let (rotation, origin) = match (poses.last(), in_link(&chain, body, &local)) {
        (Some(p), Some(g)) => {
            let r = mat_const(&mut s, &p.rotation, &rows(&g));
            let gt = s.constant_vec(&g.translation);
            let t = s.mat_vec(&p.rotation, &gt);
            (r, s.add_vec(&p.origin, &t))
        }
        _ => (
            s.constant_mat(&rows(&local)),
            s.constant_vec(&local.translation),
        ),
    };
    let (zero, one) = (s.zero(), s.c(1.0));
    let mut values = Vec::with_capacity(16);
    for i in 0..3 {
        values.extend(rotation[i]);
        values.push(origin[i]);
    }
    values.extend([zero, zero, zero, one]);
    s.b.output(OutputArray {
        name: "T".into(),
        shape: vec![4, 4],
        values,
        symmetric: false,
    });
    Some(crate::passes::dce::run(&s.b.finish()))
}

/// `jacobian_FRAME` (output `J`, 6×n row-major) of the frame named `frame` on a tree
/// without couplings, as the program `name`; `None` with couplings or no such frame.
pub fn jacobian(robot: &Robot, frame: &str, name: &str) -> Option<Program> {
    let chain = Chain::with_root(robot)?;
    let (body, local) = frame_of(robot, frame)?;
    let n = chain.links.len();
    let mut s = Sym::program(name, &["q"], n);
    let zero = s.zero();
    let mut values = vec![zero; 6 * n];
    let poses = poses_to(&mut s, &chain, robot, body);
    if let (Some(last), Some(g)) = (poses.last(), in_link(&chain, body, &local)) {
        let gt = s.constant_vec(&g.translation);
        let t = last.apply(&mut s, &gt);
        let p = s.add_vec(&last.origin, &t);
        for (pose, k) in poses.iter().zip(robot.path_to(body)) {
            let z = [0, 1, 2].map(|i| pose.pre[i][2]);
            let (lin, ang) = match chain.links[k].kind {
                sdem_dynamics::JointKind::Revolute => {
                    let r = s.sub_vec(&p, &pose.origin);
                    (s.cross(&z, &r), z)
                }
                sdem_dynamics::JointKind::Prismatic => (z, [zero; 3]),
            };
            for i in 0..3 {
                values[i * n + k] = lin[i];
                values[(i + 3) * n + k] = ang[i];
            }
        }
    }
    s.b.output(OutputArray {
        name: "J".into(),
        shape: vec![6, n],
        values,
        symmetric: false,
    });
    Some(crate::passes::dce::run(&s.b.finish()))
}

/// `jacobian_dot_FRAME` (inputs `q`, `qd`; output `Jdot`, 6×n) as the time derivative
/// of [`jacobian`]'s program, as the program `name`; `None` where [`jacobian`] is.
pub fn jacobian_dot(robot: &Robot, frame: &str, name: &str) -> Option<Result<Program>> {
    let j = super::coupled::lower(robot, |r| jacobian(r, frame, name))?;
    Some(crate::tangent::time_derivative(&j, name, "J", "Jdot"))
}

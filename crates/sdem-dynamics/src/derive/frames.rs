//! Forward kinematics of frames and their geometric Jacobians (CONTRACTS §5).
//!
//! Column `k` of the world-aligned Jacobian of a frame with world origin `p`
//! is `(ω_k × p + v_k, ω_k)` for the world twist `(ω_k, v_k)` of a joint on
//! the frame's path, zero otherwise. The body-aligned column is joint `k`'s
//! twist expressed in the frame itself, `(v_k', ω_k')`: the velocity of the
//! frame's origin and its angular velocity in its own axes. Computing it in
//! the frame keeps the joints above `k` out of the polynomials.

use crate::kinematics::{Kinematics, PolyTransform, Twist};
use crate::poly_matrix::PolyMatrix;
use crate::robot::{BodyId, Robot, Transform};

/// World twists of all joints.
pub(crate) fn world_twists(robot: &Robot, kin: &Kinematics, poses: &[PolyTransform]) -> Vec<Twist> {
    robot
        .joints
        .iter()
        .enumerate()
        .map(|(k, joint)| kin.parent_twists[k].to_parent(&poses[joint.parent]))
        .collect()
}

/// The world pose of a frame fixed on `body` at `local`.
pub(crate) fn frame_pose(
    poses: &[PolyTransform],
    body: BodyId,
    local: &Transform,
) -> PolyTransform {
    poses[body].compose(&PolyTransform::constant(local))
}

/// World-aligned Jacobian (6 × N) of the frame with world pose `pose` on `body`.
pub(crate) fn jacobian_world(
    n: usize,
    kin: &Kinematics,
    world: &[Twist],
    body: BodyId,
    pose: &PolyTransform,
) -> PolyMatrix {
    let mut j = PolyMatrix::zeros(6, n);
    for &k in &kin.paths[body] {
        let s = &world[k];
        let lin = s.point_velocity(&pose.translation);
        for r in 0..3 {
            *j.get_mut(r, k) = lin[r].clone();
            *j.get_mut(r + 3, k) = s.angular[r].clone();
        }
    }
    j
}

/// Body-aligned Jacobian (6 × N) of the frame fixed on `body` at `local`.
pub(crate) fn jacobian_body(
    n: usize,
    kin: &Kinematics,
    body: BodyId,
    local: &Transform,
) -> PolyMatrix {
    let x = PolyTransform::constant(local);
    let mut j = PolyMatrix::zeros(6, n);
    for (pos, &k) in kin.paths[body].iter().enumerate() {
        let s = kin.body_twists[body][pos].to_child(&x);
        for r in 0..3 {
            *j.get_mut(r, k) = s.linear[r].clone();
            *j.get_mut(r + 3, k) = s.angular[r].clone();
        }
    }
    j
}

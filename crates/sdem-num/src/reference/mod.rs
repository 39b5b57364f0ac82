//! The independent numeric reference: spatial-algebra (Featherstone) kinematics and
//! dynamics of a [`Robot`](sdem_dynamics::Robot) in `f64`.
//!
//! It shares nothing with the symbolic deriver but the `Robot` IR, which makes it the test
//! oracle for the deriver and the generated code; it is also a fast numeric fallback for
//! models too large to derive. Start with [`Oracle::new`].
//!
//! # Conventions
//!
//! - Coordinates are the robot's independent coordinates (`Robot::independent_joints`);
//!   couplings are expanded internally (see [`Oracle`]).
//! - Body frames follow the IR: joint `k` carries body `k + 1` and places it at
//!   `origin · motion(axis, q_k) · post` in its parent; the root's frame is the world frame.
//! - Gravity is `Robot::gravity` in world axes; `τ = M(q) q̈ + h(q, q̇) + g(q) + τ_f(q̇)`
//!   with [`Oracle::mass_matrix`], [`Oracle::coriolis`], [`Oracle::gravity`] and the joint
//!   friction [`Oracle::friction`] (`F_v q̇ + F_c sign(q̇)` on the joints that model it;
//!   [`Oracle::inverse_dynamics`] and [`Oracle::bias`] include it).
//! - Frame velocities and accelerations ([`Oracle::frame_velocity`],
//!   [`Oracle::frame_acceleration`]) stack the origin's over the angular part, like Jacobians.
//! - [`Oracle::regressor`] gives `Y` with `τ = Y π`, `π` the standard parameters of bodies
//!   `1, 2, …` ([`Oracle::parameters`]); [`Oracle::full_regressor`] appends the friction
//!   columns.
//! - Jacobians have the linear velocity of the frame origin in rows 0–2 and the angular
//!   velocity in rows 3–5 ([`Alignment`] says in which axes).
//!
//! # Floating base
//!
//! For a floating-base robot (a free joint in front of the tree),
//! [`Oracle::floating_inverse_dynamics`], [`Oracle::floating_mass_matrix`] and
//! [`Oracle::floating_bias`] treat the root as a free body: base pose (position,
//! quaternion `(w, x, y, z)`), spatial velocity and its derivative in the root
//! frame (linear first), and the tree joints after the base; see the
//! `floating` module's functions for the layout.
//!
//! # Loop closures
//!
//! For a closure joining frames `a` and `b`, let `(R_a, p_a)` and `(R_b, p_b)` be their
//! world rotations and origins, `x_b, y_b` the first two columns of `R_b` and `z_a` the
//! third column of `R_a`. The residual of each closure is, in order:
//!
//! | kind | equations | `Φ` |
//! | --- | --- | --- |
//! | `Point` | 3 | `p_a − p_b` (world coordinates) |
//! | `Revolute` | 5 | `p_a − p_b`, then `x_b · z_a`, `y_b · z_a` |
//! | `Weld` | 6 | `p_a − p_b`, then `e = ½ vee(R − Rᵀ)` with `R = R_aᵀ R_b` |
//!
//! where `vee(A) = (A₃₂, A₁₃, A₂₁)` (1-based indices), so
//! `e = ½ (R₃₂ − R₂₃, R₁₃ − R₃₁, R₂₁ − R₁₂)`: for a small rotation of `b` relative to `a`
//! by the vector `θ` in `a`'s axes, `e ≈ θ`. The two revolute equations say that `z_a`,
//! expressed in frame `b`'s axes, has no `x` or `y` component (the z axes are parallel or
//! antiparallel). Closures are stacked in the order of `Robot::loops`.
//!
//! The Jacobian `Φ_q` follows from `ṗ = J_v q̇`, `ω = J_ω q̇` of each frame (world axes,
//! [`Oracle::frame_jacobian`]):
//!
//! - position rows: `J_v,a − J_v,b`;
//! - revolute rows: `(x_b × z_a)ᵀ (J_ω,b − J_ω,a)` and `(y_b × z_a)ᵀ (J_ω,b − J_ω,a)`;
//! - weld rows: `½ (tr(R)·1 − R) R_aᵀ (J_ω,b − J_ω,a)`.
//!
//! [`Oracle::loop_gamma`] gives `γ = −(Φ_q q̇)_q q̇`, so that `Φ_q q̈ = γ` along motions
//! that keep `Φ = 0`; it is computed as `−Φ̈` at `q̈ = 0` from the frames' classical
//! accelerations ([`Oracle::frame_acceleration`]).

mod dynamics;
mod error;
mod floating;
mod kinematics;
mod loops;
mod motion;
mod oracle;
mod regressor;
mod spatial;

pub use error::{OracleError, Result};
pub use floating::quaternion_rotation;
pub use kinematics::Alignment;
pub use oracle::Oracle;
pub use regressor::PARAMETERS_PER_BODY;

#[cfg(test)]
mod tests;

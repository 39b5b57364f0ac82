//! The identification regressor: `τ = Y(q, q̇, q̈) · π`.
//!
//! `π` stacks, for bodies `1, 2, …` in index order (the root carries no
//! joint and has no columns), the ten standard parameters of
//! [`crate::Inertia::standard_parameters`]: `m, m·c_x, m·c_y, m·c_z, I_xx,
//! I_xy, I_xz, I_yy, I_yz, I_zz`, the inertia about the body origin.
//!
//! Column `(b, p)` is the torque that body `b` alone, with unit parameter `p`,
//! asks of the joints on its path. It is computed by the Newton–Euler
//! equations in body `b`'s frame, where the parameters are constants: with the
//! body's velocity `V = Σ_x s_x q̇_x = (ω, v)` (joint twists `s_x` in that
//! frame, `v` the velocity of the body origin), its derivative
//! `V̇ = Σ_m ∂V/∂q_m q̇_m + Σ_x s_x q̈_x = (α, v̇)` and gravity `g_b` in the
//! body frame, the wrench the joints must supply about the origin is
//!
//! ```text
//! n = I α + ω × (I ω) + h × a        a = v̇ + ω × v − g_b
//! f = m a − h × α + ω × (ω × h)
//! ```
//!
//! linear in `(m, h, I)`. Carried up the path one joint transform at a time,
//! the wrench gives `τ_i = s_i · (n, f)` for each joint `i` on the path, with
//! `s_i` the joint's constant twist in its child's frame. The route differs from the Lagrange–Euler `τ` of [`super::mass`] and
//! [`super::coriolis`], so `Y·π = τ` is a check.

use std::sync::atomic::{AtomicBool, Ordering};

use sdem_poly::Poly;

use super::gravity::gravity_in_bodies;
use super::{chop, parallel, within, DeriveError, Result};
use crate::kinematics::{cross, dot, mac, zero3, Kinematics, PolyVec3, Twist};
use crate::poly_matrix::PolyMatrix;
use crate::report::OutputGroup;
use crate::robot::{JointId, Robot};
use crate::symbols::Symbols;

/// Parameters per body.
pub const PARAMETERS_PER_BODY: usize = 10;

/// The six (r, s) pairs of the symmetric inertia, in parameter order.
const INERTIA_PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// How the regressor's derivation is bounded: entries of at most `max_terms`
/// terms (`None`: no limit), and a flag that stops it early when another part
/// of the derivation has failed.
#[derive(Clone, Copy)]
pub(crate) struct Bounds<'a> {
    /// [`super::DeriveOptions::max_terms`].
    pub max_terms: Option<usize>,
    /// Set by the caller to stop: the columns not yet begun are skipped.
    pub cancel: &'a AtomicBool,
}

/// The full-coordinate regressor (`N × 10·(bodies − 1)`), on all cores.
///
/// Fails with [`DeriveError::TermLimit`] at the first column found with an
/// entry over `bounds.max_terms` (the columns not yet begun are skipped), and
/// with [`DeriveError::Cancelled`] when `bounds.cancel` is set.
pub(crate) fn regressor(
    robot: &Robot,
    symbols: &Symbols,
    kin: &Kinematics,
    bounds: Bounds<'_>,
    progress: impl FnMut(usize, usize),
) -> Result<PolyMatrix> {
    regressor_on(robot, symbols, kin, parallel::threads(), bounds, progress)
}

/// The regressor on `workers` threads: first each body's unit wrenches, then
/// one job per (body, parameter) carrying its wrench up the path.
pub(super) fn regressor_on(
    robot: &Robot,
    symbols: &Symbols,
    kin: &Kinematics,
    workers: usize,
    bounds: Bounds<'_>,
    progress: impl FnMut(usize, usize),
) -> Result<PolyMatrix> {
    let n = robot.joints.len();
    let bodies = robot.bodies.len().saturating_sub(1);
    let g_body = gravity_in_bodies(robot, kin);
    let qd: Vec<Poly> = (0..n).map(|j| Poly::var(symbols.qd(j))).collect();
    let qdd: Vec<Poly> = (0..n).map(|j| Poly::var(symbols.qdd(j))).collect();
    // Deepest bodies first: their jobs are the largest.
    let mut order: Vec<usize> = (0..bodies).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(kin.paths[k + 1].len()));
    let wrenches = parallel::map(
        bodies,
        &order,
        workers,
        |k| {
            let b = k + 1;
            let tw = &kin.body_twists[b];
            BodyMotion::new(symbols, &kin.paths[b], tw, &qd, &qdd, &g_body[b]).unit_wrenches()
        },
        |_, _| {},
    );
    let jobs = bodies * PARAMETERS_PER_BODY;
    let job_order: Vec<usize> = order
        .iter()
        .flat_map(|&k| (0..PARAMETERS_PER_BODY).map(move |p| k * PARAMETERS_PER_BODY + p))
        .collect();
    let columns = parallel::map(
        jobs,
        &job_order,
        workers,
        |job| {
            if bounds.cancel.load(Ordering::Relaxed) {
                return Err(DeriveError::Cancelled);
            }
            let (k, p) = (job / PARAMETERS_PER_BODY, job % PARAMETERS_PER_BODY);
            let entries = column(robot, kin, &kin.paths[k + 1], wrenches[k][p].clone());
            for (joint, tau) in &entries {
                let entry = || format!("Y[{joint}][{job}]");
                if let Err(e) = within(bounds.max_terms, OutputGroup::Regressor, entry, tau) {
                    bounds.cancel.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Ok(entries)
        },
        progress,
    );
    let mut y = PolyMatrix::zeros(n, PARAMETERS_PER_BODY * bodies);
    let mut cancelled = false;
    for (job, entries) in columns.into_iter().enumerate() {
        match entries {
            Ok(entries) => {
                for (joint, tau) in entries {
                    *y.get_mut(joint, job) = tau;
                }
            }
            Err(DeriveError::Cancelled) => cancelled = true,
            Err(e) => return Err(e),
        }
    }
    if cancelled {
        return Err(DeriveError::Cancelled);
    }
    Ok(y)
}

/// One column: the wrench `(n, f)` of a body, in its frame, carried up `path`
/// one joint transform at a time and projected on each joint's constant twist
/// in its child's frame.
fn column(
    robot: &Robot,
    kin: &Kinematics,
    path: &[JointId],
    (mut moment, mut force): (PolyVec3, PolyVec3),
) -> Vec<(JointId, Poly)> {
    let mut out = Vec::with_capacity(path.len());
    for (step, &k) in path.iter().rev().enumerate() {
        let child = robot.joints[k].child;
        let s = kin.body_twists[child]
            .last()
            .expect("a joint's twist in its child");
        let mut tau = dot(&s.angular, &moment);
        tau += &dot(&s.linear, &force);
        out.push((k, chop(tau)));
        if step + 1 < path.len() {
            let x = &kin.joint_transforms[k];
            let f = x.rotate(&force);
            let mut n = x.rotate(&moment);
            let lever = cross(&x.translation, &f);
            for r in 0..3 {
                n[r] += &lever[r];
            }
            moment = n;
            force = f;
        }
    }
    out
}

/// A body's velocity and acceleration in its own frame.
struct BodyMotion {
    /// Angular velocity ω.
    w: PolyVec3,
    /// Angular acceleration α.
    alpha: PolyVec3,
    /// `a = v̇ + ω × v − g_b`: the origin's acceleration, gravity removed.
    accel: PolyVec3,
}

impl BodyMotion {
    fn new(
        symbols: &Symbols,
        path: &[JointId],
        tw: &[Twist],
        qd: &[Poly],
        qdd: &[Poly],
        g: &PolyVec3,
    ) -> BodyMotion {
        let mut w = zero3();
        let mut v = zero3();
        for (pos, &x) in path.iter().enumerate() {
            for r in 0..3 {
                mac(&mut w[r], &tw[pos].angular[r], &qd[x]);
                mac(&mut v[r], &tw[pos].linear[r], &qd[x]);
            }
        }
        // V̇ = Σ_m ∂V/∂q_m q̇_m + Σ_x s_x q̈_x (V depends on the path's angles only).
        let mut alpha = zero3();
        let mut accel = zero3();
        for (pos, &x) in path.iter().enumerate() {
            for r in 0..3 {
                mac(&mut alpha[r], &tw[pos].angular[r], &qdd[x]);
                mac(&mut accel[r], &tw[pos].linear[r], &qdd[x]);
                mac(&mut alpha[r], &symbols.diff_joint(&w[r], x), &qd[x]);
                mac(&mut accel[r], &symbols.diff_joint(&v[r], x), &qd[x]);
            }
        }
        let wxv = cross(&w, &v);
        for r in 0..3 {
            accel[r] += &wxv[r];
            accel[r] -= &g[r];
        }
        BodyMotion { w, alpha, accel }
    }

    /// The wrench `(n, f)` for each unit standard parameter, in parameter order.
    fn unit_wrenches(&self) -> Vec<(PolyVec3, PolyVec3)> {
        let (w, alpha, accel) = (&self.w, &self.alpha, &self.accel);
        let mut out = Vec::with_capacity(PARAMETERS_PER_BODY);
        // m: n = 0, f = a.
        out.push((zero3(), accel.clone()));
        // h = e_r: n = e_r × a, f = −e_r × α + ω ω_r − e_r |ω|².
        let ww = dot(w, w);
        for r in 0..3 {
            let mut f = unit_cross(r, alpha).map(|p| -p);
            for (k, fk) in f.iter_mut().enumerate() {
                mac(fk, &w[k], &w[r]);
            }
            f[r] -= &ww;
            out.push((unit_cross(r, accel), f));
        }
        // I = e_r e_sᵀ + e_s e_rᵀ (or e_r e_rᵀ): n = I α + ω × (I ω), f = 0.
        for &(r, s) in &INERTIA_PAIRS {
            let apply = |u: &PolyVec3| {
                let mut out = zero3();
                out[r] += &u[s];
                if r != s {
                    out[s] += &u[r];
                }
                out
            };
            let mut moment = apply(alpha);
            let gyro = cross(w, &apply(w));
            for k in 0..3 {
                moment[k] += &gyro[k];
            }
            out.push((moment, zero3()));
        }
        out
    }
}

/// `e_r × u`.
fn unit_cross(r: usize, u: &PolyVec3) -> PolyVec3 {
    let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
    let mut out = zero3();
    out[r1] = -&u[r2];
    out[r2] = u[r1].clone();
    out
}

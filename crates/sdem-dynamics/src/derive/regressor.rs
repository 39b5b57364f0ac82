//! The identification regressor: `τ = Y(q, q̇, q̈) · π`.
//!
//! `π` stacks, for bodies `1, 2, …` in index order (the root carries no
//! joint and has no columns), the ten standard parameters of
//! [`crate::Inertia::standard_parameters`]: `m, m·c_x, m·c_y, m·c_z, I_xx,
//! I_xy, I_xz, I_yy, I_yz, I_zz`, the inertia about the body origin.
//!
//! Eqs. (1)–(4) are linear in each body's pseudo-inertia, so column `(b, p)`
//! is the Lagrange–Euler `τ` of body `b` alone with unit parameter `p`. In
//! body `b`'s frame, with its velocity `V = Σ_x s_x q̇_x = (ω, v)` (joint
//! twists `s_x` in that frame), the kinetic energy
//! `T = ½(ωᵀ I ω + 2 (ω × h)·v + m v·v)` is linear in `(m, h, I)`; Lagrange's
//! equations `τ_i = d/dt ∂T/∂q̇_i − ∂T/∂q_i + ∂V/∂q_i` are then exact
//! polynomial differentiation (`d/dt = Σ_m q̇_m ∂/∂q_m + q̈_m ∂/∂q̇_m`), with
//! the potential term `∂V/∂q_i = −g_b·(ω_i × h + m v_i)`, `g_b` gravity in the
//! body frame.
//! The route differs from the composite-inertia `τ` of [`super::mass`], so
//! `Y·π = τ` is a check.

use sdem_poly::{Poly, Var};

use super::gravity::gravity_in_bodies;
use super::{chop, sum_tree};
use crate::kinematics::{dot, mac, msub, zero3, Kinematics};
use crate::poly_matrix::PolyMatrix;
use crate::robot::{JointId, Robot};
use crate::symbols::Symbols;

/// Parameters per body.
pub const PARAMETERS_PER_BODY: usize = 10;

/// The six (r, s) pairs of the symmetric inertia, in parameter order.
const INERTIA_PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// The full-coordinate regressor (`N × 10·(bodies − 1)`).
pub(crate) fn regressor(
    robot: &Robot,
    symbols: &Symbols,
    kin: &Kinematics,
    mut progress: impl FnMut(usize, usize),
) -> PolyMatrix {
    let n = robot.joints.len();
    let nb = robot.bodies.len();
    let g_body = gravity_in_bodies(robot, kin);
    let qd: Vec<Poly> = (0..n).map(|j| Poly::var(symbols.qd(j))).collect();
    let qdd: Vec<Poly> = (0..n).map(|j| Poly::var(symbols.qdd(j))).collect();
    let mut y = PolyMatrix::zeros(n, PARAMETERS_PER_BODY * nb.saturating_sub(1));
    // Ten scratch plain variables past q, q̇, q̈ stand for one body's parameters.
    let pi_index = (3 * n) as u16;
    let pi: Vec<Poly> = (0..PARAMETERS_PER_BODY as u16)
        .map(|p| Poly::plain(pi_index + p))
        .collect();
    for b in 1..nb {
        let path: &[JointId] = &kin.paths[b];
        let tw = &kin.body_twists[b];
        // The body's velocity V = Σ_x s_x q̇_x in its own frame.
        let mut w = zero3();
        let mut v = zero3();
        for (pos, &x) in path.iter().enumerate() {
            for r in 0..3 {
                mac(&mut w[r], &tw[pos].angular[r], &qd[x]);
                mac(&mut v[r], &tw[pos].linear[r], &qd[x]);
            }
        }
        // Twice the kinetic energy per unit parameter, ⟨V, V⟩_p.
        let mut energy: Vec<Poly> = Vec::with_capacity(PARAMETERS_PER_BODY);
        energy.push(dot(&v, &v));
        for r in 0..3 {
            // 2 (ω × e_r)·v = 2 (ω_{r+2} v_{r+1} − ω_{r+1} v_{r+2})
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            let mut e = Poly::zero();
            mac(&mut e, &w[r2], &v[r1]);
            msub(&mut e, &w[r1], &v[r2]);
            energy.push(e.scale(2.0));
        }
        for &(r, s) in &INERTIA_PAIRS {
            let mut e = Poly::zero();
            mac(&mut e, &w[r], &w[s]);
            energy.push(if r == s { e } else { e.scale(2.0) });
        }
        // With symbolic parameters π_p the per-parameter work is shared: the kinetic
        // energy T = ½ Σ_p π_p ⟨V, V⟩_p is linear in π, and Y_ip = ∂τ_i/∂π_p.
        let mut kinetic = Poly::zero();
        for (p, e2) in energy.iter().enumerate() {
            mac(&mut kinetic, e2, &pi[p].scale(0.5));
        }
        let g = &g_body[b];
        for (pos, &i) in path.iter().enumerate() {
            // d/dt ∂T/∂q̇_i − ∂T/∂q_i + ∂V/∂q_i
            let momentum = kinetic.diff_plain(plain_index(symbols.qd(i)));
            let mut parts = vec![-symbols.diff_joint(&kinetic, i)];
            for &m in path {
                let dm = symbols.diff_joint(&momentum, m);
                if !dm.is_zero() {
                    parts.push(dm * &qd[m]);
                }
                let dk = momentum.diff_plain(plain_index(symbols.qd(m)));
                if !dk.is_zero() {
                    parts.push(dk * &qdd[m]);
                }
            }
            // ∂V/∂q_i = −g_b·(π_m v_i + ω_i × π_h), with
            // g_b·(ω_i × e_r) = ω_{r+2} g_{r+1} − ω_{r+1} g_{r+2}.
            let s = &tw[pos];
            let mut gv = Poly::zero();
            for r in 0..3 {
                mac(&mut gv, &g[r], &s.linear[r]);
            }
            parts.push(-(gv * &pi[0]));
            for r in 0..3 {
                let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
                let mut e = Poly::zero();
                msub(&mut e, &s.angular[r2], &g[r1]);
                mac(&mut e, &s.angular[r1], &g[r2]);
                parts.push(e * &pi[1 + r]);
            }
            let tau = sum_tree(parts);
            for p in 0..PARAMETERS_PER_BODY {
                *y.get_mut(i, PARAMETERS_PER_BODY * (b - 1) + p) =
                    chop(tau.diff_plain(pi_index + p as u16));
            }
        }
        progress(b, nb - 1);
    }
    y
}

fn plain_index(v: Var) -> u16 {
    match v {
        Var::Plain(i) | Var::Cos(i) | Var::Sin(i) => i,
    }
}

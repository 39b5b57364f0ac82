//! The identification regressor: `τ = Y(q, q̇, q̈) · π`.
//!
//! `π` stacks, for bodies `1, 2, …` in index order (the root carries no
//! joint and has no columns), the ten standard parameters of
//! [`crate::Inertia::standard_parameters`]: `m, m·c_x, m·c_y, m·c_z, I_xx,
//! I_xy, I_xz, I_yy, I_yz, I_zz`, the inertia about the body origin.
//!
//! Eqs. (1)–(4) are linear in each body's pseudo-inertia, so column `(b, p)`
//! is the Lagrange–Euler `τ` of body `b` alone with unit parameter `p`. In
//! body `b`'s frame, with joint twists `s_i = (ω_i, v_i)`, the body's share of
//! the mass matrix is the bilinear form
//! `D_ik = ω_iᵀ I ω_k + (ω_i × h)·v_k + (ω_k × h)·v_i + m v_i·v_k`,
//! linear in `(m, h, I)`; its velocity terms follow by Christoffel symbols,
//! `h_i = Σ_k Ḋ_ik q̇_k − ½ ∂(q̇ᵀDq̇)/∂q_i`, and its gravity terms are
//! `g_i = −g_b·(ω_i × h + m v_i)` with `g_b` gravity in the body frame. Only
//! the joints between `i` and `b` enter each twist, so the columns are built
//! without the large intermediate expressions of a Newton–Euler expansion.
//! The route differs from the composite-inertia `τ` of [`super::mass`], so
//! `Y·π = τ` is a check.

use sdem_poly::Poly;

use super::gravity::gravity_in_bodies;
use super::{chop, sum_tree};
use crate::kinematics::{mac, msub, Kinematics, Twist};
use crate::poly_matrix::PolyMatrix;
use crate::robot::{JointId, Robot};
use crate::symbols::Symbols;

/// Parameters per body.
pub const PARAMETERS_PER_BODY: usize = 10;

/// The six (r, s) pairs of the symmetric inertia, in parameter order.
const INERTIA_PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// The ten bilinear forms `⟨s_a, s_c⟩_p` of the unit parameters `p`.
fn bilinear(a: &Twist, c: &Twist) -> [Poly; PARAMETERS_PER_BODY] {
    let (wa, va, wc, vc) = (&a.angular, &a.linear, &c.angular, &c.linear);
    let mut out: [Poly; PARAMETERS_PER_BODY] = Default::default();
    for r in 0..3 {
        mac(&mut out[0], &va[r], &vc[r]);
    }
    for r in 0..3 {
        // (ω × e_r)·v = ω_{r+2} v_{r+1} − ω_{r+1} v_{r+2}, for both orders.
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let e = &mut out[1 + r];
        mac(e, &wa[r2], &vc[r1]);
        msub(e, &wa[r1], &vc[r2]);
        mac(e, &wc[r2], &va[r1]);
        msub(e, &wc[r1], &va[r2]);
    }
    for (p, &(r, s)) in INERTIA_PAIRS.iter().enumerate() {
        let e = &mut out[4 + p];
        mac(e, &wa[r], &wc[s]);
        if r != s {
            mac(e, &wa[s], &wc[r]);
        }
    }
    out
}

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
    for b in 1..nb {
        let path: &[JointId] = &kin.paths[b];
        let tw = &kin.body_twists[b];
        let l = path.len();
        // forms[a][c][p] for a ≤ c (positions on the path).
        let mut forms: Vec<Vec<[Poly; PARAMETERS_PER_BODY]>> = vec![Vec::new(); l];
        for a in 0..l {
            for c in a..l {
                forms[a].push(bilinear(&tw[a], &tw[c]));
            }
        }
        let form = |a: usize, c: usize, p: usize| -> &Poly {
            let (a, c) = (a.min(c), a.max(c));
            &forms[a][c - a][p]
        };
        for p in 0..PARAMETERS_PER_BODY {
            let mut rows: Vec<Vec<Poly>> = vec![Vec::new(); l];
            for a in 0..l {
                for c in a..l {
                    let e = form(a, c, p);
                    if e.is_zero() {
                        continue;
                    }
                    // D q̈
                    rows[a].push(e * &qdd[path[c]]);
                    if a != c {
                        rows[c].push(e * &qdd[path[a]]);
                    }
                    for (m, &jm) in path.iter().enumerate() {
                        let de = symbols.diff_joint(e, jm);
                        if de.is_zero() {
                            continue;
                        }
                        // Σ_k Ḋ_ik q̇_k with Ḋ_ik ∋ ∂_m D_ik q̇_m, for (i, k) = (a, c) and (c, a).
                        rows[a].push(&de * &(&qd[jm] * &qd[path[c]]));
                        if a != c {
                            rows[c].push(&de * &(&qd[jm] * &qd[path[a]]));
                        }
                        // −½ ∂_m (q̇ᵀ D q̇): the pair (a, c) appears twice when a ≠ c.
                        let half = if a == c { -0.5 } else { -1.0 };
                        rows[m].push(de.scale(half) * &(&qd[path[a]] * &qd[path[c]]));
                    }
                }
            }
            // Gravity: −g_b·(m v_i) or −g_b·(ω_i × e_r) = −(ω_{r+2} g_{r+1} − ω_{r+1} g_{r+2}).
            if p < 4 {
                let g = &g_body[b];
                for (i, s) in tw.iter().enumerate() {
                    let mut e = Poly::zero();
                    if p == 0 {
                        for r in 0..3 {
                            msub(&mut e, &g[r], &s.linear[r]);
                        }
                    } else {
                        let r = p - 1;
                        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
                        msub(&mut e, &s.angular[r2], &g[r1]);
                        mac(&mut e, &s.angular[r1], &g[r2]);
                    }
                    rows[i].push(e);
                }
            }
            for (i, parts) in rows.into_iter().enumerate() {
                *y.get_mut(path[i], PARAMETERS_PER_BODY * (b - 1) + p) = chop(sum_tree(parts));
            }
        }
        progress(b, nb - 1);
    }
    y
}

//! The identification regressor: `τ = Y(q, q̇, q̈) · π`.
//!
//! `π` stacks, for bodies `1, 2, …` in index order (the root carries no
//! joint and has no columns), the ten standard parameters of
//! [`crate::Inertia::standard_parameters`]: `m, m·c, I` about the body origin.
//! The columns come from the Newton–Euler form, which is linear in `π`: in the
//! frame of body `b`, with spatial velocity `(ω, v)` and spatial acceleration
//! `(α, a)` (gravity entering as the acceleration `−g` of the root), the
//! classical acceleration of the origin is `ã = a + ω × v` and the body's
//! force is
//!
//! - `n = I α + ω × I ω + h × ã` (moment about the origin),
//! - `f = m ã + α × h + ω × (ω × h)`,
//!
//! and `τ_i = Σ_{b below i} (ω_i·n_b + v_i·f_b)` with joint `i`'s twist
//! `(ω_i, v_i)` in body `b`'s frame. This is a different route from the
//! Lagrange–Euler `τ`, so `Y·π = τ` is a real check.

use sdem_poly::Poly;

use super::gravity::gravity_in_bodies;
use crate::kinematics::{add3, cross, dot, mac, scale3, zero3, Kinematics, PolyVec3};
use crate::poly_matrix::PolyMatrix;
use crate::robot::Robot;
use crate::symbols::Symbols;

/// Parameters per body.
pub const PARAMETERS_PER_BODY: usize = 10;

/// Every entry of `v` times `x`.
fn times_var(v: &PolyVec3, x: &Poly) -> PolyVec3 {
    let mut out = zero3();
    for i in 0..3 {
        mac(&mut out[i], &v[i], x);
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
    let mut y = PolyMatrix::zeros(n, PARAMETERS_PER_BODY * nb.saturating_sub(1));
    for b in 1..nb {
        let path = &kin.paths[b];
        let tw = &kin.body_twists[b];
        let qd: Vec<Poly> = path.iter().map(|&x| Poly::var(symbols.qd(x))).collect();
        let mut w = zero3();
        let mut v = zero3();
        let mut alpha = zero3();
        let mut a = scale3(&g_body[b], -1.0);
        for (pos, &x) in path.iter().enumerate() {
            add3(&mut w, &times_var(&tw[pos].angular, &qd[pos]));
            add3(&mut v, &times_var(&tw[pos].linear, &qd[pos]));
            let qdd = Poly::var(symbols.qdd(x));
            add3(&mut alpha, &times_var(&tw[pos].angular, &qdd));
            add3(&mut a, &times_var(&tw[pos].linear, &qdd));
            // Σ_{x<y} (s_x × s_y) q̇_x q̇_y: ∂s_y/∂q_x = s_x × s_y for x above y.
            for pos2 in pos + 1..path.len() {
                let qq = &qd[pos] * &qd[pos2];
                let (s1, s2) = (&tw[pos], &tw[pos2]);
                add3(
                    &mut alpha,
                    &times_var(&cross(&s1.angular, &s2.angular), &qq),
                );
                let mut lin = cross(&s1.angular, &s2.linear);
                add3(&mut lin, &cross(&s1.linear, &s2.angular));
                add3(&mut a, &times_var(&lin, &qq));
            }
        }
        let mut acc = a;
        add3(&mut acc, &cross(&w, &v));
        let ww = dot(&w, &w);
        let mut columns: Vec<(PolyVec3, PolyVec3)> = Vec::with_capacity(PARAMETERS_PER_BODY);
        columns.push((zero3(), acc.clone()));
        for e in 0..3 {
            let mut unit = zero3();
            unit[e] = Poly::one();
            let n_col = cross(&unit, &acc);
            let mut f_col = cross(&alpha, &unit);
            // ω × (ω × e) = ω (ω·e) − e (ω·ω)
            add3(&mut f_col, &times_var(&w, &w[e]));
            f_col[e] -= &ww;
            columns.push((n_col, f_col));
        }
        for (r, s) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)] {
            // E = e_r e_sᵀ + e_s e_rᵀ (or e_r e_rᵀ): n = E α + ω × (E ω).
            let mut ea = zero3();
            let mut ew = zero3();
            ea[r] += &alpha[s];
            ew[r] += &w[s];
            if r != s {
                ea[s] += &alpha[r];
                ew[s] += &w[r];
            }
            let mut n_col = ea;
            add3(&mut n_col, &cross(&w, &ew));
            columns.push((n_col, zero3()));
        }
        for (pos, &i) in path.iter().enumerate() {
            let s = &tw[pos];
            for (p, (n_col, f_col)) in columns.iter().enumerate() {
                let mut e = dot(&s.angular, n_col);
                e += &dot(&s.linear, f_col);
                *y.get_mut(i, PARAMETERS_PER_BODY * (b - 1) + p) = e;
            }
        }
        progress(b, nb - 1);
    }
    y
}

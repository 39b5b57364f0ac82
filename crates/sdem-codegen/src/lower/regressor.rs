//! The identification regressor `τ = Y(q, q̇, q̈) · π` by the body-frame
//! Newton–Euler construction, written into the DAG: the recursive route of
//! `regressor`.
//!
//! Columns and parameters are the deriver's ([`sdem_dynamics::PARAMETERS_PER_BODY`],
//! [`crate::params`]): ten per body in body order (`m, m c_x, m c_y, m c_z, I_xx,
//! I_xy, I_xz, I_yy, I_yz, I_zz`, inertia about the body origin in body axes), then
//! the friction columns ([`crate::friction`]: `q̇_j` of every joint with friction,
//! then `sign(q̇_j)`).
//!
//! 1. The forward pass of the Newton–Euler recursion ([`crate::rnea`]) gives each
//!    link's angular velocity `ω`, acceleration `α` and the acceleration `a` of its
//!    origin with gravity removed, in the link frame of [`crate::chain`]; they are
//!    taken to the body's own frame (a constant placement, the identity for URDF
//!    joints about `z`).
//! 2. The wrench (moment about the body origin `n`, force `f`) that the body needs
//!    is linear in its parameters; per unit parameter:
//!
//!    ```text
//!    m:        n = 0,                   f = a
//!    h = e_r:  n = e_r × a,             f = −e_r × α + ω ω_r − e_r |ω|²
//!    I_rs:     n = E α + ω × (E ω),     f = 0        (E = e_r e_sᵀ + e_s e_rᵀ, or e_r e_rᵀ)
//!    ```
//!
//!    a 6 × 10 block per body.
//! 3. Joint `j` on the body's path sees the block through its twist `s_j` in the
//!    body's frame: `Y_{j,(b,p)} = s_j · (n_p, f_p)` (the wrench carried up the path
//!    and projected on the joint's axis, by duality). The twists are carried *down*
//!    the path, one link at a time, `ω' = Eᵀ ω`, `v' = Eᵀ (v + ω × t)` for a link
//!    placed at `(E, t)` in its parent: one 6-vector per (ancestor, body) pair where
//!    carrying the block up would move ten wrenches. A joint's own twist in its link
//!    frame is `(e_z, 0)` (prismatic `(0, e_z)`): its row of the block costs nothing.
//!
//! Entries of joints off the body's path are zero.

use sdem_dynamics::{JointKind, Robot, PARAMETERS_PER_BODY};

use crate::chain::{Chain, Motion, Sym, H, V};
use crate::friction::FrictionOutputs;
use crate::ir::{Expr, OutputArray, Program};
use crate::rnea::{link_states, Arrays, State};

/// The table entry of this lowering in the pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "recursive-regressor",
    purpose: "regressor by the body-frame Newton-Euler construction, when cheaper",
    level: crate::passes::info::OptLevel::O2,
};

/// The six (r, s) pairs of the symmetric inertia, in parameter order.
const INERTIA_PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// A twist: angular part, velocity of the frame's origin.
type Twist = (V, V);
/// A wrench: moment about the frame's origin, force.
type Wrench = (V, V);

/// `e_r × u`.
fn unit_cross(s: &mut Sym, r: usize, u: &V) -> V {
    let zero = s.zero();
    let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
    let mut out = [zero; 3];
    out[r1] = s.neg(u[r2]);
    out[r2] = u[r1];
    out
}

/// `Rᵀ v` for a constant rotation `R` given as a transform.
fn back(s: &mut Sym, t: &sdem_dynamics::Transform, v: &V) -> V {
    let r = [0, 1, 2].map(|i| [0, 1, 2].map(|j| t.rotation[(i, j)]));
    s.constant_mat_t_vec(&r, v)
}

/// A twist of the link frame in the body frame placed at `t` in the link frame.
fn twist_to_body(s: &mut Sym, t: &sdem_dynamics::Transform, (w, v): &Twist) -> Twist {
    let off = s.constant_vec(&t.translation);
    let wt = s.cross(w, &off);
    let at = s.add_vec(v, &wt);
    (back(s, t, w), back(s, t, &at))
}

/// A twist of the parent's frame in the child's frame (`m` the child's motion).
fn twist_to_child(s: &mut Sym, m: &Motion, (w, v): &Twist) -> Twist {
    let wt = s.cross(w, &m.origin);
    let at = s.add_vec(v, &wt);
    (s.in_child(m, w), s.in_child(m, &at))
}

/// The ten unit wrenches of a body with angular velocity `w`, angular acceleration
/// `alpha` and origin acceleration `a` (gravity removed), in its frame, parameter order.
fn unit_wrenches(s: &mut Sym, [w, alpha, a]: [V; 3]) -> Vec<Wrench> {
    let zero = s.zero();
    let mut out = Vec::with_capacity(PARAMETERS_PER_BODY);
    out.push(([zero; 3], a));
    let ww = s.dot(&w, &w);
    for r in 0..3 {
        let ea = unit_cross(s, r, &alpha);
        let mut f = [zero; 3];
        for k in 0..3 {
            let wk = s.mul(w[k], w[r]);
            f[k] = s.sub(wk, ea[k]);
        }
        f[r] = s.sub(f[r], ww);
        out.push((unit_cross(s, r, &a), f));
    }
    for (r, c) in INERTIA_PAIRS {
        let apply = |s: &mut Sym, u: &V| {
            let mut e = [zero; 3];
            e[r] = u[c];
            if r != c {
                e[c] = s.add(e[c], u[r]);
            }
            e
        };
        let ea = apply(s, &alpha);
        let ew = apply(s, &w);
        let gyro = s.cross(&w, &ew);
        out.push((s.add_vec(&ea, &gyro), [zero; 3]));
    }
    out
}

/// The motion `st` of a link frame seen in the body frame placed at `t` in it:
/// `ω`, `α` and the acceleration of the body's origin, in body axes.
fn state_in_body(s: &mut Sym, t: &sdem_dynamics::Transform, st: &State) -> [V; 3] {
    let off = s.constant_vec(&t.translation);
    let ut = s.mat_vec(&st.u, &off);
    let at = s.add_vec(&st.acc, &ut);
    [
        back(s, t, &st.omega),
        back(s, t, &st.alpha),
        back(s, t, &at),
    ]
}

/// `regressor` (inputs `q`, `qd`, `qdd`; output `Y`, n × (10 per body + the friction
/// columns), row-major) of a tree without couplings; `None` with couplings or
/// without joints. `friction` gives the friction columns (none when empty).
pub fn regressor(robot: &Robot, friction: &FrictionOutputs) -> Option<Program> {
    let chain = Chain::new(robot)?;
    let n = chain.links.len();
    let mut s = Sym::program("regressor", &["q", "qd", "qdd"], n);
    let zero = s.zero();
    let root = State {
        omega: [zero; 3],
        alpha: [zero; 3],
        acc: s.constant_vec(&(-chain.gravity)),
        u: [[zero; 3]; 3],
    };
    let motions: Vec<Motion> = (0..n).map(|k| s.motion(&chain, k)).collect();
    let arrays = Arrays {
        qd: Some(1),
        qdd: Some(2),
    };
    let states = link_states(&mut s, &chain, &motions, &root, arrays, |_, _, _| {});
    let inertial = PARAMETERS_PER_BODY * n;
    let cols = inertial + friction.parameters();
    let mut y: Vec<H> = vec![zero; n * cols];
    // twists[k]: (joint, twist) of every joint on link k's path, in link k's frame.
    let mut twists: Vec<Vec<(usize, Twist)>> = Vec::with_capacity(n);
    let (e0, ez) = ([zero; 3], [zero, zero, s.c(1.0)]);
    for (k, link) in chain.links.iter().enumerate() {
        let mut path: Vec<(usize, Twist)> = match link.parent {
            Some(p) => twists[p]
                .iter()
                .map(|(j, t)| (*j, twist_to_child(&mut s, &motions[k], t)))
                .collect(),
            None => Vec::new(),
        };
        path.push((
            k,
            match link.kind {
                JointKind::Revolute => (ez, e0),
                JointKind::Prismatic => (e0, ez),
            },
        ));
        let st = state_in_body(&mut s, &link.body, &states[k]);
        let block = unit_wrenches(&mut s, st);
        for (j, t) in &path {
            let (w, v) = twist_to_body(&mut s, &link.body, t);
            for (p, (moment, force)) in block.iter().enumerate() {
                let a = s.dot(&w, moment);
                let b = s.dot(&v, force);
                y[j * cols + PARAMETERS_PER_BODY * k + p] = s.add(a, b);
            }
        }
        twists.push(path);
    }
    let nf = friction.joints.len();
    for (f, jf) in friction.joints.iter().enumerate() {
        let qd = s.b.input(1, jf.coordinate);
        let row = jf.coordinate * cols + inertial;
        y[row + f] = qd;
        y[row + nf + f] = s.b.add(Expr::Sign(qd));
    }
    s.b.output(OutputArray {
        name: "Y".into(),
        shape: vec![n, cols],
        values: y,
        symmetric: false,
    });
    Some(crate::passes::dce::run(&s.b.finish()))
}

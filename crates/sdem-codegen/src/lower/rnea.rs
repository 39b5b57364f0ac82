//! Inverse dynamics by a recursive Newton–Euler recursion written into the DAG.
//!
//! The Lagrange–Euler polynomials of τ are large for arms with general inertial
//! parameters; the same values follow from the recursion over the tree, whose
//! operations on the robot's numeric geometry and inertias fold to far fewer
//! operations. This module builds that recursion as an expression program (it
//! is a second lowering of τ, not a numeric library), customised to the robot
//! in the manner of Khalil's symbolic Newton–Euler: it runs on the `Chain`
//! (link frames with the joint axis along `z`, so a joint's rotation is four
//! products by `cos q`, `sin q` and a constant rotation; inertias regrouped so
//! that more of them are zero), constants fold and zeros vanish as it is built.
//! [`crate::robot`] generates both forms and keeps the cheaper; both are
//! checked against the numeric oracle by the end-to-end tests.
//!
//! Link `k`'s quantities are in its frame `L_k`, moments about its origin; its
//! placement in the parent's frame is `(R Rot(z, q), t)` (prismatic: `(R, t + R z q)`);
//! `(m, h, I)` its mass, first moment and inertia about the origin; `g` gravity:
//!
//! ```text
//! w   = Rotᵀ Rᵀ ω_p
//! ω   = w + q̇ z                                (prismatic: w)
//! α   = Rotᵀ Rᵀ α_p + w × q̇ z + q̈ z            (prismatic: Rᵀ α_p)
//! a   = Rotᵀ Rᵀ (a_p + U_p t)  (+ 2 ω × q̇ z + q̈ z if prismatic),   a_root = −g
//! U   = [α]× + [ω]×[ω]×                         (shared by the body and its children)
//! f   = m a + U h,      n = I α + ω × (I ω) + h × a
//! f_p += R Rot f,       n_p += R Rot n + t × (R Rot f)   (or R (Rot n + u × Rot f), u = Rᵀ t)
//! τ   = zᵀ n  (prismatic: zᵀ f)
//! ```

use sdem_dynamics::{JointKind, Robot};

use crate::chain::{Chain, Motion, Params, Sym, H, M3, V};
use crate::crba::force_to_parent;
use crate::ir::{OutputArray, Program};

/// The table entry of this lowering in the pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "recursive",
    purpose: "tau, c or g by the Newton-Euler recursion, when that is cheaper",
    level: crate::passes::info::OptLevel::O2,
};

/// Which terms of `τ = M(q) q̈ + c(q, q̇) + g(q)` a recursion computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Terms {
    /// All of τ: inputs q, qd, qdd; output `tau`.
    InverseDynamics,
    /// `c(q, q̇)` (q̈ = 0, no gravity): inputs q, qd; output `c`.
    Coriolis,
    /// `g(q)` (q̇ = q̈ = 0): input q; output `g`.
    Gravity,
    /// `c(q, q̇) + g(q)` (q̈ = 0): inputs q, qd; output `bias`.
    Bias,
}

/// The inverse-dynamics program `tau = f(q, qd, qdd)` of a tree without
/// couplings; `None` for robots with couplings (their coordinates differ from
/// the joints').
pub fn inverse_dynamics(robot: &Robot) -> Option<Program> {
    recursion(robot, Terms::InverseDynamics)
}

/// The kinematic state of one link in its frame: angular velocity and
/// acceleration, the classical acceleration of the origin.
#[derive(Clone, Copy)]
pub(crate) struct State {
    pub omega: V,
    pub alpha: V,
    pub acc: V,
    /// `[α]× + [ω]×[ω]×`.
    pub u: M3,
}

/// The input arrays a recursion reads the joint coordinates from (`None`: zero).
#[derive(Clone, Copy)]
pub(crate) struct Arrays {
    pub qd: Option<usize>,
    pub qdd: Option<usize>,
}

/// `[α]× + [ω]×[ω]×`.
pub(crate) fn u_matrix(s: &mut Sym, w: &V, a: &V) -> M3 {
    let sq = w.map(|x| s.mul(x, x));
    let p01 = s.mul(w[0], w[1]);
    let p02 = s.mul(w[0], w[2]);
    let p12 = s.mul(w[1], w[2]);
    let d0 = s.add(sq[1], sq[2]);
    let d1 = s.add(sq[0], sq[2]);
    let d2 = s.add(sq[0], sq[1]);
    [
        [s.neg(d0), s.sub(p01, a[2]), s.add(p02, a[1])],
        [s.add(p01, a[2]), s.neg(d1), s.sub(p12, a[0])],
        [s.sub(p02, a[1]), s.add(p12, a[0]), s.neg(d2)],
    ]
}

/// `v × (0, 0, k)`.
fn cross_z(s: &mut Sym, v: &V, k: H) -> V {
    let zero = s.zero();
    let a = s.mul(v[1], k);
    let b = s.mul(v[0], k);
    [a, s.neg(b), zero]
}

/// The program for some terms of τ (see [`Terms`]); `None` with couplings.
pub fn recursion(robot: &Robot, terms: Terms) -> Option<Program> {
    let chain = Chain::new(robot)?;
    let n = chain.links.len();
    let (name, arrays, output): (&str, &[&str], &str) = match terms {
        Terms::InverseDynamics => ("inverse_dynamics", &["q", "qd", "qdd"], "tau"),
        Terms::Coriolis => ("coriolis", &["q", "qd"], "c"),
        Terms::Gravity => ("gravity", &["q"], "g"),
        Terms::Bias => ("bias", &["q", "qd"], "bias"),
    };
    let mut s = Sym::program(name, arrays, n);
    let zero = s.zero();
    let root = State {
        omega: [zero; 3],
        alpha: [zero; 3],
        acc: if terms == Terms::Coriolis {
            [zero; 3]
        } else {
            s.constant_vec(&(-chain.gravity))
        },
        u: [[zero; 3]; 3],
    };
    let motions: Vec<Motion> = (0..n).map(|k| s.motion(&chain, k)).collect();
    let arrays = Arrays {
        qd: (terms != Terms::Gravity).then_some(1),
        qdd: (terms == Terms::InverseDynamics).then_some(2),
    };
    let (tau, _) = newton_euler(&mut s, &chain, &motions, &root, arrays);
    s.b.output(OutputArray {
        name: output.into(),
        shape: vec![n],
        values: tau,
        symmetric: false,
    });
    Some(crate::passes::dce::run(&s.b.finish()))
}

/// The force and the moment about the origin that a body with parameters `par`
/// needs for the motion `st`: `f = m a + U h`, `n = I α + ω × (I ω) + h × a`.
pub(crate) fn body_wrench(s: &mut Sym, par: &Params, st: &State) -> (V, V) {
    let mass = s.c(par.mass);
    let h = s.constant_vec(&par.moment);
    let inertia = [0, 1, 2].map(|i| [0, 1, 2].map(|j| par.inertia[(i, j)]));
    let ma = s.scale_vec(&st.acc, mass);
    let uh = s.mat_vec(&st.u, &h);
    let force = s.add_vec(&ma, &uh);
    let ia = s.constant_mat_vec(&inertia, &st.alpha);
    let iw = s.constant_mat_vec(&inertia, &st.omega);
    let wiw = s.cross(&st.omega, &iw);
    let ha = s.cross(&h, &st.acc);
    let mo = s.add_vec(&ia, &wiw);
    (force, s.add_vec(&mo, &ha))
}

/// The forward pass of the recursion: every link's motion ([`State`], in its
/// frame) from the root's motion `root` and the joint velocities and
/// accelerations from `arrays`; `each` sees every link's state as soon as it is
/// built (link index, state).
pub(crate) fn link_states(
    s: &mut Sym,
    chain: &Chain,
    motions: &[Motion],
    root: &State,
    arrays: Arrays,
    mut each: impl FnMut(&mut Sym, usize, &State),
) -> Vec<State> {
    let zero = s.zero();
    let mut states: Vec<State> = Vec::with_capacity(chain.links.len());
    for (k, link) in chain.links.iter().enumerate() {
        let p = link.parent.map_or(*root, |p| states[p]);
        let m = &motions[k];
        let qd = arrays.qd.map_or(zero, |a| s.b.input(a, k));
        let qdd = arrays.qdd.map_or(zero, |a| s.b.input(a, k));
        let w = s.in_child(m, &p.omega);
        let ra = s.in_child(m, &p.alpha);
        let ut = s.mat_vec(&p.u, &m.origin);
        let lin = s.add_vec(&p.acc, &ut);
        let mut acc = s.in_child(m, &lin);
        let (omega, alpha) = match link.kind {
            JointKind::Revolute => {
                let omega = [w[0], w[1], s.add(w[2], qd)];
                let wz = cross_z(s, &w, qd);
                let a = s.add_vec(&ra, &wz);
                (omega, [a[0], a[1], s.add(a[2], qdd)])
            }
            JointKind::Prismatic => {
                let cor = cross_z(s, &w, qd);
                let cor2 = s.add_vec(&cor, &cor);
                acc = s.add_vec(&acc, &cor2);
                acc[2] = s.add(acc[2], qdd);
                (w, ra)
            }
        };
        let u = u_matrix(s, &omega, &alpha);
        let st = State {
            omega,
            alpha,
            acc,
            u,
        };
        each(s, k, &st);
        states.push(st);
    }
    states
}

/// The Newton–Euler recursion over `chain` from the root's motion `root`, with
/// the joint velocities and accelerations from `arrays`: τ of every joint, and
/// the force and moment (about the root origin, root frame) that the links
/// exert on the root.
pub(crate) fn newton_euler(
    s: &mut Sym,
    chain: &Chain,
    motions: &[Motion],
    root: &State,
    arrays: Arrays,
) -> (Vec<H>, (V, V)) {
    let n = chain.links.len();
    let zero = s.zero();
    let mut force: Vec<V> = Vec::with_capacity(n);
    let mut moment: Vec<V> = Vec::with_capacity(n);
    link_states(s, chain, motions, root, arrays, |s, k, st| {
        let (f, nm) = body_wrench(s, &chain.links[k].params, st);
        force.push(f);
        moment.push(nm);
    });
    let mut tau = vec![zero; n];
    let mut root_force = [zero; 3];
    let mut root_moment = [zero; 3];
    for k in (0..n).rev() {
        let link = &chain.links[k];
        tau[k] = match link.kind {
            JointKind::Revolute => moment[k][2],
            JointKind::Prismatic => force[k][2],
        };
        let (f, nm) = force_to_parent(s, &motions[k], &force[k], &moment[k]);
        match link.parent {
            Some(p) => {
                force[p] = s.add_vec(&force[p], &f);
                moment[p] = s.add_vec(&moment[p], &nm);
            }
            None => {
                root_force = s.add_vec(&root_force, &f);
                root_moment = s.add_vec(&root_moment, &nm);
            }
        }
    }
    (tau, (root_force, root_moment))
}

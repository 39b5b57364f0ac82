//! Inverse dynamics by a recursive Newton–Euler recursion written into the DAG.
//!
//! The Lagrange–Euler polynomials of τ are large for arms with general inertial
//! parameters; the same values follow from the recursion over the tree, whose
//! operations on the robot's numeric geometry and inertias fold to far fewer
//! operations. This module builds that recursion as an expression program (it
//! is a second lowering of τ, not a numeric library): a joint's rotation is
//! `A·c + B·s + C` with constant matrices (so a DH joint costs no more than its
//! nonzero entries), constants fold, zeros vanish. [`crate::robot`] generates
//! both forms and keeps the cheaper; both are checked against the numeric
//! oracle by the end-to-end tests, and against each other here.
//!
//! Frames: every quantity of the body carried by joint `k` is expressed in that
//! joint's frame `J_k` (the joint frame after the joint's motion, before `post`:
//! its origin lies on the axis and is fixed in the parent body), moments about
//! its origin; the body's inertia is moved into `J_k` once, numerically. With
//! `G = post_parent · origin` the constant placement of `J_k` in the parent's
//! joint frame, `R`, `p` the rotation and origin of `J_k` in it (`R = R_G·Rot(z, q)`,
//! `p = t_G`; prismatic: `R = R_G`, `p = t_G + R_G z q`), `z` the axis, `g` gravity:
//!
//! ```text
//! ω_c = Rᵀω_p + q̇ z                     (prismatic: Rᵀω_p)
//! α_c = Rᵀα_p + (Rᵀω_p) × q̇ z + q̈ z      (prismatic: Rᵀα_p)
//! a_c = Rᵀ(a_p + α_p × p + ω_p × (ω_p × p))   (+ 2 ω_c × q̇ z + q̈ z if prismatic), a_0 = −g
//! f   = m a + α × h + ω × (ω × h),  n = I α + ω × (I ω) + h × a     (h = m·com, I about the origin)
//! f_p += R f_c,  n_p += R n_c + p × (R f_c),  τ = zᵀ n_c  (prismatic: zᵀ f_c)
//! ```

use nalgebra::{Matrix3, Vector3};
use sdem_dynamics::{JointKind, Robot};

use crate::ir::{Builder, Expr, Handle, InputArray, OutputArray, Program};
use crate::passes::fold::simplify;

/// The table entry of this lowering in the pass statistics.
pub const INFO: crate::passes::PassInfo = crate::passes::PassInfo {
    name: "recursive",
    purpose: "tau, c or g by the Newton-Euler recursion, when that is cheaper",
    level: crate::passes::OptLevel::O2,
};

type H = Handle<Expr>;
type V = [H; 3];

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

/// The program for some terms of τ (see [`Terms`]); `None` with couplings.
pub fn recursion(robot: &Robot, terms: Terms) -> Option<Program> {
    if !robot.couplings.is_empty() || robot.joints.is_empty() {
        return None;
    }
    let n = robot.joints.len();
    let (name, arrays, output): (&str, &[&str], &str) = match terms {
        Terms::InverseDynamics => ("inverse_dynamics", &["q", "qd", "qdd"], "tau"),
        Terms::Coriolis => ("coriolis", &["q", "qd"], "c"),
        Terms::Gravity => ("gravity", &["q"], "g"),
        Terms::Bias => ("bias", &["q", "qd"], "bias"),
    };
    let inputs = arrays
        .iter()
        .map(|name| InputArray {
            name: (*name).into(),
            len: n,
        })
        .collect();
    let mut r = Rnea {
        b: Builder::new(name, inputs),
    };
    let zero = r.c(0.0);
    let nb = robot.bodies.len();
    let mut omega: Vec<V> = vec![[zero; 3]; nb];
    let mut alpha: Vec<V> = vec![[zero; 3]; nb];
    let mut acc: Vec<V> = vec![[zero; 3]; nb];
    if terms != Terms::Coriolis {
        acc[0] = r.constant_vec(&(-robot.gravity));
    }
    let mut rot: Vec<[V; 3]> = Vec::with_capacity(n);
    let mut pos: Vec<V> = Vec::with_capacity(n);
    let mut axes: Vec<V> = Vec::with_capacity(n);
    let mut force: Vec<V> = vec![[zero; 3]; nb];
    let mut moment: Vec<V> = vec![[zero; 3]; nb];
    for (k, j) in robot.joints.iter().enumerate() {
        let (p, c) = (j.parent, j.child);
        let (rm, pv) = r.joint_transform(robot, k);
        let z = r.constant_vec(&j.axis);
        let qd = match terms {
            Terms::Gravity => zero,
            _ => r.b.input(1, k),
        };
        let qdd = match terms {
            Terms::InverseDynamics => r.b.input(2, k),
            _ => zero,
        };
        let w = r.mat_t_vec(&rm, &omega[p]);
        let zqd = r.scale_vec(&z, qd);
        let zqdd = r.scale_vec(&z, qdd);
        let ra = r.mat_t_vec(&rm, &alpha[p]);
        // a_p + α_p × p + ω_p × (ω_p × p), then into the child frame
        let t1 = r.cross(&alpha[p], &pv);
        let t2 = r.cross(&omega[p], &pv);
        let t3 = r.cross(&omega[p], &t2);
        let lin = r.add_vec(&acc[p], &t1);
        let lin = r.add_vec(&lin, &t3);
        let mut a = r.mat_t_vec(&rm, &lin);
        match j.kind {
            JointKind::Revolute => {
                omega[c] = r.add_vec(&w, &zqd);
                let wz = r.cross(&w, &zqd);
                let s = r.add_vec(&ra, &wz);
                alpha[c] = r.add_vec(&s, &zqdd);
            }
            JointKind::Prismatic => {
                omega[c] = w;
                alpha[c] = ra;
                let cor = r.cross(&omega[c], &zqd);
                let two = r.c(2.0);
                let cor2 = r.scale_vec(&cor, two);
                a = r.add_vec(&a, &cor2);
                a = r.add_vec(&a, &zqdd);
            }
        }
        acc[c] = a;
        // body forces, with the inertia moved into J_k
        let body = &robot.bodies[c].inertia;
        let (rp, tp) = (j.post.rotation, j.post.translation);
        let moved = sdem_dynamics::Inertia {
            mass: body.mass,
            com: rp * body.com + tp,
            inertia_com: rp * body.inertia_com * rp.transpose(),
        };
        let m = r.c(moved.mass);
        let h = r.constant_vec(&(moved.com * moved.mass));
        let io = moved.inertia_origin();
        let ma = r.scale_vec(&acc[c], m);
        let ah = r.cross(&alpha[c], &h);
        let wh = r.cross(&omega[c], &h);
        let wwh = r.cross(&omega[c], &wh);
        let f = r.add_vec(&ma, &ah);
        force[c] = r.add_vec(&f, &wwh);
        let ia = r.constant_mat_vec(&io, &alpha[c]);
        let iw = r.constant_mat_vec(&io, &omega[c]);
        let wiw = r.cross(&omega[c], &iw);
        let ha = r.cross(&h, &acc[c]);
        let mo = r.add_vec(&ia, &wiw);
        moment[c] = r.add_vec(&mo, &ha);
        rot.push(rm);
        pos.push(pv);
        axes.push(z);
    }
    let mut tau = vec![zero; n];
    for k in (0..n).rev() {
        let j = &robot.joints[k];
        let (p, c) = (j.parent, j.child);
        tau[k] = match j.kind {
            JointKind::Revolute => r.dot(&axes[k], &moment[c]),
            JointKind::Prismatic => r.dot(&axes[k], &force[c]),
        };
        let rf = r.mat_vec(&rot[k], &force[c]);
        let rn = r.mat_vec(&rot[k], &moment[c]);
        let pf = r.cross(&pos[k], &rf);
        force[p] = r.add_vec(&force[p], &rf);
        let mp = r.add_vec(&moment[p], &rn);
        moment[p] = r.add_vec(&mp, &pf);
    }
    r.b.output(OutputArray {
        name: output.into(),
        shape: vec![n],
        values: tau,
        symmetric: false,
    });
    Some(crate::passes::dce::run(&r.b.finish()))
}

/// A constant with negligible rounding residue removed: |x| < 1e-14 becomes 0 and
/// values within 1e-14 of ±1 become ±1, so that rotations by ±90° keep their zeros.
fn clean(x: f64) -> f64 {
    if x.abs() < 1e-14 {
        0.0
    } else if (x.abs() - 1.0).abs() < 1e-14 {
        x.signum()
    } else {
        x
    }
}

struct Rnea {
    b: Builder,
}

impl Rnea {
    fn c(&mut self, x: f64) -> H {
        self.b.constant(clean(x))
    }
    fn add(&mut self, x: H, y: H) -> H {
        simplify(&mut self.b, Expr::Add(x, y))
    }
    fn mul(&mut self, x: H, y: H) -> H {
        simplify(&mut self.b, Expr::Mul(x, y))
    }
    fn sub(&mut self, x: H, y: H) -> H {
        simplify(&mut self.b, Expr::Sub(x, y))
    }
    fn constant_vec(&mut self, v: &Vector3<f64>) -> V {
        [self.c(v.x), self.c(v.y), self.c(v.z)]
    }
    fn add_vec(&mut self, x: &V, y: &V) -> V {
        [0, 1, 2].map(|i| self.add(x[i], y[i]))
    }
    fn scale_vec(&mut self, x: &V, k: H) -> V {
        [0, 1, 2].map(|i| self.mul(x[i], k))
    }
    fn cross(&mut self, x: &V, y: &V) -> V {
        let mut out = [x[0]; 3];
        for (i, (j, k)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let a = self.mul(x[j], y[k]);
            let b = self.mul(x[k], y[j]);
            out[i] = self.sub(a, b);
        }
        out
    }
    fn dot(&mut self, x: &V, y: &V) -> H {
        let mut acc = self.c(0.0);
        for i in 0..3 {
            let t = self.mul(x[i], y[i]);
            acc = self.add(acc, t);
        }
        acc
    }
    fn mat_vec(&mut self, m: &[V; 3], v: &V) -> V {
        let rows = *m;
        [0, 1, 2].map(|i| self.dot(&rows[i], v))
    }
    fn mat_t_vec(&mut self, m: &[V; 3], v: &V) -> V {
        let m = *m;
        let cols: [V; 3] = [0, 1, 2].map(|j| [m[0][j], m[1][j], m[2][j]]);
        [0, 1, 2].map(|i| self.dot(&cols[i], v))
    }
    fn constant_mat_vec(&mut self, m: &Matrix3<f64>, v: &V) -> V {
        let rows: [V; 3] = [0, 1, 2].map(|i| [0, 1, 2].map(|j| self.c(m[(i, j)])));
        self.mat_vec(&rows, v)
    }
    /// `k1·c + k2·s + k0` with zero terms left out.
    fn affine(&mut self, k1: f64, cq: H, k2: f64, sq: H, k0: f64) -> H {
        let a = self.c(k1);
        let a = self.mul(a, cq);
        let b = self.c(k2);
        let b = self.mul(b, sq);
        let d = self.c(k0);
        let s = self.add(a, b);
        self.add(s, d)
    }

    /// Rotation (rows) and origin of joint k's frame `J_k` in its parent's joint frame.
    fn joint_transform(&mut self, robot: &Robot, k: usize) -> ([V; 3], V) {
        let j = &robot.joints[k];
        let g = match robot.parent_joint(j.parent) {
            Some(pj) => robot.joints[pj].post.compose(&j.origin),
            None => j.origin,
        };
        let (rg, tg) = (g.rotation, g.translation);
        let a = j.axis;
        match j.kind {
            JointKind::Revolute => {
                // Rot(a, q) = (I − a aᵀ) c + [a]× s + a aᵀ
                let aat = a * a.transpose();
                let kx = sdem_dynamics::robot::cross_matrix(&a);
                let (mc, ms, m0) = (rg * (Matrix3::identity() - aat), rg * kx, rg * aat);
                let q = self.b.input(0, k);
                let cq = self.b.add(Expr::Cos(q));
                let sq = self.b.add(Expr::Sin(q));
                let rows = [0, 1, 2].map(|r| {
                    [0, 1, 2].map(|c| self.affine(mc[(r, c)], cq, ms[(r, c)], sq, m0[(r, c)]))
                });
                (rows, self.constant_vec(&tg))
            }
            JointKind::Prismatic => {
                let rows = [0, 1, 2].map(|r| [0, 1, 2].map(|c| self.c(rg[(r, c)])));
                let va = rg * a;
                let q = self.b.input(0, k);
                let zero = self.c(0.0);
                let p = [0, 1, 2].map(|r| self.affine(va[r], q, 0.0, zero, tg[r]));
                (rows, p)
            }
        }
    }
}

//! The robot as the recursive lowerings ([`crate::rnea`], [`crate::crba`]) see it:
//! one frame per joint with the joint's axis along `z`, constant placements,
//! inertias regrouped, and the symbolic vector algebra they share.
//!
//! # Frames
//!
//! Link `k` (the body carried by joint `k`) is described in the frame
//! `L_k = J_k · Q_k`, where `J_k` is the joint frame after the joint's motion
//! and `Q_k` a constant rotation with `Q_k z = axis` (the identity when the axis
//! already is `z`, a signed permutation for the other coordinate axes). Since a
//! motion along the axis commutes with `Q_k`, the placement of `L_k` in its
//! parent's frame is always
//!
//! ```text
//! revolute:  (R_k · Rot(z, q_k),  t_k)         prismatic:  (R_k,  t_k + R_k z q_k)
//! ```
//!
//! with constants `R_k`, `t_k`, so a joint's rotation costs four products by
//! `cos q_k`, `sin q_k` and a constant rotation (free when it is a signed
//! permutation, as for DH twists of ±90° and URDF's quarter turns).
//!
//! # Regrouped inertias
//!
//! The dynamics are linear in the inertial parameters, and some parameter
//! combinations never show. A link's inertia is moved, exactly, onto its parent
//! (leaves first) where the motion of the joint cannot be seen:
//!
//! - revolute: a "rod" on the joint axis — mass `m`, first moment `(0, 0, m z̄)`,
//!   inertia `diag(Y, Y, 0)` with `Y` the link's `I_yy` — has kinetic and
//!   potential energy independent of the rotation about its own axis, so it is
//!   the same on the link or on its parent; the link keeps mass 0, first moment
//!   `(m x̄, m ȳ, 0)`, `I_yy = 0`, `I_xx − Y` (Khalil's regrouping).
//! - prismatic: the rotational inertia about the link's origin (mass and first
//!   moment zero) sees only the rotation, shared with the parent.
//!
//! What reaches the root is collected in [`Chain::root`] (with the root body's
//! own inertia); a fixed root does not move and ignores it, a free root
//! ([`crate::floating`]) carries it. The Lagrangian is unchanged as a function
//! of `(q, q̇)` (and of the root's motion), so τ, `M`, `c` and `g` are
//! unchanged; only the constants differ, with more of them zero.

use nalgebra::{Matrix3, Vector3};
use sdem_dynamics::{JointKind, Robot};

use crate::ir::{Builder, Expr, Handle};
use crate::passes::fold::simplify;

/// A scalar of the program under construction.
pub(crate) type H = Handle<Expr>;
/// A 3-vector of scalars.
pub(crate) type V = [H; 3];
/// A 3×3 matrix of scalars, by rows.
pub(crate) type M3 = [V; 3];

/// Inertial parameters of a link in its frame: mass, first moment `m·c`, inertia
/// about the frame's origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Params {
    pub mass: f64,
    pub moment: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

impl Params {
    fn zero() -> Params {
        Params {
            mass: 0.0,
            moment: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// The same parameters seen from a frame in which this frame has rotation `r`
    /// and origin `t`.
    fn moved(&self, r: &Matrix3<f64>, t: &Vector3<f64>) -> Params {
        let h = r * self.moment;
        let i = r * self.inertia * r.transpose();
        let shift = Matrix3::identity() * (2.0 * t.dot(&h) + self.mass * t.dot(t))
            - (t * h.transpose() + h * t.transpose() + t * t.transpose() * self.mass);
        Params {
            mass: self.mass,
            moment: h + t * self.mass,
            inertia: i + shift,
        }
    }

    fn add(&mut self, other: &Params) {
        self.mass += other.mass;
        self.moment += other.moment;
        self.inertia += other.inertia;
    }
}

/// One joint and the link it carries, in the frames described above.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Link {
    pub kind: JointKind,
    /// The joint carrying the parent link; `None` for the root.
    pub parent: Option<usize>,
    /// Constant rotation of the link frame (at q = 0) in the parent's frame.
    pub rotation: Matrix3<f64>,
    /// Constant origin of the link frame (at q = 0) in the parent's frame.
    pub translation: Vector3<f64>,
    /// The link's (regrouped) inertial parameters in its frame.
    pub params: Params,
    /// The frame of the body the joint carries, in the link frame (constant).
    pub body: sdem_dynamics::Transform,
}

/// A tree of [`Link`]s in joint order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Chain {
    pub links: Vec<Link>,
    /// Gravity in the root frame.
    pub gravity: Vector3<f64>,
    /// The root body's inertial parameters in its frame, with what the regrouping
    /// moved onto it (used when the root is free).
    pub root: Params,
}

/// A rotation with third column `a` (a unit vector): the identity for `z`, a
/// signed cyclic permutation for the other coordinate axes.
fn axis_frame(a: &Vector3<f64>) -> Matrix3<f64> {
    let i = (0..3)
        .max_by(|&x, &y| a[x].abs().total_cmp(&a[y].abs()))
        .unwrap_or(2);
    let ai = a[i];
    // A coordinate axis only when the others are exactly zero: a tilt of 4e-8
    // (URDF exporters write `0 -1 -4.37114e-08`) is the file's number.
    let unit = (0..3).all(|k| k == i || a[k] == 0.0);
    if unit {
        let s = ai.signum();
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        let cols = match i {
            0 => [y, z * s, x * s],
            1 => [z, x * s, y * s],
            _ => [x, y * s, z * s],
        };
        return Matrix3::from_columns(&cols);
    }
    let j = (0..3)
        .min_by(|&x, &y| a[x].abs().total_cmp(&a[y].abs()))
        .unwrap_or(0);
    let e: Vector3<f64> = Vector3::ith(j, 1.0);
    let x = e.cross(a).normalize();
    let y = a.cross(&x);
    Matrix3::from_columns(&[x, y, *a])
}

impl Chain {
    /// The chain of a tree without couplings; `None` with couplings or without joints.
    pub fn new(robot: &Robot) -> Option<Chain> {
        if robot.joints.is_empty() {
            return None;
        }
        Chain::with_root(robot)
    }

    /// The chain of a tree without couplings, with any number of joints (a free
    /// root may carry none); `None` with couplings.
    pub fn with_root(robot: &Robot) -> Option<Chain> {
        if !robot.couplings.is_empty() {
            return None;
        }
        let q: Vec<Matrix3<f64>> = robot.joints.iter().map(|j| axis_frame(&j.axis)).collect();
        let mut links: Vec<Link> = robot
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| {
                let parent = robot.parent_joint(j.parent);
                // Parent link frame → joint frame at q = 0 → link frame.
                let g = match parent {
                    Some(p) => {
                        let pp = robot.joints[p].post;
                        let back = sdem_dynamics::Transform {
                            rotation: q[p].transpose(),
                            translation: Vector3::zeros(),
                        };
                        back.compose(&pp).compose(&j.origin)
                    }
                    None => j.origin,
                };
                // Body frame in the link frame: Q_kᵀ · post.
                let body = &robot.bodies[j.child].inertia;
                let rp = q[k].transpose() * j.post.rotation;
                let tp = q[k].transpose() * j.post.translation;
                let com = rp * body.com + tp;
                let about_com = rp * body.inertia_com * rp.transpose();
                let inertia = about_com
                    + (Matrix3::identity() * com.dot(&com) - com * com.transpose()) * body.mass;
                Link {
                    kind: j.kind,
                    parent,
                    rotation: g.rotation * q[k],
                    translation: g.translation,
                    params: Params {
                        mass: body.mass,
                        moment: com * body.mass,
                        inertia,
                    },
                    body: sdem_dynamics::Transform {
                        rotation: rp,
                        translation: tp,
                    },
                }
            })
            .collect();
        let base = &robot.bodies[0].inertia;
        let mut root = Params {
            mass: base.mass,
            moment: base.com * base.mass,
            inertia: base.inertia_origin(),
        };
        // Regroup, leaves first.
        for k in (0..links.len()).rev() {
            let kind = links[k].kind;
            let p = &mut links[k].params;
            let moved = match kind {
                JointKind::Revolute => {
                    let y = p.inertia[(1, 1)];
                    let rod = Params {
                        mass: p.mass,
                        moment: Vector3::new(0.0, 0.0, p.moment.z),
                        inertia: Matrix3::from_diagonal(&Vector3::new(y, y, 0.0)),
                    };
                    p.mass = 0.0;
                    p.moment.z = 0.0;
                    p.inertia[(0, 0)] -= y;
                    p.inertia[(1, 1)] = 0.0;
                    rod
                }
                JointKind::Prismatic => {
                    let rot = Params {
                        inertia: p.inertia,
                        ..Params::zero()
                    };
                    p.inertia = Matrix3::zeros();
                    rot
                }
            };
            let seen = moved.moved(&links[k].rotation, &links[k].translation);
            match links[k].parent {
                Some(parent) => links[parent].params.add(&seen),
                None => root.add(&seen),
            }
        }
        Some(Chain {
            links,
            gravity: robot.gravity,
            root,
        })
    }
}

/// A constant with negligible rounding residue removed: |x| < 1e-14 becomes 0 and
/// values within 1e-14 of ±1 become ±1, so that rotations by ±90° keep their zeros.
pub(crate) fn clean(x: f64) -> f64 {
    if x.abs() < 1e-14 {
        0.0
    } else if (x.abs() - 1.0).abs() < 1e-14 {
        x.signum()
    } else {
        x
    }
}

/// The symbolic algebra of the recursions: every operation goes through the
/// `fold` rules as it is built, so constants fold and zeros vanish at once.
pub(crate) struct Sym {
    pub b: Builder,
}

/// The motion of one joint as the recursions apply it.
#[derive(Clone, Copy)]
pub(crate) struct Motion {
    /// `cos q`, `sin q` (revolute), `None` (prismatic).
    pub trig: Option<(H, H)>,
    /// The constant rotation `R_k`.
    pub rotation: [[f64; 3]; 3],
    /// The origin of the link frame in the parent's frame (constant for revolute joints).
    pub origin: V,
}

impl Sym {
    /// The algebra of a program named `name` reading the arrays `arrays`, `n` each.
    pub fn program(name: &str, arrays: &[&str], n: usize) -> Sym {
        let inputs = arrays
            .iter()
            .map(|a| crate::ir::InputArray {
                name: (*a).into(),
                len: n,
            })
            .collect();
        Sym {
            b: Builder::new(name, inputs),
        }
    }
    pub fn c(&mut self, x: f64) -> H {
        self.b.constant(clean(x))
    }
    pub fn zero(&mut self) -> H {
        self.b.constant(0.0)
    }
    pub fn add(&mut self, x: H, y: H) -> H {
        simplify(&mut self.b, Expr::Add(x, y))
    }
    pub fn mul(&mut self, x: H, y: H) -> H {
        simplify(&mut self.b, Expr::Mul(x, y))
    }
    pub fn neg(&mut self, x: H) -> H {
        simplify(&mut self.b, Expr::Neg(x))
    }
    pub fn sub(&mut self, x: H, y: H) -> H {
        simplify(&mut self.b, Expr::Sub(x, y))
    }
    pub fn constant_vec(&mut self, v: &Vector3<f64>) -> V {
        [self.c(v.x), self.c(v.y), self.c(v.z)]
    }
    pub fn add_vec(&mut self, x: &V, y: &V) -> V {
        [0, 1, 2].map(|i| self.add(x[i], y[i]))
    }
    pub fn sub_vec(&mut self, x: &V, y: &V) -> V {
        [0, 1, 2].map(|i| self.sub(x[i], y[i]))
    }
    pub fn scale_vec(&mut self, x: &V, k: H) -> V {
        [0, 1, 2].map(|i| self.mul(x[i], k))
    }
    pub fn cross(&mut self, x: &V, y: &V) -> V {
        let mut out = [x[0]; 3];
        for (i, (j, k)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let a = self.mul(x[j], y[k]);
            let b = self.mul(x[k], y[j]);
            out[i] = self.sub(a, b);
        }
        out
    }
    pub fn dot(&mut self, x: &V, y: &V) -> H {
        let mut acc = self.zero();
        for i in 0..3 {
            let t = self.mul(x[i], y[i]);
            acc = self.add(acc, t);
        }
        acc
    }
    pub fn mat_vec(&mut self, m: &M3, v: &V) -> V {
        let rows = *m;
        [0, 1, 2].map(|i| self.dot(&rows[i], v))
    }
    pub fn constant_mat(&mut self, m: &[[f64; 3]; 3]) -> M3 {
        m.map(|row| row.map(|x| self.c(x)))
    }
    pub fn constant_mat_vec(&mut self, m: &[[f64; 3]; 3], v: &V) -> V {
        let rows = self.constant_mat(m);
        self.mat_vec(&rows, v)
    }
    pub fn constant_mat_t_vec(&mut self, m: &[[f64; 3]; 3], v: &V) -> V {
        let t = [0, 1, 2].map(|j| [m[0][j], m[1][j], m[2][j]]);
        self.constant_mat_vec(&t, v)
    }
    /// `Rot(z)·v` with `(c, s)` its cosine and sine.
    pub fn rot_z(&mut self, (c, s): (H, H), v: &V) -> V {
        let (a, b) = (self.mul(c, v[0]), self.mul(s, v[1]));
        let (d, e) = (self.mul(s, v[0]), self.mul(c, v[1]));
        [self.sub(a, b), self.add(d, e), v[2]]
    }
    /// `Rot(z)ᵀ·v`.
    pub fn rot_z_t(&mut self, (c, s): (H, H), v: &V) -> V {
        let (a, b) = (self.mul(c, v[0]), self.mul(s, v[1]));
        let (d, e) = (self.mul(s, v[0]), self.mul(c, v[1]));
        [self.add(a, b), self.sub(e, d), v[2]]
    }
    /// A vector of the parent's frame in the child link's frame.
    pub fn in_child(&mut self, m: &Motion, v: &V) -> V {
        let w = self.constant_mat_t_vec(&m.rotation, v);
        match m.trig {
            Some(cs) => self.rot_z_t(cs, &w),
            None => w,
        }
    }
    /// The motion of joint `k` of `chain`, reading `q` from input array 0.
    pub fn motion(&mut self, chain: &Chain, k: usize) -> Motion {
        self.motion_from(chain, k, 0)
    }

    /// The motion of joint `k` of `chain`, reading `q` from input array `array`.
    pub fn motion_from(&mut self, chain: &Chain, k: usize, array: usize) -> Motion {
        let l = &chain.links[k];
        let q = self.b.input(array, k);
        let rotation = [0, 1, 2].map(|i| [0, 1, 2].map(|j| clean(l.rotation[(i, j)])));
        match l.kind {
            JointKind::Revolute => {
                let c = self.b.add(Expr::Cos(q));
                let s = self.b.add(Expr::Sin(q));
                Motion {
                    trig: Some((c, s)),
                    rotation,
                    origin: self.constant_vec(&l.translation),
                }
            }
            JointKind::Prismatic => {
                let t = self.constant_vec(&l.translation);
                let zq = [0, 1, 2].map(|i| {
                    let k = self.c(rotation[i][2]);
                    self.mul(k, q)
                });
                Motion {
                    trig: None,
                    rotation,
                    origin: self.add_vec(&t, &zq),
                }
            }
        }
    }
}

//! Floating-base dynamics: the root body is a free rigid body, described by
//! its pose and its spatial velocity rather than by six joint coordinates.
//!
//! A robot with `base = "floating"` has, in the `Robot` IR, a free joint in
//! front of the tree: three prismatic and three revolute (XYZ Euler)
//! coordinates. The functions here drop those six coordinates and treat the
//! root (the free joint's child) as a free body, with
//!
//! | array | length | meaning |
//! | --- | --- | --- |
//! | `base_pose` | 7 | root origin in the world (x, y, z), then the root's orientation as a quaternion (w, x, y, z) |
//! | `base_vel` | 6 | the root's spatial velocity in the root frame: linear velocity of the root origin (3), angular velocity (3) |
//! | `base_acc` | 6 | the time derivative of `base_vel` (the same components, same frame) |
//! | `q`, `qd`, `qdd` | n | the tree joints after the base, in coordinate order |
//! | `base_wrench` | 6 | the force (3) and the moment about the root origin (3), root frame, acting on the root |
//!
//! and `M(q) [base_acc; qdd] + bias(base_pose, base_vel, q, qd) = [base_wrench; tau]`:
//!
//! - `floating_inverse_dynamics(base_pose, base_vel, base_acc, q, qd, qdd) -> base_wrench, tau`
//! - `floating_mass_matrix(q) -> M` ((6+n)×(6+n); in these body-frame base
//!   coordinates it does not depend on the base pose)
//! - `floating_bias(base_pose, base_vel, q, qd) -> bias` (6+n: Coriolis,
//!   centrifugal and gravity terms)
//! - `floating_forward_dynamics(base_pose, base_vel, base_wrench, q, qd, tau) ->
//!   base_acc, qdd`: the inverse of `floating_inverse_dynamics`, solving
//!   `M [base_acc; qdd] = [base_wrench; tau] − bias` by the unrolled sparse
//!   factorisation of [`crate::lower::solve`] (the base is the root of the
//!   tree, so eliminating from the last coordinate makes no fill-in). The base
//!   wrench is an input, as it is an output of inverse dynamics: zero for a
//!   robot in flight, the external wrench on the root otherwise.
//!
//! The pose enters only through gravity, `Rᵀ g` with `R` the root's rotation.
//! The quaternion need not be normalised: `R` is computed from the homogeneous
//! form divided by `w² + x² + y² + z²`, which is a rotation for any non-zero
//! quaternion (the one of the unit quaternion in the same direction).
//!
//! The recursions are those of [`crate::rnea`] and [`crate::crba`], with the
//! root state taken from the inputs instead of the fixed world: root angular
//! velocity `ω`, angular acceleration `ω̇`, classical acceleration of the root
//! origin `v̇ + ω × v − Rᵀ g`; the root's own inertia (with what the
//! regrouping moved onto it) is kept.

use nalgebra::Vector3;
use sdem_dynamics::{Base, JointKind, Robot};

use crate::chain::{Chain, Motion, Sym, H, V};
use crate::crba::composite_rigid_body;
use crate::ir::{Builder, Expr, InputArray, OutputArray, Program};
use crate::lower::solve::{Entry, Factorisation};
use crate::passes::fold::simplify;
use crate::rnea::{body_wrench, newton_euler, u_matrix, Arrays, State};

/// The table entry of these lowerings in the pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "floating",
    purpose: "floating-base dynamics by the recursions with a free root body",
    level: crate::passes::info::OptLevel::O0,
};

/// The function names, in API order.
pub const FUNCTIONS: [&str; 4] = [
    "floating_inverse_dynamics",
    "floating_mass_matrix",
    "floating_bias",
    "floating_forward_dynamics",
];

/// The tree of a floating-base robot with the free joint removed: the root
/// body (the free joint's child) is body 0, the other joints follow in order,
/// frames on the base's intermediate bodies and loop closures are dropped.
/// `None` unless the robot has a floating base whose first six joints are the
/// free joint at the identity (prismatic x, y, z, revolute x, y, z) and has no
/// couplings.
pub fn free_tree(robot: &Robot) -> Option<Robot> {
    if robot.base != Base::Floating || robot.joints.len() < 6 || !robot.couplings.is_empty() {
        return None;
    }
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let identity = |t: &sdem_dynamics::Transform| {
        (t.rotation - nalgebra::Matrix3::identity()).norm() < 1e-12 && t.translation.norm() < 1e-12
    };
    for (k, j) in robot.joints[..6].iter().enumerate() {
        let kind = if k < 3 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let ok = j.kind == kind
            && j.parent == k
            && j.child == k + 1
            && (j.axis - axes[k % 3]).norm() < 1e-12
            && identity(&j.origin)
            && identity(&j.post);
        if !ok {
            return None;
        }
    }
    if robot.joints[6..].iter().any(|j| j.parent < 6) {
        return None;
    }
    let joints = robot.joints[6..]
        .iter()
        .map(|j| sdem_dynamics::Joint {
            parent: j.parent - 6,
            child: j.child - 6,
            ..j.clone()
        })
        .collect();
    let frames = robot
        .frames
        .iter()
        .filter(|f| f.body >= 6)
        .map(|f| sdem_dynamics::Frame {
            body: f.body - 6,
            ..f.clone()
        })
        .collect();
    Some(Robot {
        name: robot.name.clone(),
        gravity: robot.gravity,
        base: Base::Fixed,
        bodies: robot.bodies[6..].to_vec(),
        joints,
        frames,
        couplings: Vec::new(),
        loops: Vec::new(),
    })
}

/// Whether `robot` has the floating functions.
pub fn applies(robot: &Robot) -> bool {
    free_tree(robot).is_some()
}

/// The one-line summary of each function, for the generated documentation.
pub fn summary(name: &str, n: usize) -> String {
    let base = "base_pose[7] = root origin in the world (x, y, z) and root orientation as a \
                quaternion (w, x, y, z), normalised internally; base_vel[6] = root velocity in \
                the root frame (linear velocity of the root origin, then angular velocity); \
                base_acc[6] = its time derivative (same frame)";
    let base_no_acc = base.split("; base_acc").next().unwrap_or(base).to_string();
    let joints_tau = format!(
        "q, qd, tau[{n}] = the tree joints, coordinates 6.. of the coordinate list (the first \
         six, the base's Euler coordinates, are not used)"
    );
    let joints = format!(
        "q, qd, qdd[{n}] = the tree joints, coordinates 6.. of the coordinate list (the first \
         six, the base's Euler coordinates, are not used)"
    );
    match name {
        "floating_inverse_dynamics" => format!(
            "Floating-base inverse dynamics: base_wrench[6] (force, then moment about the root \
             origin, root frame) and tau[{n}] such that M [base_acc; qdd] + bias = [base_wrench; \
             tau]. {base}; {joints}."
        ),
        "floating_mass_matrix" => format!(
            "Floating-base mass matrix M[{m}x{m}] in the coordinates (base_vel, qd): rows and \
             columns 0-2 the root's linear velocity, 3-5 its angular velocity (root frame), then \
             the {n} tree joints; independent of the base pose. {joints}.",
            m = n + 6
        ),
        "floating_forward_dynamics" => format!(
            "Floating-base forward dynamics: base_acc[6] (the time derivative of base_vel) and \
             qdd[{n}] such that M [base_acc; qdd] + bias = [base_wrench; tau], by an unrolled \
             sparse L^T D L factorisation of M. base_wrench[6] = force, then moment about the \
             root origin, root frame, acting on the root (zero in flight); {base_no_acc}; \
             {joints_tau}."
        ),
        _ => format!(
            "Floating-base bias bias[{m}] = C (base_vel, qd) + gravity terms (the base's six \
             first: force, moment, root frame), so that M [base_acc; qdd] + bias = \
             [base_wrench; tau]. {base}; {joints}.",
            m = n + 6
        ),
    }
}

/// The program of the floating function `name` ([`FUNCTIONS`]) for `robot`.
/// Fails when the robot has no free tree ([`free_tree`]), the name is not one
/// of them, or (forward dynamics) a joint carries no inertia at all, so that
/// the mass matrix is singular.
pub fn program(robot: &Robot, name: &str) -> crate::Result<Program> {
    let chain = free_tree(robot)
        .and_then(|tree| Chain::with_root(&tree))
        .ok_or_else(|| crate::Error::NeedsFloatingBase {
            name: name.to_string(),
        })?;
    match name {
        "floating_inverse_dynamics" => Ok(newton_euler_program(&chain, true)),
        "floating_bias" => Ok(newton_euler_program(&chain, false)),
        "floating_mass_matrix" => Ok(mass_matrix_program(&chain)),
        "floating_forward_dynamics" => forward_dynamics_program(&chain),
        other => Err(crate::Error::NotFloating {
            name: other.to_string(),
            known: FUNCTIONS.iter().map(|f| f.to_string()).collect(),
        }),
    }
}

fn inputs(names: &[(&str, usize)]) -> Vec<InputArray> {
    names
        .iter()
        .map(|&(name, len)| InputArray {
            name: name.into(),
            len,
        })
        .collect()
}

/// `Rᵀ g` for the root's rotation `R` from the quaternion in `base_pose[3..7]`
/// (input array `pose`), divided by its squared norm.
fn gravity_in_root(s: &mut Sym, g: &Vector3<f64>, pose: usize) -> V {
    let [w, x, y, z] = [3, 4, 5, 6].map(|i| s.b.input(pose, i));
    let sq = |s: &mut Sym, a: H, b: H| s.mul(a, b);
    let (ww, xx, yy, zz) = (sq(s, w, w), sq(s, x, x), sq(s, y, y), sq(s, z, z));
    let (xy, xz, yz) = (sq(s, x, y), sq(s, x, z), sq(s, y, z));
    let (wx, wy, wz) = (sq(s, w, x), sq(s, w, y), sq(s, w, z));
    let two = |s: &mut Sym, a: H, b: H, plus: bool| {
        let t = if plus { s.add(a, b) } else { s.sub(a, b) };
        s.add(t, t)
    };
    let diag = |s: &mut Sym, p: H, m1: H, m2: H| {
        let a = s.add(ww, p);
        let b = s.add(m1, m2);
        s.sub(a, b)
    };
    // (w² + x² + y² + z²) R, by rows.
    let m = [
        [
            diag(s, xx, yy, zz),
            two(s, xy, wz, false),
            two(s, xz, wy, true),
        ],
        [
            two(s, xy, wz, true),
            diag(s, yy, xx, zz),
            two(s, yz, wx, false),
        ],
        [
            two(s, xz, wy, false),
            two(s, yz, wx, true),
            diag(s, zz, xx, yy),
        ],
    ];
    let a = s.add(ww, xx);
    let b = s.add(yy, zz);
    let norm = s.add(a, b);
    let one = s.c(1.0);
    let inv = simplify(&mut s.b, Expr::Div(one, norm));
    let gv = s.constant_vec(g);
    [0, 1, 2].map(|i| {
        let col = [m[0][i], m[1][i], m[2][i]];
        let d = s.dot(&col, &gv);
        s.mul(d, inv)
    })
}

/// `floating_inverse_dynamics` (`with_acc`) or `floating_bias`.
fn newton_euler_program(chain: &Chain, with_acc: bool) -> Program {
    let n = chain.links.len();
    let (name, arrays): (&str, Vec<(&str, usize)>) = if with_acc {
        (
            "floating_inverse_dynamics",
            vec![
                ("base_pose", 7),
                ("base_vel", 6),
                ("base_acc", 6),
                ("q", n),
                ("qd", n),
                ("qdd", n),
            ],
        )
    } else {
        (
            "floating_bias",
            vec![("base_pose", 7), ("base_vel", 6), ("q", n), ("qd", n)],
        )
    };
    let q_array = if with_acc { 3 } else { 2 };
    let mut s = Sym {
        b: Builder::new(name, inputs(&arrays)),
    };
    let zero = s.zero();
    let v: V = [0, 1, 2].map(|i| s.b.input(1, i));
    let omega: V = [3, 4, 5].map(|i| s.b.input(1, i));
    let (vdot, alpha): (V, V) = if with_acc {
        (
            [0, 1, 2].map(|i| s.b.input(2, i)),
            [3, 4, 5].map(|i| s.b.input(2, i)),
        )
    } else {
        ([zero; 3], [zero; 3])
    };
    let g = gravity_in_root(&mut s, &chain.gravity, 0);
    let wv = s.cross(&omega, &v);
    let a = s.add_vec(&vdot, &wv);
    let acc = [0, 1, 2].map(|i| s.sub(a[i], g[i]));
    let u = u_matrix(&mut s, &omega, &alpha);
    let root = State {
        omega,
        alpha,
        acc,
        u,
    };
    let motions: Vec<Motion> = (0..n).map(|k| s.motion_from(chain, k, q_array)).collect();
    let joint_arrays = Arrays {
        qd: Some(q_array + 1),
        qdd: with_acc.then_some(q_array + 2),
    };
    let (tau, (f_links, n_links)) = newton_euler(&mut s, chain, &motions, &root, joint_arrays);
    let (f_own, n_own) = body_wrench(&mut s, &chain.root, &root);
    let force = s.add_vec(&f_own, &f_links);
    let moment = s.add_vec(&n_own, &n_links);
    let wrench: Vec<H> = force.iter().chain(&moment).copied().collect();
    if with_acc {
        s.b.output(OutputArray {
            name: "base_wrench".into(),
            shape: vec![6],
            values: wrench,
            symmetric: false,
        });
        s.b.output(OutputArray {
            name: "tau".into(),
            shape: vec![n],
            values: tau,
            symmetric: false,
        });
    } else {
        s.b.output(OutputArray {
            name: "bias".into(),
            shape: vec![n + 6],
            values: wrench.into_iter().chain(tau).collect(),
            symmetric: false,
        });
    }
    crate::passes::dce::run(&s.b.finish())
}

/// `floating_mass_matrix`: the composite-rigid-body recursion with the root's
/// composite inertia as the base block and the base rows of every column.
fn mass_matrix_program(chain: &Chain) -> Program {
    let n = chain.links.len();
    let mut s = Sym {
        b: Builder::new("floating_mass_matrix", inputs(&[("q", n)])),
    };
    let motions: Vec<Motion> = (0..n).map(|k| s.motion(chain, k)).collect();
    let crba = composite_rigid_body(&mut s, chain, &motions, true);
    let zero = s.zero();
    let dim = n + 6;
    let mut m = vec![zero; dim * dim];
    if let Some(c) = crba.root {
        let h = c.moment;
        let nh = h.map(|x| s.neg(x));
        // [[m 1, −[h]×], [[h]×, I]] for the base coordinates (v, ω).
        for i in 0..3 {
            m[i * dim + i] = c.mass;
            for j in 0..3 {
                m[(3 + i) * dim + 3 + j] = c.inertia[i][j];
            }
        }
        let skew = [(0, 1, 2), (1, 2, 0), (2, 0, 1)];
        for (i, j, k) in skew {
            // [h]×: (i, j) = −h_k, (j, i) = h_k.
            m[(3 + i) * dim + j] = nh[k];
            m[(3 + j) * dim + i] = h[k];
            m[i * dim + 3 + j] = h[k];
            m[j * dim + 3 + i] = nh[k];
        }
    }
    for (k, (f, nm)) in crba.base.iter().enumerate() {
        for i in 0..3 {
            m[i * dim + 6 + k] = f[i];
            m[(6 + k) * dim + i] = f[i];
            m[(3 + i) * dim + 6 + k] = nm[i];
            m[(6 + k) * dim + 3 + i] = nm[i];
        }
    }
    for i in 0..n {
        for j in 0..n {
            m[(6 + i) * dim + 6 + j] = crba.tree[i * n + j];
        }
    }
    s.b.output(OutputArray {
        name: "M".into(),
        shape: vec![dim, dim],
        values: m,
        symmetric: true,
    });
    crate::passes::dce::run(&s.b.finish())
}

/// `floating_forward_dynamics`: the mass matrix and the bias imported into one
/// program, then `M x = [base_wrench; tau] − bias` solved by the unrolled
/// factorisation; `x` split into `base_acc` (6) and `qdd` (n).
fn forward_dynamics_program(chain: &Chain) -> crate::Result<Program> {
    let n = chain.links.len();
    let mass = mass_matrix_program(chain);
    let bias = newton_euler_program(chain, false);
    let mut b = Builder::new(
        "floating_forward_dynamics",
        inputs(&[
            ("base_pose", 7),
            ("base_vel", 6),
            ("base_wrench", 6),
            ("q", n),
            ("qd", n),
            ("tau", n),
        ]),
    );
    let m = b.import(&mass, &[3]).remove(0);
    let bias = b.import(&bias, &[0, 1, 3, 4]).remove(0);
    // rhs = [base_wrench; tau] − bias, built before the factorisation.
    let rhs: Vec<Entry> = bias
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let f = if i < 6 {
                b.input(2, i)
            } else {
                b.input(5, i - 6)
            };
            Some(match b.constant_of(v) {
                Some(0.0) => f,
                _ => b.difference(f, v),
            })
        })
        .collect();
    let x = Factorisation::new(&mut b, &m, n + 6)?.solve(&mut b, rhs);
    let zero = b.constant(0.0);
    let mut x: Vec<H> = x.into_iter().map(|e| e.unwrap_or(zero)).collect();
    let qdd = x.split_off(6);
    b.output(OutputArray {
        name: "base_acc".into(),
        shape: vec![6],
        values: x,
        symmetric: false,
    });
    b.output(OutputArray {
        name: "qdd".into(),
        shape: vec![n],
        values: qdd,
        symmetric: false,
    });
    Ok(crate::passes::dce::run(&b.finish()))
}

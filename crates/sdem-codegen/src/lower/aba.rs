//! Forward dynamics by the articulated-body algorithm, written into the DAG.
//!
//! A third lowering of `forward_dynamics` next to the Lagrange–Euler
//! `M⁻¹(τ − c − g)` and the composite-rigid-body mass matrix with the
//! Newton–Euler bias (both solved by [`crate::lower::solve`]): three passes
//! over the [`Chain`] (link frames with the joint axis along `z`, regrouped
//! inertias), with the robot's numeric geometry and inertias folded and zeros
//! gone as it is built. Its cost grows linearly with the number of joints,
//! against the cubic factorisation of the others, so it wins for long chains;
//! [`crate::robot`] keeps whichever route is cheapest.
//!
//! Spatial vectors are in link coordinates: a motion `(ω, v)` (angular, then
//! the linear velocity of the frame origin), a force `(n, f)` (moment about the
//! origin, then force); a joint's motion subspace `s` is `(z, 0)` (revolute) or
//! `(0, z)` (prismatic). A rigid body `(m, h, I)` (mass, first moment, inertia
//! about the origin) has the spatial inertia `[[I, [h]×], [[h]×ᵀ, m 1]]`;
//! `X` moves motions from the parent's frame into link `k`'s, `Xᵀ` forces back:
//!
//! ```text
//! outward:  v = X v_p + s q̇,   c = v ×m s q̇,   I^A = I,   p^A = v ×f (I v)
//! inward:   U = I^A s,  D = sᵀ U,  u = τ − sᵀ p^A
//!           I^a = I^A − U Uᵀ / D   (row and column along s exactly zero)
//!           p^a = p^A + I^a c + U u / D
//!           I^A_p += Xᵀ I^a X,   p^A_p += Xᵀ p^a
//! outward:  a' = X a_p + c  (a_root = (0, −g)),   q̈ = (u − Uᵀ a') / D,   a = a' + s q̈
//! ```
//!
//! One division per joint (`1 / D`). `D` is a pivot of the mass matrix, so it
//! is positive wherever `M` is positive definite; a structurally zero `D` (a
//! joint that moves no inertia at all) leaves the algorithm out.

use sdem_dynamics::{JointKind, Robot};

use crate::chain::{Chain, Motion, Params, Sym, H, M3, V};
use crate::crba::{force_to_parent, offset, rot_z_sym, rotate_sym};
use crate::friction::FrictionOutputs;
use crate::ir::{Builder, Expr, InputArray, OutputArray, Program};
use crate::passes::fold::simplify;

/// The table entry of this lowering in the pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "aba",
    purpose: "forward dynamics by the articulated-body algorithm, when that is cheaper",
    level: crate::passes::info::OptLevel::O2,
};

/// A symmetric 6×6 spatial (articulated) inertia, both triangles, rows and
/// columns in the order `(ω, v)` → `(n, f)`.
type Inertia = [[H; 6]; 6];

/// A spatial vector: angular (or moment) part first.
type Spatial = (V, V);

/// The `forward_dynamics` program `qdd = f(q, qd, tau)` of a tree without
/// couplings by the articulated-body algorithm, with the joint friction of
/// `friction` (if any) taken off `tau`; `None` for robots with couplings or
/// loop closures (they keep the other routes), without joints, or with a joint
/// that moves no inertia.
pub fn forward_dynamics(robot: &Robot, friction: &FrictionOutputs) -> Option<Program> {
    if !robot.loops.is_empty() {
        return None;
    }
    let chain = Chain::new(robot)?;
    let n = chain.links.len();
    let inputs = ["q", "qd", "tau"]
        .iter()
        .map(|name| InputArray {
            name: (*name).into(),
            len: n,
        })
        .collect();
    let mut s = Sym {
        b: Builder::new("forward_dynamics", inputs),
    };
    let zero = s.zero();
    let mut tau_f = vec![zero; n];
    crate::friction::add_to(&mut s.b, friction, 1, &mut tau_f);
    let tau: Vec<H> = (0..n)
        .map(|k| {
            let t = s.b.input(2, k);
            s.sub(t, tau_f[k])
        })
        .collect();
    let motions: Vec<Motion> = (0..n).map(|k| s.motion(&chain, k)).collect();
    let qdd = articulated_body(&mut s, &chain, &motions, &tau)?;
    s.b.output(OutputArray {
        name: "qdd".into(),
        shape: vec![n],
        values: qdd,
        symmetric: false,
    });
    Some(crate::passes::dce::run(&s.b.finish()))
}

/// The index of the joint axis in a spatial vector: `ω_z` or `v_z`.
fn axis(kind: JointKind) -> usize {
    match kind {
        JointKind::Revolute => 2,
        JointKind::Prismatic => 5,
    }
}

fn get(x: &Spatial, i: usize) -> H {
    if i < 3 {
        x.0[i]
    } else {
        x.1[i - 3]
    }
}

/// The spatial inertia of a rigid body.
fn rigid(s: &mut Sym, p: &Params) -> Inertia {
    let zero = s.zero();
    let m = s.c(p.mass);
    let h = s.constant_vec(&p.moment);
    let nh = h.map(|x| s.neg(x));
    let mut out = [[zero; 6]; 6];
    for (i, row) in out.iter_mut().take(3).enumerate() {
        for (j, x) in row.iter_mut().take(3).enumerate() {
            *x = s.c(p.inertia[(i, j)]);
        }
    }
    for (i, row) in out.iter_mut().enumerate().skip(3) {
        row[i] = m;
    }
    // [h]× in the upper right block: (i, j) = −ε_ijk h_k; its transpose below.
    for (i, j, k) in [(0, 1, 2), (1, 2, 0), (2, 0, 1)] {
        out[i][3 + j] = nh[k];
        out[j][3 + i] = h[k];
        out[3 + j][i] = nh[k];
        out[3 + i][j] = h[k];
    }
    out
}

/// `I x` for a spatial inertia and a motion.
fn apply(s: &mut Sym, ia: &Inertia, x: &Spatial) -> Spatial {
    let row = |s: &mut Sym, i: usize| {
        let a = s.dot(&[ia[i][0], ia[i][1], ia[i][2]], &x.0);
        let b = s.dot(&[ia[i][3], ia[i][4], ia[i][5]], &x.1);
        s.add(a, b)
    };
    ([0, 1, 2].map(|i| row(s, i)), [3, 4, 5].map(|i| row(s, i)))
}

/// `v ×f f` for a motion `v = (ω, v)` and a force `f = (n, f)`.
fn cross_force(s: &mut Sym, v: &Spatial, f: &Spatial) -> Spatial {
    let a = s.cross(&v.0, &f.0);
    let b = s.cross(&v.1, &f.1);
    (s.add_vec(&a, &b), s.cross(&v.0, &f.1))
}

/// A motion of the parent's frame in link `m`'s frame: `(Eᵀ ω, Eᵀ (v + ω × t))`.
fn motion_to_child(s: &mut Sym, m: &Motion, x: &Spatial) -> Spatial {
    let (off, before) = offset(s, m);
    let (w, v) = if before {
        let w = s.constant_mat_t_vec(&m.rotation, &x.0);
        let v = s.constant_mat_t_vec(&m.rotation, &x.1);
        let wu = s.cross(&w, &off);
        (w, s.add_vec(&v, &wu))
    } else {
        let wt = s.cross(&x.0, &off);
        let v = s.add_vec(&x.1, &wt);
        (
            s.constant_mat_t_vec(&m.rotation, &x.0),
            s.constant_mat_t_vec(&m.rotation, &v),
        )
    };
    match m.trig {
        Some(cs) => (s.rot_z_t(cs, &w), s.rot_z_t(cs, &v)),
        None => (w, v),
    }
}

/// The 3×3 blocks `(A, B, C)` of `[[A, B], [Bᵀ, C]]`.
fn blocks(ia: &Inertia) -> (M3, M3, M3) {
    let block = |r: usize, c: usize| [0, 1, 2].map(|i| [0, 1, 2].map(|j| ia[r + i][c + j]));
    (block(0, 0), block(0, 3), block(3, 3))
}

fn from_blocks(a: &M3, b: &M3, c: &M3) -> Inertia {
    let mut out = [[a[0][0]; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[i][j];
            out[i][3 + j] = b[i][j];
            out[3 + j][i] = b[i][j];
            out[3 + i][3 + j] = c[i][j];
        }
    }
    out
}

fn transpose(m: &M3) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i]))
}

/// `Rot(z) X Rot(z)ᵀ` for a general `X`: the columns rotated, then the rows.
fn rot_z_general(s: &mut Sym, cs: (H, H), x: &M3) -> M3 {
    let cols = transpose(x).map(|c| s.rot_z(cs, &c));
    // `cols[j]` is column j of Rot·X; rows of Rot·X rotated give Rot·X·Rotᵀ.
    let rx = transpose(&cols);
    rx.map(|r| s.rot_z(cs, &r))
}

/// `R X Rᵀ` for a constant rotation `R` and a general `X`.
fn rotate_general(s: &mut Sym, r: &[[f64; 3]; 3], x: &M3) -> M3 {
    let cols = transpose(x).map(|c| s.constant_mat_vec(r, &c));
    let rx = transpose(&cols);
    rx.map(|row| s.constant_mat_vec(r, &row))
}

/// The inertia rotated: `diag(E, E) I diag(Eᵀ, Eᵀ)`.
fn rotate_inertia(s: &mut Sym, ia: &Inertia, rotation: Rotation) -> Inertia {
    let (a, b, c) = blocks(ia);
    let (a, b, c) = match rotation {
        Rotation::Z(cs) => (
            rot_z_sym(s, cs, &a),
            rot_z_general(s, cs, &b),
            rot_z_sym(s, cs, &c),
        ),
        Rotation::Constant(r) => (
            rotate_sym(s, &r, &a),
            rotate_general(s, &r, &b),
            rotate_sym(s, &r, &c),
        ),
    };
    from_blocks(&a, &b, &c)
}

/// A rotation applied to an inertia.
#[derive(Clone, Copy)]
enum Rotation {
    /// `Rot(z)` with cosine and sine.
    Z((H, H)),
    /// A constant rotation.
    Constant([[f64; 3]; 3]),
}

/// The inertia seen from a frame in which this one has its origin at `t` (same
/// axes): `[[A − Q − Qᵀ − [t]× C [t]×, B + [t]× C], [·, C]]` with `Q = B [t]×`.
fn shift_inertia(s: &mut Sym, ia: &Inertia, t: &V) -> Inertia {
    let (a, b, c) = blocks(ia);
    // [t]× C by columns: t × C[:, j].
    let tc_cols = transpose(&c).map(|col| s.cross(t, &col));
    let tc = transpose(&tc_cols);
    let b2: M3 = [0, 1, 2].map(|i| [0, 1, 2].map(|j| s.add(b[i][j], tc[i][j])));
    // M [t]× by rows: row_i × t.
    let q = b.map(|row| s.cross(&row, t));
    let tct = tc.map(|row| s.cross(&row, t));
    let mut a2 = a;
    for i in 0..3 {
        for j in i..3 {
            let qq = s.add(q[i][j], q[j][i]);
            let d = s.add(qq, tct[i][j]);
            let x = s.sub(a[i][j], d);
            a2[i][j] = x;
            a2[j][i] = x;
        }
    }
    from_blocks(&a2, &b2, &c)
}

/// `Xᵀ I X`: an inertia of link `m`'s frame seen from the parent's frame.
fn inertia_to_parent(s: &mut Sym, m: &Motion, ia: &Inertia) -> Inertia {
    let rotated = match m.trig {
        Some(cs) => rotate_inertia(s, ia, Rotation::Z(cs)),
        None => *ia,
    };
    let (off, before) = offset(s, m);
    if before {
        let shifted = shift_inertia(s, &rotated, &off);
        rotate_inertia(s, &shifted, Rotation::Constant(m.rotation))
    } else {
        let turned = rotate_inertia(s, &rotated, Rotation::Constant(m.rotation));
        shift_inertia(s, &turned, &off)
    }
}

fn add_inertia(s: &mut Sym, x: &Inertia, y: &Inertia) -> Inertia {
    let mut out = *x;
    for i in 0..6 {
        for j in i..6 {
            let v = s.add(x[i][j], y[i][j]);
            out[i][j] = v;
            out[j][i] = v;
        }
    }
    out
}

/// `v × (0, 0, k)`.
fn cross_z(s: &mut Sym, v: &V, k: H) -> V {
    let zero = s.zero();
    let a = s.mul(v[1], k);
    let b = s.mul(v[0], k);
    [a, s.neg(b), zero]
}

/// The three passes of the articulated-body algorithm over `chain` for the
/// joint forces `tau`; `q̈` of every joint, `None` if a pivot `D` is
/// structurally zero.
fn articulated_body(s: &mut Sym, chain: &Chain, motions: &[Motion], tau: &[H]) -> Option<Vec<H>> {
    let n = chain.links.len();
    let zero = s.zero();
    let zv = [zero; 3];
    // Outward: velocities, velocity-product accelerations, rigid inertias and biases.
    let mut vel: Vec<Spatial> = Vec::with_capacity(n);
    let mut bias_acc: Vec<Spatial> = Vec::with_capacity(n);
    let mut inertia: Vec<Inertia> = Vec::with_capacity(n);
    let mut force: Vec<Spatial> = Vec::with_capacity(n);
    for (k, link) in chain.links.iter().enumerate() {
        let qd = s.b.input(1, k);
        let (w, v) = match link.parent {
            Some(p) => motion_to_child(s, &motions[k], &vel[p]),
            None => (zv, zv),
        };
        let (own, c) = match link.kind {
            JointKind::Revolute => {
                let c = (cross_z(s, &w, qd), cross_z(s, &v, qd));
                (([w[0], w[1], s.add(w[2], qd)], v), c)
            }
            JointKind::Prismatic => {
                let c = (zv, cross_z(s, &w, qd));
                ((w, [v[0], v[1], s.add(v[2], qd)]), c)
            }
        };
        let i = rigid(s, &link.params);
        let iv = apply(s, &i, &own);
        force.push(cross_force(s, &own, &iv));
        inertia.push(i);
        vel.push(own);
        bias_acc.push(c);
    }
    // Inward: articulated inertias and bias forces.
    let mut u_vec: Vec<Spatial> = vec![(zv, zv); n];
    let mut u_force: Vec<H> = vec![zero; n];
    let mut recip: Vec<H> = vec![zero; n];
    for k in (0..n).rev() {
        let link = &chain.links[k];
        let ax = axis(link.kind);
        let ia = inertia[k];
        let col: [H; 6] = [0, 1, 2, 3, 4, 5].map(|i| ia[i][ax]);
        let d = col[ax];
        if s.b.constant_of(d) == Some(0.0) {
            return None;
        }
        let one = s.c(1.0);
        let inv = simplify(&mut s.b, Expr::Div(one, d));
        let u = s.sub(tau[k], get(&force[k], ax));
        u_vec[k] = ([col[0], col[1], col[2]], [col[3], col[4], col[5]]);
        u_force[k] = u;
        recip[k] = inv;
        let Some(p) = link.parent else { continue };
        let w: [H; 6] = col.map(|x| s.mul(x, inv));
        let mut ia_a = ia;
        for i in 0..6 {
            for j in i..6 {
                let x = if i == ax || j == ax {
                    zero
                } else {
                    let t = s.mul(w[i], col[j]);
                    s.sub(ia[i][j], t)
                };
                ia_a[i][j] = x;
                ia_a[j][i] = x;
            }
        }
        let ic = apply(s, &ia_a, &bias_acc[k]);
        let wu: [H; 6] = w.map(|x| s.mul(x, u));
        let pa: Spatial = (
            [0, 1, 2].map(|i| {
                let x = s.add(force[k].0[i], ic.0[i]);
                s.add(x, wu[i])
            }),
            [0, 1, 2].map(|i| {
                let x = s.add(force[k].1[i], ic.1[i]);
                s.add(x, wu[3 + i])
            }),
        );
        let seen = inertia_to_parent(s, &motions[k], &ia_a);
        inertia[p] = add_inertia(s, &inertia[p], &seen);
        let (f, nm) = force_to_parent(s, &motions[k], &pa.1, &pa.0);
        force[p] = (s.add_vec(&force[p].0, &nm), s.add_vec(&force[p].1, &f));
    }
    // Outward: accelerations and q̈.
    let gravity = s.constant_vec(&(-chain.gravity));
    let root: Spatial = (zv, gravity);
    let mut acc: Vec<Spatial> = Vec::with_capacity(n);
    let mut qdd = vec![zero; n];
    for (k, link) in chain.links.iter().enumerate() {
        let ap = link.parent.map_or(root, |p| acc[p]);
        let (w, v) = motion_to_child(s, &motions[k], &ap);
        let a = (s.add_vec(&w, &bias_acc[k].0), s.add_vec(&v, &bias_acc[k].1));
        let ua0 = s.dot(&u_vec[k].0, &a.0);
        let ua1 = s.dot(&u_vec[k].1, &a.1);
        let ua = s.add(ua0, ua1);
        let num = s.sub(u_force[k], ua);
        let x = s.mul(num, recip[k]);
        qdd[k] = x;
        let (mut w, mut v) = a;
        match link.kind {
            JointKind::Revolute => w[2] = s.add(w[2], x),
            JointKind::Prismatic => v[2] = s.add(v[2], x),
        }
        acc.push((w, v));
    }
    Some(qdd)
}

//! The mass matrix by the composite-rigid-body recursion, written into the DAG.
//!
//! A second lowering of `M(q)` next to the Lagrange–Euler polynomials: the
//! recursion over the `Chain` (link frames with the joint axis along `z`,
//! regrouped inertias) on the robot's numeric geometry, with constants folded and
//! zeros gone as it is built. [`crate::robot`] keeps whichever is cheaper.
//!
//! With link `k`'s composite inertia `(m, h, I)` (mass, first moment, inertia
//! about the origin of `L_k`, all of the subtree it carries), the parent
//! placement `(R, t)` of `L_k`, and `Rot = Rot(z, q_k)`:
//!
//! ```text
//! composite, leaves first (into the parent's frame; u = Rᵀ t when that is sparser):
//!   h' = R Rot h + m t
//!   I' = R Rot I Rotᵀ Rᵀ + (2 t·h'' + m t·t) 1 − (t h''ᵀ + h'' tᵀ + m t tᵀ),  h'' = R Rot h
//!   with Rot I Rotᵀ = I + the xy-block terms of sin², sin·cos (no cos² or sin² apart)
//! column k: revolute (f, n) = (z × h, I z), prismatic (f, n) = (m z, h × z); M_kk = z·n or z·f
//!   up the path: f ← R Rot f,  n ← R Rot n + t × f,  M_jk = z·n (revolute j) or z·f
//! ```

use crate::chain::{Chain, Motion, Sym, H, M3, V};
use crate::ir::{Builder, InputArray, OutputArray, Program};
use sdem_dynamics::{JointKind, Robot};

/// The table entry of this lowering in the pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "crba",
    purpose: "the mass matrix by the composite-rigid-body recursion, when that is cheaper",
    level: crate::passes::info::OptLevel::O2,
};

/// A composite inertia under construction: mass, first moment, inertia about
/// the frame's origin.
#[derive(Clone, Copy)]
pub(crate) struct Composite {
    pub mass: H,
    pub moment: V,
    pub inertia: M3,
}

/// What the composite-rigid-body recursion yields.
pub(crate) struct Crba {
    /// The joint-space mass matrix, n×n row-major (both triangles).
    pub tree: Vec<H>,
    /// With a free root: for every joint k, the spatial force `(f, n)` (root
    /// frame, moment about the root origin) of a unit acceleration of joint k,
    /// i.e. the base rows of column k; empty otherwise.
    pub base: Vec<(V, V)>,
    /// With a free root: the composite inertia of the whole robot about the
    /// root origin, root frame (`Chain::root` included).
    pub root: Option<Composite>,
}

/// The mass-matrix program `M = f(q)` (output `M`, n×n, symmetric) of a tree
/// without couplings; `None` for robots with couplings or without joints.
pub fn mass_matrix(robot: &Robot) -> Option<Program> {
    let chain = Chain::new(robot)?;
    let n = chain.links.len();
    let mut s = Sym {
        b: Builder::new(
            "mass_matrix",
            vec![InputArray {
                name: "q".into(),
                len: n,
            }],
        ),
    };
    let motions: Vec<Motion> = (0..n).map(|k| s.motion(&chain, k)).collect();
    let m = composite_rigid_body(&mut s, &chain, &motions, false).tree;
    s.b.output(OutputArray {
        name: "M".into(),
        shape: vec![n, n],
        values: m,
        symmetric: true,
    });
    Some(crate::passes::dce::run(&s.b.finish()))
}

/// The component of a spatial force along joint `k`'s axis.
fn along(chain: &Chain, k: usize, f: &V, n: &V) -> H {
    match chain.links[k].kind {
        JointKind::Revolute => n[2],
        JointKind::Prismatic => f[2],
    }
}

/// How many entries of `v` are not the constant zero.
fn nonzeros(s: &Sym, v: &V) -> usize {
    v.iter()
        .filter(|&&h| s.b.constant_of(h) != Some(0.0))
        .count()
}

/// The origin `t` of the link frame in the parent's frame, and `u = Rᵀ t`; which to
/// use (true: `u`, applied before the constant rotation).
pub(crate) fn offset(s: &mut Sym, m: &Motion) -> (V, bool) {
    let t = m.origin;
    let u = s.constant_mat_t_vec(&m.rotation, &t);
    if nonzeros(s, &u) < nonzeros(s, &t) {
        (u, true)
    } else {
        (t, false)
    }
}

/// A spatial force `(f, n)` of the link frame in the parent's frame.
pub(crate) fn force_to_parent(s: &mut Sym, m: &Motion, f: &V, n: &V) -> (V, V) {
    let (off, before) = offset(s, m);
    let (fr, nr) = match m.trig {
        Some(cs) => (s.rot_z(cs, f), s.rot_z(cs, n)),
        None => (*f, *n),
    };
    if before {
        let x = s.cross(&off, &fr);
        let nn = s.add_vec(&nr, &x);
        (
            s.constant_mat_vec(&m.rotation, &fr),
            s.constant_mat_vec(&m.rotation, &nn),
        )
    } else {
        let f2 = s.constant_mat_vec(&m.rotation, &fr);
        let n2 = s.constant_mat_vec(&m.rotation, &nr);
        let x = s.cross(&off, &f2);
        (f2, s.add_vec(&n2, &x))
    }
}

/// `Rot(z) I Rot(z)ᵀ` for a symmetric `I`.
pub(crate) fn rot_z_sym(s: &mut Sym, (c, sn): (H, H), i: &M3) -> M3 {
    let ss = s.mul(sn, sn);
    let cs = s.mul(c, sn);
    let d = s.sub(i[0][0], i[1][1]);
    let cs2 = s.add(cs, cs);
    let t1 = s.mul(ss, d);
    let t2 = s.mul(cs2, i[0][1]);
    let t = s.add(t1, t2);
    let xx = s.sub(i[0][0], t);
    let yy = s.add(i[1][1], t);
    let one = s.c(1.0);
    let ss2 = s.add(ss, ss);
    let c2 = s.sub(one, ss2);
    let a = s.mul(cs, d);
    let b = s.mul(c2, i[0][1]);
    let xy = s.add(a, b);
    let (a, b) = (s.mul(c, i[0][2]), s.mul(sn, i[1][2]));
    let xz = s.sub(a, b);
    let (a, b) = (s.mul(sn, i[0][2]), s.mul(c, i[1][2]));
    let yz = s.add(a, b);
    [[xx, xy, xz], [xy, yy, yz], [xz, yz, i[2][2]]]
}

/// `R I Rᵀ` for a constant rotation `R` and a symmetric `I`.
pub(crate) fn rotate_sym(s: &mut Sym, r: &[[f64; 3]; 3], i: &M3) -> M3 {
    let rows = s.constant_mat(r);
    let cols: M3 = [0, 1, 2].map(|j| [i[0][j], i[1][j], i[2][j]]);
    let ri: M3 = [0, 1, 2].map(|a| [0, 1, 2].map(|j| s.dot(&rows[a], &cols[j])));
    let mut out = ri;
    for a in 0..3 {
        for b in a..3 {
            let x = s.dot(&ri[a], &rows[b]);
            out[a][b] = x;
            out[b][a] = x;
        }
    }
    out
}

/// The composite `(m, h, I)` seen from a frame displaced by `t` (parallel axes).
fn shift(s: &mut Sym, c: &Composite, t: &V) -> Composite {
    let mt = s.scale_vec(t, c.mass);
    let th = [0, 1, 2].map(|k| s.mul(t[k], c.moment[k]));
    let mtt = [0, 1, 2].map(|k| s.mul(mt[k], t[k]));
    let mut inertia = c.inertia;
    for a in 0..3 {
        for b in a..3 {
            let x = if a == b {
                let (j, l) = ((a + 1) % 3, (a + 2) % 3);
                let p = s.add(th[j], th[l]);
                let p2 = s.add(p, p);
                let q = s.add(mtt[j], mtt[l]);
                let d = s.add(p2, q);
                s.add(c.inertia[a][a], d)
            } else {
                let u = s.mul(t[a], c.moment[b]);
                let v = s.mul(c.moment[a], t[b]);
                let w = s.mul(mt[a], t[b]);
                let uv = s.add(u, v);
                let all = s.add(uv, w);
                s.sub(c.inertia[a][b], all)
            };
            inertia[a][b] = x;
            inertia[b][a] = x;
        }
    }
    Composite {
        mass: c.mass,
        moment: s.add_vec(&c.moment, &mt),
        inertia,
    }
}

/// A composite of the link frame seen from the parent's frame.
fn move_composite(s: &mut Sym, m: &Motion, c: &Composite) -> Composite {
    let rotated = match m.trig {
        Some(cs) => Composite {
            mass: c.mass,
            moment: s.rot_z(cs, &c.moment),
            inertia: rot_z_sym(s, cs, &c.inertia),
        },
        None => *c,
    };
    let (off, before) = offset(s, m);
    let constant = |s: &mut Sym, c: &Composite| Composite {
        mass: c.mass,
        moment: s.constant_mat_vec(&m.rotation, &c.moment),
        inertia: rotate_sym(s, &m.rotation, &c.inertia),
    };
    if before {
        let shifted = shift(s, &rotated, &off);
        constant(s, &shifted)
    } else {
        let turned = constant(s, &rotated);
        shift(s, &turned, &off)
    }
}

/// The composite-rigid-body recursion over `chain`; with `free_root`, the root's
/// composite inertia and the base rows of every column as well (see [`Crba`]).
pub(crate) fn composite_rigid_body(
    s: &mut Sym,
    chain: &Chain,
    motions: &[Motion],
    free_root: bool,
) -> Crba {
    let n = chain.links.len();
    let constant = |s: &mut Sym, p: &crate::chain::Params| Composite {
        mass: s.c(p.mass),
        moment: s.constant_vec(&p.moment),
        inertia: [0, 1, 2].map(|i| [0, 1, 2].map(|j| s.c(p.inertia[(i, j)]))),
    };
    let mut comp: Vec<Composite> = chain.links.iter().map(|l| constant(s, &l.params)).collect();
    let mut root = free_root.then(|| constant(s, &chain.root));
    let add = |s: &mut Sym, c: &mut Composite, seen: &Composite| {
        c.mass = s.add(c.mass, seen.mass);
        c.moment = s.add_vec(&c.moment, &seen.moment);
        for i in 0..3 {
            for j in i..3 {
                let x = s.add(c.inertia[i][j], seen.inertia[i][j]);
                c.inertia[i][j] = x;
                c.inertia[j][i] = x;
            }
        }
    };
    for k in (0..n).rev() {
        match (chain.links[k].parent, root.as_mut()) {
            (Some(p), _) => {
                let seen = move_composite(s, &motions[k], &comp[k]);
                add(s, &mut comp[p], &seen);
            }
            (None, Some(r)) => {
                let seen = move_composite(s, &motions[k], &comp[k]);
                add(s, r, &seen);
            }
            (None, None) => {}
        }
    }
    let zero = s.zero();
    let mut m = vec![zero; n * n];
    let mut base = Vec::new();
    for k in 0..n {
        let c = &comp[k];
        let (mut f, mut nm) = match chain.links[k].kind {
            JointKind::Revolute => {
                let f = [s.neg(c.moment[1]), c.moment[0], zero];
                (f, [c.inertia[0][2], c.inertia[1][2], c.inertia[2][2]])
            }
            JointKind::Prismatic => {
                let neg = s.neg(c.moment[0]);
                ([zero, zero, c.mass], [c.moment[1], neg, zero])
            }
        };
        m[k * n + k] = along(chain, k, &f, &nm);
        let mut j = k;
        while let Some(p) = chain.links[j].parent {
            (f, nm) = force_to_parent(s, &motions[j], &f, &nm);
            m[p * n + k] = along(chain, p, &f, &nm);
            m[k * n + p] = m[p * n + k];
            j = p;
        }
        if free_root {
            base.push(force_to_parent(s, &motions[j], &f, &nm));
        }
    }
    Crba {
        tree: m,
        base,
        root,
    }
}

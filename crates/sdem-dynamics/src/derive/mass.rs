//! The mass matrix, eq. (2): `D_ik = Σ_j tr(U_jk J_j U_jiᵀ)`.
//!
//! With `U_jk = W_k T_j` (see [`crate::kinematics`]) the sum over the bodies
//! `j` below both joints becomes one trace against the *composite*
//! pseudo-inertia of the subtree of the deeper joint `k`:
//! `D_ik = tr(W_k (Σ_j T_j J_j T_jᵀ) W_iᵀ)`. The trace is invariant under a
//! change of frame (the last rows of `W` vanish), so it is evaluated in the
//! frame of body `k`, where `W_k` is constant, the composite depends only on
//! the joints below `k`, and `W_i` only on the joints between `i` and `k`.
//! For twists `(ω, v)` and a composite `(m, h, Σ)` (`Σ = ∫ r rᵀ dm`,
//! `h = ∫ r dm`) the trace is `ω_iᵀ I ω_k + (ω_k × h)·v_i + (ω_i × h)·v_k +
//! m v_i·v_k` with `I = tr(Σ)·1 − Σ`, the inertia about the frame origin.

use sdem_poly::Poly;

use crate::kinematics::{
    add3, cross, dot, mac, msub, zero3, Kinematics, PolyTransform, PolyVec3, Twist,
};
use crate::poly_matrix::PolyMatrix;
use crate::robot::Robot;

/// The inertia of a subtree in one body frame: mass, first and second moments.
#[derive(Clone, Debug)]
pub(crate) struct Composite {
    /// Total mass.
    pub mass: f64,
    /// `h = ∫ r dm`.
    pub first: PolyVec3,
    /// `Σ = ∫ r rᵀ dm` (symmetric).
    pub second: [[Poly; 3]; 3],
}

impl Composite {
    fn of_body(robot: &Robot, b: usize) -> Composite {
        let inertia = &robot.bodies[b].inertia;
        let j = inertia.pseudo_inertia();
        let mut second: [[Poly; 3]; 3] = Default::default();
        for (r, row) in second.iter_mut().enumerate() {
            for (c, e) in row.iter_mut().enumerate() {
                *e = Poly::constant(j[(r, c)]);
            }
        }
        Composite {
            mass: inertia.mass,
            first: [
                Poly::constant(j[(0, 3)]),
                Poly::constant(j[(1, 3)]),
                Poly::constant(j[(2, 3)]),
            ],
            second,
        }
    }

    /// Adds `other`, given in the child frame of `x`, to `self` (the parent frame):
    /// `h += R h' + m p`, `Σ += R Σ' Rᵀ + (R h') pᵀ + p (R h')ᵀ + m p pᵀ`.
    fn add_from_child(&mut self, other: &Composite, x: &PolyTransform) {
        let rh = x.rotate(&other.first);
        let p = &x.translation;
        let mut rs: [[Poly; 3]; 3] = Default::default();
        for (r, row) in rs.iter_mut().enumerate() {
            for (c, e) in row.iter_mut().enumerate() {
                for k in 0..3 {
                    mac(e, &x.rotation[r][k], &other.second[k][c]);
                }
            }
        }
        for a in 0..3 {
            for b in a..3 {
                let mut e = Poly::zero();
                for k in 0..3 {
                    mac(&mut e, &rs[a][k], &x.rotation[b][k]);
                }
                mac(&mut e, &rh[a], &p[b]);
                mac(&mut e, &p[a], &rh[b]);
                let mut pp = Poly::zero();
                mac(&mut pp, &p[a], &p[b]);
                e.add_scaled(&pp, other.mass);
                self.second[a][b] += &e;
                if a != b {
                    self.second[b][a] += &e;
                }
            }
        }
        for (i, e) in self.first.iter_mut().enumerate() {
            *e += &rh[i];
            e.add_scaled(&p[i], other.mass);
        }
        self.mass += other.mass;
    }

    /// The momentum `(I ω + h × v, m v + ω × h)` of the composite moving with twist `s`.
    pub fn momentum(&self, s: &Twist) -> (PolyVec3, PolyVec3) {
        let (w, v) = (&s.angular, &s.linear);
        let trace = &(&self.second[0][0] + &self.second[1][1]) + &self.second[2][2];
        let mut n = zero3();
        for (r, e) in n.iter_mut().enumerate() {
            mac(e, &trace, &w[r]);
            for k in 0..3 {
                msub(e, &self.second[r][k], &w[k]);
            }
        }
        add3(&mut n, &cross(&self.first, v));
        let mut f = [
            v[0].scale(self.mass),
            v[1].scale(self.mass),
            v[2].scale(self.mass),
        ];
        add3(&mut f, &cross(w, &self.first));
        (n, f)
    }
}

/// The composite inertia of every body's subtree, in that body's frame.
pub(crate) fn composites(robot: &Robot, kin: &Kinematics) -> Vec<Composite> {
    let mut comps: Vec<Composite> = (0..robot.bodies.len())
        .map(|b| Composite::of_body(robot, b))
        .collect();
    for k in (0..robot.joints.len()).rev() {
        let joint = &robot.joints[k];
        let child = comps[joint.child].clone();
        comps[joint.parent].add_from_child(&child, &kin.joint_transforms[k]);
    }
    comps
}

/// The full-coordinate mass matrix (all joints, followers included).
pub(crate) fn mass_matrix(
    robot: &Robot,
    kin: &Kinematics,
    comps: &[Composite],
    max_terms: Option<usize>,
    mut progress: impl FnMut(usize, usize),
) -> crate::derive::Result<PolyMatrix> {
    let n = robot.joints.len();
    let mut d = PolyMatrix::zeros(n, n);
    for k in 0..n {
        let b = robot.joints[k].child;
        let twists = &kin.body_twists[b];
        let own = twists
            .last()
            .expect("a body below a joint has that joint on its path");
        let (nk, fk) = comps[b].momentum(own);
        for (pos, &i) in kin.paths[b].iter().enumerate() {
            let s = &twists[pos];
            let mut e = dot(&s.angular, &nk);
            e += &dot(&s.linear, &fk);
            let entry = || format!("D[{i}][{k}]");
            super::within(max_terms, crate::OutputGroup::MassMatrix, entry, &e)?;
            if i != k {
                *d.get_mut(k, i) = e.clone();
            }
            *d.get_mut(i, k) = e;
        }
        progress(k + 1, n);
    }
    Ok(d)
}

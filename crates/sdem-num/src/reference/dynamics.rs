//! Inverse dynamics (RNEA), the mass matrix (CRBA), gravity, bias and energies.

use nalgebra::{DMatrix, DVector, Vector3};
use sdem_dynamics::JointKind;

use super::error::Result;
use super::oracle::{check_len, check_shape, Oracle};
use super::spatial::{rotation, Force, Motion, Placement};

impl Oracle {
    /// Joint transforms (each body in its parent's frame) for the loaded `ws.q`.
    pub(super) fn update_local(&mut self) {
        for (j, joint) in self.joints.iter().enumerate() {
            let q = self.ws.q[j];
            self.ws.local[j + 1] = match joint.kind {
                JointKind::Revolute => {
                    // origin · Rot(a, q) · post = (R_o R_p) · Rot(R_pᵀ a, q), translation
                    // R_o · Rot(a, q) p_post + p_o.
                    let (s, c) = q.sin_cos();
                    let x = &joint.post.p;
                    let a = &joint.axis;
                    let turned = x * c + a.cross(x) * s + a * (a.dot(x) * (1.0 - c));
                    Placement {
                        r: joint.fixed_rotation * rotation(&joint.post_axis, q),
                        p: joint.origin.r * turned + joint.origin.p,
                    }
                }
                JointKind::Prismatic => Placement {
                    r: joint.fixed_rotation,
                    p: joint.origin.r * (joint.axis * q + joint.post.p) + joint.origin.p,
                },
            };
        }
    }

    /// Joint transforms and world placements of every body for the loaded `ws.q`.
    pub(super) fn update_placements(&mut self) {
        self.update_local();
        for (j, joint) in self.joints.iter().enumerate() {
            let body = j + 1;
            self.ws.world[body] = self.ws.world[joint.parent].compose(&self.ws.local[body]);
        }
    }

    /// Velocities (and, if `acc`, accelerations including `gravity_on`) of every body in
    /// its own frame, from the loaded workspace. Joint transforms must be current.
    pub(super) fn forward_motion(&mut self, acc: bool, gravity_on: bool) {
        let ws = &mut self.ws;
        ws.vel[0] = Motion::ZERO;
        // Gravity enters as an upward acceleration of the root (world) frame.
        ws.acc[0] = Motion {
            w: Vector3::zeros(),
            v: if gravity_on {
                -self.gravity
            } else {
                Vector3::zeros()
            },
        };
        for (j, joint) in self.joints.iter().enumerate() {
            let body = j + 1;
            let x = &ws.local[body];
            let sqd = joint.s.scaled(ws.qd[j]);
            let v = x.motion_to_child(&ws.vel[joint.parent]) + sqd;
            ws.vel[body] = v;
            if acc {
                ws.acc[body] = x.motion_to_child(&ws.acc[joint.parent])
                    + joint.s.scaled(ws.qdd[j])
                    + v.cross_motion(&sqd);
            }
        }
    }

    /// The recursive Newton–Euler pass on the loaded workspace; leaves `ws.tau` (full tree).
    fn rnea_full(&mut self, gravity_on: bool) {
        self.update_local();
        self.forward_motion(true, gravity_on);
        let ws = &mut self.ws;
        for body in 0..ws.force.len() {
            let inertia = &self.inertia[body];
            let v = &ws.vel[body];
            ws.force[body] = inertia.apply(&ws.acc[body]) + v.cross_force(&inertia.apply(v));
        }
        for (j, joint) in self.joints.iter().enumerate().rev() {
            let body = j + 1;
            let f = ws.force[body];
            ws.tau[j] = joint.s.dot(&f);
            let fp = ws.local[body].force_to_parent(&f);
            ws.force[joint.parent] += fp;
        }
    }

    /// Projects the full-tree `ws.tau` onto the independent coordinates: `Gᵀ τ_full`.
    fn project_tau(&self, out: &mut [f64]) {
        out.iter_mut().for_each(|t| *t = 0.0);
        for (j, c) in self.coords.iter().enumerate() {
            out[c.column] += c.gain * self.ws.tau[j];
        }
    }

    /// Adds the joint friction `τ_f,j = F_v q̇_j + F_c sign(q̇_j)` of the joints that have it.
    fn add_friction(&self, qd: &[f64], tau: &mut [f64]) {
        for &(column, f) in &self.friction {
            tau[column] += f.torque(qd[column]);
        }
    }

    /// The joint friction torques `τ_f(q̇)` the robot models, alone (zero where a
    /// joint has none), whether or not they enter the dynamics
    /// ([`Oracle::with_friction`]).
    pub fn friction(&self, qd: &[f64]) -> Result<DVector<f64>> {
        check_len("qd", qd, self.dof)?;
        let mut tau = DVector::zeros(self.dof);
        for &(column, f) in &self.modelled {
            tau[column] += f.torque(qd[column]);
        }
        Ok(tau)
    }

    /// Inverse dynamics `τ = M(q) q̈ + h(q, q̇) + g(q) (+ τ_f(q̇))` by the recursive
    /// Newton–Euler algorithm, joint friction `τ_f` included with [`Oracle::with_friction`], written into `tau` (length
    /// [`Oracle::dof`]). Allocates nothing.
    pub fn inverse_dynamics_into(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        check_len("tau", tau, self.dof)?;
        self.load(q, Some(qd), Some(qdd))?;
        self.rnea_full(true);
        self.project_tau(tau);
        self.add_friction(qd, tau);
        Ok(())
    }

    /// Inverse dynamics `τ = M(q) q̈ + h(q, q̇) + g(q) + τ_f(q̇)` (RNEA, gravity and joint
    /// friction included).
    pub fn inverse_dynamics(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<DVector<f64>> {
        let mut tau = DVector::zeros(self.dof);
        self.inverse_dynamics_into(q, qd, qdd, tau.as_mut_slice())?;
        Ok(tau)
    }

    /// The gravity torques `g(q)`: inverse dynamics at rest (`q̇ = q̈ = 0`).
    pub fn gravity(&mut self, q: &[f64]) -> Result<DVector<f64>> {
        self.load(q, None, None)?;
        self.rnea_full(true);
        let mut tau = DVector::zeros(self.dof);
        self.project_tau(tau.as_mut_slice());
        Ok(tau)
    }

    /// The velocity-product (Coriolis and centrifugal) torques `h(q, q̇)`: inverse dynamics
    /// with `q̈ = 0` and gravity off.
    pub fn coriolis(&mut self, q: &[f64], qd: &[f64]) -> Result<DVector<f64>> {
        self.load(q, Some(qd), None)?;
        self.rnea_full(false);
        let mut tau = DVector::zeros(self.dof);
        self.project_tau(tau.as_mut_slice());
        Ok(tau)
    }

    /// The bias torques `h(q, q̇) + g(q) + τ_f(q̇)`: inverse dynamics with `q̈ = 0` (joint
    /// friction included, so that forward dynamics `M q̈ = τ − bias` has it).
    pub fn bias(&mut self, q: &[f64], qd: &[f64]) -> Result<DVector<f64>> {
        self.load(q, Some(qd), None)?;
        self.rnea_full(true);
        let mut tau = DVector::zeros(self.dof);
        self.project_tau(tau.as_mut_slice());
        self.add_friction(qd, tau.as_mut_slice());
        Ok(tau)
    }

    /// The composite-rigid-body algorithm on the full tree for the current placements,
    /// into `m` (tree joints × tree joints).
    fn crba_full(&mut self, m: &mut DMatrix<f64>) {
        let ws = &mut self.ws;
        ws.composite.copy_from_slice(&self.inertia);
        for (j, joint) in self.joints.iter().enumerate().rev() {
            let body = j + 1;
            if joint.parent != 0 {
                let moved = ws.local[body].inertia_to_parent(&ws.composite[body]);
                ws.composite[joint.parent] += moved;
            }
        }
        m.as_mut_slice().fill(0.0);
        for (i, joint) in self.joints.iter().enumerate() {
            let mut f: Force = ws.composite[i + 1].apply(&joint.s);
            m[(i, i)] = joint.s.dot(&f);
            let mut body = i + 1;
            while self.joints[body - 1].parent != 0 {
                f = ws.local[body].force_to_parent(&f);
                body = self.joints[body - 1].parent;
                let k = body - 1;
                let value = self.joints[k].s.dot(&f);
                m[(i, k)] = value;
                m[(k, i)] = value;
            }
        }
    }

    /// The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm, written into
    /// `out` (`dof × dof`). Allocates nothing.
    pub fn mass_matrix_into(&mut self, q: &[f64], out: &mut DMatrix<f64>) -> Result<()> {
        check_shape("mass matrix", out, (self.dof, self.dof))?;
        self.load(q, None, None)?;
        self.update_local();
        if self.uncoupled {
            self.crba_full(out);
            return Ok(());
        }
        let mut full = std::mem::take(&mut self.ws.mass);
        self.crba_full(&mut full);
        out.as_mut_slice().fill(0.0);
        for (i, ci) in self.coords.iter().enumerate() {
            for (k, ck) in self.coords.iter().enumerate() {
                out[(ci.column, ck.column)] += ci.gain * ck.gain * full[(i, k)];
            }
        }
        self.ws.mass = full;
        Ok(())
    }

    /// The joint-space mass matrix `M(q)` (CRBA), symmetric positive (semi-)definite.
    pub fn mass_matrix(&mut self, q: &[f64]) -> Result<DMatrix<f64>> {
        let mut m = DMatrix::zeros(self.dof, self.dof);
        self.mass_matrix_into(q, &mut m)?;
        Ok(m)
    }

    /// The kinetic energy `½ Σ_b v_bᵀ I_b v_b`, summed over bodies from their spatial
    /// velocities (equal to `½ q̇ᵀ M q̇`).
    pub fn kinetic_energy(&mut self, q: &[f64], qd: &[f64]) -> Result<f64> {
        self.load(q, Some(qd), None)?;
        self.update_local();
        self.forward_motion(false, false);
        let ws = &self.ws;
        Ok(0.5
            * ws.vel
                .iter()
                .zip(&self.inertia)
                .map(|(v, i)| v.dot(&i.apply(v)))
                .sum::<f64>())
    }

    /// The potential energy `−Σ_b m_b gᵀ c_b` of gravity, `c_b` the world position of body b's
    /// centre of mass (zero at the world origin).
    pub fn potential_energy(&mut self, q: &[f64]) -> Result<f64> {
        self.load(q, None, None)?;
        self.update_placements();
        let ws = &self.ws;
        Ok(-ws
            .world
            .iter()
            .zip(&self.inertia)
            .map(|(x, i)| self.gravity.dot(&(x.p * i.m + x.r * i.h)))
            .sum::<f64>())
    }
}

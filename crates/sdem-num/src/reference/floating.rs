//! Floating-base dynamics with the root as a free body: the standard
//! spatial-algebra RNEA and CRBA with the root's spatial velocity in its own
//! frame as the base coordinates.
//!
//! For a robot whose first six joints are the free joint of a floating base
//! (prismatic x, y, z and revolute x, y, z at the identity, body 6 the root),
//! the base state is
//!
//! - `base_pose` (7): the root origin in the world, then the root's orientation
//!   as a quaternion `(w, x, y, z)` (normalised here; it must not be zero);
//! - `base_vel` (6): the root's spatial velocity in the root frame, linear
//!   velocity of the root origin first, then the angular velocity;
//! - `base_acc` (6): the time derivative of `base_vel` (same components);
//!
//! and `q`, `qd`, `qdd` (n) are the tree joints after the base (coordinates
//! 6.. of the robot). Then `M(q) [base_acc; qdd] + bias = [base_wrench; τ]`,
//! `base_wrench` the force and the moment about the root origin (root frame)
//! acting on the root. In Featherstone's terms the root's spatial acceleration
//! is `a_root = (ω̇, v̇ − Rᵀ g)` (gravity as a fictitious acceleration of the
//! world, seen in the root frame) and `base_wrench` is the net force of the
//! root's RNEA.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sdem_dynamics::JointKind;

use super::error::{OracleError, Result};
use super::oracle::{check_len, check_shape, Oracle};
use super::spatial::{Force, Motion};

/// The root body of a floating base.
const ROOT: usize = 6;

/// The rotation of a quaternion `(w, x, y, z)`, normalised first.
pub fn quaternion_rotation(quat: &[f64]) -> Result<Matrix3<f64>> {
    check_len("base orientation quaternion", quat, 4)?;
    let norm = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(OracleError::InvalidRobot(
            "the base orientation quaternion is zero or not finite".into(),
        ));
    }
    let [w, x, y, z] = [0, 1, 2, 3].map(|i| quat[i] / norm);
    Ok(Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    ))
}

impl Oracle {
    /// Whether the robot has a free base these functions apply to: the first
    /// six joints are a free joint at the identity (prismatic x, y, z, then
    /// revolute x, y, z), no other joint is mounted on its intermediate bodies,
    /// and there are no couplings.
    pub fn has_free_base(&self) -> bool {
        if self.joints.len() < ROOT || !self.uncoupled {
            return false;
        }
        let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
        let base_ok = self.joints[..ROOT].iter().enumerate().all(|(k, j)| {
            let kind = if k < 3 {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            j.kind == kind
                && j.parent == k
                && (j.axis - axes[k % 3]).norm() < 1e-12
                && (j.origin.r - Matrix3::identity()).norm() < 1e-12
                && j.origin.p.norm() < 1e-12
                && (j.post.r - Matrix3::identity()).norm() < 1e-12
                && j.post.p.norm() < 1e-12
        });
        base_ok && self.joints[ROOT..].iter().all(|j| j.parent >= ROOT)
    }

    /// The number of tree joints after the free base (the length of `q`, `qd`,
    /// `qdd` and τ of the floating functions).
    pub fn floating_dof(&self) -> Result<usize> {
        if self.has_free_base() {
            Ok(self.joints.len() - ROOT)
        } else {
            Err(OracleError::InvalidRobot(
                "the floating-base functions need a floating base (a free joint at the \
                 identity in front of the tree) and no couplings"
                    .into(),
            ))
        }
    }

    /// Loads the tree joints into the workspace (base coordinates zero) and
    /// updates the joint transforms.
    fn load_tree(&mut self, q: &[f64], qd: &[f64], qdd: Option<&[f64]>) -> Result<usize> {
        let n = self.floating_dof()?;
        check_len("q", q, n)?;
        check_len("qd", qd, n)?;
        if let Some(a) = qdd {
            check_len("qdd", a, n)?;
        }
        let ws = &mut self.ws;
        ws.q[..ROOT].fill(0.0);
        ws.qd[..ROOT].fill(0.0);
        ws.qdd[..ROOT].fill(0.0);
        ws.q[ROOT..].copy_from_slice(q);
        ws.qd[ROOT..].copy_from_slice(qd);
        match qdd {
            Some(a) => ws.qdd[ROOT..].copy_from_slice(a),
            None => ws.qdd[ROOT..].fill(0.0),
        }
        self.update_local();
        Ok(n)
    }

    /// Floating-base inverse dynamics: `[base_wrench; τ]` (6 + n) for the base
    /// state and tree joints described in the module documentation.
    ///
    /// ```
    /// use sdem_num::fixtures;
    /// use sdem_num::reference::Oracle;
    ///
    /// let robot = fixtures::random_floating_tree(3, 4);
    /// let mut oracle = Oracle::new(&robot).unwrap();
    /// let n = oracle.floating_dof().unwrap();
    /// let pose = [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0];
    /// let zero = vec![0.0; n];
    /// let out = oracle
    ///     .floating_inverse_dynamics(&pose, &[0.0; 6], &[0.0; 6], &zero, &zero, &zero)
    ///     .unwrap();
    /// assert_eq!(out.len(), 6 + n);
    /// ```
    pub fn floating_inverse_dynamics(
        &mut self,
        base_pose: &[f64],
        base_vel: &[f64],
        base_acc: &[f64],
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<DVector<f64>> {
        let mut out = DVector::zeros(6 + q.len());
        self.floating_inverse_dynamics_into(
            base_pose,
            base_vel,
            base_acc,
            q,
            qd,
            qdd,
            out.as_mut_slice(),
        )?;
        Ok(out)
    }

    /// [`Oracle::floating_inverse_dynamics`] into `out` (6 + n), without allocating.
    #[allow(clippy::too_many_arguments)]
    pub fn floating_inverse_dynamics_into(
        &mut self,
        base_pose: &[f64],
        base_vel: &[f64],
        base_acc: &[f64],
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        check_len("base_acc", base_acc, 6)?;
        self.floating_rnea(base_pose, base_vel, Some(base_acc), q, qd, Some(qdd), out)
    }

    /// The floating-base bias `[base part; joint part]` (6 + n): inverse
    /// dynamics with `base_acc = 0` and `qdd = 0` (velocity products and gravity).
    pub fn floating_bias(
        &mut self,
        base_pose: &[f64],
        base_vel: &[f64],
        q: &[f64],
        qd: &[f64],
    ) -> Result<DVector<f64>> {
        let mut out = DVector::zeros(6 + q.len());
        self.floating_bias_into(base_pose, base_vel, q, qd, out.as_mut_slice())?;
        Ok(out)
    }

    /// [`Oracle::floating_bias`] into `out` (6 + n), without allocating.
    pub fn floating_bias_into(
        &mut self,
        base_pose: &[f64],
        base_vel: &[f64],
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.floating_rnea(base_pose, base_vel, None, q, qd, None, out)
    }

    #[allow(clippy::too_many_arguments)]
    fn floating_rnea(
        &mut self,
        base_pose: &[f64],
        base_vel: &[f64],
        base_acc: Option<&[f64]>,
        q: &[f64],
        qd: &[f64],
        qdd: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<()> {
        check_len("base_pose", base_pose, 7)?;
        check_len("base_vel", base_vel, 6)?;
        let r = quaternion_rotation(&base_pose[3..7])?;
        let n = self.load_tree(q, qd, qdd)?;
        check_len("out", out, 6 + n)?;
        let vec3 = |x: &[f64]| Vector3::new(x[0], x[1], x[2]);
        let ws = &mut self.ws;
        ws.vel[ROOT] = Motion {
            w: vec3(&base_vel[3..6]),
            v: vec3(&base_vel[0..3]),
        };
        let (alpha, vdot) = base_acc.map_or((Vector3::zeros(), Vector3::zeros()), |a| {
            (vec3(&a[3..6]), vec3(&a[0..3]))
        });
        ws.acc[ROOT] = Motion {
            w: alpha,
            v: vdot - r.transpose() * self.gravity,
        };
        for (j, joint) in self.joints.iter().enumerate().skip(ROOT) {
            let body = j + 1;
            let x = &ws.local[body];
            let sqd = joint.s.scaled(ws.qd[j]);
            let v = x.motion_to_child(&ws.vel[joint.parent]) + sqd;
            ws.vel[body] = v;
            ws.acc[body] = x.motion_to_child(&ws.acc[joint.parent])
                + joint.s.scaled(ws.qdd[j])
                + v.cross_motion(&sqd);
        }
        for body in ROOT..ws.force.len() {
            let inertia = &self.inertia[body];
            let v = &ws.vel[body];
            ws.force[body] = inertia.apply(&ws.acc[body]) + v.cross_force(&inertia.apply(v));
        }
        for (j, joint) in self.joints.iter().enumerate().skip(ROOT).rev() {
            let body = j + 1;
            let f = ws.force[body];
            out[j] = joint.s.dot(&f);
            let fp = ws.local[body].force_to_parent(&f);
            ws.force[joint.parent] += fp;
        }
        let root: Force = ws.force[ROOT];
        out[..3].copy_from_slice(root.f.as_slice());
        out[3..6].copy_from_slice(root.n.as_slice());
        Ok(())
    }

    /// The floating-base mass matrix ((6 + n) × (6 + n)) in the coordinates
    /// `(base_vel, qd)`, by the composite-rigid-body algorithm on the tree with a
    /// free root: the base block is the root's composite inertia, the base rows
    /// of joint k's column the spatial force of its subtree's composite inertia
    /// moved along joint k's motion, in the root frame.
    pub fn floating_mass_matrix(&mut self, q: &[f64]) -> Result<DMatrix<f64>> {
        let n = self.floating_dof()?;
        let mut m = DMatrix::zeros(6 + n, 6 + n);
        self.floating_mass_matrix_into(q, &mut m)?;
        Ok(m)
    }

    /// [`Oracle::floating_mass_matrix`] into `m` ((6 + n) × (6 + n)), without
    /// allocating.
    pub fn floating_mass_matrix_into(&mut self, q: &[f64], m: &mut DMatrix<f64>) -> Result<()> {
        let n = self.floating_dof()?;
        check_len("q", q, n)?;
        check_shape("floating mass matrix", m, (6 + n, 6 + n))?;
        let ws = &mut self.ws;
        ws.q[..ROOT].fill(0.0);
        ws.q[ROOT..].copy_from_slice(q);
        self.update_local();
        let ws = &mut self.ws;
        ws.composite.copy_from_slice(&self.inertia);
        for (j, joint) in self.joints.iter().enumerate().skip(ROOT).rev() {
            let moved = ws.local[j + 1].inertia_to_parent(&ws.composite[j + 1]);
            ws.composite[joint.parent] += moved;
        }
        m.fill(0.0);
        let base_rows = |m: &mut DMatrix<f64>, col: usize, f: &Force| {
            for i in 0..3 {
                m[(i, col)] = f.f[i];
                m[(3 + i, col)] = f.n[i];
                m[(col, i)] = f.f[i];
                m[(col, 3 + i)] = f.n[i];
            }
        };
        for c in 0..6 {
            let mut unit = Motion::ZERO;
            if c < 3 {
                unit.v[c] = 1.0;
            } else {
                unit.w[c - 3] = 1.0;
            }
            let f = ws.composite[ROOT].apply(&unit);
            base_rows(m, c, &f);
        }
        for (i, joint) in self.joints.iter().enumerate().skip(ROOT) {
            let mut f: Force = ws.composite[i + 1].apply(&joint.s);
            m[(i, i)] = joint.s.dot(&f);
            let mut body = i + 1;
            while self.joints[body - 1].parent != ROOT {
                f = ws.local[body].force_to_parent(&f);
                body = self.joints[body - 1].parent;
                let k = body - 1;
                let value = self.joints[k].s.dot(&f);
                m[(i, k)] = value;
                m[(k, i)] = value;
            }
            f = ws.local[body].force_to_parent(&f);
            base_rows(m, i, &f);
        }
        Ok(())
    }
}

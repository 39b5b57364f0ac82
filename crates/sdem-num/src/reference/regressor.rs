//! The inertial-parameter regressor `τ = Y(q, q̇, q̈) · π`.
//!
//! `π` stacks, for bodies `1, 2, …` in index order (the root has no columns), the ten
//! standard parameters of `sdem_dynamics::Inertia::standard_parameters`:
//! `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]`, the inertia taken about the body
//! origin (`Ixy` is the matrix entry, not its negative). The Newton–Euler force of a body is
//! linear in its spatial inertia, so column `(b, k)` of `Y` is the joint-torque image of the
//! force body `b` would feel with the unit parameter vector `e_k` as its inertia.
//!
//! Joint friction is linear in its coefficients too: `τ_f = Y_f(q̇) π_f` with
//! [`Oracle::friction_regressor`] and [`Oracle::friction_parameters`] (for the `F` joints
//! with friction, in coordinate order: `F` viscous columns `q̇_j`, then `F` Coulomb
//! columns `sign(q̇_j)`). The whole torque is `τ = [Y | Y_f] [π; π_f]`
//! ([`Oracle::full_regressor`], [`Oracle::full_parameters`]).

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::error::Result;
use super::oracle::{check_shape, Oracle};
use super::spatial::{Force, RigidInertia};

/// Parameters per body in `π`.
pub const PARAMETERS_PER_BODY: usize = 10;

/// The spatial inertia whose standard parameters are `p`.
fn from_parameters(p: &[f64; PARAMETERS_PER_BODY]) -> RigidInertia {
    RigidInertia {
        m: p[0],
        h: Vector3::new(p[1], p[2], p[3]),
        i: Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]),
    }
}

impl Oracle {
    /// The robot's parameter vector `π` (length `10 · (bodies − 1)`), so that
    /// `regressor(q, q̇, q̈) · π = inverse_dynamics(q, q̇, q̈)` less the joint friction
    /// (see [`Oracle::full_parameters`]).
    pub fn parameters(&self) -> DVector<f64> {
        DVector::from_iterator(
            PARAMETERS_PER_BODY * self.joints.len(),
            self.inertia[1..].iter().flat_map(|a| {
                [
                    a.m,
                    a.h.x,
                    a.h.y,
                    a.h.z,
                    a.i[(0, 0)],
                    a.i[(0, 1)],
                    a.i[(0, 2)],
                    a.i[(1, 1)],
                    a.i[(1, 2)],
                    a.i[(2, 2)],
                ]
            }),
        )
    }

    /// The regressor `Y(q, q̇, q̈)` (dof × `10 · (bodies − 1)`), gravity included, written into
    /// `out`. Allocates nothing. See the [`Oracle::regressor`] docs for `π`.
    pub fn regressor_into(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut DMatrix<f64>,
    ) -> Result<()> {
        let cols = PARAMETERS_PER_BODY * self.joints.len();
        check_shape("regressor", out, (self.dof, cols))?;
        self.load(q, Some(qd), Some(qdd))?;
        self.update_local();
        self.forward_motion(true, true);
        out.as_mut_slice().fill(0.0);
        for body in 1..=self.joints.len() {
            let v = self.ws.vel[body];
            let a = self.ws.acc[body];
            for k in 0..PARAMETERS_PER_BODY {
                let mut p = [0.0; PARAMETERS_PER_BODY];
                p[k] = 1.0;
                let unit = from_parameters(&p);
                let mut f: Force = unit.apply(&a) + v.cross_force(&unit.apply(&v));
                let col = PARAMETERS_PER_BODY * (body - 1) + k;
                let mut at = body;
                loop {
                    let j = at - 1;
                    let c = self.coords[j];
                    out[(c.column, col)] += c.gain * self.joints[j].s.dot(&f);
                    let parent = self.joints[j].parent;
                    if parent == 0 {
                        break;
                    }
                    f = self.ws.local[at].force_to_parent(&f);
                    at = parent;
                }
            }
        }
        Ok(())
    }

    /// The regressor `Y(q, q̇, q̈)` with `τ = Y π`, linear in the standard inertial parameters
    /// `π` ([`Oracle::parameters`]): for bodies `1, 2, …` in order,
    /// `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]` with the inertia about the body
    /// origin, as `sdem_dynamics::Inertia::standard_parameters` gives them.
    pub fn regressor(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<DMatrix<f64>> {
        let mut out = DMatrix::zeros(self.dof, PARAMETERS_PER_BODY * self.joints.len());
        self.regressor_into(q, qd, qdd, &mut out)?;
        Ok(out)
    }

    /// The number of joints with friction, `F` (the friction regressor has `2 F` columns).
    pub fn friction_joints(&self) -> usize {
        self.friction.len()
    }

    /// The independent coordinates with friction, in order.
    pub fn friction_coordinates(&self) -> Vec<usize> {
        self.friction.iter().map(|(c, _)| *c).collect()
    }

    /// The friction coefficients `π_f`: the viscous ones of the joints with friction, then
    /// their Coulomb ones.
    pub fn friction_parameters(&self) -> DVector<f64> {
        DVector::from_iterator(
            2 * self.friction.len(),
            self.friction
                .iter()
                .map(|(_, f)| f.viscous)
                .chain(self.friction.iter().map(|(_, f)| f.coulomb)),
        )
    }

    /// The friction regressor `Y_f(q̇)` (dof × `2 F`), `τ_f = Y_f π_f`, into `out`.
    /// Allocates nothing.
    pub fn friction_regressor_into(&self, qd: &[f64], out: &mut DMatrix<f64>) -> Result<()> {
        super::oracle::check_len("qd", qd, self.dof)?;
        let f = self.friction.len();
        check_shape("friction regressor", out, (self.dof, 2 * f))?;
        out.as_mut_slice().fill(0.0);
        for (k, &(column, _)) in self.friction.iter().enumerate() {
            out[(column, k)] = qd[column];
            out[(column, f + k)] = sdem_dynamics::robot::sign(qd[column]);
        }
        Ok(())
    }

    /// The friction regressor `Y_f(q̇)` (see [`Oracle::friction_regressor_into`]).
    pub fn friction_regressor(&self, qd: &[f64]) -> Result<DMatrix<f64>> {
        let mut out = DMatrix::zeros(self.dof, 2 * self.friction.len());
        self.friction_regressor_into(qd, &mut out)?;
        Ok(out)
    }

    /// `[Y | Y_f]`: the inertial regressor, then the friction columns, so that
    /// `full_regressor · full_parameters = inverse_dynamics`.
    pub fn full_regressor(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<DMatrix<f64>> {
        let y = self.regressor(q, qd, qdd)?;
        let yf = self.friction_regressor(qd)?;
        let mut out = DMatrix::zeros(self.dof, y.ncols() + yf.ncols());
        out.columns_mut(0, y.ncols()).copy_from(&y);
        out.columns_mut(y.ncols(), yf.ncols()).copy_from(&yf);
        Ok(out)
    }

    /// `[π; π_f]`: the standard inertial parameters, then the friction coefficients.
    pub fn full_parameters(&self) -> DVector<f64> {
        let pi = self.parameters();
        let pf = self.friction_parameters();
        DVector::from_iterator(pi.len() + pf.len(), pi.iter().chain(pf.iter()).copied())
    }
}

//! Each kind's Lagrange–Euler form: a [`Function`] of polynomials, with the
//! summary the generated documentation shows ([`RobotOutputs::function`]).

use sdem_poly::{Poly, Var};

use super::{Kind, RobotOutputs};
use crate::function::{Function, Input, Output, Solve, Source};
use crate::{Error, Result};

/// The order of the runtime input `pi`, added to each summary that takes it.
pub(crate) const PI_NOTE: &str = " pi: the standard inertial parameters, 10 per body (bodies \
     in order, the root excluded): m, m*cx, m*cy, m*cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, inertia \
     about the body origin in body axes (the regressor's columns).";

/// The friction entries of `pi`, added after [`PI_NOTE`] for robots with friction.
pub(crate) const PI_FRICTION_NOTE: &str = " Then the viscous coefficient F_v of each joint \
     with friction, in joint order, then their Coulomb coefficients F_c.";

/// Fails unless `polys` has `len` entries.
fn check(what: &str, polys: &[Poly], len: usize) -> Result<()> {
    if polys.len() == len {
        Ok(())
    } else {
        Err(Error::Function(format!(
            "{what} has {} entries, expected {len}",
            polys.len()
        )))
    }
}

impl RobotOutputs {
    fn value_var(&self, array: &str, k: usize) -> Result<Var> {
        self.vars
            .find(&Source::value(array, k))
            .ok_or_else(|| Error::Function(format!("no ring variable stands for {array}[{k}]")))
    }

    /// Fails unless M, c and g have their sizes.
    fn check_dynamics(&self) -> Result<()> {
        let n = self.dof();
        check("the mass matrix", &self.mass_matrix, n * n)?;
        check("the Coriolis vector", &self.coriolis, n)?;
        check("the gravity vector", &self.gravity, n)
    }

    /// c + g, plus the joint friction where it enters the dynamics.
    fn bias_polys(&self) -> Vec<Poly> {
        let friction = &self.dynamics_friction().torque;
        (0..self.coriolis.len().min(self.gravity.len()))
            .map(|i| {
                let b = &self.coriolis[i] + &self.gravity[i];
                match friction.get(i) {
                    Some(f) => &b + f,
                    None => b,
                }
            })
            .collect()
    }

    /// τ = M·qdd + c + g (+ τ_f) as polynomials.
    fn tau_polys(&self) -> Result<Vec<Poly>> {
        let n = self.dof();
        self.check_dynamics()?;
        let mut tau = self.bias_polys();
        for k in 0..n {
            let x = Poly::var(self.value_var("qdd", k)?);
            for (i, t) in tau.iter_mut().enumerate() {
                t.add_product(&self.mass_matrix[i * n + k], &x);
            }
        }
        Ok(tau)
    }

    /// The summary of `kind` for the generated documentation: the catalogue's,
    /// completed where it depends on the robot.
    pub fn summary(&self, kind: &Kind) -> String {
        let mut s = kind.entry().summary.to_string();
        match kind {
            Kind::BaseRegressor => {
                for (k, e) in self
                    .base
                    .iter()
                    .flat_map(|b| b.expressions.iter().enumerate())
                {
                    s.push_str(&format!(" pi_b[{k}] = {e};"));
                }
            }
            Kind::Friction if self.friction_in_dynamics => {
                s.push_str(", included in inverse_dynamics and forward_dynamics.");
            }
            Kind::Friction => s.push_str(
                ", not included in the dynamics functions, which are the rigid-body equations \
                 (generate with --friction to include it).",
            ),
            Kind::Floating(name) => {
                s = crate::floating::summary(name, self.dof().saturating_sub(6))
            }
            _ => {}
        }
        s
    }

    /// The function for `kind` as polynomials (its Lagrange–Euler form), and its
    /// summary.
    pub fn function(&self, kind: &Kind) -> Result<(Function, String)> {
        let n = self.dof();
        let q = || Input::new("q", n);
        let qd = || Input::outer("qd", n);
        let qdd = || Input::outer("qdd", n);
        let with_pi = |mut inputs: Vec<Input>| {
            inputs.extend(self.runtime_parameters.map(|p| Input::new("pi", p)));
            inputs
        };
        let name = self.function_name(kind);
        let f = |inputs: Vec<Input>, outputs: Vec<Output>| Function {
            name: name.clone(),
            inputs,
            outputs,
            solve: None,
        };
        let missing = |what: &str| Error::Function(format!("{name}: {what} was not derived"));
        let function = match kind {
            Kind::InverseDynamics => f(
                with_pi(vec![q(), qd(), qdd()]),
                vec![Output::vector("tau", self.tau_polys()?)],
            ),
            Kind::InverseDynamicsDerivatives => {
                let tau = self.tau_polys()?;
                let dq = crate::derivatives::jacobian(&self.vars, &tau, "q", n);
                let dqd = crate::derivatives::jacobian(&self.vars, &tau, "qd", n);
                f(
                    with_pi(vec![q(), qd(), qdd()]),
                    vec![
                        Output::vector("tau", tau),
                        Output::matrix("dtau_dq", n, n, dq),
                        Output::matrix("dtau_dqd", n, n, dqd),
                    ],
                )
            }
            Kind::ForwardDynamicsDerivatives | Kind::Floating(_) => {
                return Err(Error::Function(format!(
                    "{name} has no Lagrange-Euler form (it is composed of compiled programs)"
                )))
            }
            Kind::JacobianDot(k) => {
                let j = self.frames[*k]
                    .jacobian
                    .as_ref()
                    .ok_or_else(|| missing("the Jacobian"))?;
                check("a frame Jacobian", j, 6 * n)?;
                let qdv = (0..n)
                    .map(|k| self.value_var("qd", k))
                    .collect::<Result<Vec<_>>>()?;
                let jdot = j
                    .iter()
                    .map(|p| crate::derivatives::time_derivative(&self.vars, p, &qdv))
                    .collect();
                f(vec![q(), qd()], vec![Output::matrix("Jdot", 6, n, jdot)])
            }
            Kind::MassMatrix => {
                self.check_dynamics()?;
                f(
                    with_pi(vec![q()]),
                    vec![Output::matrix("M", n, n, self.mass_matrix.clone()).symmetric()],
                )
            }
            Kind::Coriolis => {
                self.check_dynamics()?;
                f(
                    with_pi(vec![q(), qd()]),
                    vec![Output::vector("c", self.coriolis.clone())],
                )
            }
            Kind::Gravity => {
                self.check_dynamics()?;
                f(
                    with_pi(vec![q()]),
                    vec![Output::vector("g", self.gravity.clone())],
                )
            }
            Kind::ForwardDynamics => {
                self.check_dynamics()?;
                let mut func = f(
                    with_pi(vec![q(), qd(), Input::outer("tau", n)]),
                    vec![
                        Output::matrix("M", n, n, self.mass_matrix.clone()).symmetric(),
                        Output::vector("bias", self.bias_polys()),
                    ],
                );
                func.solve = Some(Solve {
                    matrix: "M".into(),
                    bias: "bias".into(),
                    forces: "tau".into(),
                    result: "qdd".into(),
                });
                func
            }
            Kind::Fk(k) => {
                let fr = &self.frames[*k];
                check("a frame transform", &fr.transform, 16)?;
                f(
                    vec![q()],
                    vec![Output::matrix("T", 4, 4, fr.transform.clone())],
                )
            }
            Kind::Jacobian(k) => {
                let j = self.frames[*k]
                    .jacobian
                    .as_ref()
                    .ok_or_else(|| missing("the Jacobian"))?;
                check("a frame Jacobian", j, 6 * n)?;
                f(vec![q()], vec![Output::matrix("J", 6, n, j.clone())])
            }
            Kind::Regressor => {
                let (y, p) = self
                    .regressor
                    .as_ref()
                    .ok_or_else(|| missing("the regressor"))?;
                check("the regressor", y, n * p)?;
                f(
                    vec![q(), qd(), qdd()],
                    vec![Output::matrix("Y", n, *p, y.clone())],
                )
            }
            Kind::BaseRegressor => {
                let b = self.base.as_ref().ok_or(Error::NeedsBaseMap)?;
                check("the base regressor", &b.regressor, n * b.count)?;
                f(
                    vec![q(), qd(), qdd()],
                    vec![Output::matrix("Yb", n, b.count, b.regressor.clone())],
                )
            }
            Kind::Friction => {
                let inputs = if self.friction_in_dynamics {
                    with_pi(vec![qd()])
                } else {
                    vec![qd()]
                };
                f(
                    inputs,
                    vec![Output::vector("tau_f", self.friction.torque.clone())],
                )
            }
            Kind::PotentialEnergy => {
                let v = self
                    .potential_energy
                    .clone()
                    .ok_or_else(|| missing("the potential energy"))?;
                f(vec![q()], vec![Output::vector("V", vec![v])])
            }
            Kind::LoopResidual | Kind::LoopJacobian | Kind::LoopGamma => {
                let l = self
                    .loops
                    .as_ref()
                    .ok_or_else(|| missing("the loop-closure equations"))?;
                let m = l.residual.len();
                check("the loop Jacobian", &l.jacobian, m * n)?;
                check("the loop acceleration term", &l.gamma, m)?;
                match kind {
                    Kind::LoopResidual => {
                        f(vec![q()], vec![Output::vector("phi", l.residual.clone())])
                    }
                    Kind::LoopJacobian => f(
                        vec![q()],
                        vec![Output::matrix("phi_q", m, n, l.jacobian.clone())],
                    ),
                    _ => f(
                        vec![q(), qd()],
                        vec![Output::vector("gam", l.gamma.clone())],
                    ),
                }
            }
        };
        Ok((function, self.summary(kind)))
    }

    /// The summary of `function` (made by any route) with the meaning of its
    /// runtime input `pi`, if it has one.
    pub fn summary_with_pi(&self, kind: &Kind, takes_pi: bool) -> String {
        let mut summary = self.summary(kind);
        if !takes_pi {
            return summary;
        }
        match (&self.base, self.runtime_base) {
            (Some(b), true) => {
                summary.push_str(" pi: the base parameters,");
                for (k, e) in b.expressions.iter().enumerate() {
                    summary.push_str(&format!(" pi[{k}] = {e};"));
                }
            }
            _ => {
                summary.push_str(PI_NOTE);
                if !self.dynamics_friction().is_empty() {
                    summary.push_str(PI_FRICTION_NOTE);
                }
            }
        }
        summary
    }
}

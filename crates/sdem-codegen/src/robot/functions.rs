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
        Err(Error::Size {
            what: what.into(),
            found: polys.len(),
            expected: len.to_string(),
        })
    }
}

/// What every polynomial function of one kind shares: its name, the number of
/// coordinates and the runtime parameters' length.
struct Shape {
    n: usize,
    name: String,
    pi: Option<usize>,
}

impl Shape {
    fn q(&self) -> Input {
        Input::new("q", self.n)
    }

    fn qd(&self) -> Input {
        Input::outer("qd", self.n)
    }

    fn qdd(&self) -> Input {
        Input::outer("qdd", self.n)
    }

    /// `inputs` followed by `pi` when the parameters are runtime inputs.
    fn with_pi(&self, mut inputs: Vec<Input>) -> Vec<Input> {
        inputs.extend(self.pi.map(|p| Input::new("pi", p)));
        inputs
    }

    fn f(&self, inputs: Vec<Input>, outputs: Vec<Output>) -> Function {
        Function {
            name: self.name.clone(),
            inputs,
            outputs,
            solve: None,
        }
    }

    fn missing(&self, what: &str) -> Error {
        Error::NotDerived {
            function: self.name.clone(),
            what: what.into(),
        }
    }
}

impl RobotOutputs {
    fn value_var(&self, array: &str, k: usize) -> Result<Var> {
        self.vars
            .find(&Source::value(array, k))
            .ok_or_else(|| Error::NoRingVariable {
                array: array.into(),
                index: k,
            })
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
        let shape = Shape {
            n: self.dof(),
            name: self.function_name(kind),
            pi: self.runtime_parameters,
        };
        let function = match kind {
            Kind::ForwardDynamicsDerivatives | Kind::Floating(_) => {
                return Err(Error::NoPolynomialForm {
                    function: shape.name,
                })
            }
            Kind::InverseDynamics
            | Kind::InverseDynamicsDerivatives
            | Kind::MassMatrix
            | Kind::Coriolis
            | Kind::Gravity
            | Kind::ForwardDynamics
            | Kind::Friction => self.dynamics_function(kind, &shape)?,
            Kind::LoopResidual | Kind::LoopJacobian | Kind::LoopGamma => {
                self.loop_function(kind, &shape)?
            }
            _ => self.kinematics_function(kind, &shape)?,
        };
        Ok((function, self.summary(kind)))
    }

    /// The dynamics functions' polynomial forms (and friction's).
    fn dynamics_function(&self, kind: &Kind, s: &Shape) -> Result<Function> {
        let n = s.n;
        Ok(match kind {
            Kind::InverseDynamics => s.f(
                s.with_pi(vec![s.q(), s.qd(), s.qdd()]),
                vec![Output::vector("tau", self.tau_polys()?)],
            ),
            Kind::InverseDynamicsDerivatives => {
                let tau = self.tau_polys()?;
                let dq = crate::derivatives::jacobian(&self.vars, &tau, "q", n);
                let dqd = crate::derivatives::jacobian(&self.vars, &tau, "qd", n);
                s.f(
                    s.with_pi(vec![s.q(), s.qd(), s.qdd()]),
                    vec![
                        Output::vector("tau", tau),
                        Output::matrix("dtau_dq", n, n, dq),
                        Output::matrix("dtau_dqd", n, n, dqd),
                    ],
                )
            }
            Kind::MassMatrix => {
                self.check_dynamics()?;
                s.f(
                    s.with_pi(vec![s.q()]),
                    vec![Output::matrix("M", n, n, self.mass_matrix.clone()).symmetric()],
                )
            }
            Kind::Coriolis => {
                self.check_dynamics()?;
                s.f(
                    s.with_pi(vec![s.q(), s.qd()]),
                    vec![Output::vector("c", self.coriolis.clone())],
                )
            }
            Kind::Gravity => {
                self.check_dynamics()?;
                s.f(
                    s.with_pi(vec![s.q()]),
                    vec![Output::vector("g", self.gravity.clone())],
                )
            }
            Kind::ForwardDynamics => {
                self.check_dynamics()?;
                let mut func = s.f(
                    s.with_pi(vec![s.q(), s.qd(), Input::outer("tau", n)]),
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
            _ => {
                let inputs = if self.friction_in_dynamics {
                    s.with_pi(vec![s.qd()])
                } else {
                    vec![s.qd()]
                };
                s.f(
                    inputs,
                    vec![Output::vector("tau_f", self.friction.torque.clone())],
                )
            }
        })
    }

    /// The kinematic functions' polynomial forms, the regressors' and the
    /// potential energy's.
    fn kinematics_function(&self, kind: &Kind, s: &Shape) -> Result<Function> {
        let n = s.n;
        let jacobian = |k: usize| -> Result<&Vec<Poly>> {
            let j = self.frames[k]
                .jacobian
                .as_ref()
                .ok_or_else(|| s.missing("the Jacobian"))?;
            check("a frame Jacobian", j, 6 * n)?;
            Ok(j)
        };
        Ok(match kind {
            Kind::JacobianDot(k) => {
                let j = jacobian(*k)?;
                let qdv = (0..n)
                    .map(|k| self.value_var("qd", k))
                    .collect::<Result<Vec<_>>>()?;
                let jdot = j
                    .iter()
                    .map(|p| crate::derivatives::time_derivative(&self.vars, p, &qdv))
                    .collect();
                s.f(
                    vec![s.q(), s.qd()],
                    vec![Output::matrix("Jdot", 6, n, jdot)],
                )
            }
            Kind::Fk(k) => {
                let fr = &self.frames[*k];
                check("a frame transform", &fr.transform, 16)?;
                s.f(
                    vec![s.q()],
                    vec![Output::matrix("T", 4, 4, fr.transform.clone())],
                )
            }
            Kind::Jacobian(k) => s.f(
                vec![s.q()],
                vec![Output::matrix("J", 6, n, jacobian(*k)?.clone())],
            ),
            Kind::Regressor => {
                let (y, p) = self
                    .regressor
                    .as_ref()
                    .ok_or_else(|| s.missing("the regressor"))?;
                check("the regressor", y, n * p)?;
                s.f(
                    vec![s.q(), s.qd(), s.qdd()],
                    vec![Output::matrix("Y", n, *p, y.clone())],
                )
            }
            Kind::BaseRegressor => {
                let b = self.base.as_ref().ok_or(Error::NeedsBaseMap)?;
                check("the base regressor", &b.regressor, n * b.count)?;
                s.f(
                    vec![s.q(), s.qd(), s.qdd()],
                    vec![Output::matrix("Yb", n, b.count, b.regressor.clone())],
                )
            }
            _ => {
                let v = self
                    .potential_energy
                    .clone()
                    .ok_or_else(|| s.missing("the potential energy"))?;
                s.f(vec![s.q()], vec![Output::vector("V", vec![v])])
            }
        })
    }

    /// The loop-closure functions' polynomial forms.
    fn loop_function(&self, kind: &Kind, s: &Shape) -> Result<Function> {
        let n = s.n;
        let l = self
            .loops
            .as_ref()
            .ok_or_else(|| s.missing("the loop-closure equations"))?;
        let m = l.residual.len();
        check("the loop Jacobian", &l.jacobian, m * n)?;
        check("the loop acceleration term", &l.gamma, m)?;
        Ok(match kind {
            Kind::LoopResidual => s.f(vec![s.q()], vec![Output::vector("phi", l.residual.clone())]),
            Kind::LoopJacobian => s.f(
                vec![s.q()],
                vec![Output::matrix("phi_q", m, n, l.jacobian.clone())],
            ),
            _ => s.f(
                vec![s.q(), s.qd()],
                vec![Output::vector("gam", l.gamma.clone())],
            ),
        })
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

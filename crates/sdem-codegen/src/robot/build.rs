//! Building [`RobotOutputs`]: from a derived [`Model`], then the steps that
//! add the tree, the friction, the base map and the runtime parameters. The
//! driver ([`crate::api::generate`]) applies them in this file's order from its
//! options; each step says what it needs before it.

use sdem_dynamics::{JointKind as RobotJointKind, Model, Robot, Symbol};
use sdem_poly::{Poly, Var};

use super::{FrameOutputs, LoopOutputs, Method, OrderError, RobotOutputs};
use crate::backend::{JointKind, UnitJoint};
use crate::base::{BaseMap, BaseOutputs};
use crate::friction::FrictionOutputs;
use crate::function::{Source, VarMap};
use crate::{Error, Result};

/// What a ring variable of the deriver means, as a [`Source`].
fn source_of(symbol: Symbol) -> Source {
    match symbol {
        Symbol::Cos {
            coordinate,
            multiplier,
            offset,
        } => Source::Cos {
            array: "q".into(),
            index: coordinate,
            scale: multiplier,
            offset,
        },
        Symbol::Sin {
            coordinate,
            multiplier,
            offset,
        } => Source::Sin {
            array: "q".into(),
            index: coordinate,
            scale: multiplier,
            offset,
        },
        Symbol::Position { coordinate } => Source::value("q", coordinate),
        Symbol::Velocity { coordinate } => Source::value("qd", coordinate),
        Symbol::Acceleration { coordinate } => Source::value("qdd", coordinate),
    }
}

impl RobotOutputs {
    /// The outputs of a derived [`Model`] (D, h and g, frames, Jacobians and the
    /// regressor are taken when present). Without D, h and g the dynamics functions
    /// come from the recursions alone, which [`RobotOutputs::with_robot`] enables.
    pub fn from_model(model: &Model) -> Result<RobotOutputs> {
        let s = &model.symbols;
        let n = s.joint_count();
        let mut vars = VarMap::new();
        let candidates = (0..n as u16)
            .flat_map(|i| [Var::Cos(i), Var::Sin(i)])
            .chain((0..3 * n as u16).map(Var::Plain));
        for v in candidates {
            if let Some(symbol) = s.meaning(v) {
                vars.insert(v, source_of(symbol));
            }
        }
        let joints = s
            .independent_joints()
            .iter()
            .zip(s.coordinate_names())
            .map(|(&j, name)| UnitJoint {
                name: name.to_string(),
                kind: match s.kind(j) {
                    sdem_dynamics::JointKind::Revolute => JointKind::Revolute,
                    sdem_dynamics::JointKind::Prismatic => JointKind::Prismatic,
                },
            })
            .collect();
        let frames = model
            .frames
            .iter()
            .map(|f| FrameOutputs {
                name: f.name.clone(),
                transform: f.pose.entries().to_vec(),
                jacobian: f.jacobian_world.as_ref().map(|j| j.entries().to_vec()),
            })
            .collect();
        Ok(RobotOutputs {
            name: model.name.clone(),
            joints,
            vars,
            mass_matrix: model
                .mass_matrix
                .as_ref()
                .map(|m| m.entries().to_vec())
                .unwrap_or_default(),
            coriolis: model.coriolis.clone().unwrap_or_default(),
            gravity: model.gravity.clone().unwrap_or_default(),
            frames,
            regressor: model
                .regressor
                .as_ref()
                .map(|y| (y.entries().to_vec(), y.cols())),
            potential_energy: model.potential_energy.clone(),
            loops: (!model.loops.is_empty()).then(|| LoopOutputs {
                residual: model
                    .loops
                    .iter()
                    .flat_map(|l| l.residual.clone())
                    .collect(),
                jacobian: model
                    .loops
                    .iter()
                    .flat_map(|l| {
                        (0..l.jacobian.rows())
                            .flat_map(|r| (0..l.jacobian.cols()).map(move |c| (r, c)))
                            .map(|(r, c)| l.jacobian.get(r, c).clone())
                            .collect::<Vec<_>>()
                    })
                    .collect(),
                gamma: model.loops.iter().flat_map(|l| l.gamma.clone()).collect(),
            }),
            tree: None,
            method: Method::Auto,
            max_terms: None,
            runtime_parameters: None,
            friction: FrictionOutputs::default(),
            friction_in_dynamics: false,
            base: None,
            runtime_base: false,
        })
    }

    /// The outputs of a floating-base robot for its floating functions alone,
    /// with no symbolic derivation (they come from the recursions): only
    /// [`crate::floating::FUNCTIONS`] can be selected and compiled. Fails unless
    /// the robot has a free tree ([`crate::floating::free_tree`]).
    pub fn floating_only(robot: &Robot) -> Result<RobotOutputs> {
        if !crate::floating::applies(robot) {
            return Err(Error::NeedsFloatingBase {
                name: robot.name.clone(),
            });
        }
        let joints = robot
            .joints
            .iter()
            .map(|j| UnitJoint {
                name: j.name.clone(),
                kind: match j.kind {
                    RobotJointKind::Revolute => JointKind::Revolute,
                    RobotJointKind::Prismatic => JointKind::Prismatic,
                },
            })
            .collect();
        Ok(RobotOutputs {
            name: robot.name.clone(),
            joints,
            vars: VarMap::new(),
            mass_matrix: Vec::new(),
            coriolis: Vec::new(),
            gravity: Vec::new(),
            frames: Vec::new(),
            regressor: None,
            potential_energy: None,
            loops: None,
            tree: Some(robot.clone()),
            method: Method::Recursive,
            max_terms: None,
            runtime_parameters: None,
            friction: FrictionOutputs::default(),
            friction_in_dynamics: false,
            base: None,
            runtime_base: false,
        })
    }

    /// An expression-size budget: a function whose Lagrange–Euler form has more than
    /// `max` polynomial terms is not lowered that way. With [`Method::Auto`] the
    /// recursive form is taken instead where one exists; otherwise compiling fails
    /// with [`Error::Budget`], naming the function, its size and what to try.
    pub fn with_max_terms(mut self, max: Option<usize>) -> Self {
        self.max_terms = max;
        self
    }

    /// Makes the standard inertial parameters the runtime input `pi` of
    /// `inverse_dynamics`, `mass_matrix`, `coriolis`, `gravity` and
    /// `forward_dynamics` (`sdem build --params runtime`): `M`, `c` and `g` are
    /// rebuilt from the regressor as polynomials in the state and `pi`
    /// ([`crate::params`]), so each function is optimised as a whole. Needs the
    /// regressor; drops the Newton–Euler route (its inertias are constants) and
    /// the potential energy (not expressible through `Y`).
    pub fn with_runtime_parameters(self) -> Result<Self> {
        let (y, p) = self.regressor.clone().ok_or_else(|| Error::NotDerived {
            function: "runtime parameters".into(),
            what: "the regressor".into(),
        })?;
        self.runtime_from(y, p)
    }

    /// Makes the base parameters `π_b` ([`RobotOutputs::with_base_parameters`]) the
    /// runtime input `pi` of the dynamics functions (`sdem build --params
    /// runtime-base`): like [`RobotOutputs::with_runtime_parameters`] with the base
    /// regressor in place of the regressor, so `τ(q, q̇, q̈, π_b) = Y_b π_b`. `pi` has
    /// the base regressor's columns: the base parameters, then the friction
    /// coefficients of the joints with friction.
    pub fn with_runtime_base_parameters(self) -> Result<Self> {
        let b = self.base.clone().ok_or(Error::NeedsBaseMap)?;
        let mut out = self.runtime_from(b.regressor, b.count)?;
        out.runtime_base = true;
        Ok(out)
    }

    /// The dynamics rebuilt from a regressor `y` (n × p, the friction columns last) as
    /// polynomials in the state and the runtime input `pi` (p).
    fn runtime_from(mut self, y: Vec<Poly>, p: usize) -> Result<Self> {
        if self.runtime_parameters.is_some() {
            return Err(OrderError::RuntimeTwice.into());
        }
        let n = self.dof();
        let find = |array: &str| -> Vec<Option<Var>> {
            (0..n)
                .map(|k| self.vars.find(&Source::value(array, k)))
                .collect()
        };
        let (qd, qdd) = (find("qd"), find("qdd"));
        let pi = crate::params::parameter_vars(&mut self.vars, p)?;
        // The friction columns are the last 2F: τ_f comes from them alone.
        let nf = self.dynamics_friction().parameters();
        let inertial = p - nf;
        let y_inertial: Vec<Poly> = (0..n)
            .flat_map(|i| y[i * p..i * p + inertial].iter().cloned())
            .collect();
        let d = crate::params::parametric_dynamics(&y_inertial, n, &qd, &qdd, &pi[..inertial])?;
        if nf > 0 {
            self.friction.torque = self.friction.torque_with(n, &pi[inertial..]);
        }
        self.mass_matrix = d.mass_matrix;
        self.coriolis = d.coriolis;
        self.gravity = d.gravity;
        self.potential_energy = None;
        self.tree = None;
        self.runtime_parameters = Some(p);
        Ok(self)
    }

    /// Adds the base regressor `Y_b` (the function `base_regressor`) from `map`, the
    /// base parameters of the robot the model was derived from ([`crate::base`]); call
    /// it after [`RobotOutputs::with_friction`]. Fails when the map does not reduce
    /// this robot's regressor (`Y ≠ Y_b K`) or there is no regressor.
    pub fn with_base_parameters(mut self, map: &BaseMap) -> Result<Self> {
        let (y, cols) = self.regressor.as_ref().ok_or_else(|| Error::NotDerived {
            function: "the base regressor".into(),
            what: "the regressor".into(),
        })?;
        if self.runtime_parameters.is_some() {
            return Err(OrderError::BaseAfterRuntime.into());
        }
        let n = self.dof();
        let extra = self.dynamics_friction().parameters();
        let regressor = map.reduce(y, n, *cols, extra)?;
        let mut expressions = map.expressions.clone();
        for kind in ["fv", "fc"] {
            for f in &self.dynamics_friction().joints {
                expressions.push(format!("{kind}_{}", self.joints[f.coordinate].name));
            }
        }
        let columns = map
            .independent
            .iter()
            .copied()
            .chain(map.standard..map.standard + extra)
            .collect();
        self.base = Some(BaseOutputs {
            regressor,
            count: map.count() + extra,
            columns,
            expressions,
        });
        Ok(self)
    }

    /// Adds the joint friction of `robot` into the dynamics:
    /// [`RobotOutputs::with_friction_switch`] with `true`.
    pub fn with_friction(self, robot: &Robot) -> Result<Self> {
        self.with_friction_switch(robot, true)
    }

    /// Adds the joint friction of `robot` (the robot the model was derived from; see
    /// [`crate::friction`]): always the function `friction`; with `in_dynamics`
    /// also `tau_f` in `inverse_dynamics` and the bias of `forward_dynamics` and the
    /// regressor's friction columns (off: the rigid-body equations, as Pinocchio's).
    /// Call it before [`RobotOutputs::with_base_parameters`] and
    /// [`RobotOutputs::with_runtime_parameters`]. A robot without friction changes
    /// nothing.
    pub fn with_friction_switch(mut self, robot: &Robot, in_dynamics: bool) -> Result<Self> {
        if robot.friction_joints().is_empty() {
            return Ok(self);
        }
        if self.runtime_parameters.is_some() || self.base.is_some() || !self.friction.is_empty() {
            return Err(OrderError::Friction.into());
        }
        if robot.dof() != self.dof() {
            return Err(Error::Coordinates {
                robot: robot.dof(),
                model: self.dof(),
            });
        }
        let n = self.dof();
        let qd: Vec<Option<Var>> = (0..n)
            .map(|k| self.vars.find(&Source::value("qd", k)))
            .collect();
        self.friction = FrictionOutputs::of(robot, &mut self.vars, &qd)?;
        self.friction_in_dynamics = in_dynamics;
        if in_dynamics {
            if let Some((y, p)) = self.regressor.as_mut() {
                *p = self.friction.extend_regressor(y, n, *p);
            }
        }
        Ok(self)
    }

    /// Chooses the derivation route (see [`Method`]).
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// Allows the recursive lowerings for `robot` (the robot the model was derived
    /// from; with couplings, see [`crate::lower::coupled`]).
    pub fn with_robot(mut self, robot: &Robot) -> Self {
        if Self::recursion_applies(robot) && robot.dof() == self.dof() {
            self.tree = Some(robot.clone());
            // Frames whose polynomials were not derived are made by the chain.
            if self.frames.is_empty() {
                self.frames = robot
                    .frames
                    .iter()
                    .map(|f| FrameOutputs {
                        name: f.name.clone(),
                        transform: Vec::new(),
                        jacobian: None,
                    })
                    .collect();
            }
        }
        self
    }
}

//! The standard robot API: which functions exist, what they take and return,
//! and how each is made from the symbolic results of the deriver.
//!
//! | function | inputs | outputs |
//! | --- | --- | --- |
//! | `inverse_dynamics` | q, qd, qdd | tau = M·qdd + c + g |
//! | `mass_matrix` | q | M (n×n, symmetric) |
//! | `coriolis` | q, qd | c = h(q, qd) |
//! | `gravity` | q | g |
//! | `forward_dynamics` | q, qd, tau | qdd = M⁻¹(tau − c − g) |
//! | `fk_FRAME` | q | T (4×4) |
//! | `jacobian_FRAME` | q | J (6×n) |
//! | `regressor` | q, qd, qdd | Y (n×p) with tau = Y·π |
//! | `base_regressor` | q, qd, qdd | Yb (n×n_b) with tau = Yb·π_b (with a [`crate::base::BaseMap`] only) |
//! | `potential_energy` | q | V, with g = ∂V/∂q |
//! | `loop_residual` | q | phi (m): the loop-closure equations Φ(q), all loops stacked |
//! | `loop_jacobian` | q | phi_q (m×n) = ∂Φ/∂q |
//! | `loop_gamma` | q, qd | gam (m) = γ = −(Φ_q qd)_q qd, so that Φ_q qdd = γ |
//! | `friction` | qd | tau_f = F_v qd + F_c sign(qd) (robots with joint friction only) |
//! | `inverse_dynamics_derivatives` | q, qd, qdd | tau, dtau_dq (n×n), dtau_dqd (n×n) |
//! | `forward_dynamics_derivatives` | q, qd, tau | qdd, dqdd_dq, dqdd_dqd, dqdd_dtau = M⁻¹ (n×n each) |
//! | `jacobian_dot_FRAME` | q, qd | Jdot (6×n) = dJ/dt |
//! | `floating_inverse_dynamics` | base_pose, base_vel, base_acc, q, qd, qdd | base_wrench (6), tau (n − 6) |
//! | `floating_mass_matrix` | q | M ((n)×(n)) in the base's body-frame velocity coordinates |
//! | `floating_bias` | base_pose, base_vel, q, qd | bias (n) |
//! | `floating_forward_dynamics` | base_pose, base_vel, base_wrench, q, qd, tau | base_acc (6), qdd (n − 6) |
//!
//! The floating functions exist for floating-base trees without couplings
//! (see [`crate::floating`]); their `q`, `qd`, `qdd` are the tree joints after
//! the base's six coordinates.
//!
//! A frame named `dot_x` next to a frame `x` would give two functions named
//! `jacobian_dot_x`; selecting that name, or compiling both, fails with an error
//! naming both frames ([`Error::Function`]) rather than renaming either.
//!
//! The derivative functions are not in [`RobotOutputs::kinds`] (the default
//! selection) but in [`RobotOutputs::derivative_kinds`]; [`RobotOutputs::select`]
//! finds both. Derivative matrices are row-major: row i is output i, column k is
//! variable k.
//!
//! With runtime parameters ([`RobotOutputs::with_runtime_parameters`]) the five
//! dynamics functions take one more input `pi` (p), after the others: the
//! standard inertial parameters in the regressor's column order ([`crate::params`]).
//!
//! Joint friction ([`RobotOutputs::with_friction`], [`crate::friction`]) adds
//! `tau_f` to `inverse_dynamics` (and its derivatives) and to the bias of
//! `forward_dynamics`, two columns per joint with friction to the regressor, and
//! the function `friction`.

use sdem_dynamics::{Model, Robot, Symbol};
use sdem_poly::{Poly, Var};

use crate::backend::{JointKind, Unit, UnitFunction, UnitJoint};
use crate::base::{BaseMap, BaseOutputs};
use crate::friction::FrictionOutputs;
use crate::function::{Function, Input, Output, Solve, Source, VarMap};
use crate::ir::Program;
use crate::passes::{OptLevel, PassStat, Pipeline, Report, Route};
use crate::rnea::Terms;
use crate::{Error, Result};

/// A frame's kinematics.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameOutputs {
    /// The frame's name (any text).
    pub name: String,
    /// Its world transform, 4×4 row-major (16 polynomials).
    pub transform: Vec<Poly>,
    /// Its world-aligned Jacobian, 6×n row-major (rows: linear, then angular velocity),
    /// if derived.
    pub jacobian: Option<Vec<Poly>>,
}

/// The loop-closure equations of a closed chain, all loops stacked in
/// declaration order.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopOutputs {
    /// `Φ(q)`, m equations.
    pub residual: Vec<Poly>,
    /// `Φ_q(q)`, m×n row-major.
    pub jacobian: Vec<Poly>,
    /// `γ(q, qd) = −(Φ_q qd)_q qd`, m.
    pub gamma: Vec<Poly>,
}

/// The symbolic results for one robot.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotOutputs {
    /// The robot's name (any text).
    pub name: String,
    /// The independent coordinates in order.
    pub joints: Vec<UnitJoint>,
    /// What the ring variables mean, in terms of the arrays `q`, `qd` and `qdd`.
    pub vars: VarMap,
    /// The mass matrix D, n×n row-major.
    pub mass_matrix: Vec<Poly>,
    /// The Coriolis and centrifugal terms h(q, qd), n.
    pub coriolis: Vec<Poly>,
    /// The gravity terms g(q), n.
    pub gravity: Vec<Poly>,
    /// Frames with forward kinematics and Jacobians.
    pub frames: Vec<FrameOutputs>,
    /// The regressor Y, n×p row-major, and p; `None` if not derived.
    pub regressor: Option<(Vec<Poly>, usize)>,
    /// The potential energy of gravity V(q); `None` if not derived.
    pub potential_energy: Option<Poly>,
    /// The loop-closure equations of all loops, stacked; `None` for a tree or
    /// when not derived.
    pub loops: Option<LoopOutputs>,
    /// The robot itself, when inverse dynamics, Coriolis and gravity terms may also
    /// be lowered by the Newton–Euler recursion ([`crate::rnea`]); the cheaper form
    /// of each is kept.
    pub tree: Option<Robot>,
    /// Which derivation to use for the functions that have two (default [`Method::Auto`]).
    pub method: Method,
    /// The most polynomial terms a function's Lagrange–Euler form may have before it
    /// is lowered (`None`: no limit); see [`RobotOutputs::with_max_terms`].
    pub max_terms: Option<usize>,
    /// `Some(p)` when the inertial parameters are the runtime input `pi` (p) of the
    /// dynamics functions; see [`RobotOutputs::with_runtime_parameters`].
    pub runtime_parameters: Option<usize>,
    /// Joint friction (empty without); see [`RobotOutputs::with_friction`].
    pub friction: FrictionOutputs,
    /// The base regressor, when a base map was given
    /// ([`RobotOutputs::with_base_parameters`]).
    pub base: Option<BaseOutputs>,
    /// Whether `pi` holds the base parameters rather than the standard ones
    /// ([`RobotOutputs::with_runtime_base_parameters`]).
    pub runtime_base: bool,
}

/// Which derivation `inverse_dynamics`, `mass_matrix`, `coriolis`, `gravity` and
/// `forward_dynamics` come from (`sdem build --method le|ne|aba|auto`).
///
/// `forward_dynamics` has three routes: Lagrange–Euler (`M⁻¹(τ − c − g)` from the
/// polynomials), recursive (composite-rigid-body `M` and Newton–Euler bias, then
/// the same factorisation) and the articulated-body algorithm ([`crate::aba`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// `le`: the deriver's Lagrange–Euler polynomials, always.
    LagrangeEuler,
    /// `ne`: the recursions over the tree (Newton–Euler, composite rigid body)
    /// wherever they exist (trees without couplings), at every `-O` level.
    Recursive,
    /// `aba`: as `ne`, and `forward_dynamics` by the articulated-body algorithm
    /// (trees without couplings or loop closures; others fall back as `ne` does).
    Articulated,
    /// `auto` (the default): at `-O2`, every route where it exists (for
    /// `forward_dynamics` the articulated-body algorithm too), and the one with
    /// fewer operations is kept; below `-O2`, Lagrange–Euler.
    #[default]
    Auto,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "le" => Ok(Method::LagrangeEuler),
            "ne" => Ok(Method::Recursive),
            "aba" => Ok(Method::Articulated),
            "auto" => Ok(Method::Auto),
            other => Err(format!("unknown method {other:?} (le, ne, aba, auto)")),
        }
    }
}

/// Where the inertial parameters live (`sdem build --params constant|runtime|runtime-base`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Parameters {
    /// `constant` (the default): the description's values, folded into the code.
    #[default]
    Constant,
    /// `runtime`: an input `pi` of every dynamics function
    /// ([`RobotOutputs::with_runtime_parameters`]).
    Runtime,
    /// `runtime-base`: the base parameters `π_b` are the input `pi` of every dynamics
    /// function ([`RobotOutputs::with_runtime_base_parameters`]).
    RuntimeBase,
}

impl std::str::FromStr for Parameters {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "constant" => Ok(Parameters::Constant),
            "runtime" => Ok(Parameters::Runtime),
            "runtime-base" => Ok(Parameters::RuntimeBase),
            other => Err(format!(
                "unknown parameters {other:?} (constant, runtime, runtime-base)"
            )),
        }
    }
}

/// One function of the standard API.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// `inverse_dynamics(q, qd, qdd, tau)`.
    InverseDynamics,
    /// `mass_matrix(q, M)`.
    MassMatrix,
    /// `coriolis(q, qd, c)`.
    Coriolis,
    /// `gravity(q, g)`.
    Gravity,
    /// `forward_dynamics(q, qd, tau, qdd)`.
    ForwardDynamics,
    /// `fk_FRAME(q, T)` for frame k.
    Fk(usize),
    /// `jacobian_FRAME(q, J)` for frame k.
    Jacobian(usize),
    /// `regressor(q, qd, qdd, Y)`.
    Regressor,
    /// `potential_energy(q, V)`.
    PotentialEnergy,
    /// `loop_residual(q, phi)`.
    LoopResidual,
    /// `loop_jacobian(q, phi_q)`.
    LoopJacobian,
    /// `loop_gamma(q, qd, gamma)`.
    LoopGamma,
    /// `inverse_dynamics_derivatives(q, qd, qdd, tau, dtau_dq, dtau_dqd)`.
    InverseDynamicsDerivatives,
    /// `jacobian_dot_FRAME(q, qd, Jdot)` for frame k.
    JacobianDot(usize),
    /// `forward_dynamics_derivatives(q, qd, tau, qdd, dqdd_dq, dqdd_dqd, dqdd_dtau)`.
    ForwardDynamicsDerivatives,
    /// `friction(qd, tau_f)`.
    Friction,
    /// `base_regressor(q, qd, qdd, Yb)`.
    BaseRegressor,
    /// A floating-base function, by name ([`crate::floating::FUNCTIONS`]).
    Floating(&'static str),
}

impl RobotOutputs {
    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Every function this robot has, in API order.
    pub fn kinds(&self) -> Vec<Kind> {
        let mut k = vec![
            Kind::InverseDynamics,
            Kind::MassMatrix,
            Kind::Coriolis,
            Kind::Gravity,
            Kind::ForwardDynamics,
        ];
        k.extend((0..self.frames.len()).map(Kind::Fk));
        k.extend(
            (0..self.frames.len())
                .filter(|&f| self.frames[f].jacobian.is_some())
                .map(Kind::Jacobian),
        );
        if self.regressor.is_some() || self.tree.is_some() {
            k.push(Kind::Regressor);
        }
        if self.base.is_some() {
            k.push(Kind::BaseRegressor);
        }
        if self.potential_energy.is_some() || self.tree.is_some() {
            k.push(Kind::PotentialEnergy);
        }
        if self.loops.is_some() {
            k.extend([Kind::LoopResidual, Kind::LoopJacobian, Kind::LoopGamma]);
        }
        if !self.friction.is_empty() {
            k.push(Kind::Friction);
        }
        k.extend(self.floating_kinds());
        k
    }

    /// The floating-base functions ([`crate::floating`]), for a floating-base tree
    /// without couplings given by [`RobotOutputs::with_robot`].
    pub fn floating_kinds(&self) -> Vec<Kind> {
        match &self.tree {
            Some(t) if crate::floating::applies(t) => crate::floating::FUNCTIONS
                .iter()
                .copied()
                .map(Kind::Floating)
                .collect(),
            _ => Vec::new(),
        }
    }

    /// The derivative functions this robot has (selectable by name, not in
    /// [`RobotOutputs::kinds`]).
    pub fn derivative_kinds(&self) -> Vec<Kind> {
        let mut k = vec![
            Kind::InverseDynamicsDerivatives,
            Kind::ForwardDynamicsDerivatives,
        ];
        k.extend(
            (0..self.frames.len())
                .filter(|&f| self.frames[f].jacobian.is_some())
                .map(Kind::JacobianDot),
        );
        k
    }

    /// The number of loop-closure equations (0 for a tree).
    pub fn loop_equations(&self) -> usize {
        self.loops.as_ref().map_or(0, |l| l.residual.len())
    }

    /// The function name of a kind (`fk_` and `jacobian_` followed by the raw frame name).
    pub fn function_name(&self, kind: &Kind) -> String {
        match kind {
            Kind::InverseDynamics => "inverse_dynamics".into(),
            Kind::MassMatrix => "mass_matrix".into(),
            Kind::Coriolis => "coriolis".into(),
            Kind::Gravity => "gravity".into(),
            Kind::ForwardDynamics => "forward_dynamics".into(),
            Kind::Fk(k) => format!("fk_{}", self.frames[*k].name),
            Kind::Jacobian(k) => format!("jacobian_{}", self.frames[*k].name),
            Kind::Regressor => "regressor".into(),
            Kind::PotentialEnergy => "potential_energy".into(),
            Kind::LoopResidual => "loop_residual".into(),
            Kind::LoopJacobian => "loop_jacobian".into(),
            Kind::LoopGamma => "loop_gamma".into(),
            Kind::InverseDynamicsDerivatives => "inverse_dynamics_derivatives".into(),
            Kind::JacobianDot(k) => format!("jacobian_dot_{}", self.frames[*k].name),
            Kind::ForwardDynamicsDerivatives => "forward_dynamics_derivatives".into(),
            Kind::Friction => "friction".into(),
            Kind::BaseRegressor => "base_regressor".into(),
            Kind::Floating(name) => (*name).into(),
        }
    }

    /// Selects functions by name: `inverse_dynamics`, …, `fk` / `jacobian` (every
    /// frame), `fk_NAME` / `jacobian_NAME` (one frame), `jacobian_dot` (every frame)
    /// and the derivative functions.
    pub fn select(&self, names: &[String]) -> Result<Vec<Kind>> {
        let mut all = self.kinds();
        all.extend(self.derivative_kinds());
        let mut out: Vec<Kind> = Vec::new();
        for name in names {
            let hits: Vec<Kind> = all
                .iter()
                .filter(|k| {
                    let f = self.function_name(k);
                    f == *name
                        || (name == "fk" && matches!(k, Kind::Fk(_)))
                        || (name == "jacobian" && matches!(k, Kind::Jacobian(_)))
                        || (name == "jacobian_dot" && matches!(k, Kind::JacobianDot(_)))
                })
                .cloned()
                .collect();
            let exact: Vec<&Kind> = hits
                .iter()
                .filter(|k| self.function_name(k) == *name)
                .collect();
            if let [a, b, ..] = exact.as_slice() {
                return Err(self.clash(a, b));
            }
            if hits.is_empty() {
                let known: Vec<String> = all.iter().map(|k| self.function_name(k)).collect();
                return Err(Error::Function(format!(
                    "unknown function {name:?}; this robot has: {}",
                    known.join(", ")
                )));
            }
            for h in hits {
                if !out.contains(&h) {
                    out.push(h);
                }
            }
        }
        out.sort_by_key(|k| all.iter().position(|a| a == k));
        Ok(out)
    }

    /// The diagnostic for two kinds with one function name (`jacobian_dot_x` is
    /// both the Jacobian of a frame `dot_x` and the Jacobian derivative of `x`).
    fn clash(&self, a: &Kind, b: &Kind) -> Error {
        let what = |k: &Kind| match k {
            Kind::Fk(f) => format!("the transform of frame {:?}", self.frames[*f].name),
            Kind::Jacobian(f) => format!("the Jacobian of frame {:?}", self.frames[*f].name),
            Kind::JacobianDot(f) => format!(
                "the Jacobian time derivative of frame {:?}",
                self.frames[*f].name
            ),
            other => format!("the function {}", self.function_name(other)),
        };
        Error::Function(format!(
            "two functions would be named {:?}: {} and {}; rename one of the frames",
            self.function_name(a),
            what(a),
            what(b)
        ))
    }

    /// Fails with [`RobotOutputs::clash`] when two of `kinds` share a function name.
    fn check_names(&self, kinds: &[Kind]) -> Result<()> {
        let mut seen: std::collections::HashMap<String, &Kind> = Default::default();
        for k in kinds {
            if let Some(other) = seen.insert(self.function_name(k), k) {
                return Err(self.clash(other, k));
            }
        }
        Ok(())
    }

    fn qdd_var(&self, k: usize) -> Result<Var> {
        self.value_var("qdd", k)
    }

    fn value_var(&self, array: &str, k: usize) -> Result<Var> {
        self.vars
            .find(&Source::value(array, k))
            .ok_or_else(|| Error::Function(format!("no ring variable stands for {array}[{k}]")))
    }

    /// Whether the Lagrange–Euler polynomials of M, c and g were derived (they are
    /// not when only the recursive route is wanted: [`crate::builder::derive_options_for`]).
    pub fn has_lagrange_euler_dynamics(&self) -> bool {
        !(self.mass_matrix.is_empty() && self.coriolis.is_empty() && self.gravity.is_empty())
            || self.dof() == 0
    }

    /// c + g, plus the joint friction where modelled (as many entries as both c and g
    /// have: none when they were not derived).
    fn bias_polys(&self) -> Vec<Poly> {
        (0..self.coriolis.len().min(self.gravity.len()))
            .map(|i| {
                let b = &self.coriolis[i] + &self.gravity[i];
                match self.friction.torque.get(i) {
                    Some(f) => &b + f,
                    None => b,
                }
            })
            .collect()
    }

    /// τ = M·qdd + c + g (+ τ_f) as polynomials; empty when M, c and g were not derived
    /// (the recursive route alone makes `inverse_dynamics` then).
    fn tau_polys(&self) -> Result<Vec<Poly>> {
        let n = self.dof();
        if !self.has_lagrange_euler_dynamics() {
            return Ok(Vec::new());
        }
        let mut tau = self.bias_polys();
        for k in 0..n {
            let x = Poly::var(self.qdd_var(k)?);
            for (i, t) in tau.iter_mut().enumerate() {
                t.add_product(&self.mass_matrix[i * n + k], &x);
            }
        }
        Ok(tau)
    }

    /// The function for `kind`, and a one-line summary for documentation.
    pub fn function(&self, kind: &Kind) -> Result<(Function, String)> {
        let n = self.dof();
        let q = || Input::new("q", n);
        let qd = || Input::outer("qd", n);
        let qdd = || Input::outer("qdd", n);
        let with_pi = |mut inputs: Vec<Input>| {
            inputs.extend(self.runtime_parameters.map(|p| Input::new("pi", p)));
            inputs
        };
        let check = |what: &str, polys: &[Poly], len: usize| {
            if polys.len() == len {
                Ok(())
            } else {
                Err(Error::Function(format!(
                    "{what} has {} entries, expected {len}",
                    polys.len()
                )))
            }
        };
        if self.has_lagrange_euler_dynamics() {
            check("the mass matrix", &self.mass_matrix, n * n)?;
            check("the Coriolis vector", &self.coriolis, n)?;
            check("the gravity vector", &self.gravity, n)?;
        }
        let name = self.function_name(kind);
        let f = |inputs: Vec<Input>, outputs: Vec<Output>| Function {
            name: name.clone(),
            inputs,
            outputs,
            solve: None,
        };
        let bias = || self.bias_polys();
        Ok(match kind {
            Kind::InverseDynamics => (
                f(
                    with_pi(vec![q(), qd(), qdd()]),
                    vec![Output::vector("tau", self.tau_polys()?)],
                ),
                "Inverse dynamics: tau = M(q) qdd + c(q, qd) + g(q).".into(),
            ),
            Kind::InverseDynamicsDerivatives => {
                let tau = self.tau_polys()?;
                let dq = crate::derivatives::jacobian(&self.vars, &tau, "q", n);
                let dqd = crate::derivatives::jacobian(&self.vars, &tau, "qd", n);
                (
                    f(
                        with_pi(vec![q(), qd(), qdd()]),
                        vec![
                            Output::vector("tau", tau),
                            Output::matrix("dtau_dq", n, n, dq),
                            Output::matrix("dtau_dqd", n, n, dqd),
                        ],
                    ),
                    "Inverse dynamics and its derivatives: tau, dtau/dq and dtau/dqd \
                     (n x n, row i = tau_i, column k = q_k or qd_k; dtau/dqdd = M)."
                        .into(),
                )
            }
            Kind::ForwardDynamicsDerivatives => {
                return Err(Error::Function(
                    "forward_dynamics_derivatives is composed of compiled programs, not \
                     polynomials: use RobotOutputs::compile"
                        .into(),
                ))
            }
            Kind::Floating(name) => {
                return Err(Error::Function(format!(
                    "{name} has no Lagrange-Euler form (it is made by the recursions)"
                )))
            }
            Kind::JacobianDot(k) => {
                let j = self.frames[*k]
                    .jacobian
                    .as_ref()
                    .ok_or_else(|| Error::Function("no Jacobian was derived".into()))?;
                check("a frame Jacobian", j, 6 * n)?;
                let qdv = (0..n)
                    .map(|k| self.value_var("qd", k))
                    .collect::<Result<Vec<_>>>()?;
                let jdot = j
                    .iter()
                    .map(|p| crate::derivatives::time_derivative(&self.vars, p, &qdv))
                    .collect();
                (
                    f(vec![q(), qd()], vec![Output::matrix("Jdot", 6, n, jdot)]),
                    "Time derivative of the world-aligned Jacobian, Jdot = sum_k dJ/dq_k qd_k \
                     (so that the frame's acceleration is J qdd + Jdot qd)."
                        .into(),
                )
            }
            Kind::MassMatrix => (
                f(
                    with_pi(vec![q()]),
                    vec![Output::matrix("M", n, n, self.mass_matrix.clone()).symmetric()],
                ),
                "Mass matrix M(q), symmetric positive definite.".into(),
            ),
            Kind::Coriolis => (
                f(
                    with_pi(vec![q(), qd()]),
                    vec![Output::vector("c", self.coriolis.clone())],
                ),
                "Coriolis and centrifugal terms c = h(q, qd).".into(),
            ),
            Kind::Gravity => (
                f(
                    with_pi(vec![q()]),
                    vec![Output::vector("g", self.gravity.clone())],
                ),
                "Gravity terms g(q).".into(),
            ),
            Kind::ForwardDynamics => {
                let mut func = f(
                    with_pi(vec![q(), qd(), Input::outer("tau", n)]),
                    vec![
                        Output::matrix("M", n, n, self.mass_matrix.clone()).symmetric(),
                        Output::vector("bias", bias()),
                    ],
                );
                func.solve = Some(Solve {
                    matrix: "M".into(),
                    bias: "bias".into(),
                    forces: "tau".into(),
                    result: "qdd".into(),
                });
                (
                    func,
                    "Forward dynamics: qdd = M(q)^-1 (tau - c(q, qd) - g(q)), by an unrolled \
                     sparse L^T D L factorisation."
                        .into(),
                )
            }
            Kind::Fk(k) => {
                let fr = &self.frames[*k];
                check("a frame transform", &fr.transform, 16)?;
                (
                    f(
                        vec![q()],
                        vec![Output::matrix("T", 4, 4, fr.transform.clone())],
                    ),
                    "Forward kinematics: the frame's world transform T (4x4 homogeneous).".into(),
                )
            }
            Kind::Jacobian(k) => {
                let j = self.frames[*k]
                    .jacobian
                    .as_ref()
                    .ok_or_else(|| Error::Function("no Jacobian was derived".into()))?;
                check("a frame Jacobian", j, 6 * n)?;
                (
                    f(vec![q()], vec![Output::matrix("J", 6, n, j.clone())]),
                    "World-aligned Jacobian J (rows 0-2 linear, 3-5 angular velocity).".into(),
                )
            }
            Kind::Regressor => {
                // Without the polynomials, the recursive route alone makes it.
                let (y, p) = match &self.regressor {
                    Some((y, p)) => (y.clone(), *p),
                    None if self.tree.is_some() => {
                        (Vec::new(), 10 * n + self.friction.parameters())
                    }
                    None => return Err(Error::Function("no regressor was derived".into())),
                };
                if self.regressor.is_some() {
                    check("the regressor", &y, n * p)?;
                }
                (
                    f(vec![q(), qd(), qdd()], vec![Output::matrix("Y", n, p, y)]),
                    "Identification regressor Y(q, qd, qdd): tau = Y pi.".into(),
                )
            }
            Kind::BaseRegressor => {
                let b = self
                    .base
                    .as_ref()
                    .ok_or_else(|| Error::Function("no base map was given".into()))?;
                check("the base regressor", &b.regressor, n * b.count)?;
                let mut doc = String::from(
                    "Base regressor Yb(q, qd, qdd): tau = Yb pi_b, with the base parameters",
                );
                for (k, e) in b.expressions.iter().enumerate() {
                    doc.push_str(&format!(" pi_b[{k}] = {e};"));
                }
                (
                    f(
                        vec![q(), qd(), qdd()],
                        vec![Output::matrix("Yb", n, b.count, b.regressor.clone())],
                    ),
                    doc,
                )
            }
            Kind::Friction => (
                f(
                    with_pi(vec![qd()]),
                    vec![Output::vector("tau_f", self.friction.torque.clone())],
                ),
                "Joint friction tau_f = F_v qd + F_c sign(qd) (sign(0) = 0), included in \
                 inverse_dynamics and forward_dynamics."
                    .into(),
            ),
            Kind::PotentialEnergy => {
                let v = match &self.potential_energy {
                    Some(v) => vec![v.clone()],
                    None if self.tree.is_some() => Vec::new(),
                    None => return Err(Error::Function("no potential energy was derived".into())),
                };
                (
                    f(vec![q()], vec![Output::vector("V", v)]),
                    "Potential energy of gravity V(q) (g = dV/dq).".into(),
                )
            }
            Kind::LoopResidual | Kind::LoopJacobian | Kind::LoopGamma => {
                let l = self
                    .loops
                    .as_ref()
                    .ok_or_else(|| Error::Function("the robot has no loop closures".into()))?;
                let m = l.residual.len();
                check("the loop Jacobian", &l.jacobian, m * n)?;
                check("the loop acceleration term", &l.gamma, m)?;
                match kind {
                    Kind::LoopResidual => (
                        f(vec![q()], vec![Output::vector("phi", l.residual.clone())]),
                        "Loop-closure residual phi(q), zero on assembled configurations.".into(),
                    ),
                    Kind::LoopJacobian => (
                        f(
                            vec![q()],
                            vec![Output::matrix("phi_q", m, n, l.jacobian.clone())],
                        ),
                        "Loop-closure Jacobian phi_q = d phi / dq.".into(),
                    ),
                    _ => (
                        f(
                            vec![q(), qd()],
                            vec![Output::vector("gam", l.gamma.clone())],
                        ),
                        "Loop acceleration term gam = -(phi_q qd)_q qd, so that phi_q qdd = gam."
                            .into(),
                    ),
                }
            }
        })
    }

    /// Optimises every selected function and collects them into a [`Unit`].
    ///
    /// Which derivation each function comes from follows [`RobotOutputs::method`]:
    /// with [`Method::Auto`] (at `-O2`) both routes are generated where a recursive
    /// one exists and the one with the lower [`crate::OpCounts::cost`] is kept; the
    /// report's `route` says which.
    pub fn compile(&self, kinds: &[Kind], pipeline: &Pipeline) -> Result<(Unit, Vec<Report>)> {
        self.check_names(kinds)?;
        let mut functions = Vec::new();
        let mut reports = Vec::new();
        for kind in kinds {
            if *kind == Kind::ForwardDynamicsDerivatives {
                // Reuse M and the inverse-dynamics derivatives when compiled already.
                let done = |k: &Kind| {
                    kinds[..functions.len()]
                        .iter()
                        .position(|x| x == k)
                        .map(|i| (&functions[i], &reports[i]))
                };
                let (program, report) = self.forward_dynamics_derivatives(
                    done(&Kind::MassMatrix),
                    done(&Kind::InverseDynamicsDerivatives),
                    pipeline,
                )?;
                let mut summary = FDD_SUMMARY.to_string();
                if program.inputs.iter().any(|i| i.name == "pi") {
                    summary.push_str(PI_NOTE);
                }
                functions.push(UnitFunction { program, summary });
                reports.push(report);
                continue;
            }
            if let Kind::Floating(name) = kind {
                let (unit_function, report) = self.floating(name, pipeline)?;
                functions.push(unit_function);
                reports.push(report);
                continue;
            }
            let (f, mut summary) = self.function(kind)?;
            if f.inputs.iter().any(|i| i.name == "pi") {
                match (&self.base, self.runtime_base) {
                    (Some(b), true) => {
                        summary.push_str(" pi: the base parameters,");
                        for (k, e) in b.expressions.iter().enumerate() {
                            summary.push_str(&format!(" pi[{k}] = {e};"));
                        }
                    }
                    _ => {
                        summary.push_str(PI_NOTE);
                        if !self.friction.is_empty() {
                            summary.push_str(PI_FRICTION_NOTE);
                        }
                    }
                }
            }
            if *kind == Kind::ForwardDynamics && self.method == Method::Articulated {
                if let Some((program, mut report)) = self.articulated(pipeline)? {
                    report.route = Route::Articulated;
                    functions.push(UnitFunction { program, summary });
                    reports.push(report);
                    continue;
                }
            }
            let only_recursive = (!self.has_lagrange_euler_dynamics() && is_dynamics(kind))
                || (*kind == Kind::Regressor && self.regressor.is_none())
                || (*kind == Kind::PotentialEnergy && self.potential_energy.is_none());
            let forced = matches!(self.method, Method::Recursive | Method::Articulated);
            let recursive = match self.method {
                _ if only_recursive => Some(self.recursive(kind, pipeline)?.ok_or_else(|| {
                    Error::Function(format!(
                        "{}: its Lagrange-Euler form was not derived and the recursion does \
                         not apply to this robot (couplings); use --method le or auto",
                        f.name
                    ))
                })?),
                Method::LagrangeEuler => None,
                Method::Recursive | Method::Articulated => self.recursive(kind, pipeline)?,
                Method::Auto if pipeline.level >= OptLevel::O2 => self.recursive(kind, pipeline)?,
                Method::Auto => None,
            };
            let (program, report) = match recursive {
                Some((rec, mut rec_report, _)) if forced || only_recursive => {
                    rec_report.route = Route::Recursive;
                    (rec, rec_report)
                }
                Some((rec, mut rec_report, _)) if self.over_budget(&f).is_some() => {
                    rec_report.route = Route::Recursive;
                    (rec, rec_report)
                }
                Some((rec, rec_report, info)) => keep_cheaper(
                    self.lagrange_euler(&f, pipeline)?,
                    (rec, rec_report),
                    info,
                    Some(Route::Recursive),
                ),
                None => self.lagrange_euler(&f, pipeline)?,
            };
            let (program, report) = match self.method {
                Method::Auto
                    if *kind == Kind::ForwardDynamics && pipeline.level >= OptLevel::O2 =>
                {
                    self.cheaper_articulated(program, report, pipeline)?
                }
                _ => (program, report),
            };
            let (program, report) = match kind {
                Kind::JacobianDot(frame) if pipeline.level >= OptLevel::O2 => {
                    self.cheaper_jacobian_dot(*frame, program, report, pipeline)?
                }
                _ => (program, report),
            };
            functions.push(UnitFunction { program, summary });
            reports.push(report);
        }
        Ok((
            Unit {
                robot: self.name.clone(),
                joints: self.joints.clone(),
                functions,
            },
            reports,
        ))
    }

    /// `forward_dynamics` by the articulated-body algorithm, optimised; `None`
    /// without a tree or when it does not apply ([`crate::aba::forward_dynamics`]).
    fn articulated(&self, pipeline: &Pipeline) -> Result<Option<(Program, Report)>> {
        match self
            .tree
            .as_ref()
            .and_then(|t| crate::aba::forward_dynamics(t, &self.friction))
        {
            Some(p) => Ok(Some(pipeline.run_program(p)?)),
            None => Ok(None),
        }
    }

    /// `program` (forward dynamics by another route, with its `report`), or the
    /// articulated-body algorithm when that costs less; the comparison is recorded
    /// as a pass of the report.
    fn cheaper_articulated(
        &self,
        program: Program,
        report: Report,
        pipeline: &Pipeline,
    ) -> Result<(Program, Report)> {
        Ok(match self.articulated(pipeline)? {
            Some(aba) => keep_cheaper(
                (program, report),
                aba,
                crate::aba::INFO,
                Some(Route::Articulated),
            ),
            None => (program, report),
        })
    }

    /// A floating-base function, by the recursions ([`crate::floating`]).
    fn floating(&self, name: &str, pipeline: &Pipeline) -> Result<(UnitFunction, Report)> {
        let tree = self.tree.as_ref().ok_or_else(|| {
            Error::Function(format!("{name}: the robot has no floating-base tree"))
        })?;
        let program = crate::floating::program(tree, name)?;
        let (program, mut report) = pipeline.run_program(program)?;
        report.route = Route::Recursive;
        let summary = crate::floating::summary(name, self.dof().saturating_sub(6));
        Ok((UnitFunction { program, summary }, report))
    }

    /// The number of terms of `f`'s polynomials, if over the budget.
    fn over_budget(&self, f: &Function) -> Option<usize> {
        let limit = self.max_terms?;
        let terms: usize = f.outputs.iter().flat_map(|o| &o.polys).map(Poly::len).sum();
        (terms > limit).then_some(terms)
    }

    /// The function through the Lagrange–Euler polynomials, within the budget.
    fn lagrange_euler(&self, f: &Function, pipeline: &Pipeline) -> Result<(Program, Report)> {
        if let (Some(terms), Some(limit)) = (self.over_budget(f), self.max_terms) {
            let recursive = self.tree.is_some()
                && matches!(
                    f.name.as_str(),
                    "inverse_dynamics"
                        | "mass_matrix"
                        | "coriolis"
                        | "gravity"
                        | "forward_dynamics"
                );
            let hint = if recursive && self.method == Method::LagrangeEuler {
                "try --method ne (or auto), or raise --max-terms".to_string()
            } else {
                "raise --max-terms, or select fewer functions with --functions".to_string()
            };
            return Err(Error::Budget {
                function: f.name.clone(),
                terms,
                limit,
                hint,
            });
        }
        pipeline.run(&f.to_sop(&self.vars)?)
    }

    /// The recursive program of `kind`, optimised, with its report and table entry;
    /// `None` when there is none (no tree, couplings, or a kinematic function).
    fn recursive(
        &self,
        kind: &Kind,
        pipeline: &Pipeline,
    ) -> Result<Option<(Program, Report, crate::passes::PassInfo)>> {
        let Some(tree) = self.tree.as_ref() else {
            return Ok(None);
        };
        let name = self.function_name(kind);
        let (program, info) = match kind {
            Kind::InverseDynamics => (
                crate::rnea::recursion(tree, Terms::InverseDynamics),
                crate::rnea::INFO,
            ),
            Kind::Coriolis => (
                crate::rnea::recursion(tree, Terms::Coriolis),
                crate::rnea::INFO,
            ),
            Kind::Gravity => (
                crate::rnea::recursion(tree, Terms::Gravity),
                crate::rnea::INFO,
            ),
            Kind::MassMatrix => (crate::crba::mass_matrix(tree), crate::crba::INFO),
            Kind::InverseDynamicsDerivatives => return self.derivatives_recursive(tree, pipeline),
            Kind::ForwardDynamics => (
                self.forward_dynamics_recursive(pipeline)?,
                crate::rnea::INFO,
            ),
            Kind::Fk(f) => (
                crate::lower::kinematics::fk(tree, &self.frames[*f].name, &name),
                crate::lower::kinematics::INFO,
            ),
            Kind::Jacobian(f) => (
                crate::lower::kinematics::jacobian(tree, &self.frames[*f].name, &name),
                crate::lower::kinematics::INFO,
            ),
            Kind::JacobianDot(f) => (
                crate::lower::kinematics::jacobian_dot(tree, &self.frames[*f].name, &name)
                    .transpose()?,
                crate::lower::kinematics::INFO,
            ),
            Kind::PotentialEnergy => (
                crate::lower::potential::potential_energy(tree),
                crate::lower::potential::INFO,
            ),
            Kind::Regressor => (
                crate::lower::regressor::regressor(tree, &self.friction),
                crate::lower::regressor::INFO,
            ),
            _ => (None, crate::rnea::INFO),
        };
        let program = match (kind, program) {
            (Kind::InverseDynamics, Some(p)) => Some(self.with_modelled_friction(p)?),
            (_, program) => program,
        };
        match program {
            Some(p) => {
                let (p, report) = pipeline.run_program(p)?;
                Ok(Some((p, report, info)))
            }
            None => Ok(None),
        }
    }
}

impl RobotOutputs {
    /// `inverse_dynamics_derivatives` from the Newton–Euler program (friction
    /// included): its Jacobians along `q` and `q̇` by forward mode
    /// ([`crate::tangent`], one sweep per element of `q` and `q̇`) and by reverse
    /// mode ([`crate::adjoint`], one sweep per joint), both optimised; the one with
    /// the lower [`crate::OpCounts::cost`] is kept, and the report records the
    /// choice as the pass `adjoint`. `None` with couplings.
    fn derivatives_recursive(
        &self,
        tree: &Robot,
        pipeline: &Pipeline,
    ) -> Result<Option<(Program, Report, crate::passes::PassInfo)>> {
        let Some(tau) = crate::rnea::recursion(tree, Terms::InverseDynamics) else {
            return Ok(None);
        };
        let tau = self.with_modelled_friction(tau)?;
        let name = self.function_name(&Kind::InverseDynamicsDerivatives);
        let wrt = [("q", "dtau_dq"), ("qd", "dtau_dqd")];
        let forward = pipeline.run_program(crate::tangent::jacobians(&tau, &name, "tau", &wrt)?)?;
        let reverse = pipeline.run_program(crate::adjoint::jacobians(&tau, &name, "tau", &wrt)?)?;
        let (program, report) = keep_cheaper(forward, reverse, crate::adjoint::INFO, None);
        Ok(Some((program, report, crate::tangent::INFO)))
    }
}

impl RobotOutputs {
    /// `jacobian_dot_FRAME` as the time derivative of the optimised `jacobian_FRAME`
    /// program (one tangent along `q̇` on its DAG, [`crate::tangent::time_derivative`]),
    /// kept in place of `program` (the Lagrange–Euler polynomials differentiated in
    /// the ring, with its `report`) when it has the lower [`crate::OpCounts::cost`];
    /// the report records the choice as the pass `jdot-dag`.
    fn cheaper_jacobian_dot(
        &self,
        frame: usize,
        program: Program,
        report: Report,
        pipeline: &Pipeline,
    ) -> Result<(Program, Report)> {
        let (f, _) = self.function(&Kind::Jacobian(frame))?;
        let (jacobian, jacobian_report) = self.lagrange_euler(&f, pipeline)?;
        let dag = crate::tangent::time_derivative(&jacobian, &program.name, "J", "Jdot")?;
        let (dag, mut dag_report) = pipeline.run_program(dag)?;
        dag_report.time += jacobian_report.time;
        Ok(keep_cheaper(
            (program, report),
            (dag, dag_report),
            crate::tangent::JDOT_INFO,
            None,
        ))
    }
}

/// The cheaper (by [`crate::OpCounts::cost`]) of two optimised programs for one
/// function: `current` with its report, or `candidate` (another route or form).
/// The comparison is recorded in the kept report as the pass `info`, the
/// candidate's time is added to it, and `route` (the candidate's) replaces the
/// report's route when the candidate is kept.
fn keep_cheaper(
    (program, mut report): (Program, Report),
    (candidate, candidate_report): (Program, Report),
    info: crate::passes::PassInfo,
    route: Option<Route>,
) -> (Program, Report) {
    let kept = candidate_report.result.ops.cost() < report.result.ops.cost();
    report.passes.push(PassStat {
        info,
        before: report.result,
        after: if kept {
            candidate_report.result
        } else {
            report.result
        },
        time: candidate_report.time,
        kept,
    });
    report.time += candidate_report.time;
    if !kept {
        return (program, report);
    }
    report.result = candidate_report.result;
    if let Some(route) = route {
        report.route = route;
    }
    (candidate, report)
}

/// Whether `kind` is one of the functions the recursions over the tree can make.
fn is_dynamics(kind: &Kind) -> bool {
    matches!(
        kind,
        Kind::InverseDynamics
            | Kind::MassMatrix
            | Kind::Coriolis
            | Kind::Gravity
            | Kind::ForwardDynamics
            | Kind::InverseDynamicsDerivatives
    )
}

/// The summary of `forward_dynamics_derivatives`.
const FDD_SUMMARY: &str = "Forward dynamics and its derivatives: qdd = M^-1 (tau - c - g), \
     dqdd/dq = -M^-1 dtau/dq and dqdd/dqd = -M^-1 dtau/dqd (taken at the computed qdd), \
     dqdd/dtau = M^-1 (n x n, row i = qdd_i, column k = q_k, qd_k or tau_k), one \
     factorisation of M for all.";

/// The order of the runtime input `pi`, added to each summary that takes it.
const PI_NOTE: &str = " pi: the standard inertial parameters, 10 per body (bodies in order, \
     the root excluded): m, m*cx, m*cy, m*cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, inertia about the \
     body origin in body axes (the regressor's columns).";

/// The friction entries of `pi`, added after [`PI_NOTE`] for robots with friction.
const PI_FRICTION_NOTE: &str = " Then the viscous coefficient F_v of each joint with \
     friction, in joint order, then their Coulomb coefficients F_c.";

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
            base: None,
            runtime_base: false,
        })
    }

    /// `forward_dynamics_derivatives` from the compiled `mass_matrix` and
    /// `inverse_dynamics_derivatives` (each by its route under [`RobotOutputs::method`]),
    /// see [`crate::derivatives::forward_dynamics_derivatives`]; the route reported is
    /// that of the inverse-dynamics derivatives.
    /// `mass` and `inverse` are those functions when compiled already.
    fn forward_dynamics_derivatives(
        &self,
        mass: Option<(&UnitFunction, &Report)>,
        inverse: Option<(&UnitFunction, &Report)>,
        pipeline: &Pipeline,
    ) -> Result<(Program, Report)> {
        let compiled = |done: Option<(&UnitFunction, &Report)>, kind: Kind| match done {
            Some((f, r)) => Ok((f.program.clone(), r.route)),
            None => {
                let (mut unit, reports) = self.compile(&[kind], pipeline)?;
                Ok::<_, Error>((unit.functions.remove(0).program, reports[0].route))
            }
        };
        let (m, _) = compiled(mass, Kind::MassMatrix)?;
        let (inv, route) = compiled(inverse, Kind::InverseDynamicsDerivatives)?;
        let p = crate::derivatives::forward_dynamics_derivatives(&m, &inv)?;
        let (p, mut report) = pipeline.run_program(p)?;
        report.route = route;
        Ok((p, report))
    }

    /// Forward dynamics with the bias `c + g` by the recursion and the cheaper `M`
    /// (composite rigid body or Lagrange–Euler; the former alone with
    /// [`Method::Recursive`]), solved as usual; `None` without a tree.
    fn forward_dynamics_recursive(&self, pipeline: &Pipeline) -> Result<Option<Program>> {
        let Some(bias) = self
            .tree
            .as_ref()
            .and_then(|t| crate::rnea::recursion(t, Terms::Bias))
        else {
            return Ok(None);
        };
        let Some(crba) = self.tree.as_ref().and_then(crate::crba::mass_matrix) else {
            return Ok(None);
        };
        let (crba, crba_report) = pipeline.run_program(crba)?;
        let (f, _) = self.function(&Kind::MassMatrix)?;
        let m = if matches!(self.method, Method::Recursive | Method::Articulated)
            || !self.has_lagrange_euler_dynamics()
            || self.over_budget(&f).is_some()
        {
            crba
        } else {
            let (le, le_report) = self.lagrange_euler(&f, pipeline)?;
            if crba_report.result.ops.cost() < le_report.result.ops.cost() {
                crba
            } else {
                le
            }
        };
        let n = self.dof();
        let inputs = ["q", "qd", "tau"]
            .iter()
            .map(|name| crate::ir::InputArray {
                name: (*name).into(),
                len: n,
            })
            .collect();
        let mut b = crate::ir::Builder::new("forward_dynamics", inputs);
        let mut mv = b.import(&m, &[0]);
        let mut bv = b.import(&bias, &[0, 1]);
        crate::friction::add_to(&mut b, &self.friction, 1, &mut bv[0]);
        let outputs = vec![
            crate::ir::OutputArray {
                name: "M".into(),
                shape: vec![n, n],
                values: mv.remove(0),
                symmetric: true,
            },
            crate::ir::OutputArray {
                name: "bias".into(),
                shape: vec![n],
                values: bv.remove(0),
                symmetric: false,
            },
        ];
        let solve = Solve {
            matrix: "M".into(),
            bias: "bias".into(),
            forces: "tau".into(),
            result: "qdd".into(),
        };
        for o in crate::lower::solve::lower_solve(&mut b, outputs, &solve)? {
            b.output(o);
        }
        Ok(Some(b.finish()))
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
        let (y, p) = self.regressor.clone().ok_or_else(|| {
            Error::Function("runtime parameters need the regressor to be derived".into())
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
        let b = self
            .base
            .clone()
            .ok_or_else(|| Error::Function("runtime base parameters need a base map".into()))?;
        let mut out = self.runtime_from(b.regressor, b.count)?;
        out.runtime_base = true;
        Ok(out)
    }

    /// The dynamics rebuilt from a regressor `y` (n × p, the friction columns last) as
    /// polynomials in the state and the runtime input `pi` (p).
    fn runtime_from(mut self, y: Vec<Poly>, p: usize) -> Result<Self> {
        if self.runtime_parameters.is_some() {
            return Err(Error::Function("runtime parameters are already set".into()));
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
        let nf = self.friction.parameters();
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

    /// Whether the recursions over the tree ([`crate::rnea`], [`crate::crba`]) can make
    /// `robot`'s dynamics functions: trees (and the spanning trees of closed chains)
    /// without couplings, whose coordinates are the joints'.
    pub fn recursion_applies(robot: &Robot) -> bool {
        robot.couplings.is_empty()
    }

    /// Adds the base regressor `Y_b` (the function `base_regressor`) from `map`, the
    /// base parameters of the robot the model was derived from ([`crate::base`]); call
    /// it after [`RobotOutputs::with_friction`]. Fails when the map does not reduce
    /// this robot's regressor (`Y ≠ Y_b K`) or there is no regressor.
    pub fn with_base_parameters(mut self, map: &BaseMap) -> Result<Self> {
        let (y, cols) = self.regressor.as_ref().ok_or_else(|| {
            Error::Function("the base regressor needs the regressor to be derived".into())
        })?;
        if self.runtime_parameters.is_some() {
            return Err(Error::Function(
                "give the base map before making the parameters runtime inputs".into(),
            ));
        }
        let n = self.dof();
        let extra = self.friction.parameters();
        let regressor = map.reduce(y, n, *cols, extra)?;
        let mut expressions = map.expressions.clone();
        for kind in ["fv", "fc"] {
            for f in &self.friction.joints {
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

    /// Adds the joint friction of `robot` (the robot the model was derived from; see
    /// [`crate::friction`]): `tau_f` in `inverse_dynamics` and the bias of
    /// `forward_dynamics`, the regressor's friction columns and the function
    /// `friction`. Call it before [`RobotOutputs::with_runtime_parameters`]. A robot
    /// without friction changes nothing.
    pub fn with_friction(mut self, robot: &Robot) -> Result<Self> {
        if robot.friction_joints().is_empty() {
            return Ok(self);
        }
        if self.runtime_parameters.is_some() || !self.friction.is_empty() {
            return Err(Error::Function(
                "friction must be added once, before runtime parameters".into(),
            ));
        }
        if robot.dof() != self.dof() {
            return Err(Error::Function(format!(
                "the robot has {} coordinates, the model {}",
                robot.dof(),
                self.dof()
            )));
        }
        let n = self.dof();
        let qd: Vec<Option<Var>> = (0..n)
            .map(|k| self.vars.find(&Source::value("qd", k)))
            .collect();
        self.friction = FrictionOutputs::of(robot, &mut self.vars, &qd)?;
        if let Some((y, p)) = self.regressor.as_mut() {
            *p = self.friction.extend_regressor(y, n, *p);
        }
        Ok(self)
    }

    /// `program` with the joint friction, if any, added to its output `tau` (so that the
    /// tangents of the derivative route see it too).
    fn with_modelled_friction(&self, program: Program) -> Result<Program> {
        if self.friction.is_empty() {
            Ok(program)
        } else {
            self.add_friction(program, "tau")
        }
    }

    /// `program` with the joint friction added to its output `output` (reading `qd`).
    fn add_friction(&self, program: Program, output: &str) -> Result<Program> {
        let qd = program
            .inputs
            .iter()
            .position(|i| i.name == "qd")
            .ok_or_else(|| Error::Function(format!("{} has no input qd", program.name)))?;
        let mut b = crate::ir::Builder::new(program.name.clone(), program.inputs.clone());
        let arrays: Vec<usize> = (0..program.inputs.len()).collect();
        let values = b.import(&program, &arrays);
        for (o, mut v) in program.outputs.iter().zip(values) {
            if o.name == output {
                crate::friction::add_to(&mut b, &self.friction, qd, &mut v);
            }
            b.output(crate::ir::OutputArray {
                name: o.name.clone(),
                shape: o.shape.clone(),
                values: v,
                symmetric: o.symmetric,
            });
        }
        Ok(b.finish())
    }

    /// Chooses the derivation route (see [`Method`]).
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// Allows the Newton–Euler lowering of inverse dynamics for `robot` (the robot
    /// the model was derived from); ignored for robots with couplings.
    pub fn with_robot(mut self, robot: &Robot) -> Self {
        if Self::recursion_applies(robot) && robot.joints.len() == self.dof() {
            self.tree = Some(robot.clone());
        }
        self
    }
}

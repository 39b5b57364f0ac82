//! [`Options`]: everything that decides which programs [`crate::api::generate`]
//! makes, as one plain value (no call order, no hidden state).

use std::sync::Arc;

use crate::backend::Precision;
use crate::base::BaseMap;
use crate::passes::info::OptLevel;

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
    /// `forward_dynamics` the articulated-body algorithm too) and within the
    /// [`Budget`], and the one with fewer operations is kept; below `-O2`,
    /// Lagrange–Euler where it is within the budget.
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
    /// ([`crate::robot::RobotOutputs::with_runtime_parameters`]).
    Runtime,
    /// `runtime-base`: the base parameters `π_b` are the input `pi` of every dynamics
    /// function ([`crate::robot::RobotOutputs::with_runtime_base_parameters`]).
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

/// How large the Lagrange–Euler polynomials may grow.
///
/// Two limits. `max_terms` (`--max-terms`) is the user's: a function whose
/// Lagrange–Euler form has more polynomial terms is not lowered that way (the
/// recursive route is taken where one exists, otherwise generation fails with
/// [`crate::Error::Budget`]). `lagrange_euler_coordinates` and
/// `lagrange_euler_terms` decide *before deriving* whether the Lagrange–Euler
/// candidate is tried at all under [`Method::Auto`]
/// ([`Budget::lagrange_euler_fits`]): the robot's number of coordinates, and the
/// deriver's cheap term-count estimate ([`sdem_dynamics::estimate_terms`], which
/// expands nothing) of the mass matrix and the gravity terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// The most polynomial terms one function's Lagrange–Euler form may have
    /// (`None`: no limit).
    pub max_terms: Option<usize>,
    /// Above this many coordinates the Lagrange–Euler candidate is not derived
    /// where another route exists, and functions with no other route are left
    /// out of the default selection (default 30).
    pub lagrange_euler_coordinates: usize,
    /// Above this many estimated terms (mass matrix plus gravity terms) the
    /// Lagrange–Euler candidate is not derived where another route exists
    /// (default [`Budget::LAGRANGE_EULER_TERMS`]).
    pub lagrange_euler_terms: f64,
}

impl Budget {
    /// The default of [`Budget::lagrange_euler_terms`]. Estimates of mass matrix
    /// plus gravity (`sdem_dynamics::estimate_terms`): PUMA 560 1,097, the
    /// quadruped 9,826, the 7-joint arm (exact right angles) 12,238 — all kept;
    /// public arms with rounded angles: xArm7 73,566, Kinova 17,331, Z1 15,226,
    /// SO-101 12,706 — their polynomial route took 6–180 s to optimise and lost
    /// to the recursions on every function.
    pub const LAGRANGE_EULER_TERMS: f64 = 12_500.0;
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_terms: None,
            lagrange_euler_coordinates: 30,
            lagrange_euler_terms: Budget::LAGRANGE_EULER_TERMS,
        }
    }
}

impl Budget {
    /// Whether the Lagrange–Euler polynomials of `robot` are expected to fit this
    /// budget, decided before anything is expanded: no more coordinates than
    /// `lagrange_euler_coordinates`, and an estimate within `lagrange_euler_terms`
    /// (a robot the estimator cannot read is taken as over budget).
    pub fn lagrange_euler_fits(&self, robot: &sdem_dynamics::Robot) -> bool {
        robot.dof() <= self.lagrange_euler_coordinates
            && sdem_dynamics::estimate_terms(robot)
                .is_ok_and(|e| e.mass_matrix + e.gravity <= self.lagrange_euler_terms)
    }
}

/// Called with the deriver's progress ([`sdem_dynamics::Progress`]).
pub type ProgressFn = Arc<dyn Fn(&sdem_dynamics::Progress) + Send + Sync>;

/// Everything [`crate::api::generate`] needs besides the robot.
#[derive(Clone, Default)]
pub struct Options {
    /// The functions, by name (`inverse_dynamics` or `inverse-dynamics`, `fk`,
    /// `fk_FRAME`, …; see [`crate::api::catalogue`]); empty: the default selection.
    pub functions: Vec<String>,
    /// The optimisation level.
    pub level: OptLevel,
    /// The derivation route of the dynamics functions.
    pub method: Method,
    /// Whether joint friction enters the dynamics (`--friction`). Off (the
    /// default), every dynamics function is the rigid-body one (as Pinocchio's
    /// `rnea`/`aba`/`crba`); the function `friction(qd)` is generated either way.
    pub friction: bool,
    /// Where the inertial parameters live.
    pub parameters: Parameters,
    /// The robot's base parameters (numeric, from sdem-num): with them the
    /// function `base_regressor` exists and [`Parameters::RuntimeBase`] is possible.
    pub base: Option<BaseMap>,
    /// The precision of the generated code (`f32` re-orders sums, see
    /// [`crate::passes::sum_order`]).
    pub precision: Precision,
    /// The size budget of the Lagrange–Euler polynomials.
    pub budget: Budget,
    /// Run the IR verifier after every pass.
    pub verify_each: bool,
    /// Told about the derivation's progress.
    pub progress: Option<ProgressFn>,
}

impl std::fmt::Debug for Options {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Options")
            .field("functions", &self.functions)
            .field("level", &self.level)
            .field("method", &self.method)
            .field("friction", &self.friction)
            .field("parameters", &self.parameters)
            .field("base", &self.base.is_some())
            .field("precision", &self.precision)
            .field("budget", &self.budget)
            .field("verify_each", &self.verify_each)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl Options {
    /// The defaults with these functions.
    pub fn functions<S: Into<String>>(names: impl IntoIterator<Item = S>) -> Options {
        Options {
            functions: names.into_iter().map(Into::into).collect(),
            ..Options::default()
        }
    }
}

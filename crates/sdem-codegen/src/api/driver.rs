//! The one driver: [`generate`] turns a robot and [`Options`] into optimised
//! programs. Every caller (the [`crate::Builder`], `sdem build`, `eval`,
//! `verify`, `simulate`, `view`, the in-process compiled model) makes its
//! programs here, so two callers given the same options get the same IR.
//!
//! ```text
//! select      names → kinds, checked against the robot's catalogue (nothing derived yet)
//! plan        which polynomials the deriver must expand (routes and budget decide)
//! derive      sdem-dynamics, with the progress callback
//! outputs     RobotOutputs: friction, base map, parameters, all from Options
//! compile     every kind by its routes; one keep_cheapest records each choice
//! f32         sum-order, when the precision is f32
//! ```

use std::time::{Duration, Instant};

use sdem_dynamics::{DeriveError, DeriveOptions, DeriveReport, FrameSelection, Model, Robot};

use super::catalogue::{Catalogue, Kind};
use super::options::{Method, Options, Parameters};
use super::routes;
use crate::backend::{Precision, Unit};
use crate::passes::{sum_order, Pipeline, Report};
use crate::robot::RobotOutputs;
use crate::{Error, Result};

/// What [`generate`] did besides the programs.
#[derive(Clone, Debug, Default)]
pub struct Generated {
    /// One report per function, in the unit's order (passes, route choices, sizes).
    pub functions: Vec<Report>,
    /// The kind of each function, in the unit's order.
    pub kinds: Vec<Kind>,
    /// The frames the kinds' frame indices refer to.
    pub frames: Vec<String>,
    /// For the base regressor's columns, the regressor's columns they are.
    pub base_columns: Option<Vec<usize>>,
    /// Things the user should know (functions left out of the default selection).
    pub notes: Vec<String>,
    /// The deriver's statistics (`None` when nothing was derived symbolically).
    pub derivation: Option<DeriveReport>,
    /// Wall time of the derivation.
    pub derive_time: Duration,
    /// Wall time of lowering and optimising.
    pub optimise_time: Duration,
}

impl Generated {
    /// The description of `kinds` compiled from `outputs` (no reports, notes or
    /// times yet): what [`generate`] fills in, for callers that compile
    /// [`RobotOutputs`] themselves.
    pub fn of(outputs: &RobotOutputs, kinds: Vec<Kind>) -> Generated {
        Generated {
            kinds,
            frames: outputs.frames.iter().map(|f| f.name.clone()).collect(),
            base_columns: outputs.base.as_ref().map(|b| b.columns.clone()),
            ..Generated::default()
        }
    }
}

/// The kinds `options` selects for `robot`, checked before anything is derived;
/// also the notes on functions left out of the default selection.
pub fn select(robot: &Robot, options: &Options) -> Result<(Catalogue, Vec<Kind>, Vec<String>)> {
    let constant = options.parameters == Parameters::Constant;
    let catalogue = Catalogue::of_robot(robot, options.base.is_some(), constant);
    let inverts_mass =
        |k: &Kind| matches!(k, Kind::ForwardDynamics | Kind::ForwardDynamicsDerivatives);
    if !options.functions.is_empty() {
        let kinds = catalogue.select(&options.functions)?;
        catalogue.check_names(&kinds)?;
        if robot.dof() == 0 {
            if let Some(k) = kinds.iter().find(|k| !matches!(k, Kind::Fk(_))) {
                return Err(Error::NoDegreesOfFreedom {
                    function: catalogue.function_name(k),
                });
            }
        }
        if let Some(k) = kinds.iter().find(|k| inverts_mass(k)) {
            let joints = massless_coordinates(robot);
            if !joints.is_empty() {
                return Err(Error::SingularMassMatrix {
                    function: catalogue.function_name(k),
                    joints,
                });
            }
        }
        return Ok((catalogue, kinds, Vec::new()));
    }
    let mut kinds = catalogue.kinds();
    let mut notes = Vec::new();
    if robot.dof() == 0 {
        // Without coordinates only the frames' poses (constants) have values.
        kinds.retain(|k| matches!(k, Kind::Fk(_)));
        notes.push(format!(
            "{}: no degrees of freedom: generating the frames' forward kinematics \
             (constant transforms; the functions still take q, of length 0) and no dynamics",
            robot.name
        ));
        catalogue.check_names(&kinds)?;
        return Ok((catalogue, kinds, notes));
    }
    if !options.budget.lagrange_euler_fits(robot) {
        let (kept, left): (Vec<Kind>, Vec<Kind>) = kinds
            .into_iter()
            .partition(|k| routes::has_recursive_route(k, robot));
        if !left.is_empty() {
            let names: Vec<String> = left.iter().map(|k| catalogue.function_name(k)).collect();
            notes.push(format!(
                "{}: {} coordinates, over the Lagrange-Euler budget (at most {} coordinates \
                 and {} estimated terms): leaving out {} (they have no other route; select \
                 them with --functions to try)",
                robot.name,
                robot.dof(),
                options.budget.lagrange_euler_coordinates,
                options.budget.lagrange_euler_terms,
                names.join(", ")
            ));
        }
        kinds = kept;
    }
    let massless = massless_coordinates(robot);
    if !massless.is_empty() {
        let (left, kept): (Vec<Kind>, Vec<Kind>) = kinds.into_iter().partition(inverts_mass);
        if !left.is_empty() {
            let names: Vec<String> = left.iter().map(|k| catalogue.function_name(k)).collect();
            notes.push(format!(
                "{}: the mass matrix is singular: joint{} {} move{} only massless links; \
                 leaving out {} (select it with --functions to see where it fails)",
                robot.name,
                if massless.len() == 1 { "" } else { "s" },
                massless.join(", "),
                if massless.len() == 1 { "s" } else { "" },
                names.join(", ")
            ));
        }
        kinds = kept;
    }
    catalogue.check_names(&kinds)?;
    Ok((catalogue, kinds, notes))
}

/// The coordinates of `robot` (by joint name, in order) whose row and column of
/// the mass matrix are zero: every joint they move (the coordinate's own and its
/// coupling followers) carries only bodies without mass or inertia.
pub fn massless_coordinates(robot: &Robot) -> Vec<String> {
    let mut heavy = vec![false; robot.joints.len()];
    for (b, body) in robot.bodies.iter().enumerate() {
        let i = &body.inertia;
        if i.mass != 0.0 || i.inertia_com.iter().any(|&x| x != 0.0) {
            for j in robot.path_to(b) {
                heavy[j] = true;
            }
        }
    }
    robot
        .independent_joints()
        .into_iter()
        .filter(|&j| {
            !heavy[j]
                && robot
                    .couplings
                    .iter()
                    .filter(|c| c.leader == j)
                    .all(|c| !heavy[c.follower])
        })
        .map(|j| format!("`{}`", robot.joints[j].name))
        .collect()
}

/// What the deriver must expand for `kinds` under `options`: frames only for the
/// kinematic functions, the regressor only when asked for (or needed by the
/// parameters or the base map), the Lagrange–Euler dynamics only where that
/// route is a candidate ([`routes::lagrange_euler_dynamics`]).
pub fn plan(robot: &Robot, kinds: &[Kind], options: &Options) -> DeriveOptions {
    let any = |p: &dyn Fn(&Kind) -> bool| kinds.iter().any(p);
    let le_fits = routes::lagrange_euler_dynamics(robot, options);
    let dynamics = any(&Kind::is_dynamics) && le_fits;
    // The regressor and the potential energy have recursive lowerings: their
    // polynomials are derived only where the Lagrange–Euler route is in play.
    let polynomial = |kind: Kind| {
        any(&|k| *k == kind) && (le_fits || !routes::has_recursive_route(&kind, robot))
    };
    // Where the Lagrange–Euler route is out, the chain of frame products makes
    // the kinematics (runtime parameters drop the tree: they keep the polynomials).
    let chain = !le_fits && options.parameters == Parameters::Constant;
    let frames = any(&|k| k.frame().is_some() && !(chain && routes::has_recursive_route(k, robot)));
    DeriveOptions {
        mass_matrix: dynamics,
        coriolis: dynamics,
        gravity: dynamics || polynomial(Kind::PotentialEnergy),
        frames: if frames {
            FrameSelection::All
        } else {
            FrameSelection::Named(Vec::new())
        },
        jacobians: frames && any(&|k| matches!(k, Kind::Jacobian(_) | Kind::JacobianDot(_))),
        regressor: polynomial(Kind::Regressor) || needs_regressor_polynomials(kinds, options),
        loops: any(&|k| matches!(k, Kind::LoopResidual | Kind::LoopJacobian | Kind::LoopGamma)),
        max_terms: options.budget.max_terms,
        ..DeriveOptions::none()
    }
}

/// Whether the regressor's polynomials are needed whatever the route: by the base
/// regressor, a base map or runtime parameters (the recursive regressor serves
/// the `regressor` function alone).
fn needs_regressor_polynomials(kinds: &[Kind], options: &Options) -> bool {
    kinds.contains(&Kind::BaseRegressor)
        || options.parameters != Parameters::Constant
        || options.base.is_some()
}

/// Derives `plan`, reporting progress where `options` asks.
fn derive(
    robot: &Robot,
    plan: &DeriveOptions,
    options: &Options,
) -> std::result::Result<Model, DeriveError> {
    match &options.progress {
        Some(tell) => Model::derive_with_progress(robot, plan, &mut |p| tell(p)),
        None => Model::derive(robot, plan),
    }
}

/// Whether a derivation stopped by `--max-terms` is retried without the
/// Lagrange–Euler dynamics: under [`Method::Auto`], where the recursions apply.
fn falls_back(robot: &Robot, options: &Options) -> bool {
    options.method == Method::Auto
        && options.parameters == Parameters::Constant
        && RobotOutputs::recursion_applies(robot)
}

/// The deriver's error, a stop at `--max-terms` made the budget error with what to do.
fn over_budget(robot: &Robot, e: DeriveError) -> Error {
    match e {
        DeriveError::TermLimit {
            group,
            entry,
            terms,
            limit,
        } => Error::Budget {
            function: format!("the {} entry {entry}", group.name()),
            terms,
            limit,
            hint: if RobotOutputs::recursion_applies(robot) {
                "try --method ne (or auto), or raise --max-terms".into()
            } else {
                "raise --max-terms (with couplings no recursion makes the dynamics)".into()
            },
        },
        other => Error::Derive(other),
    }
}

/// The symbolic outputs of `model` (derived from `robot`) configured by `options`.
pub fn outputs(robot: &Robot, model: &Model, options: &Options) -> Result<RobotOutputs> {
    let mut outputs = RobotOutputs::from_model(model)?
        .with_robot(robot)
        .with_friction_switch(robot, options.friction)?
        .with_method(options.method)
        .with_max_terms(options.budget.max_terms);
    if let Some(map) = &options.base {
        outputs = outputs.with_base_parameters(map)?;
    }
    match options.parameters {
        Parameters::Constant => Ok(outputs),
        Parameters::Runtime => outputs.with_runtime_parameters(),
        Parameters::RuntimeBase => outputs.with_runtime_base_parameters(),
    }
}

/// The optimised programs of the functions `options` selects for `robot`, and
/// what was done to make them.
///
/// Names are checked against the robot before anything is derived; the
/// deriver expands only what the selected functions' candidate routes need;
/// each function's candidates are compared and the cheapest kept, every choice
/// recorded in its report.
pub fn generate(robot: &Robot, options: &Options) -> Result<(Unit, Generated)> {
    if options.parameters == Parameters::RuntimeBase && options.base.is_none() {
        return Err(Error::NeedsBaseMap);
    }
    let (catalogue, kinds, mut notes) = select(robot, options)?;
    let t = Instant::now();
    let floating_only = !kinds.is_empty()
        && kinds.iter().all(|k| matches!(k, Kind::Floating(_)))
        && options.base.is_none();
    let (outputs, derivation) = if floating_only {
        (RobotOutputs::floating_only(robot)?, None)
    } else {
        let mut plan = plan(robot, &kinds, options);
        let model = match derive(robot, &plan, options) {
            Err(e @ DeriveError::TermLimit { .. }) if falls_back(robot, options) => {
                notes.push(format!(
                    "{e}: the Lagrange-Euler dynamics are left out, the recursions make them"
                ));
                plan.mass_matrix = false;
                plan.coriolis = false;
                plan.gravity = false;
                plan.inverse_dynamics = false;
                plan.regressor = needs_regressor_polynomials(&kinds, options);
                derive(robot, &plan, options)
            }
            other => other,
        }
        .map_err(|e| over_budget(robot, e))?;
        let report = model.report.clone();
        (outputs(robot, &model, options)?, Some(report))
    };
    let derive_time = t.elapsed();
    let t = Instant::now();
    // The outputs list the robot's frames in its order, as the catalogue did.
    let available = outputs.catalogue().all();
    if let Some(k) = kinds.iter().find(|k| !available.contains(k)) {
        return Err(Error::NotDerived {
            function: catalogue.function_name(k),
            what: "its polynomials".into(),
        });
    }
    let pipeline = Pipeline {
        level: options.level,
        verify_each: options.verify_each,
    };
    let (mut unit, mut reports) = outputs.compile(&kinds, &pipeline)?;
    if options.precision == Precision::F32 {
        let ranges = sum_order::Ranges::for_robot(robot, &unit.joints);
        sum_order::apply(&mut unit, &mut reports, &ranges, &pipeline);
    }
    Ok((
        unit,
        Generated {
            functions: reports,
            notes,
            derivation,
            derive_time,
            optimise_time: t.elapsed(),
            ..Generated::of(&outputs, kinds)
        },
    ))
}

//! The routes: for each kind, its candidate lowerings, and one
//! [`keep_cheapest`] that chooses among them.
//!
//! A [`Candidate`] is a way of making one function (the Lagrange–Euler
//! polynomials, a recursion over the tree, the articulated-body algorithm, a
//! derivative taken on the DAG …), made only when asked for. [`candidates`]
//! lists them per kind, in the order they are compared; [`tiers`] says, from
//! the [`Method`] and the optimisation level, which routes may be used and which
//! ones are fallbacks; [`choose`] makes the candidates of the first tier that has
//! any and keeps the cheapest, recording every comparison as a pass of the
//! kept report (its [`PassInfo`] is the candidate's row of the pass table,
//! [`super::table::TABLE`]).
//!
//! To add a lowering of a kind: push a [`Candidate`] with its route and table
//! entry in [`candidates`] (and its entry into `table::TABLE`); if it makes
//! the kind without the Lagrange–Euler polynomials, say so in
//! [`has_recursive_route`], so the driver neither derives them nor drops the
//! kind from the default selection of a robot over the budget.

use sdem_dynamics::Robot;

use super::catalogue::Kind;
use super::compose::{
    derivatives_recursive, forward_dynamics_recursive, jacobian_dot_on_the_dag, lagrange_euler,
    with_friction,
};
use super::options::{Method, Options, Parameters};
use crate::backend::UnitFunction;
use crate::ir::Program;
use crate::lower::{coupled, kinematics};
use crate::passes::{keep_cheapest, Made, OptLevel, PassInfo, Pipeline, Report, Route};
use crate::rnea::Terms;
use crate::robot::RobotOutputs;
use crate::{Error, Result};

/// One way of making a function.
pub struct Candidate<'a> {
    /// The route its program comes from.
    pub route: Route,
    /// Its row of the pass table, recorded when it is compared.
    pub info: PassInfo,
    make: Box<dyn FnOnce() -> Result<Option<Made>> + 'a>,
}

impl<'a> Candidate<'a> {
    /// A candidate made by `make` (`Ok(None)`: it does not apply here).
    pub fn new(
        route: Route,
        info: PassInfo,
        make: impl FnOnce() -> Result<Option<Made>> + 'a,
    ) -> Self {
        Candidate {
            route,
            info,
            make: Box::new(make),
        }
    }
}

/// The pass-table row of the Lagrange–Euler candidate (the first compared, so
/// never recorded as a comparison itself).
pub const LAGRANGE_EULER: PassInfo = PassInfo {
    name: "lagrange-euler",
    purpose: "the deriver's Lagrange-Euler polynomials, lowered and optimised",
    level: OptLevel::O0,
};

/// Whether `kind` can be made for `robot` without the Lagrange–Euler
/// polynomials (by a recursion, or from nothing but the symbols).
pub fn has_recursive_route(kind: &Kind, robot: &Robot) -> bool {
    match kind {
        Kind::Floating(_) | Kind::Friction => true,
        Kind::Fk(_) | Kind::Jacobian(_) | Kind::JacobianDot(_) | Kind::PotentialEnergy => {
            RobotOutputs::recursion_applies(robot)
        }
        // The recursive regressor is written for trees without couplings.
        Kind::Regressor => robot.couplings.is_empty(),
        k => k.is_dynamics() && RobotOutputs::recursion_applies(robot),
    }
}

/// Whether the driver derives the Lagrange–Euler polynomials of M, c and g for
/// the dynamics functions: where no recursion applies (couplings), with
/// [`Method::LagrangeEuler`], and with [`Method::Auto`] where the budget says
/// they fit ([`super::options::Budget::lagrange_euler_fits`]). Runtime parameters
/// rebuild the dynamics from the regressor instead.
pub fn lagrange_euler_dynamics(robot: &Robot, options: &Options) -> bool {
    if options.parameters != Parameters::Constant {
        return false;
    }
    if !RobotOutputs::recursion_applies(robot) {
        return true;
    }
    match options.method {
        Method::LagrangeEuler => true,
        Method::Recursive | Method::Articulated => false,
        Method::Auto => options.budget.lagrange_euler_fits(robot),
    }
}

/// The routes that may make `kind`, most preferred tier first: the first tier
/// with a candidate that applies is used, the cheapest of its candidates kept.
pub fn tiers(method: Method, level: OptLevel, kind: &Kind) -> Vec<Vec<Route>> {
    use Route::{Articulated, LagrangeEuler, Recursive};
    match method {
        Method::LagrangeEuler => vec![vec![LagrangeEuler]],
        Method::Articulated if *kind == Kind::ForwardDynamics => {
            vec![vec![Articulated], vec![Recursive], vec![LagrangeEuler]]
        }
        Method::Recursive | Method::Articulated => vec![vec![Recursive], vec![LagrangeEuler]],
        Method::Auto if level >= OptLevel::O2 => {
            vec![vec![LagrangeEuler, Recursive, Articulated]]
        }
        Method::Auto => vec![vec![LagrangeEuler], vec![Recursive]],
    }
}

/// The candidates of `kind`, in the order they are compared.
pub fn candidates<'a>(
    outputs: &'a RobotOutputs,
    kind: &'a Kind,
    pipeline: &'a Pipeline,
) -> Vec<Candidate<'a>> {
    let le = lagrange_euler_candidate(outputs, kind, pipeline);
    let tree = outputs.tree.as_ref();
    let recursive = |info: PassInfo, make: fn(&Robot) -> Option<Program>| {
        Candidate::new(Route::Recursive, info, move || {
            optimised(pipeline, tree.and_then(|t| coupled::lower(t, make)))
        })
    };
    match kind {
        Kind::InverseDynamics => vec![
            le,
            Candidate::new(Route::Recursive, crate::rnea::INFO, move || {
                let tau = tree.and_then(|t| {
                    coupled::lower(t, |t| crate::rnea::recursion(t, Terms::InverseDynamics))
                });
                optimised(
                    pipeline,
                    tau.map(|p| with_friction(outputs, p)).transpose()?,
                )
            }),
        ],
        Kind::Coriolis => vec![
            le,
            recursive(crate::rnea::INFO, |t| {
                crate::rnea::recursion(t, Terms::Coriolis)
            }),
        ],
        Kind::Gravity => vec![
            le,
            recursive(crate::rnea::INFO, |t| {
                crate::rnea::recursion(t, Terms::Gravity)
            }),
        ],
        Kind::MassMatrix => vec![le, recursive(crate::crba::INFO, crate::crba::mass_matrix)],
        Kind::ForwardDynamics => vec![
            le,
            Candidate::new(Route::Recursive, crate::rnea::INFO, move || {
                optimised(pipeline, forward_dynamics_recursive(outputs, pipeline)?)
            }),
            Candidate::new(Route::Articulated, crate::aba::INFO, move || {
                let friction = outputs.dynamics_friction();
                optimised(
                    pipeline,
                    tree.and_then(|t| crate::aba::forward_dynamics(t, friction)),
                )
            }),
        ],
        Kind::InverseDynamicsDerivatives => vec![
            le,
            Candidate::new(Route::Recursive, crate::tangent::INFO, move || {
                derivatives_recursive(outputs, pipeline)
            }),
        ],
        Kind::JacobianDot(frame) => vec![
            le,
            Candidate::new(Route::LagrangeEuler, crate::tangent::JDOT_INFO, move || {
                if outputs.frames[*frame].jacobian.is_none() {
                    return Ok(None);
                }
                jacobian_dot_on_the_dag(outputs, *frame, pipeline)
            }),
            Candidate::new(Route::Recursive, kinematics::INFO, move || {
                let name = outputs.function_name(kind);
                let frame = &outputs.frames[*frame].name;
                let jdot = tree.and_then(|t| kinematics::jacobian_dot(t, frame, &name));
                optimised(pipeline, jdot.transpose()?)
            }),
        ],
        Kind::Fk(frame) | Kind::Jacobian(frame) => vec![
            le,
            Candidate::new(Route::Recursive, kinematics::INFO, move || {
                let name = outputs.function_name(kind);
                let frame = &outputs.frames[*frame].name;
                let make = if matches!(kind, Kind::Fk(_)) {
                    kinematics::fk
                } else {
                    kinematics::jacobian
                };
                optimised(
                    pipeline,
                    tree.and_then(|t| coupled::lower(t, |t| make(t, frame, &name))),
                )
            }),
        ],
        Kind::PotentialEnergy => vec![
            le,
            recursive(
                crate::lower::potential::INFO,
                crate::lower::potential::potential_energy,
            ),
        ],
        Kind::Regressor => vec![
            le,
            Candidate::new(Route::Recursive, crate::lower::regressor::INFO, move || {
                let friction = outputs.dynamics_friction();
                optimised(
                    pipeline,
                    tree.and_then(|t| crate::lower::regressor::regressor(t, friction)),
                )
            }),
        ],
        _ => vec![le],
    }
}

/// The Lagrange–Euler candidate of `kind`: its derived polynomials lowered, where
/// they were derived.
fn lagrange_euler_candidate<'a>(
    outputs: &'a RobotOutputs,
    kind: &'a Kind,
    pipeline: &'a Pipeline,
) -> Candidate<'a> {
    Candidate::new(Route::LagrangeEuler, LAGRANGE_EULER, move || {
        let underived = match kind {
            Kind::Regressor => outputs.regressor.is_none(),
            Kind::PotentialEnergy => outputs.potential_energy.is_none(),
            Kind::Fk(f) => outputs.frames[*f].transform.is_empty(),
            Kind::Jacobian(f) | Kind::JacobianDot(f) => outputs.frames[*f].jacobian.is_none(),
            k => k.is_dynamics() && !outputs.has_lagrange_euler_dynamics(),
        };
        if underived {
            return Ok(None);
        }
        let (f, _) = outputs.function(kind)?;
        lagrange_euler(outputs, &f, pipeline).map(Some)
    })
}

/// `program` optimised by `pipeline`, where the route made one.
fn optimised(pipeline: &Pipeline, program: Option<Program>) -> Result<Option<(Program, Report)>> {
    program.map(|p| pipeline.run_program(p)).transpose()
}

/// How many times the other routes' operation count (mul + add) the
/// Lagrange–Euler polynomials of a function may have in terms before that
/// candidate is not lowered at all. The optimiser compresses the polynomials
/// (Horner factoring, shared subexpressions), but by less than this: where the
/// polynomials win (the PUMA 560's gravity, frames and Jacobians) they have
/// fewer terms than the recursion has operations; where they are larger than
/// this they lost on every robot measured, after seconds of optimising
/// (`docs/op-counts.md`).
pub const LAGRANGE_EULER_RATIO: usize = 4;

/// The number of polynomial terms of `kind`'s Lagrange–Euler form (the
/// Jacobian's, twice, for its time derivative); `None` where not derived.
fn lagrange_euler_terms(outputs: &RobotOutputs, kind: &Kind) -> Option<usize> {
    let (of, factor) = match kind {
        Kind::JacobianDot(f) => (Kind::Jacobian(*f), 2),
        k => (k.clone(), 1),
    };
    let (f, _) = outputs.function(&of).ok()?;
    let terms: usize = f
        .outputs
        .iter()
        .flat_map(|o| &o.polys)
        .map(|p| p.len())
        .sum();
    Some(terms * factor)
}

/// `kind` by its routes under `outputs.method` at `pipeline`'s level: the
/// candidates of the first tier ([`tiers`]) that has any, the cheapest kept.
/// Within a tier the other routes are made first; a Lagrange–Euler candidate
/// whose polynomials have more than [`LAGRANGE_EULER_RATIO`] times their
/// operations in terms is then not lowered. A Lagrange–Euler candidate over the
/// budget is skipped when another of its tier applies (and its error returned
/// when none does).
pub fn choose(outputs: &RobotOutputs, kind: &Kind, pipeline: &Pipeline) -> Result<Made> {
    let mut all: Vec<Option<Candidate>> = candidates(outputs, kind, pipeline)
        .into_iter()
        .map(Some)
        .collect();
    let mut budget_error = None;
    for tier in tiers(outputs.method, pipeline.level, kind) {
        let polynomial =
            |c: &Option<Candidate>| c.as_ref().is_some_and(|c| c.route == Route::LagrangeEuler);
        let order: Vec<usize> = (0..all.len())
            .filter(|&i| !polynomial(&all[i]))
            .chain((0..all.len()).filter(|&i| polynomial(&all[i])))
            .collect();
        let mut made: Vec<(usize, Made, PassInfo, Route)> = Vec::new();
        let mut cheapest: Option<usize> = None;
        for i in order {
            if !all[i].as_ref().is_some_and(|c| tier.contains(&c.route)) {
                continue;
            }
            let Some(c) = all[i].take() else { continue };
            if c.route == Route::LagrangeEuler {
                let bound = cheapest.map(|ops| ops.saturating_mul(LAGRANGE_EULER_RATIO));
                if let (Some(bound), Some(terms)) = (bound, lagrange_euler_terms(outputs, kind)) {
                    if terms > bound {
                        continue;
                    }
                }
            }
            match (c.make)() {
                Ok(Some((p, r))) => {
                    let ops = p.op_counts();
                    let ops = ops.mul + ops.add;
                    cheapest = Some(cheapest.map_or(ops, |c| c.min(ops)));
                    made.push((i, (p, r), c.info, c.route));
                }
                Ok(None) => {}
                Err(e @ Error::Budget { .. }) => budget_error = Some(e),
                Err(e) => return Err(e),
            }
        }
        if made.is_empty() {
            continue;
        }
        // Compared in the candidates' order, as listed.
        made.sort_by_key(|(i, ..)| *i);
        let mut made = made.into_iter();
        let (_, mut first, _, route) = made.next().expect("not empty");
        first.1.route = route;
        let rest = made
            .map(|(_, m, info, route)| (m, info, Some(route)))
            .collect();
        return Ok(keep_cheapest(first, rest));
    }
    Err(budget_error.unwrap_or_else(|| Error::NoRoute {
        function: outputs.function_name(kind),
    }))
}

/// A floating-base function, by the recursions ([`crate::floating`]).
pub fn floating(outputs: &RobotOutputs, name: &str, pipeline: &Pipeline) -> Result<Made> {
    let tree = outputs
        .tree
        .as_ref()
        .ok_or_else(|| Error::NeedsFloatingBase {
            name: name.to_string(),
        })?;
    let program = crate::floating::program(tree, name)?;
    let (program, mut report) = pipeline.run_program(program)?;
    report.route = Route::Recursive;
    Ok((program, report))
}

/// `forward_dynamics_derivatives` from the compiled `mass_matrix` and
/// `inverse_dynamics_derivatives` (each by its routes), see
/// [`crate::derivatives::forward_dynamics_derivatives`]; the route reported is
/// that of the inverse-dynamics derivatives. `mass` and `inverse` are those
/// functions when compiled already.
pub fn forward_dynamics_derivatives(
    outputs: &RobotOutputs,
    mass: Option<(&UnitFunction, &Report)>,
    inverse: Option<(&UnitFunction, &Report)>,
    pipeline: &Pipeline,
) -> Result<Made> {
    let compiled = |done: Option<(&UnitFunction, &Report)>, kind: Kind| match done {
        Some((f, r)) => Ok((f.program.clone(), r.route)),
        None => choose(outputs, &kind, pipeline).map(|(p, r)| (p, r.route)),
    };
    let (m, _) = compiled(mass, Kind::MassMatrix)?;
    let (inv, route) = compiled(inverse, Kind::InverseDynamicsDerivatives)?;
    let p = crate::derivatives::forward_dynamics_derivatives(&m, &inv)?;
    let (p, mut report) = pipeline.run_program(p)?;
    report.route = route;
    Ok((p, report))
}

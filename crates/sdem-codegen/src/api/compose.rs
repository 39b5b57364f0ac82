//! The lowerings composed of others: the Lagrange–Euler lowering within the
//! budget, forward dynamics from the recursive bias and the cheaper mass
//! matrix, the derivatives of the Newton–Euler program (forward or reverse
//! mode), `jacobian_dot` on the DAG, and the friction added to a recursive
//! program. The candidates of [`super::routes`] call them.

use sdem_poly::Poly;

use super::catalogue::Kind;
use super::options::Method;
use crate::function::{Function, Solve};
use crate::ir::{InputArray, OutputArray, Program};
use crate::lower::coupled;
use crate::passes::{keep_cheapest, Made, OptLevel, Pipeline};
use crate::rnea::Terms;
use crate::robot::RobotOutputs;
use crate::{Error, Result};

/// The number of terms of `f`'s polynomials, if over the budget.
fn over_budget(outputs: &RobotOutputs, f: &Function) -> Option<usize> {
    let limit = outputs.max_terms?;
    let terms: usize = f.outputs.iter().flat_map(|o| &o.polys).map(Poly::len).sum();
    (terms > limit).then_some(terms)
}

/// The function through the Lagrange–Euler polynomials, within the budget.
pub fn lagrange_euler(outputs: &RobotOutputs, f: &Function, pipeline: &Pipeline) -> Result<Made> {
    if let (Some(terms), Some(limit)) = (over_budget(outputs, f), outputs.max_terms) {
        let recursive = outputs.tree.is_some()
            && matches!(
                f.name.as_str(),
                "inverse_dynamics" | "mass_matrix" | "coriolis" | "gravity" | "forward_dynamics"
            );
        let hint = if recursive && outputs.method == Method::LagrangeEuler {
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
    pipeline.run(&f.to_sop(&outputs.vars)?)
}

/// `program` with the joint friction that enters the dynamics, if any, added to
/// its output `tau` (so that the tangents of the derivative route see it too).
pub(super) fn with_friction(outputs: &RobotOutputs, program: Program) -> Result<Program> {
    let friction = outputs.dynamics_friction();
    if friction.is_empty() {
        return Ok(program);
    }
    let qd = program
        .inputs
        .iter()
        .position(|i| i.name == "qd")
        .ok_or_else(|| Error::NoInput {
            program: program.name.clone(),
            input: "qd".into(),
        })?;
    let mut b = crate::ir::Builder::new(program.name.clone(), program.inputs.clone());
    let arrays: Vec<usize> = (0..program.inputs.len()).collect();
    let values = b.import(&program, &arrays);
    for (o, mut v) in program.outputs.iter().zip(values) {
        if o.name == "tau" {
            crate::friction::add_to(&mut b, friction, qd, &mut v);
        }
        b.output(OutputArray {
            name: o.name.clone(),
            shape: o.shape.clone(),
            values: v,
            symmetric: o.symmetric,
        });
    }
    Ok(b.finish())
}

/// Forward dynamics with the bias `c + g` by the recursion and the cheaper `M`
/// (composite rigid body or Lagrange–Euler; the former alone with
/// [`Method::Recursive`]), solved as usual; `None` without a tree.
pub(super) fn forward_dynamics_recursive(
    outputs: &RobotOutputs,
    pipeline: &Pipeline,
) -> Result<Option<Program>> {
    let Some(tree) = outputs.tree.as_ref() else {
        return Ok(None);
    };
    let (Some(bias), Some(crba)) = (
        coupled::lower(tree, |t| crate::rnea::recursion(t, Terms::Bias)),
        coupled::lower(tree, crate::crba::mass_matrix),
    ) else {
        return Ok(None);
    };
    let crba = pipeline.run_program(crba)?;
    let lagrange_euler_mass = outputs.has_lagrange_euler_dynamics()
        && !matches!(outputs.method, Method::Recursive | Method::Articulated);
    let m = if lagrange_euler_mass {
        let (f, _) = outputs.function(&Kind::MassMatrix)?;
        match over_budget(outputs, &f) {
            Some(_) => crba.0,
            None => {
                let le = lagrange_euler(outputs, &f, pipeline)?;
                keep_cheapest(le, vec![(crba, crate::crba::INFO, None)]).0
            }
        }
    } else {
        crba.0
    };
    let n = outputs.dof();
    let inputs = ["q", "qd", "tau"]
        .iter()
        .map(|name| InputArray {
            name: (*name).into(),
            len: n,
        })
        .collect();
    let mut b = crate::ir::Builder::new("forward_dynamics", inputs);
    let mut mv = b.import(&m, &[0]);
    let mut bv = b.import(&bias, &[0, 1]);
    crate::friction::add_to(&mut b, outputs.dynamics_friction(), 1, &mut bv[0]);
    let arrays = vec![
        OutputArray {
            name: "M".into(),
            shape: vec![n, n],
            values: mv.remove(0),
            symmetric: true,
        },
        OutputArray {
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
    for o in crate::lower::solve::lower_solve(&mut b, arrays, &solve)? {
        b.output(o);
    }
    Ok(Some(b.finish()))
}

/// `inverse_dynamics_derivatives` from the Newton–Euler program (friction
/// included where it enters the dynamics): its Jacobians along `q` and `q̇` by
/// forward mode ([`crate::tangent`], one sweep per element of `q` and `q̇`) and
/// by reverse mode ([`crate::adjoint`], one sweep per joint), both optimised;
/// the cheaper is kept, the choice recorded as the pass `adjoint`. `None`
/// without a tree.
pub(super) fn derivatives_recursive(
    outputs: &RobotOutputs,
    pipeline: &Pipeline,
) -> Result<Option<Made>> {
    let Some(tau) = outputs
        .tree
        .as_ref()
        .and_then(|t| coupled::lower(t, |t| crate::rnea::recursion(t, Terms::InverseDynamics)))
    else {
        return Ok(None);
    };
    let tau = with_friction(outputs, tau)?;
    let name = outputs.function_name(&Kind::InverseDynamicsDerivatives);
    let wrt = [("q", "dtau_dq"), ("qd", "dtau_dqd")];
    let forward = pipeline.run_program(crate::tangent::jacobians(&tau, &name, "tau", &wrt)?)?;
    let reverse = pipeline.run_program(crate::adjoint::jacobians(&tau, &name, "tau", &wrt)?)?;
    Ok(Some(keep_cheapest(
        forward,
        vec![(reverse, crate::adjoint::INFO, None)],
    )))
}

/// `jacobian_dot_FRAME` as the time derivative of the optimised
/// `jacobian_FRAME` program (one tangent along `q̇` on its DAG,
/// [`crate::tangent::time_derivative`]); at `-O2` only.
pub(super) fn jacobian_dot_on_the_dag(
    outputs: &RobotOutputs,
    frame: usize,
    pipeline: &Pipeline,
) -> Result<Option<Made>> {
    if pipeline.level < OptLevel::O2 {
        return Ok(None);
    }
    let (f, _) = outputs.function(&Kind::Jacobian(frame))?;
    let (jacobian, jacobian_report) = lagrange_euler(outputs, &f, pipeline)?;
    let name = outputs.function_name(&Kind::JacobianDot(frame));
    let dag = crate::tangent::time_derivative(&jacobian, &name, "J", "Jdot")?;
    let (dag, mut report) = pipeline.run_program(dag)?;
    report.time += jacobian_report.time;
    Ok(Some((dag, report)))
}

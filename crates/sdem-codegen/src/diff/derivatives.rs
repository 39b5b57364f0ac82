//! Exact derivatives of the Lagrange–Euler polynomials in the ring: the
//! partial derivatives of τ for optimal control, and Jacobian time derivatives.
//!
//! The ring variables that stand for an input element are found through the
//! [`VarMap`]: `∂/∂q_k` is, by the chain rule, the sum over the trigonometric
//! pairs `cos/sin(a·q_k + b)` of `a · d/dθ` ([`Poly::diff_trig`]), plus the
//! derivative along a plain variable that is `q_k` itself (prismatic joints).
//!
//! [`forward_dynamics_derivatives`] composes the forward-dynamics derivatives
//! from the mass matrix and the inverse-dynamics derivatives, whichever route
//! (these polynomials, or [`crate::tangent`] on the Newton–Euler DAG) each took.

use std::collections::BTreeSet;

use sdem_poly::{Poly, Var};

use crate::function::{Source, VarMap};
use crate::ir::{Builder, Expr, Handle, InputArray, OutputArray, Program};
use crate::lower::solve::{Entry, Factorisation};
use crate::passes::fold::simplify;
use crate::{tangent, Error, Result};

/// `∂p/∂array[k]`, through every ring variable that stands for `array[k]`.
pub fn partial(vars: &VarMap, p: &Poly, array: &str, k: usize) -> Poly {
    let mut out = Poly::zero();
    let mut pairs = BTreeSet::new();
    for (v, source) in vars.iter() {
        match (v, source) {
            (
                Var::Cos(i) | Var::Sin(i),
                Source::Cos {
                    array: a,
                    index,
                    scale,
                    ..
                }
                | Source::Sin {
                    array: a,
                    index,
                    scale,
                    ..
                },
            ) if a == array && *index == k && pairs.insert(i) => {
                out.add_scaled(&p.diff_trig(i), *scale);
            }
            (Var::Plain(i), Source::Value { array: a, index }) if a == array && *index == k => {
                out.add_scaled(&p.diff_plain(i), 1.0);
            }
            _ => {}
        }
    }
    out
}

/// The Jacobian `∂f/∂array` of a vector of polynomials, `f.len() × n` row-major
/// (row i: output i, column k: `array[k]`).
pub fn jacobian(vars: &VarMap, f: &[Poly], array: &str, n: usize) -> Vec<Poly> {
    f.iter()
        .flat_map(|p| (0..n).map(move |k| partial(vars, p, array, k)))
        .collect()
}

/// The time derivative `Σ_k ∂p/∂q_k · q̇_k` of a polynomial in q, where `qd[k]`
/// is the ring variable standing for `q̇_k`.
pub fn time_derivative(vars: &VarMap, p: &Poly, qd: &[Var]) -> Poly {
    let mut out = Poly::zero();
    for (k, v) in qd.iter().enumerate() {
        let d = partial(vars, p, "q", k);
        if !d.is_zero() {
            out.add_product(&d, &Poly::var(*v));
        }
    }
    out
}

/// `forward_dynamics_derivatives(q, qd, tau [, pi]) → (qdd, dqdd_dq, dqdd_dqd, dqdd_dtau)`
/// from the optimised `mass_matrix` (output `M`) and `inverse_dynamics_derivatives`
/// (outputs `tau`, `dtau_dq`, `dtau_dqd`) programs of the same robot, whichever
/// route each took.
///
/// `q̈ = M⁻¹ (τ − τ_id(q, q̇, 0))` by the unrolled factorisation of `M`
/// ([`Factorisation`]); differentiating `τ_id(q, q̇, q̈(q, q̇, τ)) = τ` gives
/// `∂q̈/∂x = −M⁻¹ ∂τ_id/∂x` for x = q, q̇, with `∂τ_id/∂x` taken at the computed
/// q̈, and `∂q̈/∂τ = M⁻¹`: every column is one more solve with the same
/// factorisation. Matrices are n×n row-major, row i = q̈_i, column k = the
/// variable's element k. Inputs after `q, qd, tau` are the inverse-dynamics
/// program's other inputs (the runtime parameters `pi`), in its order.
pub fn forward_dynamics_derivatives(mass_matrix: &Program, inverse: &Program) -> Result<Program> {
    let n = inverse
        .inputs
        .iter()
        .find(|i| i.name == "q")
        .ok_or_else(|| Error::NoInput {
            program: inverse.name.clone(),
            input: "q".into(),
        })?
        .len;
    let mut inputs: Vec<InputArray> = ["q", "qd", "tau"]
        .iter()
        .map(|name| InputArray {
            name: (*name).into(),
            len: n,
        })
        .collect();
    inputs.extend(
        inverse
            .inputs
            .iter()
            .filter(|i| !["q", "qd", "qdd"].contains(&i.name.as_str()))
            .cloned(),
    );
    let position = |name: &str| inputs.iter().position(|i| i.name == name);
    let mut b = Builder::new("forward_dynamics_derivatives", inputs.clone());
    let feed = |p: &Program, qdd: &[Handle<Expr>]| {
        let names: Vec<(Option<usize>, bool)> = p
            .inputs
            .iter()
            .map(|i| (position(&i.name), i.name == "qdd"))
            .collect();
        let qdd = qdd.to_vec();
        move |b: &mut Builder, a: u32, i: u32| match names[a as usize] {
            (_, true) => qdd[i as usize],
            (Some(k), false) => b.input(k, i as usize),
            (None, false) => unreachable!("checked before copying"),
        }
    };
    for p in [mass_matrix, inverse] {
        if let Some(i) = p
            .inputs
            .iter()
            .find(|i| i.name != "qdd" && position(&i.name).is_none())
        {
            return Err(Error::UnexpectedInput {
                program: p.name.clone(),
                input: i.name.clone(),
            });
        }
    }
    let map = tangent::copy(&mut b, mass_matrix, feed(mass_matrix, &[]));
    let m = tangent::output_values(mass_matrix, &map, "M")?;
    if m.len() != n * n {
        return Err(square(&mass_matrix.name, "M", m.len(), n));
    }
    let zero = b.constant(0.0);
    let map = tangent::copy(&mut b, inverse, feed(inverse, &vec![zero; n]));
    let bias = tangent::output_values(inverse, &map, "tau")?;
    let tau = position("tau").expect("an input");
    let rhs = (0..n)
        .map(|i| {
            let t = b.input(tau, i);
            Some(simplify(&mut b, Expr::Sub(t, bias[i])))
        })
        .collect();
    let fact = Factorisation::new(&mut b, &m, n)?;
    let qdd: Vec<Handle<Expr>> = fact
        .solve(&mut b, rhs)
        .into_iter()
        .map(|x| x.unwrap_or(zero))
        .collect();
    let map = tangent::copy(&mut b, inverse, feed(inverse, &qdd));
    let mut outputs = vec![OutputArray {
        name: "qdd".into(),
        shape: vec![n],
        values: qdd,
        symmetric: false,
    }];
    let mut solve_columns =
        |b: &mut Builder, name: &str, column: &dyn Fn(&mut Builder, usize, usize) -> Entry| {
            let cols: Vec<Vec<Entry>> = (0..n)
                .map(|k| {
                    let rhs = (0..n).map(|i| column(b, i, k)).collect();
                    fact.solve(b, rhs)
                })
                .collect();
            outputs.push(OutputArray {
                name: name.into(),
                shape: vec![n, n],
                values: (0..n * n)
                    .map(|e| cols[e % n][e / n].unwrap_or(zero))
                    .collect(),
                symmetric: false,
            });
        };
    for (from, to) in [("dtau_dq", "dqdd_dq"), ("dtau_dqd", "dqdd_dqd")] {
        let d = tangent::output_values(inverse, &map, from)?;
        if d.len() != n * n {
            return Err(square(&inverse.name, from, d.len(), n));
        }
        solve_columns(&mut b, to, &|b, i, k| match b.constant_of(d[i * n + k]) {
            Some(0.0) => None,
            _ => Some(simplify(b, Expr::Neg(d[i * n + k]))),
        });
    }
    let one = b.constant(1.0);
    solve_columns(&mut b, "dqdd_dtau", &|_, i, k| (i == k).then_some(one));
    for o in outputs {
        b.output(o);
    }
    let p = crate::passes::dce::run(&b.finish());
    crate::ir::verify::verify(&p)?;
    Ok(p)
}

/// The error for a matrix output that is not n × n.
fn square(program: &str, output: &str, found: usize, n: usize) -> Error {
    Error::Size {
        what: format!("{program}'s {output}"),
        found,
        expected: format!("{n}×{n}"),
    }
}

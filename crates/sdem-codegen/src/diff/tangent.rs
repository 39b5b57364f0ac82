//! Forward-mode differentiation on the expression DAG.
//!
//! For one input element `x` (a *direction*), the tangent `ẋ_e = ∂e/∂x` of every
//! expression `e` follows from its operands' tangents, front to back through the
//! arena (operands precede users, so one pass suffices):
//!
//! ```text
//! const, other inputs   0                  the input x      1
//! −a                    −ȧ                 a ± b            ȧ ± ḃ
//! a · b                 ȧ·b + a·ḃ          a / b            (ȧ − (a/b)·ḃ) / b
//! cos a                 −sin a · ȧ         sin a            cos a · ȧ
//! sqrt a                ȧ / (2·sqrt a)
//! ```
//!
//! A zero tangent is *absent* and generates nothing, so a direction costs only
//! where `x` reaches (a joint velocity reaches the links beyond its joint and
//! the forces back to the root). Tangents are built in the same hash-consing
//! [`Builder`] as the function itself, through the `fold` rules
//! ([`crate::passes::fold::simplify`]): the function's values (`sin a`, `a/b`)
//! are the same nodes in the derivative, and what the directions have in common
//! is computed once, before CSE runs on the whole.
//!
//! [`jacobians`] applies this to a program's output for every element of some
//! input arrays (the recursive route of `inverse_dynamics_derivatives`:
//! [`crate::rnea`]'s τ differentiated along q and q̇, kept where it has fewer
//! operations than reverse mode, [`crate::adjoint`]); [`copy`] imports a
//! program with its inputs replaced by expressions of another.

use crate::ir::{Builder, Expr, Handle, OutputArray, Program};
use crate::passes::fold::simplify;
use crate::{Error, Result};

type H = Handle<Expr>;

/// The table entry of the recursive route of `inverse_dynamics_derivatives` in the
/// pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "tangent",
    purpose: "dtau/dq, dtau/dqd on the Newton-Euler DAG (forward or reverse mode), when cheaper",
    level: crate::passes::info::OptLevel::O2,
};

/// The table entry of `jacobian_dot_FRAME` as the time derivative of the optimised
/// Jacobian program ([`time_derivative`]) in the pass statistics.
pub const JDOT_INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "jdot-dag",
    purpose: "Jdot by one tangent along qd on the optimised Jacobian's DAG, when cheaper",
    level: crate::passes::info::OptLevel::O2,
};

/// Copies the live expressions of `program` into `b`, reading input element
/// `(array, index)` as `input(b, array, index)`, folding as it goes; returns the
/// new handle of every expression of `program` (`None` for dead ones).
pub fn copy(
    b: &mut Builder,
    program: &Program,
    mut input: impl FnMut(&mut Builder, u32, u32) -> H,
) -> Vec<Option<H>> {
    let live = program.live();
    let mut map: Vec<Option<H>> = vec![None; program.exprs.len()];
    for (h, e) in program.exprs.iter() {
        if !live[h.index()] {
            continue;
        }
        map[h.index()] = Some(match *e {
            Expr::Input { array, index } => input(b, array, index),
            other => {
                let mapped = other.map_operands(|op| map[op.index()].expect("operands are live"));
                simplify(b, mapped)
            }
        });
    }
    map
}

/// The values of `output` after [`copy`]: the new handle of each element.
pub fn output_values(program: &Program, map: &[Option<H>], output: &str) -> Result<Vec<H>> {
    let o = program.output(output).ok_or_else(|| Error::NoOutput {
        program: program.name.clone(),
        output: output.to_string(),
    })?;
    Ok(o.values
        .iter()
        .map(|v| map[v.index()].expect("outputs are live"))
        .collect())
}

/// The tangent of every expression of `program` along input element
/// `(array, index)`, built in `b` where `map` (from [`copy`]) holds the
/// expressions' values; `None` where the tangent is zero.
pub fn tangent(
    b: &mut Builder,
    program: &Program,
    map: &[Option<H>],
    array: u32,
    index: u32,
) -> Vec<Option<H>> {
    along(b, program, map, |b, a, i| {
        (a == array && i == index).then(|| b.constant(1.0))
    })
}

/// The tangent of every expression of `program` along the direction that gives
/// input element `(array, index)` the tangent `seed(b, array, index)` (`None`:
/// zero), built in `b` where `map` (from [`copy`]) holds the expressions' values.
/// With the seed `q̇` on `q`, this is the time derivative of a function of `q`.
pub fn along(
    b: &mut Builder,
    program: &Program,
    map: &[Option<H>],
    mut seed: impl FnMut(&mut Builder, u32, u32) -> Option<H>,
) -> Vec<Option<H>> {
    let mut t: Vec<Option<H>> = vec![None; program.exprs.len()];
    for (h, e) in program.exprs.iter() {
        let Some(value) = map[h.index()] else {
            continue;
        };
        let v = |x: H| map[x.index()].expect("operands are live");
        let d = |x: H| t[x.index()];
        t[h.index()] = match *e {
            Expr::Const(_) => None,
            Expr::Input { array, index } => seed(b, array, index),
            // sign is piecewise constant: its derivative is zero wherever it exists.
            Expr::Sign(_) => None,
            Expr::Neg(x) => d(x).map(|dx| simplify(b, Expr::Neg(dx))),
            Expr::Add(x, y) => match (d(x), d(y)) {
                (Some(dx), Some(dy)) => Some(simplify(b, Expr::Add(dx, dy))),
                (one, other) => one.or(other),
            },
            Expr::Sub(x, y) => match (d(x), d(y)) {
                (Some(dx), Some(dy)) => Some(simplify(b, Expr::Sub(dx, dy))),
                (Some(dx), None) => Some(dx),
                (None, Some(dy)) => Some(simplify(b, Expr::Neg(dy))),
                (None, None) => None,
            },
            Expr::Mul(x, y) => {
                let left = d(x).map(|dx| simplify(b, Expr::Mul(dx, v(y))));
                let right = d(y).map(|dy| simplify(b, Expr::Mul(v(x), dy)));
                match (left, right) {
                    (Some(l), Some(r)) => Some(simplify(b, Expr::Add(l, r))),
                    (one, other) => one.or(other),
                }
            }
            Expr::Div(x, y) => {
                // (ẋ − (x/y)·ẏ) / y, with x/y the expression's own value.
                let num = match (d(x), d(y)) {
                    (dx, Some(dy)) => {
                        let r = simplify(b, Expr::Mul(value, dy));
                        Some(match dx {
                            Some(dx) => simplify(b, Expr::Sub(dx, r)),
                            None => simplify(b, Expr::Neg(r)),
                        })
                    }
                    (dx, None) => dx,
                };
                num.map(|n| simplify(b, Expr::Div(n, v(y))))
            }
            Expr::Cos(x) => d(x).map(|dx| {
                let s = simplify(b, Expr::Sin(v(x)));
                let p = simplify(b, Expr::Mul(s, dx));
                simplify(b, Expr::Neg(p))
            }),
            Expr::Sin(x) => d(x).map(|dx| {
                let c = simplify(b, Expr::Cos(v(x)));
                simplify(b, Expr::Mul(c, dx))
            }),
            Expr::Sqrt(x) => d(x).map(|dx| {
                let two = b.constant(2.0);
                let den = simplify(b, Expr::Mul(two, value));
                simplify(b, Expr::Div(dx, den))
            }),
        };
    }
    t
}

/// `program` with, for each `(array, name)` of `wrt`, the Jacobian of output
/// `output` along input array `array` appended as the output `name`
/// (`len(output) × len(array)`, row-major: row i output element i, column k
/// element k of the array). The program keeps its inputs and outputs; `name`
/// becomes its name.
pub fn jacobians(
    program: &Program,
    name: &str,
    output: &str,
    wrt: &[(&str, &str)],
) -> Result<Program> {
    let mut b = Builder::new(name, program.inputs.clone());
    let map = copy(&mut b, program, |b, a, i| b.input(a as usize, i as usize));
    let out = program.output(output).ok_or_else(|| Error::NoOutput {
        program: program.name.clone(),
        output: output.to_string(),
    })?;
    let mut derivatives = Vec::with_capacity(wrt.len());
    for (array, dname) in wrt {
        let a = program
            .inputs
            .iter()
            .position(|i| i.name == *array)
            .ok_or_else(|| Error::NoInput {
                program: program.name.clone(),
                input: array.to_string(),
            })?;
        let n = program.inputs[a].len;
        let zero = b.constant(0.0);
        let mut columns = Vec::with_capacity(n);
        for k in 0..n {
            let t = tangent(&mut b, program, &map, a as u32, k as u32);
            columns.push(
                out.values
                    .iter()
                    .map(|v| t[v.index()].unwrap_or(zero))
                    .collect::<Vec<H>>(),
            );
        }
        let rows = out.values.len();
        derivatives.push(OutputArray {
            name: (*dname).into(),
            shape: vec![rows, n],
            values: (0..rows)
                .flat_map(|i| columns.iter().map(move |c| c[i]))
                .collect(),
            symmetric: false,
        });
    }
    for o in &program.outputs {
        b.output(OutputArray {
            values: o
                .values
                .iter()
                .map(|v| map[v.index()].expect("outputs are live"))
                .collect(),
            ..o.clone()
        });
    }
    for d in derivatives {
        b.output(d);
    }
    let p = crate::passes::dce::run(&b.finish());
    crate::ir::verify::verify(&p)?;
    Ok(p)
}

/// The time derivative of output `output` of `program`, a function of input
/// array `q` (and possibly others, held constant): a program named `name` with
/// `program`'s inputs followed by `qd` (as long as `q`) and the single output
/// `dname` = `Σ_k ∂output/∂q_k · qd_k`, by one tangent along `qd`.
pub fn time_derivative(
    program: &Program,
    name: &str,
    output: &str,
    dname: &str,
) -> Result<Program> {
    let q = program
        .inputs
        .iter()
        .position(|i| i.name == "q")
        .ok_or_else(|| Error::NoInput {
            program: program.name.clone(),
            input: "q".into(),
        })?;
    let mut inputs = program.inputs.clone();
    inputs.push(crate::ir::InputArray {
        name: "qd".into(),
        len: program.inputs[q].len,
    });
    let qd = inputs.len() - 1;
    let mut b = Builder::new(name, inputs);
    let map = copy(&mut b, program, |b, a, i| b.input(a as usize, i as usize));
    let out = program.output(output).ok_or_else(|| Error::NoOutput {
        program: program.name.clone(),
        output: output.to_string(),
    })?;
    let t = along(&mut b, program, &map, |b, a, i| {
        (a as usize == q).then(|| b.input(qd, i as usize))
    });
    let zero = b.constant(0.0);
    b.output(OutputArray {
        name: dname.into(),
        shape: out.shape.clone(),
        values: out
            .values
            .iter()
            .map(|v| t[v.index()].unwrap_or(zero))
            .collect(),
        symmetric: false,
    });
    let p = crate::passes::dce::run(&b.finish());
    crate::ir::verify::verify(&p)?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::eval::Evaluator;
    use crate::ir::InputArray;

    /// `f(x, y) = [x·sin y / sqrt(x) − cos(x·y), (x + y) / (x − y)]` and its exact partials.
    fn sample() -> Program {
        let mut b = Builder::new(
            "f",
            vec![
                InputArray {
                    name: "x".into(),
                    len: 1,
                },
                InputArray {
                    name: "y".into(),
                    len: 1,
                },
            ],
        );
        let x = b.input(0, 0);
        let y = b.input(1, 0);
        let sy = b.add(Expr::Sin(y));
        let xs = b.product(x, sy);
        let r = b.add(Expr::Sqrt(x));
        let q = b.add(Expr::Div(xs, r));
        let xy = b.product(x, y);
        let c = b.add(Expr::Cos(xy));
        let f0 = b.difference(q, c);
        let num = b.sum(x, y);
        let den = b.difference(x, y);
        let f1 = b.add(Expr::Div(num, den));
        let nf = b.add(Expr::Neg(f1));
        b.output(OutputArray {
            name: "f".into(),
            shape: vec![2],
            values: vec![f0, nf],
            symmetric: false,
        });
        b.finish()
    }

    fn exact(x: f64, y: f64) -> ([f64; 2], [f64; 2]) {
        // f0 = sqrt(x) sin y − cos(xy); f1 = −(x + y)/(x − y)
        let dx0 = y.sin() / (2.0 * x.sqrt()) + y * (x * y).sin();
        let dy0 = x.sqrt() * y.cos() + x * (x * y).sin();
        let dx1 = 2.0 * y / (x - y).powi(2);
        let dy1 = -2.0 * x / (x - y).powi(2);
        ([dx0, dx1], [dy0, dy1])
    }

    #[test]
    fn every_rule_matches_the_exact_partials() {
        let p = jacobians(&sample(), "df", "f", &[("x", "df_dx"), ("y", "df_dy")]).unwrap();
        let mut ev = Evaluator::new(&p).unwrap();
        for (x, y) in [(0.7, -1.3), (2.5, 0.4), (1.1, 3.0)] {
            let out = ev.eval_to_vecs(&[&[x], &[y]]).unwrap();
            let (dx, dy) = exact(x, y);
            for i in 0..2 {
                assert!((out[1][i] - dx[i]).abs() < 1e-12, "d/dx {i}: {:?}", out[1]);
                assert!((out[2][i] - dy[i]).abs() < 1e-12, "d/dy {i}: {:?}", out[2]);
            }
        }
    }

    #[test]
    fn the_time_derivative_is_the_tangent_along_qd() {
        // J(q, k) = [sin(q0)·q1·k, q0·q1 / cos(q1)]: k an input held constant.
        let mut b = Builder::new(
            "j",
            vec![
                InputArray {
                    name: "q".into(),
                    len: 2,
                },
                InputArray {
                    name: "k".into(),
                    len: 1,
                },
            ],
        );
        let (q0, q1, k) = (b.input(0, 0), b.input(0, 1), b.input(1, 0));
        let s = b.add(Expr::Sin(q0));
        let sq = b.product(s, q1);
        let j0 = b.product(sq, k);
        let c = b.add(Expr::Cos(q1));
        let p = b.product(q0, q1);
        let j1 = b.add(Expr::Div(p, c));
        b.output(OutputArray {
            name: "J".into(),
            shape: vec![2],
            values: vec![j0, j1],
            symmetric: false,
        });
        let d = time_derivative(&b.finish(), "jd", "J", "Jdot").unwrap();
        let names: Vec<&str> = d.inputs.iter().map(|i| i.name.as_str()).collect();
        assert_eq!(names, ["q", "k", "qd"]);
        let mut ev = Evaluator::new(&d).unwrap();
        let (x, y, kk, u, v) = (0.7f64, -0.4f64, 1.5f64, 2.0f64, -3.0f64);
        let out = ev.eval_to_vecs(&[&[x, y], &[kk], &[u, v]]).unwrap();
        let want0 = kk * (x.cos() * y * u + x.sin() * v);
        let want1 = (y * u + x * v) / y.cos() + x * y * y.sin() / (y.cos() * y.cos()) * v;
        assert!((out[0][0] - want0).abs() < 1e-12, "{:?}", out[0]);
        assert!((out[0][1] - want1).abs() < 1e-12, "{:?}", out[0]);
    }

    #[test]
    fn a_direction_that_reaches_nothing_costs_nothing() {
        let mut b = Builder::new(
            "g",
            vec![InputArray {
                name: "x".into(),
                len: 2,
            }],
        );
        let x0 = b.input(0, 0);
        let s = b.add(Expr::Sin(x0));
        let p = b.product(s, s);
        b.output(OutputArray {
            name: "g".into(),
            shape: vec![1],
            values: vec![p],
            symmetric: false,
        });
        let g = b.finish();
        let d = jacobians(&g, "dg", "g", &[("x", "dg_dx")]).unwrap();
        let out = &d.output("dg_dx").unwrap().values;
        assert_eq!(d.exprs[out[1]], Expr::Const(0.0));
        // d(sin² x0) = cos·sin + sin·cos: the product sin·cos is one node.
        assert_eq!(d.op_counts().mul, 2);
        assert_eq!(d.op_counts().trig, 2);
    }
}

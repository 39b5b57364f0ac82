//! Reverse-mode differentiation on the expression DAG.
//!
//! For one output element `y` (a *seed*), the adjoint `ē = ∂y/∂e` of every
//! expression `e` is the sum over its users `u` of `ū · ∂u/∂e`, back to front
//! through the arena (users follow their operands, so one pass suffices and an
//! adjoint is complete before it is passed on):
//!
//! ```text
//! u = −a       ā −= ū                  u = a ± b    ā += ū,  b̄ ±= ū
//! u = a · b    ā += ū·b,  b̄ += ū·a      u = a / b    ā += ū/b,  b̄ −= ū·u/b
//! u = cos a    ā −= ū·sin a            u = sin a    ā += ū·cos a
//! u = sqrt a   ā += ū/(2·u)            u = sign a   nothing (piecewise constant)
//! ```
//!
//! The adjoints of the input elements are the row `∂y/∂x` of the Jacobian. A zero
//! adjoint is *absent* and passes nothing on, so a seed costs only what `y` depends
//! on. [`crate::tangent`] computes a column per input element (forward mode); this
//! a row per output element: for τ of the Newton–Euler recursion, one sweep per
//! joint visits the outward pass of every link but the inward pass only of the
//! joint's subtree, where a tangent visits the outward pass of the subtree and the
//! inward pass of every link, for each of the 2n elements of `q` and `q̇`.
//! [`jacobians`] builds the same outputs as [`crate::tangent::jacobians`], and the
//! caller keeps whichever has fewer operations.

use crate::ir::{Builder, Expr, Handle, OutputArray, Program};
use crate::passes::fold::simplify;
use crate::tangent::copy;
use crate::{Error, Result};

type H = Handle<Expr>;

/// The table entry of the reverse-mode choice for `inverse_dynamics_derivatives`
/// in the pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "adjoint",
    purpose: "dtau/dq, dtau/dqd by reverse mode (a sweep per joint), when cheaper than tangents",
    level: crate::passes::info::OptLevel::O2,
};

/// What an operand's adjoint gains from its user's adjoint `ū`.
#[derive(Clone, Copy)]
enum Part {
    /// `ū`.
    One,
    /// `ū · f`.
    Times(H),
    /// `ū / d`.
    Over(H),
    /// `(ū / d) · f`.
    OverTimes(H, H),
    /// `ū · sin t`.
    Sin(H),
    /// `ū · cos t`.
    Cos(H),
    /// `ū / (2 r)`.
    HalfOver(H),
}

/// Adds `c` (or `−c` when `negate`) to the adjoint `slot`.
fn accumulate(b: &mut Builder, slot: &mut Option<H>, c: H, negate: bool) {
    *slot = Some(match (*slot, negate) {
        (None, false) => c,
        (None, true) => simplify(b, Expr::Neg(c)),
        (Some(a), false) => simplify(b, Expr::Add(a, c)),
        (Some(a), true) => simplify(b, Expr::Sub(a, c)),
    });
}

/// The expressions of `program` that depend on an element of one of `arrays`
/// (indices into its inputs): the only ones whose adjoints reach those elements.
pub fn depends_on(program: &Program, arrays: &[usize]) -> Vec<bool> {
    let mut dep = vec![false; program.exprs.len()];
    for (h, e) in program.exprs.iter() {
        dep[h.index()] = match *e {
            Expr::Input { array, .. } => arrays.contains(&(array as usize)),
            Expr::Sign(_) => false,
            other => other.operands().any(|x| dep[x.index()]),
        };
    }
    dep
}

/// The adjoint of every expression of `program` that `relevant` marks (see
/// [`depends_on`]) for the seed `output` (an expression of `program`), built in
/// `b` where `map` (from [`copy`]) holds the expressions' values; `None` where
/// the adjoint is zero or not wanted.
pub fn adjoints(
    b: &mut Builder,
    program: &Program,
    map: &[Option<H>],
    relevant: &[bool],
    output: H,
) -> Vec<Option<H>> {
    let mut adj: Vec<Option<H>> = vec![None; program.exprs.len()];
    if !relevant[output.index()] {
        return adj;
    }
    adj[output.index()] = Some(b.constant(1.0));
    for i in (0..=output.index()).rev() {
        let Some(a) = adj[i] else {
            continue;
        };
        let Some(value) = map[i] else {
            continue;
        };
        let e = program.exprs[Handle::new(i)];
        let v = |x: H| map[x.index()].expect("operands are live");
        // What each operand gains: (operand, what of ū, whether negated).
        let parts: [(Option<H>, Part, bool); 2] = match e {
            Expr::Const(_) | Expr::Input { .. } | Expr::Sign(_) => [(None, Part::One, false); 2],
            Expr::Neg(x) => [(Some(x), Part::One, true), (None, Part::One, false)],
            Expr::Add(x, y) => [(Some(x), Part::One, false), (Some(y), Part::One, false)],
            Expr::Sub(x, y) => [(Some(x), Part::One, false), (Some(y), Part::One, true)],
            Expr::Mul(x, y) => [
                (Some(x), Part::Times(v(y)), false),
                (Some(y), Part::Times(v(x)), false),
            ],
            Expr::Div(x, y) => [
                (Some(x), Part::Over(v(y)), false),
                (Some(y), Part::OverTimes(v(y), value), true),
            ],
            Expr::Cos(x) => [(Some(x), Part::Sin(v(x)), true), (None, Part::One, false)],
            Expr::Sin(x) => [(Some(x), Part::Cos(v(x)), false), (None, Part::One, false)],
            Expr::Sqrt(x) => [
                (Some(x), Part::HalfOver(value), false),
                (None, Part::One, false),
            ],
        };
        for (x, part, negate) in parts {
            let Some(x) = x.filter(|x| relevant[x.index()]) else {
                continue;
            };
            let c = match part {
                Part::One => a,
                Part::Times(f) => simplify(b, Expr::Mul(a, f)),
                Part::Over(d) => simplify(b, Expr::Div(a, d)),
                Part::OverTimes(d, f) => {
                    let q = simplify(b, Expr::Div(a, d));
                    simplify(b, Expr::Mul(q, f))
                }
                Part::Sin(t) => {
                    let s = simplify(b, Expr::Sin(t));
                    simplify(b, Expr::Mul(a, s))
                }
                Part::Cos(t) => {
                    let c = simplify(b, Expr::Cos(t));
                    simplify(b, Expr::Mul(a, c))
                }
                Part::HalfOver(r) => {
                    let two = b.constant(2.0);
                    let den = simplify(b, Expr::Mul(two, r));
                    simplify(b, Expr::Div(a, den))
                }
            };
            accumulate(b, &mut adj[x.index()], c, negate);
        }
    }
    adj
}

/// `program` with, for each `(array, name)` of `wrt`, the Jacobian of output
/// `output` along input array `array` appended as the output `name`, by one
/// reverse sweep per element of `output`: the same outputs, in the same layout, as
/// [`crate::tangent::jacobians`].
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
    let arrays = wrt
        .iter()
        .map(|(array, _)| {
            program
                .inputs
                .iter()
                .position(|i| i.name == *array)
                .ok_or_else(|| Error::NoInput {
                    program: program.name.clone(),
                    input: array.to_string(),
                })
        })
        .collect::<Result<Vec<usize>>>()?;
    // The input element (array, index) of each expression that reads one.
    let reads: Vec<Option<(usize, usize)>> = program
        .exprs
        .iter()
        .map(|(_, e)| match *e {
            Expr::Input { array, index } => Some((array as usize, index as usize)),
            _ => None,
        })
        .collect();
    let relevant = depends_on(program, &arrays);
    let zero = b.constant(0.0);
    let mut blocks: Vec<Vec<H>> = arrays
        .iter()
        .map(|&a| vec![zero; out.values.len() * program.inputs[a].len])
        .collect();
    for (row, &y) in out.values.iter().enumerate() {
        let adj = adjoints(&mut b, program, &map, &relevant, y);
        for (h, read) in reads.iter().enumerate() {
            let (Some((array, index)), Some(d)) = (*read, adj[h]) else {
                continue;
            };
            if let Some(k) = arrays.iter().position(|&a| a == array) {
                let cols = program.inputs[array].len;
                blocks[k][row * cols + index] = d;
            }
        }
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
    for ((&a, (_, dname)), values) in arrays.iter().zip(wrt).zip(blocks) {
        b.output(OutputArray {
            name: (*dname).into(),
            shape: vec![out.values.len(), program.inputs[a].len],
            values,
            symmetric: false,
        });
    }
    let p = crate::passes::dce::run(&b.finish());
    crate::ir::verify::verify(&p)?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::eval::Evaluator;
    use crate::ir::InputArray;

    /// `f(x, y) = [sqrt(x)·sin y − cos(x·y) + sign(y)·x, −(x + y)/(x − y)]`.
    fn sample() -> Program {
        let input = |name: &str| InputArray {
            name: name.into(),
            len: 1,
        };
        let mut b = Builder::new("f", vec![input("x"), input("y")]);
        let x = b.input(0, 0);
        let y = b.input(1, 0);
        let sy = b.add(Expr::Sin(y));
        let r = b.add(Expr::Sqrt(x));
        let rs = b.product(r, sy);
        let xy = b.product(x, y);
        let c = b.add(Expr::Cos(xy));
        let sign = b.add(Expr::Sign(y));
        let sx = b.product(sign, x);
        let d = b.difference(rs, c);
        let f0 = b.sum(d, sx);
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

    #[test]
    fn every_rule_matches_the_exact_partials() {
        let p = jacobians(&sample(), "df", "f", &[("x", "df_dx"), ("y", "df_dy")]).unwrap();
        let mut ev = Evaluator::new(&p).unwrap();
        for (x, y) in [(0.7f64, -1.3f64), (2.5, 0.4), (1.1, 3.0)] {
            let out = ev.eval_to_vecs(&[&[x], &[y]]).unwrap();
            let dx0 = y.sin() / (2.0 * x.sqrt()) + y * (x * y).sin() + y.signum();
            let dy0 = x.sqrt() * y.cos() + x * (x * y).sin();
            let dx1 = 2.0 * y / (x - y).powi(2);
            let dy1 = -2.0 * x / (x - y).powi(2);
            for (got, want) in [
                (out[1][0], dx0),
                (out[1][1], dx1),
                (out[2][0], dy0),
                (out[2][1], dy1),
            ] {
                assert!((got - want).abs() < 1e-12, "{got} vs {want} at ({x}, {y})");
            }
        }
    }

    /// Reverse and forward mode give the same Jacobians of the Newton–Euler τ
    /// (revolute and prismatic joints).
    #[test]
    fn reverse_and_forward_mode_agree_on_the_newton_euler_program() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
        for file in ["puma560.toml", "stanford.toml"] {
            let robot = sdem_dynamics::model::load(dir.join(file)).unwrap();
            let tau = crate::rnea::inverse_dynamics(&robot).unwrap();
            let wrt = [("q", "dq"), ("qd", "dqd")];
            let rev = jacobians(&tau, "d", "tau", &wrt).unwrap();
            let fwd = crate::tangent::jacobians(&tau, "d", "tau", &wrt).unwrap();
            let (mut a, mut b) = (Evaluator::new(&rev).unwrap(), Evaluator::new(&fwd).unwrap());
            let n = robot.dof();
            for k in 0..5 {
                let x: Vec<Vec<f64>> = (0..3)
                    .map(|a| {
                        (0..n)
                            .map(|i| ((7 * k + 3 * i + a) as f64).sin() * 2.0)
                            .collect()
                    })
                    .collect();
                let inputs: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
                let (u, v) = (
                    a.eval_to_vecs(&inputs).unwrap(),
                    b.eval_to_vecs(&inputs).unwrap(),
                );
                for (uo, vo) in u.iter().zip(&v) {
                    for (g, w) in uo.iter().zip(vo) {
                        assert!(
                            (g - w).abs() <= 1e-10 * w.abs().max(1.0),
                            "{file}: {g} vs {w}"
                        );
                    }
                }
            }
        }
    }
}

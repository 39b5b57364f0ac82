//! The gravity torques and the mass matrix the HTML page shows: the optimised
//! programs `sdem build` turns into `gravity(q, g)` and `mass_matrix(q, M)`
//! (made by the same [`sdem_codegen::generate`]),
//! exported as data so the page evaluates exactly that arithmetic at any
//! configuration, and their values at the exported configuration as sdem's
//! default in-process engine (the JIT) computes them.

use crate::engine::Engine;
use sdem_codegen::{generate, Expr, Options, Program};
use sdem_dynamics::Robot;

use super::json;
use super::{Result, ViewError};

/// The two programs and their values at one configuration.
#[derive(Clone, Debug)]
pub struct Dynamics {
    /// `gravity(q, g)`.
    pub gravity: Program,
    /// `mass_matrix(q, M)` (row-major, dof × dof).
    pub mass_matrix: Program,
    /// g(q) at the configuration given to [`Dynamics::at`].
    pub gravity_at_q: Vec<f64>,
    /// M(q) at that configuration, row-major.
    pub mass_matrix_at_q: Vec<f64>,
    /// The 2-norm condition number of M(q) there (largest over smallest eigenvalue).
    pub condition_at_q: f64,
}

/// Checks that `program` reads nothing but `q`, which the page supplies.
fn reads_only_q(robot: &Robot, program: Program) -> Result<Program> {
    let dof = robot.dof();
    if program.inputs.len() != 1 || program.inputs[0].name != "q" || program.inputs[0].len != dof {
        return Err(ViewError::ReadsMoreThanQ(program.name));
    }
    Ok(program)
}

/// The largest eigenvalue of the symmetric matrix `m` (row-major, n × n) over its
/// smallest in magnitude.
pub fn condition_number(m: &[f64], n: usize) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let a = nalgebra::DMatrix::from_row_slice(n, n, m);
    let e = a.symmetric_eigenvalues();
    let max = e.iter().fold(0.0f64, |x, v| x.max(v.abs()));
    let min = e.iter().fold(f64::INFINITY, |x, v| x.min(v.abs()));
    max / min
}

impl Dynamics {
    /// Derives and optimises both functions for `robot` and evaluates them at `q`.
    pub fn at(robot: &Robot, q: &[f64]) -> Result<Dynamics> {
        let (unit, _) = generate(robot, &Options::functions(["mass_matrix", "gravity"]))?;
        let mut programs = unit.functions.into_iter().map(|f| f.program);
        let (Some(mass_matrix), Some(gravity)) = (programs.next(), programs.next()) else {
            return Err(ViewError::LeftOut);
        };
        let gravity = reads_only_q(robot, gravity)?;
        let mass_matrix = reads_only_q(robot, mass_matrix)?;
        let eval = |p: &Program| -> Result<Vec<f64>> {
            let mut e = Engine::default().compile(&[p])?.remove(0);
            let mut out = e.eval_to_vecs(&[q])?;
            Ok(out.swap_remove(0))
        };
        let gravity_at_q = eval(&gravity)?;
        let mass_matrix_at_q = eval(&mass_matrix)?;
        let condition_at_q = condition_number(&mass_matrix_at_q, robot.dof());
        Ok(Dynamics {
            gravity,
            mass_matrix,
            gravity_at_q,
            mass_matrix_at_q,
            condition_at_q,
        })
    }
}

/// A program as JSON: `{"name", "code": [[op, …], …], "output": [handles]}` with the
/// live expressions only, renumbered in evaluation order. Operations: `["c", x]` a
/// constant, `["q", i]` input element i, `["cos"|"sin"|"sqrt"|"sign"|"neg", a]`,
/// `["add"|"sub"|"mul"|"div", a, b]`, operands being earlier entries of `code`.
/// `output` is the first output array, row-major.
pub fn program_json(p: &Program) -> String {
    let live = p.live();
    let mut index = vec![usize::MAX; p.exprs.len()];
    let mut code = Vec::new();
    for (h, e) in p.exprs.iter() {
        if !live[h.index()] {
            continue;
        }
        let r = |x: sdem_codegen::Handle<Expr>| index[x.index()];
        let item = match *e {
            Expr::Const(c) => format!("[\"c\",{}]", json::number(c)),
            Expr::Input { index: i, .. } => format!("[\"q\",{i}]"),
            Expr::Cos(a) => format!("[\"cos\",{}]", r(a)),
            Expr::Sin(a) => format!("[\"sin\",{}]", r(a)),
            Expr::Sqrt(a) => format!("[\"sqrt\",{}]", r(a)),
            Expr::Sign(a) => format!("[\"sign\",{}]", r(a)),
            Expr::Neg(a) => format!("[\"neg\",{}]", r(a)),
            Expr::Add(a, b) => format!("[\"add\",{},{}]", r(a), r(b)),
            Expr::Sub(a, b) => format!("[\"sub\",{},{}]", r(a), r(b)),
            Expr::Mul(a, b) => format!("[\"mul\",{},{}]", r(a), r(b)),
            Expr::Div(a, b) => format!("[\"div\",{},{}]", r(a), r(b)),
        };
        index[h.index()] = code.len();
        code.push(item);
    }
    let output: Vec<String> = p
        .outputs
        .first()
        .map(|o| {
            o.values
                .iter()
                .map(|h| index[h.index()].to_string())
                .collect()
        })
        .unwrap_or_default();
    format!(
        "{{\"name\":{},\"code\":[{}],\"output\":[{}]}}",
        json::string(&p.name),
        code.join(","),
        output.join(",")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use sdem_num::{fixtures, Oracle};

    #[test]
    fn values_at_q_match_the_reference() {
        let robot = fixtures::planar_two_link(1.0, 0.8, 2.0, 1.5);
        let q = [0.4, -1.1];
        let d = Dynamics::at(&robot, &q).unwrap();
        let mut oracle = Oracle::new(&robot).unwrap();
        let g = oracle.gravity(&q).unwrap();
        let m = oracle.mass_matrix(&q).unwrap();
        for i in 0..2 {
            assert!((d.gravity_at_q[i] - g[i]).abs() < 1e-10);
            for k in 0..2 {
                assert!((d.mass_matrix_at_q[2 * i + k] - m[(i, k)]).abs() < 1e-10);
            }
        }
        let e = m.symmetric_eigenvalues();
        let cond = e.max() / e.min();
        assert!((d.condition_at_q - cond).abs() < 1e-9 * cond);
        let text = program_json(&d.gravity);
        assert!(text.starts_with("{\"name\":") && text.contains("\"output\":["));
    }

    #[test]
    fn condition_of_a_diagonal_matrix() {
        assert_eq!(condition_number(&[4.0, 0.0, 0.0, 0.5], 2), 8.0);
    }
}

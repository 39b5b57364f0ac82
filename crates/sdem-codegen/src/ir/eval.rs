//! The in-process evaluator: runs a program on `f64` inputs.
//!
//! [`Evaluator::new`] copies the live expressions into a flat instruction list
//! and allocates one slot per expression; [`Evaluator::eval`] then allocates
//! nothing.

use super::{Expr, Handle, Program};
use crate::{Error, Result};

/// Evaluates one program repeatedly without allocating.
#[derive(Clone, Debug)]
pub struct Evaluator {
    code: Vec<(usize, Expr)>,
    slots: Vec<f64>,
    input_lens: Vec<usize>,
    outputs: Vec<Vec<usize>>,
}

impl Evaluator {
    /// Prepares `program` (which should have passed [`crate::ir::verify::verify`]).
    pub fn new(program: &Program) -> Result<Evaluator> {
        crate::ir::verify::verify(program)?;
        let live = program.live();
        let code = program
            .exprs
            .iter()
            .filter(|(h, _)| live[h.index()])
            .map(|(h, e)| (h.index(), *e))
            .collect();
        Ok(Evaluator {
            code,
            slots: vec![0.0; program.exprs.len()],
            input_lens: program.inputs.iter().map(|i| i.len).collect(),
            outputs: program
                .outputs
                .iter()
                .map(|o| o.values.iter().map(|h| h.index()).collect())
                .collect(),
        })
    }

    /// Evaluates: `inputs[k]` is input array k, `outputs[k]` receives output array k.
    pub fn eval(&mut self, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> Result<()> {
        if inputs.len() != self.input_lens.len()
            || inputs
                .iter()
                .zip(&self.input_lens)
                .any(|(a, &n)| a.len() != n)
        {
            return Err(Error::Eval("input arrays do not match the program".into()));
        }
        if outputs.len() != self.outputs.len()
            || outputs
                .iter()
                .zip(&self.outputs)
                .any(|(a, o)| a.len() != o.len())
        {
            return Err(Error::Eval("output arrays do not match the program".into()));
        }
        let s = &mut self.slots;
        let v = |s: &[f64], h: Handle<Expr>| s[h.index()];
        for &(i, e) in &self.code {
            s[i] = match e {
                Expr::Const(c) => c,
                Expr::Input { array, index } => inputs[array as usize][index as usize],
                Expr::Cos(x) => v(s, x).cos(),
                Expr::Sin(x) => v(s, x).sin(),
                Expr::Sqrt(x) => v(s, x).sqrt(),
                Expr::Sign(x) => sdem_dynamics::robot::sign(v(s, x)),
                Expr::Neg(x) => -v(s, x),
                Expr::Add(a, b) => v(s, a) + v(s, b),
                Expr::Sub(a, b) => v(s, a) - v(s, b),
                Expr::Mul(a, b) => v(s, a) * v(s, b),
                Expr::Div(a, b) => v(s, a) / v(s, b),
            };
        }
        for (dst, src) in outputs.iter_mut().zip(&self.outputs) {
            for (d, &i) in dst.iter_mut().zip(src) {
                *d = s[i];
            }
        }
        Ok(())
    }

    /// Evaluates and returns the outputs as fresh vectors (allocates; for tests).
    pub fn eval_to_vecs(&mut self, inputs: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
        let mut out: Vec<Vec<f64>> = self.outputs.iter().map(|o| vec![0.0; o.len()]).collect();
        {
            let mut refs: Vec<&mut [f64]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
            self.eval(inputs, &mut refs)?;
        }
        Ok(out)
    }
}

//! The in-process evaluator: runs a program on `f64` inputs, or in `f32`.
//!
//! [`Evaluator::new`] copies the live expressions into a flat instruction list
//! and allocates one slot per expression; [`Evaluator::eval`] then allocates
//! nothing. [`Evaluator::eval_f32`] runs the same instructions with every value
//! an `f32` (constants rounded to nearest, `sin`/`cos`/`sqrt` of `f32`), as the
//! generated `f32` code does: it measures the accuracy of `--precision f32` and
//! of the WGSL kernels without compiling them.

use super::{Expr, Handle, Program};
use crate::{Error, Result};

/// Evaluates one program repeatedly without allocating.
#[derive(Clone, Debug)]
pub struct Evaluator {
    code: Vec<(usize, Expr)>,
    slots: Vec<f64>,
    slots32: Vec<f32>,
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
            slots32: vec![0.0; program.exprs.len()],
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
        self.check(inputs, outputs)?;
        run(&self.code, &mut self.slots, inputs, outputs, &self.outputs);
        Ok(())
    }

    /// Evaluates in `f32` arithmetic, like [`Evaluator::eval`].
    pub fn eval_f32(&mut self, inputs: &[&[f32]], outputs: &mut [&mut [f32]]) -> Result<()> {
        self.check(inputs, outputs)?;
        run(
            &self.code,
            &mut self.slots32,
            inputs,
            outputs,
            &self.outputs,
        );
        Ok(())
    }

    fn check<A, B>(&self, inputs: &[&[A]], outputs: &mut [&mut [B]]) -> Result<()> {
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

/// The arithmetic the evaluator runs in.
trait Scalar: Copy + std::ops::Neg<Output = Self> {
    fn from_f64(c: f64) -> Self;
    fn cos(self) -> Self;
    fn sin(self) -> Self;
    fn sqrt(self) -> Self;
    fn sign(self) -> Self;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
}

macro_rules! scalar {
    ($t:ty) => {
        impl Scalar for $t {
            fn from_f64(c: f64) -> Self {
                c as $t
            }
            fn cos(self) -> Self {
                <$t>::cos(self)
            }
            fn sin(self) -> Self {
                <$t>::sin(self)
            }
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            fn sign(self) -> Self {
                if self > 0.0 {
                    1.0
                } else if self < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            fn add(self, o: Self) -> Self {
                self + o
            }
            fn sub(self, o: Self) -> Self {
                self - o
            }
            fn mul(self, o: Self) -> Self {
                self * o
            }
            fn div(self, o: Self) -> Self {
                self / o
            }
        }
    };
}
scalar!(f64);
scalar!(f32);

/// Runs `code` (inputs and outputs already checked against the program).
fn run<T: Scalar>(
    code: &[(usize, Expr)],
    s: &mut [T],
    inputs: &[&[T]],
    outputs: &mut [&mut [T]],
    output_slots: &[Vec<usize>],
) {
    let v = |s: &[T], h: Handle<Expr>| s[h.index()];
    for &(i, e) in code {
        s[i] = match e {
            Expr::Const(c) => T::from_f64(c),
            Expr::Input { array, index } => inputs[array as usize][index as usize],
            Expr::Cos(x) => v(s, x).cos(),
            Expr::Sin(x) => v(s, x).sin(),
            Expr::Sqrt(x) => v(s, x).sqrt(),
            Expr::Sign(x) => v(s, x).sign(),
            Expr::Neg(x) => -v(s, x),
            Expr::Add(a, b) => v(s, a).add(v(s, b)),
            Expr::Sub(a, b) => v(s, a).sub(v(s, b)),
            Expr::Mul(a, b) => v(s, a).mul(v(s, b)),
            Expr::Div(a, b) => v(s, a).div(v(s, b)),
        };
    }
    for (dst, src) in outputs.iter_mut().zip(output_slots) {
        for (d, &i) in dst.iter_mut().zip(src) {
            *d = s[i];
        }
    }
}

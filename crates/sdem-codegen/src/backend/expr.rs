//! The right-hand side of one straight-line assignment, printed the same way by every
//! C-like backend; each language supplies only its literals and maths-function names.

use crate::ir::{Expr, Handle, Program};
use crate::{Error, Result};

/// What a backend's expression syntax needs to say for itself.
pub(crate) trait ExprSyntax {
    /// A constant standing on its own as a right-hand side.
    fn literal(&self, c: f64) -> Result<String>;

    /// A constant used as an operand (a language may need to parenthesise negatives).
    fn operand_literal(&self, c: f64) -> Result<String> {
        self.literal(c)
    }

    /// The name of the maths function `f` (`cos`, `sin`, `sqrt`) at the chosen precision.
    fn math(&self, f: &str) -> String;

    /// `sign(x)` of an operand `x` (`1`, `-1`, or `0` for zero and NaN) at the chosen
    /// precision.
    fn sign(&self, x: &str) -> String;
}

/// Expression `h` as an operand: its literal if it is a constant, else its name.
pub(crate) fn operand(
    syntax: &impl ExprSyntax,
    p: &Program,
    h: Handle<Expr>,
    names: &[Option<String>],
) -> Result<String> {
    match p.exprs[h] {
        Expr::Const(c) => syntax.operand_literal(c),
        _ => names[h.index()].clone().ok_or(Error::UnnamedOperand),
    }
}

/// The right-hand side of `e`: operands are constants or the names already given to
/// earlier nodes (`names`), inputs are elements of the parameter arrays (`params`).
pub(crate) fn rhs(
    syntax: &impl ExprSyntax,
    p: &Program,
    e: &Expr,
    names: &[Option<String>],
    params: &[String],
) -> Result<String> {
    let op = |h: Handle<Expr>| operand(syntax, p, h, names);
    Ok(match *e {
        Expr::Const(c) => syntax.literal(c)?,
        Expr::Input { array, index } => format!("{}[{index}]", params[array as usize]),
        Expr::Cos(x) => format!("{}({})", syntax.math("cos"), op(x)?),
        Expr::Sin(x) => format!("{}({})", syntax.math("sin"), op(x)?),
        Expr::Sqrt(x) => format!("{}({})", syntax.math("sqrt"), op(x)?),
        Expr::Sign(x) => syntax.sign(&op(x)?),
        Expr::Neg(x) => format!("-{}", op(x)?),
        Expr::Add(a, b) => format!("{} + {}", op(a)?, op(b)?),
        Expr::Sub(a, b) => format!("{} - {}", op(a)?, op(b)?),
        Expr::Mul(a, b) => format!("{} * {}", op(a)?, op(b)?),
        Expr::Div(a, b) => format!("{} / {}", op(a)?, op(b)?),
    })
}

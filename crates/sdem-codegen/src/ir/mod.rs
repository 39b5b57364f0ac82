//! The expression IR: a hash-consed DAG of scalar operations, and the
//! straight-line [`Program`] that evaluates it.
//!
//! # Meaning
//!
//! A [`Program`] computes named output arrays from named input arrays. All
//! values are real scalars (`f64` in the evaluator; `double` or `float` in
//! generated code).
//!
//! - **Inputs.** `inputs` lists the input arrays in parameter order, each with a
//!   name and a length. [`Expr::Input`] reads one element of one array.
//! - **Expressions.** `exprs` is an [`Arena`] of [`Expr`]. An expression refers to
//!   other expressions by [`Handle`] and only to expressions *before* it in the
//!   arena, so the arena order is a valid evaluation order and the graph has no
//!   cycles. Every expression is a pure function of its operands: evaluating a
//!   program means evaluating `exprs` front to back, once each.
//! - **Sharing.** The arena is hash-consed: no two expressions are equal
//!   (same variant, same operands, constants equal bit for bit), and the operands
//!   of the commutative operations `Add` and `Mul` are ordered (`a <= b`). An
//!   expression used in several places is therefore computed once; a backend
//!   gives it one temporary.
//! - **Outputs.** `outputs` lists the output arrays in parameter order. Each has a
//!   name, a shape (row-major; `[n]` a vector, `[r, c]` a matrix) and one handle
//!   per element. Two elements may name the same handle (a symmetric matrix
//!   stores its upper triangle twice); `symmetric` records that an output is a
//!   symmetric square matrix, which the structure pass may exploit.
//! - **Operations.** `Const` is a finite literal. `Cos`/`Sin`/`Sqrt` are the usual
//!   functions (of any operand: a joint angle, or `k·q + o` for a coupled joint).
//!   `Sign` is `1`, `−1` or `0` as its operand is positive, negative or neither
//!   (zero, NaN): the only discontinuous operation, used by Coulomb friction.
//!   `Add`, `Sub`, `Mul`, `Div`, `Neg` are IEEE arithmetic. Nothing else exists:
//!   no control flow, no memory beyond the inputs and outputs.
//!
//! The text form ([`text`]) prints and parses a program exactly; the verifier
//! ([`verify`]) checks every invariant above; the evaluator ([`eval`]) runs a
//! program in-process; [`count`] gives its exact operation counts.

pub mod arena;
pub mod builder;
pub mod count;
pub mod eval;
pub mod text;
pub mod verify;

pub use arena::{Arena, Handle};
pub use builder::Builder;
pub use count::OpCounts;

/// One scalar operation of the DAG.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expr {
    /// A finite literal.
    Const(f64),
    /// Element `index` of input array `array` (an index into [`Program::inputs`]).
    Input {
        /// Which input array.
        array: u32,
        /// Which element of it.
        index: u32,
    },
    /// `cos(x)`.
    Cos(Handle<Expr>),
    /// `sin(x)`.
    Sin(Handle<Expr>),
    /// `sqrt(x)`.
    Sqrt(Handle<Expr>),
    /// `sign(x)`: `1` if `x > 0`, `-1` if `x < 0`, else `0`.
    Sign(Handle<Expr>),
    /// `-x`.
    Neg(Handle<Expr>),
    /// `a + b` (commutative: `a <= b`).
    Add(Handle<Expr>, Handle<Expr>),
    /// `a - b`.
    Sub(Handle<Expr>, Handle<Expr>),
    /// `a * b` (commutative: `a <= b`).
    Mul(Handle<Expr>, Handle<Expr>),
    /// `a / b`.
    Div(Handle<Expr>, Handle<Expr>),
}

impl Expr {
    /// The operands of this expression, in order.
    pub fn operands(&self) -> impl Iterator<Item = Handle<Expr>> {
        let (a, b) = match *self {
            Expr::Const(_) | Expr::Input { .. } => (None, None),
            Expr::Cos(x) | Expr::Sin(x) | Expr::Sqrt(x) | Expr::Sign(x) | Expr::Neg(x) => {
                (Some(x), None)
            }
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
                (Some(a), Some(b))
            }
        };
        a.into_iter().chain(b)
    }

    /// The same operation with every operand replaced through `f`.
    pub fn map_operands(&self, mut f: impl FnMut(Handle<Expr>) -> Handle<Expr>) -> Expr {
        match *self {
            Expr::Const(_) | Expr::Input { .. } => *self,
            Expr::Cos(x) => Expr::Cos(f(x)),
            Expr::Sin(x) => Expr::Sin(f(x)),
            Expr::Sqrt(x) => Expr::Sqrt(f(x)),
            Expr::Sign(x) => Expr::Sign(f(x)),
            Expr::Neg(x) => Expr::Neg(f(x)),
            Expr::Add(a, b) => Expr::Add(f(a), f(b)),
            Expr::Sub(a, b) => Expr::Sub(f(a), f(b)),
            Expr::Mul(a, b) => Expr::Mul(f(a), f(b)),
            Expr::Div(a, b) => Expr::Div(f(a), f(b)),
        }
    }

    /// Whether the operation is commutative (its operands are kept ordered).
    pub fn is_commutative(&self) -> bool {
        matches!(self, Expr::Add(..) | Expr::Mul(..))
    }

    /// The mnemonic used by the text form.
    pub fn mnemonic(&self) -> &'static str {
        match self {
            Expr::Const(_) => "const",
            Expr::Input { .. } => "load",
            Expr::Cos(_) => "cos",
            Expr::Sin(_) => "sin",
            Expr::Sqrt(_) => "sqrt",
            Expr::Sign(_) => "sign",
            Expr::Neg(_) => "neg",
            Expr::Add(..) => "add",
            Expr::Sub(..) => "sub",
            Expr::Mul(..) => "mul",
            Expr::Div(..) => "div",
        }
    }
}

/// A named input array.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputArray {
    /// The array's name (any text; backends mangle it).
    pub name: String,
    /// Its number of elements.
    pub len: usize,
}

/// A named output array.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputArray {
    /// The array's name (any text; backends mangle it).
    pub name: String,
    /// Its shape, row-major: `[n]` or `[rows, cols]`.
    pub shape: Vec<usize>,
    /// One handle per element, row-major.
    pub values: Vec<Handle<Expr>>,
    /// Whether the output is a symmetric square matrix.
    pub symmetric: bool,
}

impl OutputArray {
    /// The number of elements the shape describes.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// Whether the shape describes no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A straight-line program: inputs, a hash-consed expression arena, outputs.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Program {
    /// The program's name (a function name such as `inverse_dynamics`).
    pub name: String,
    /// Input arrays in parameter order.
    pub inputs: Vec<InputArray>,
    /// The expressions, in evaluation order.
    pub exprs: Arena<Expr>,
    /// Output arrays in parameter order.
    pub outputs: Vec<OutputArray>,
}

impl Program {
    /// For each expression, whether some output reaches it.
    pub fn live(&self) -> Vec<bool> {
        let mut live = vec![false; self.exprs.len()];
        for out in &self.outputs {
            for &h in &out.values {
                live[h.index()] = true;
            }
        }
        for i in (0..self.exprs.len()).rev() {
            if live[i] {
                for op in self.exprs[Handle::new(i)].operands() {
                    live[op.index()] = true;
                }
            }
        }
        live
    }

    /// For each expression, the number of uses by live expressions and output elements.
    pub fn use_counts(&self) -> Vec<u32> {
        let live = self.live();
        let mut uses = vec![0u32; self.exprs.len()];
        for (h, e) in self.exprs.iter() {
            if live[h.index()] {
                for op in e.operands() {
                    uses[op.index()] += 1;
                }
            }
        }
        for out in &self.outputs {
            for &h in &out.values {
                uses[h.index()] += 1;
            }
        }
        uses
    }

    /// The operation counts of the live part of the program.
    pub fn op_counts(&self) -> OpCounts {
        OpCounts::of(self)
    }

    /// The output array with this name.
    pub fn output(&self, name: &str) -> Option<&OutputArray> {
        self.outputs.iter().find(|o| o.name == name)
    }
}

//! The verifier: checks that a [`Program`] is well formed.
//!
//! Invariants checked, in order:
//!
//! 1. **Backward handles.** Every operand of expression `k` is an expression `< k`
//!    (so the arena order is an evaluation order and there are no cycles).
//! 2. **Inputs in range.** `Input { array, index }` names an existing input array
//!    and `index < len` of that array.
//! 3. **Finite constants.** Every `Const` is finite (no NaN, no infinity).
//! 4. **Ordered commutative operands.** `Add(a, b)` and `Mul(a, b)` have `a <= b`.
//! 5. **Hash-consed.** No two expressions are equal (same operation, same operands,
//!    constants equal bit for bit).
//! 6. **Output shapes.** Every output has a shape of one or two dimensions and
//!    exactly as many element handles as the shape describes.
//! 7. **Output handles in range.** Every output element names an expression.
//! 8. **Symmetry.** An output marked symmetric is a square matrix.
//! 9. **Distinct names.** Input and output arrays have non-empty names, all
//!    different from each other (they become parameters of one function).
//!
//! Once a program verifies, the evaluator and every backend succeed on it or
//! return an error; they never panic.

use std::collections::hash_map::Entry;
use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

use super::{Expr, Program};

/// What is wrong with a program.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum VerifyError {
    /// An operand does not precede its user.
    #[error("v{expr} uses v{operand}, which does not precede it")]
    ForwardReference {
        /// The user.
        expr: usize,
        /// The offending operand.
        operand: usize,
    },
    /// An input read is out of range.
    #[error("v{expr} reads a missing input element")]
    BadInput {
        /// The offending expression.
        expr: usize,
    },
    /// A constant is NaN or infinite.
    #[error("v{expr} is a non-finite constant")]
    NonFinite {
        /// The offending expression.
        expr: usize,
    },
    /// A commutative operation has its operands out of order.
    #[error("v{expr} has commutative operands out of order")]
    Unordered {
        /// The offending expression.
        expr: usize,
    },
    /// Two expressions are equal.
    #[error("v{expr} duplicates v{first}")]
    Duplicate {
        /// The later copy.
        expr: usize,
        /// The first.
        first: usize,
    },
    /// An output's shape is malformed or does not match its element count.
    #[error("output {output:?} has a bad shape or element count")]
    OutputShape {
        /// The output's name.
        output: String,
    },
    /// An output element names no expression.
    #[error("output {output:?} names a missing expression")]
    OutputHandle {
        /// The output's name.
        output: String,
    },
    /// A symmetric output is not a square matrix.
    #[error("output {output:?} is marked symmetric but is not square")]
    NotSquare {
        /// The output's name.
        output: String,
    },
    /// Two arrays share a name, or a name is empty.
    #[error("array name {name:?} is empty or used twice")]
    Name {
        /// The name.
        name: String,
    },
}

/// Checks every invariant listed in the module documentation.
pub fn verify(program: &Program) -> Result<(), VerifyError> {
    let mut seen: HashMap<ExprKey, usize, BuildHasherDefault<KeyHasher>> =
        HashMap::with_capacity_and_hasher(program.exprs.len(), Default::default());
    for (h, e) in program.exprs.iter() {
        let k = h.index();
        for op in e.operands() {
            if op.index() >= k {
                return Err(VerifyError::ForwardReference {
                    expr: k,
                    operand: op.index(),
                });
            }
        }
        match *e {
            Expr::Input { array, index } => {
                let ok = program
                    .inputs
                    .get(array as usize)
                    .is_some_and(|a| (index as usize) < a.len);
                if !ok {
                    return Err(VerifyError::BadInput { expr: k });
                }
            }
            Expr::Const(c) if !c.is_finite() => return Err(VerifyError::NonFinite { expr: k }),
            Expr::Add(a, b) | Expr::Mul(a, b) if b < a => {
                return Err(VerifyError::Unordered { expr: k })
            }
            _ => {}
        }
        match seen.entry(ExprKey::of(e)) {
            Entry::Occupied(first) => {
                return Err(VerifyError::Duplicate {
                    expr: k,
                    first: *first.get(),
                })
            }
            Entry::Vacant(slot) => {
                slot.insert(k);
            }
        }
    }
    let mut names = HashSet::new();
    for name in program
        .inputs
        .iter()
        .map(|i| &i.name)
        .chain(program.outputs.iter().map(|o| &o.name))
    {
        if name.is_empty() || !names.insert(name.as_str()) {
            return Err(VerifyError::Name { name: name.clone() });
        }
    }
    for out in &program.outputs {
        let dims_ok = matches!(out.shape.len(), 1 | 2);
        if !dims_ok || out.values.len() != out.len() {
            return Err(VerifyError::OutputShape {
                output: out.name.clone(),
            });
        }
        if out.values.iter().any(|v| v.index() >= program.exprs.len()) {
            return Err(VerifyError::OutputHandle {
                output: out.name.clone(),
            });
        }
        if out.symmetric && !(out.shape.len() == 2 && out.shape[0] == out.shape[1]) {
            return Err(VerifyError::NotSquare {
                output: out.name.clone(),
            });
        }
    }
    Ok(())
}

/// Equality of expressions with constants compared bit for bit.
#[derive(PartialEq, Eq, Hash)]
struct ExprKey(u8, u64, u64);

impl ExprKey {
    fn of(e: &Expr) -> ExprKey {
        let i = |h: super::Handle<Expr>| h.index() as u64;
        match *e {
            Expr::Const(c) => ExprKey(0, c.to_bits(), 0),
            Expr::Input { array, index } => ExprKey(1, array as u64, index as u64),
            Expr::Cos(x) => ExprKey(2, i(x), 0),
            Expr::Sin(x) => ExprKey(3, i(x), 0),
            Expr::Sqrt(x) => ExprKey(4, i(x), 0),
            Expr::Neg(x) => ExprKey(5, i(x), 0),
            Expr::Add(a, b) => ExprKey(6, i(a), i(b)),
            Expr::Sub(a, b) => ExprKey(7, i(a), i(b)),
            Expr::Mul(a, b) => ExprKey(8, i(a), i(b)),
            Expr::Div(a, b) => ExprKey(9, i(a), i(b)),
            Expr::Sign(x) => ExprKey(10, i(x), 0),
        }
    }
}

/// A multiplicative hash of the integers of an [`ExprKey`]: the default
/// SipHash made verification of a large program cost more than its
/// translation to native code; the keys are not chosen by an adversary.
#[derive(Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u8(&mut self, v: u8) {
        self.write_u64(u64::from(v));
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

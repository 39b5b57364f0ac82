//! `fold`: constant folding, zero and one elimination, and sign propagation.
//!
//! The rules, applied bottom-up while rebuilding the arena:
//!
//! ```text
//! c1 ∘ c2   ==  fold(c1 ∘ c2)   for + − × ÷, and f(c) for cos, sin, sqrt, sign, −   (if finite)
//! x + 0     ==  x               0 + x  ==  x
//! x − 0     ==  x               0 − x  ==  −x          x − x  ==  0
//! x × 0     ==  0               x × 1  ==  x           x × −1 ==  −x
//! x ÷ 1     ==  x
//! −(−x)     ==  x
//! x + (−y)  ==  x − y           (−x) + y  ==  y − x
//! x − (−y)  ==  x + y           (−x) − y  ==  −(x + y)
//! (−x) × y  ==  −(x × y)        c × (−x)  ==  (−c) × x
//! (−x) × (−y) == x × y          (−x) ÷ y  ==  −(x ÷ y)
//! cos(−x)   ==  cos x           sin(−x)   ==  −sin x
//! ```
//!
//! `x × 0 == 0` and `x − x == 0` hold for finite `x`; generated code is only
//! meaningful for finite inputs. Negations float upward until an addition or
//! subtraction absorbs them.

use super::{OptLevel, PassInfo};
use crate::ir::{Builder, Expr, Handle, Program};

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "fold",
    purpose: "fold constants, drop additions of 0 and products with 0 or 1, float signs up",
    level: OptLevel::O1,
};

/// Runs the pass.
pub fn run(p: &Program) -> Program {
    Builder::rebuild(p, simplify)
}

/// Adds `e` to the builder, simplified by the rules above.
pub fn simplify(b: &mut Builder, e: Expr) -> Handle<Expr> {
    let c = |b: &Builder, h: Handle<Expr>| b.constant_of(h);
    let neg_of = |b: &Builder, h: Handle<Expr>| match b.get(h) {
        Expr::Neg(x) => Some(x),
        _ => None,
    };
    // Constant folding.
    let folded = match e {
        Expr::Cos(x) => c(b, x).map(f64::cos),
        Expr::Sin(x) => c(b, x).map(f64::sin),
        Expr::Sqrt(x) => c(b, x).map(f64::sqrt),
        Expr::Sign(x) => c(b, x).map(sdem_dynamics::robot::sign),
        Expr::Neg(x) => c(b, x).map(|v| -v),
        Expr::Add(x, y) => c(b, x).zip(c(b, y)).map(|(u, v)| u + v),
        Expr::Sub(x, y) => c(b, x).zip(c(b, y)).map(|(u, v)| u - v),
        Expr::Mul(x, y) => c(b, x).zip(c(b, y)).map(|(u, v)| u * v),
        Expr::Div(x, y) => c(b, x).zip(c(b, y)).map(|(u, v)| u / v),
        _ => None,
    };
    if let Some(v) = folded.filter(|v| v.is_finite()) {
        return b.constant(v);
    }
    match e {
        Expr::Neg(x) => {
            if let Some(y) = neg_of(b, x) {
                return y;
            }
        }
        Expr::Cos(x) => {
            if let Some(y) = neg_of(b, x) {
                return simplify(b, Expr::Cos(y));
            }
        }
        Expr::Sin(x) => {
            if let Some(y) = neg_of(b, x) {
                let s = simplify(b, Expr::Sin(y));
                return simplify(b, Expr::Neg(s));
            }
        }
        Expr::Add(x, y) => {
            if c(b, x) == Some(0.0) {
                return y;
            }
            if c(b, y) == Some(0.0) {
                return x;
            }
            if let Some(v) = neg_of(b, y) {
                return simplify(b, Expr::Sub(x, v));
            }
            if let Some(u) = neg_of(b, x) {
                return simplify(b, Expr::Sub(y, u));
            }
        }
        Expr::Sub(x, y) => {
            if x == y {
                return b.constant(0.0);
            }
            if c(b, y) == Some(0.0) {
                return x;
            }
            if c(b, x) == Some(0.0) {
                return simplify(b, Expr::Neg(y));
            }
            if let Some(v) = neg_of(b, y) {
                return simplify(b, Expr::Add(x, v));
            }
            if let Some(u) = neg_of(b, x) {
                let s = simplify(b, Expr::Add(u, y));
                return simplify(b, Expr::Neg(s));
            }
        }
        Expr::Mul(x, y) => {
            for (k, other) in [(x, y), (y, x)] {
                match c(b, k) {
                    Some(0.0) => return b.constant(0.0),
                    Some(1.0) => return other,
                    Some(-1.0) => return simplify(b, Expr::Neg(other)),
                    Some(v) => {
                        if let Some(z) = neg_of(b, other) {
                            let nk = b.constant(-v);
                            return simplify(b, Expr::Mul(nk, z));
                        }
                    }
                    None => {}
                }
            }
            match (neg_of(b, x), neg_of(b, y)) {
                (Some(u), Some(v)) => return simplify(b, Expr::Mul(u, v)),
                (Some(u), None) => {
                    let m = simplify(b, Expr::Mul(u, y));
                    return simplify(b, Expr::Neg(m));
                }
                (None, Some(v)) => {
                    let m = simplify(b, Expr::Mul(x, v));
                    return simplify(b, Expr::Neg(m));
                }
                (None, None) => {}
            }
        }
        Expr::Div(x, y) => {
            if c(b, y) == Some(1.0) {
                return x;
            }
            if let Some(u) = neg_of(b, x) {
                let d = simplify(b, Expr::Div(u, y));
                return simplify(b, Expr::Neg(d));
            }
        }
        _ => {}
    }
    b.add(e)
}

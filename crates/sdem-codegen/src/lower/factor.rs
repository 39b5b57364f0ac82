//! `factor`: common-factor extraction by multivariate Horner factoring, while lowering.
//!
//! ```text
//! m·P + m·Q          ==  m·(P + Q)            (common monomial factor)
//! k·x + k·a·y + c    ==  k·(x + a·y + c/k)    (a scale, when that costs nothing: k·P and P share P)
//! x·P + x·Q + R      ==  x·(P + Q) + R        (Horner step on the most frequent symbol)
//! ```
//!
//! Symbols of *outer* input arrays (velocities, accelerations) are factored out
//! before any other, so that `τ_i = Σ_k q̈_k·D_ik + …` keeps each `D_ik` as one
//! sub-polynomial, which lowers to the very expression the mass matrix uses.
//! Then the symbol occurring in the most terms is factored, ties going to the
//! lower symbol id. Equal sub-polynomials produce equal expressions, which
//! hash-consing merges across all outputs.

use crate::ir::{Expr, Handle};
use crate::lower::Lowerer;
use crate::passes::info::{OptLevel, PassInfo};
use crate::sop::{Mono, SymId, Term};

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "factor",
    purpose: "lower polynomials in multivariate Horner form, sharing common factors",
    level: OptLevel::O2,
};

/// Which inner symbol a Horner step factors out first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Order {
    /// The symbol in the most terms.
    Frequency,
    /// The symbol of the first joint (of those in at least two terms).
    FirstJoint,
    /// The symbol of the last joint (of those in at least two terms).
    LastJoint,
}

/// The orders the pipeline tries; it keeps the cheapest result.
pub const ORDERS: [Order; 3] = [Order::Frequency, Order::FirstJoint, Order::LastJoint];

/// Lowers the polynomial with these terms (sorted by monomial) in Horner form.
pub fn horner(l: &mut Lowerer, terms: &[Term]) -> Handle<Expr> {
    match terms {
        [] => return l.b.constant(0.0),
        [t] => return term(l, t),
        _ => {}
    }
    let g = common_factor(terms);
    if !g.is_empty() {
        let rest: Vec<Term> = terms
            .iter()
            .map(|t| Term {
                coef: t.coef,
                mono: divide(&t.mono, &g),
            })
            .collect();
        let inner = horner(l, &sorted(rest));
        return match l.mono(&g) {
            Some(m) => mul(l, m, inner),
            None => inner,
        };
    }
    if let Some(k) = scale_worth_extracting(terms) {
        let rest: Vec<Term> = terms
            .iter()
            .map(|t| Term {
                coef: t.coef / k,
                mono: t.mono.clone(),
            })
            .collect();
        let inner = horner(l, &rest);
        return scale(l, k, inner);
    }
    match choose(l, terms) {
        None => {
            let mut acc: Option<Handle<Expr>> = None;
            for t in terms {
                let x = term(l, t);
                acc = Some(match acc {
                    None => x,
                    Some(a) => add(l, a, x),
                });
            }
            acc.unwrap_or_else(|| l.b.constant(0.0))
        }
        Some(v) => {
            let (with, without): (Vec<&Term>, Vec<&Term>) =
                terms.iter().partition(|t| exponent(&t.mono, v) > 0);
            let q: Vec<Term> = with
                .iter()
                .map(|t| Term {
                    coef: t.coef,
                    mono: divide(&t.mono, &[(v, 1)]),
                })
                .collect();
            let q = horner(l, &sorted(q));
            let x = l.sym(v);
            let prod = mul(l, x, q);
            if without.is_empty() {
                prod
            } else {
                let r: Vec<Term> = without.into_iter().cloned().collect();
                let r = horner(l, &r);
                add(l, prod, r)
            }
        }
    }
}

/// The coefficient to factor out of a sum, if that costs no multiplication: the
/// first non-constant term's, when at least two non-constant terms remain and it is
/// not ±1. (`k·(m₁ + a·m₂ + …)` costs what `k·m₁ + k·a·m₂ + …` does, and lets `P`
/// and `k·P` share `P`; a constant term's coefficient is free either way.)
fn scale_worth_extracting(terms: &[Term]) -> Option<f64> {
    let mut non_constant = terms.iter().filter(|t| !t.mono.is_empty());
    let k = non_constant.next()?.coef;
    if non_constant.next().is_none() || k.abs() == 1.0 {
        return None;
    }
    Some(k)
}

fn mul(l: &mut Lowerer, a: Handle<Expr>, b: Handle<Expr>) -> Handle<Expr> {
    crate::passes::fold::simplify(&mut l.b, Expr::Mul(a, b))
}

fn add(l: &mut Lowerer, a: Handle<Expr>, b: Handle<Expr>) -> Handle<Expr> {
    crate::passes::fold::simplify(&mut l.b, Expr::Add(a, b))
}

/// `k · x` with the cheapest form for `k = ±1`.
fn scale(l: &mut Lowerer, k: f64, x: Handle<Expr>) -> Handle<Expr> {
    let c = l.b.constant(k);
    mul(l, c, x)
}

/// One term: `coef · monomial`.
fn term(l: &mut Lowerer, t: &Term) -> Handle<Expr> {
    match l.mono(&t.mono) {
        None => l.b.constant(t.coef),
        Some(m) => scale(l, t.coef, m),
    }
}

/// The symbol to factor out next: outer symbols first (any count), then the inner
/// symbol in the most terms (at least two); `None` if no factoring helps.
fn choose(l: &Lowerer, terms: &[Term]) -> Option<SymId> {
    let mut counts: Vec<(SymId, usize)> = Vec::new();
    for t in terms {
        for &(s, _) in &t.mono {
            match counts.iter_mut().find(|(x, _)| *x == s) {
                Some(c) => c.1 += 1,
                None => counts.push((s, 1)),
            }
        }
    }
    counts.sort_unstable();
    let order = l.order;
    let key = |s: SymId| joint_key(l, s);
    let best = |want_outer: bool, min: usize| {
        counts
            .iter()
            .filter(|&&(s, n)| l.f.is_outer(s) == want_outer && n >= min)
            .fold(None, |best: Option<(SymId, usize)>, &(s, n)| {
                let better = match best {
                    None => true,
                    Some((b, bn)) => match order {
                        Order::Frequency => n > bn,
                        Order::FirstJoint => {
                            (key(s), std::cmp::Reverse(n)) < (key(b), std::cmp::Reverse(bn))
                        }
                        Order::LastJoint => (key(s), n) > (key(b), bn),
                    },
                };
                if better {
                    Some((s, n))
                } else {
                    best
                }
            })
            .map(|(s, _)| s)
    };
    best(true, 1).or_else(|| best(false, 2))
}

/// The coordinate a symbol belongs to: its input element (the last one of a sum angle);
/// plain values after all angles.
fn joint_key(l: &Lowerer, s: SymId) -> u32 {
    use crate::sop::{Angle, Sym};
    let angle_key = |a: u32| {
        l.f.symbols
            .expand_angle(a)
            .iter()
            .filter_map(|&(x, _)| match l.f.symbols.angles[x as usize] {
                Angle::Input { index, .. } => Some(index),
                Angle::Sum { .. } => None,
            })
            .max()
            .unwrap_or(0)
    };
    match l.f.symbols.syms[s as usize] {
        Sym::Cos(a) | Sym::Sin(a) => angle_key(a),
        Sym::Value { index, .. } => 1 << 20 | index,
        Sym::Sign { index, .. } => 1 << 21 | index,
    }
}

fn exponent(m: &Mono, s: SymId) -> u32 {
    m.iter().find(|(x, _)| *x == s).map_or(0, |&(_, e)| e)
}

/// The largest monomial dividing every term's monomial.
fn common_factor(terms: &[Term]) -> Mono {
    let mut g: Mono = terms[0].mono.clone();
    for t in &terms[1..] {
        g = g
            .into_iter()
            .filter_map(|(s, e)| {
                let f = exponent(&t.mono, s).min(e);
                (f > 0).then_some((s, f))
            })
            .collect();
        if g.is_empty() {
            break;
        }
    }
    g
}

/// `m / d` for a divisor `d` of `m`.
fn divide(m: &Mono, d: &[(SymId, u32)]) -> Mono {
    m.iter()
        .filter_map(|&(s, e)| {
            let f = e - d.iter().find(|(x, _)| *x == s).map_or(0, |&(_, k)| k);
            (f > 0).then_some((s, f))
        })
        .collect()
}

fn sorted(mut terms: Vec<Term>) -> Vec<Term> {
    terms.sort_by(|a, b| a.mono.cmp(&b.mono));
    terms
}

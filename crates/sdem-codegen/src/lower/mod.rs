//! Lowering: a [`SopFunction`] becomes a [`Program`].
//!
//! Symbols become expressions once each (`cos q_i` and `sin q_i` once per joint,
//! an angle sum `cos(a + b) = cos a cos b − sin a sin b` once per sum). Each
//! output polynomial is then lowered either *literally* (`-O0`: every term is
//! `coefficient · x · y · …`, terms added left to right) or by multivariate
//! Horner factoring (the `factor` pass, [`factor`]). An optional
//! [`crate::sop::Solve`] is lowered last ([`solve`]).

pub mod aba;
pub(crate) mod chain;
pub mod coupled;
pub mod crba;
pub mod factor;
pub mod floating;
pub mod kinematics;
pub mod potential;
pub mod regressor;
pub mod rnea;
pub mod solve;

use crate::ir::{Builder, Expr, Handle, OutputArray, Program};
use crate::sop::{Angle, Mono, SopFunction, SopPoly, Sym, SymId};
use crate::Result;

/// How output polynomials are turned into expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// Term by term, exactly as written.
    Literal,
    /// Multivariate Horner factoring with shared sub-polynomials (most frequent
    /// symbol first).
    Horner,
    /// Horner factoring with another choice of symbol order.
    HornerOrdered(factor::Order),
}

/// Lowers `f` with the given strategy. The result verifies.
pub fn lower(f: &SopFunction, strategy: Strategy) -> Result<Program> {
    let mut l = Lowerer::new(f);
    if let Strategy::HornerOrdered(order) = strategy {
        l.order = order;
    }
    let mut lowered: Vec<(usize, Vec<Handle<Expr>>)> = Vec::new();
    for (k, out) in f.outputs.iter().enumerate() {
        let values = out
            .polys
            .iter()
            .map(|p| match strategy {
                Strategy::Literal => l.literal(p),
                Strategy::Horner | Strategy::HornerOrdered(_) => factor::horner(&mut l, &p.terms),
            })
            .collect();
        lowered.push((k, values));
    }
    let mut outputs: Vec<OutputArray> = lowered
        .into_iter()
        .map(|(k, values)| OutputArray {
            name: f.outputs[k].name.clone(),
            shape: f.outputs[k].shape.clone(),
            values,
            symmetric: f.outputs[k].symmetric,
        })
        .collect();
    if let Some(s) = &f.solve {
        outputs = solve::lower_solve(&mut l.b, outputs, s)?;
    }
    for o in outputs {
        l.b.output(o);
    }
    let program = l.b.finish();
    crate::ir::verify::verify(&program)?;
    Ok(program)
}

/// The state of one lowering: the builder and the expression of each symbol.
pub struct Lowerer<'f> {
    /// The function being lowered.
    pub f: &'f SopFunction,
    /// The program being built.
    pub b: Builder,
    /// The Horner symbol order.
    pub order: factor::Order,
    syms: Vec<Option<Handle<Expr>>>,
    angles: Vec<Option<(Handle<Expr>, Handle<Expr>)>>,
}

impl<'f> Lowerer<'f> {
    /// A lowering of `f` into an empty program.
    pub fn new(f: &'f SopFunction) -> Self {
        Lowerer {
            f,
            b: Builder::new(f.name.clone(), f.inputs.clone()),
            order: factor::Order::Frequency,
            syms: vec![None; f.symbols.syms.len()],
            angles: vec![None; f.symbols.angles.len()],
        }
    }

    /// The expression of symbol `s` (built on first use).
    pub fn sym(&mut self, s: SymId) -> Handle<Expr> {
        if let Some(h) = self.syms[s as usize] {
            return h;
        }
        let h = match self.f.symbols.syms[s as usize] {
            Sym::Value { array, index } => self.b.input(array as usize, index as usize),
            Sym::Sign { array, index } => {
                let x = self.b.input(array as usize, index as usize);
                self.b.add(crate::ir::Expr::Sign(x))
            }
            Sym::Cos(a) => self.angle(a).0,
            Sym::Sin(a) => self.angle(a).1,
        };
        self.syms[s as usize] = Some(h);
        h
    }

    /// `(cos, sin)` of angle `a`.
    fn angle(&mut self, a: u32) -> (Handle<Expr>, Handle<Expr>) {
        if let Some(cs) = self.angles[a as usize] {
            return cs;
        }
        let cs = match self.f.symbols.angles[a as usize] {
            Angle::Input {
                array,
                index,
                scale,
                offset,
            } => {
                let mut x = self.b.input(array as usize, index as usize);
                if scale != 1.0 {
                    let k = self.b.constant(scale);
                    x = self.b.product(k, x);
                }
                if offset != 0.0 {
                    let o = self.b.constant(offset);
                    x = self.b.sum(x, o);
                }
                (self.b.add(Expr::Cos(x)), self.b.add(Expr::Sin(x)))
            }
            Angle::Sum { a, b, minus } => {
                let (ca, sa) = self.angle(a);
                let (cb, sb) = self.angle(b);
                let cc = self.b.product(ca, cb);
                let ss = self.b.product(sa, sb);
                let sc = self.b.product(sa, cb);
                let cs = self.b.product(ca, sb);
                if minus {
                    (self.b.sum(cc, ss), self.b.difference(sc, cs))
                } else {
                    (self.b.difference(cc, ss), self.b.sum(sc, cs))
                }
            }
        };
        self.angles[a as usize] = Some(cs);
        cs
    }

    /// The product of a monomial's symbols, left to right (`None` for the empty monomial).
    pub fn mono(&mut self, mono: &Mono) -> Option<Handle<Expr>> {
        let mut acc: Option<Handle<Expr>> = None;
        for &(s, e) in mono {
            let x = self.sym(s);
            for _ in 0..e {
                acc = Some(match acc {
                    None => x,
                    Some(a) => self.b.product(a, x),
                });
            }
        }
        acc
    }

    /// A polynomial term by term: `c·x·y + c'·z + …`.
    pub fn literal(&mut self, p: &SopPoly) -> Handle<Expr> {
        let mut acc: Option<Handle<Expr>> = None;
        for t in &p.terms {
            let c = self.b.constant(t.coef);
            let term = match self.mono(&t.mono) {
                None => c,
                Some(m) => self.b.product(c, m),
            };
            acc = Some(match acc {
                None => term,
                Some(a) => self.b.sum(a, term),
            });
        }
        match acc {
            Some(h) => h,
            None => self.b.constant(0.0),
        }
    }
}

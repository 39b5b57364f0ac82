//! Exact operation counts of a program.
//!
//! Only live expressions count (those some output reaches); each counts once,
//! however many users it has, because the program computes it once.

use std::fmt;
use std::ops::Add;

use super::{Expr, Handle, Program};

/// How many operations of each kind a program performs per evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct OpCounts {
    /// Multiplications.
    pub mul: usize,
    /// Additions and subtractions.
    pub add: usize,
    /// Divisions.
    pub div: usize,
    /// Negations.
    pub neg: usize,
    /// Calls of `sin` and `cos`.
    pub trig: usize,
    /// Calls of `sqrt`.
    pub sqrt: usize,
    /// Signs (`sign(x)`, two comparisons each; Coulomb friction).
    pub sign: usize,
    /// Distinct input elements read.
    pub loads: usize,
    /// Output elements written.
    pub stores: usize,
    /// Live operations that need a temporary (everything but constants and loads).
    pub temps: usize,
}

impl OpCounts {
    /// The counts of `program`.
    pub fn of(program: &Program) -> OpCounts {
        let live = program.live();
        let mut c = OpCounts::default();
        for (h, e) in program.exprs.iter() {
            if live[h.index()] {
                c.count(e);
            }
        }
        c.stores = program.outputs.iter().map(|o| o.values.len()).sum();
        c
    }

    /// The counts of the expressions `roots` reach in `program` (no stores).
    pub fn of_roots(program: &Program, roots: &[Handle<Expr>]) -> OpCounts {
        let mut seen = vec![false; program.exprs.len()];
        for r in roots {
            seen[r.index()] = true;
        }
        let mut c = OpCounts::default();
        for i in (0..program.exprs.len()).rev() {
            if seen[i] {
                let e = program.exprs[Handle::new(i)];
                c.count(&e);
                for op in e.operands() {
                    seen[op.index()] = true;
                }
            }
        }
        c
    }

    fn count(&mut self, e: &Expr) {
        match e {
            Expr::Const(_) => return,
            Expr::Input { .. } => {
                self.loads += 1;
                return;
            }
            Expr::Cos(_) | Expr::Sin(_) => self.trig += 1,
            Expr::Sqrt(_) => self.sqrt += 1,
            Expr::Sign(_) => self.sign += 1,
            Expr::Neg(_) => self.neg += 1,
            Expr::Add(..) | Expr::Sub(..) => self.add += 1,
            Expr::Mul(..) => self.mul += 1,
            Expr::Div(..) => self.div += 1,
        }
        self.temps += 1;
    }

    /// Arithmetic operations of all kinds (mul + add + div + neg + trig + sqrt + sign).
    pub fn flops(&self) -> usize {
        self.mul + self.add + self.div + self.neg + self.trig + self.sqrt + self.sign
    }

    /// A cost that weighs operations by their rough price on a CPU (mul, add, neg 1;
    /// div 4; sqrt 6; sin/cos 20; sign 2). Passes compare costs to never make code worse.
    pub fn cost(&self) -> usize {
        self.mul
            + self.add
            + self.neg
            + 4 * self.div
            + 6 * self.sqrt
            + 20 * self.trig
            + 2 * self.sign
    }
}

impl Add for OpCounts {
    type Output = OpCounts;
    fn add(self, o: OpCounts) -> OpCounts {
        OpCounts {
            mul: self.mul + o.mul,
            add: self.add + o.add,
            div: self.div + o.div,
            neg: self.neg + o.neg,
            trig: self.trig + o.trig,
            sqrt: self.sqrt + o.sqrt,
            sign: self.sign + o.sign,
            loads: self.loads + o.loads,
            stores: self.stores + o.stores,
            temps: self.temps + o.temps,
        }
    }
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} mul, {} add, {} div, {} neg, {} sin/cos, {} sqrt, ",
            self.mul, self.add, self.div, self.neg, self.trig, self.sqrt
        )?;
        if self.sign > 0 {
            write!(f, "{} sign, ", self.sign)?;
        }
        write!(f, "{} loads, {} stores", self.loads, self.stores)
    }
}

//! Evaluation at a point.

use crate::poly::Poly;
use crate::var::Var;

/// A point at which to evaluate: `cos`/`sin` of each trig pair (computed once)
/// and the value of each plain variable.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Point {
    cos_sin: Vec<(f64, f64)>,
    plain: Vec<f64>,
}

impl Point {
    /// `angles[i]` is `q_i` of trig pair `i`, `plain[i]` the value of `Plain(i)`.
    pub fn new(angles: &[f64], plain: &[f64]) -> Point {
        Point {
            cos_sin: angles.iter().map(|a| (a.cos(), a.sin())).collect(),
            plain: plain.to_vec(),
        }
    }

    /// From precomputed `(cos q_i, sin q_i)` pairs and plain values.
    pub fn from_cos_sin(cs: &[(f64, f64)], plain: &[f64]) -> Point {
        Point {
            cos_sin: cs.to_vec(),
            plain: plain.to_vec(),
        }
    }

    /// The value of a variable; NaN when the point gives it no value.
    pub fn value(&self, v: Var) -> f64 {
        match v {
            Var::Cos(i) => self.cos_sin.get(i as usize).map_or(f64::NAN, |p| p.0),
            Var::Sin(i) => self.cos_sin.get(i as usize).map_or(f64::NAN, |p| p.1),
            Var::Plain(i) => self.plain.get(i as usize).copied().unwrap_or(f64::NAN),
        }
    }
}

impl Poly {
    /// The value at `p`. A variable the point gives no value makes the result NaN.
    pub fn eval(&self, p: &Point) -> f64 {
        let l = &*self.layout;
        // Powers of each variable up to the largest exponent its field holds.
        let tables: Vec<Vec<f64>> = (0..l.vars.len())
            .map(|k| {
                let x = p.value(l.vars[k]);
                let mut t = Vec::with_capacity(l.capacity(k) as usize + 1);
                let mut acc = 1.0;
                for _ in 0..=l.capacity(k) {
                    t.push(acc);
                    acc *= x;
                }
                t
            })
            .collect();
        self.keys
            .chunks_exact(l.stride)
            .zip(&self.coefs)
            .map(|(key, &c)| {
                tables
                    .iter()
                    .enumerate()
                    .fold(c, |acc, (k, t)| acc * t[l.get(key, k) as usize])
            })
            .sum()
    }
}

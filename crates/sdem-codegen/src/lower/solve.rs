//! Lowering a symmetric positive-definite solve `M x = τ − bias` (forward dynamics).
//!
//! `M` is factored as `M = Lᵀ·D·L` (L unit lower triangular) by eliminating
//! from the last coordinate to the first. For a kinematic tree whose joints are
//! numbered parents first, `M_ij = 0` unless one of i, j is an ancestor of the
//! other, and this order creates no fill-in: the zero pattern of `L` is that of
//! `M`'s lower triangle. Entries whose polynomial is zero are *structural* zeros
//! and generate no code at all. Each pivot is inverted once (one division per
//! coordinate); the rest is multiplications and subtractions. Then, with
//! `b = forces − bias`, `Lᵀ y = b`, `z = D⁻¹ y`, `L x = z`.
//!
//! [`Factorisation`] is the factorisation alone, for several right-hand sides
//! (the forward-dynamics derivatives solve `M X = −∂τ/∂q`, `−∂τ/∂q̇` and `I`
//! with the one factorisation that gives q̈).

use crate::ir::{Builder, Expr, Handle, OutputArray};
use crate::sop::Solve;
use crate::{Error, Result};

/// A solve that does not fit its function ([`Error::Solve`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SolveError {
    /// The matrix has not n × n entries.
    #[error("the matrix is not n x n")]
    NotSquare,
    /// A pivot is a structural zero (the matrix is singular for every state).
    #[error("pivot {0} is structurally zero")]
    ZeroPivot(usize),
    /// The solve names an output the function does not have.
    #[error("no output {0:?}")]
    MissingOutput(String),
    /// The matrix and the bias have different sizes.
    #[error("matrix and bias disagree")]
    Disagree,
    /// The forces input is missing or has another length.
    #[error("no input {name:?} of length {len}")]
    Forces {
        /// The input's name.
        name: String,
        /// Its length.
        len: usize,
    },
}

/// An entry of a matrix or vector being solved for: `None` is a structural zero.
pub type Entry = Option<Handle<Expr>>;

fn zero_or(b: &Builder, h: Handle<Expr>) -> Entry {
    match b.constant_of(h) {
        Some(0.0) => None,
        _ => Some(h),
    }
}

/// The unrolled factorisation `M = Lᵀ·D·L` of a symmetric positive-definite
/// matrix, written into a builder once and used for any number of right-hand
/// sides ([`Factorisation::solve`]).
#[derive(Clone, Debug)]
pub struct Factorisation {
    /// `l[i][j]` for `j < i`: `L`'s strict lower triangle; `l[i][i]` unused.
    l: Vec<Vec<Entry>>,
    /// `1 / D_kk`.
    recip: Vec<Handle<Expr>>,
}

impl Factorisation {
    /// Factors the `n × n` matrix `m` (row-major handles; the lower triangle is read).
    pub fn new(b: &mut Builder, m: &[Handle<Expr>], n: usize) -> Result<Factorisation> {
        if m.len() != n * n {
            return Err(SolveError::NotSquare.into());
        }
        // h[i][j] for j <= i: the working lower triangle, read from M's lower triangle.
        let mut h: Vec<Vec<Entry>> = (0..n)
            .map(|i| (0..=i).map(|j| zero_or(b, m[i * n + j])).collect())
            .collect();
        let one = b.constant(1.0);
        let mut recip: Vec<Handle<Expr>> = vec![one; n];
        for k in (0..n).rev() {
            let d = h[k][k].ok_or(Error::Solve(SolveError::ZeroPivot(k)))?;
            recip[k] = b.add(Expr::Div(one, d));
            for i in (0..k).rev() {
                let Some(hki) = h[k][i] else { continue };
                let a = b.product(hki, recip[k]);
                for j in (0..=i).rev() {
                    let Some(hkj) = h[k][j] else { continue };
                    let t = b.product(hkj, a);
                    h[i][j] = Some(match h[i][j] {
                        Some(x) => b.difference(x, t),
                        None => b.add(Expr::Neg(t)),
                    });
                }
                h[k][i] = Some(a);
            }
        }
        Ok(Factorisation { l: h, recip })
    }

    /// The solution `x` of `M x = rhs` (structural zeros in `rhs` cost nothing).
    pub fn solve(&self, b: &mut Builder, rhs: Vec<Entry>) -> Vec<Entry> {
        let (h, recip) = (&self.l, &self.recip);
        let n = recip.len();
        // Lᵀ y = rhs, from the last coordinate up.
        let mut y: Vec<Entry> = rhs;
        for i in (0..n).rev() {
            for k in i + 1..n {
                if let (Some(lki), Some(yk)) = (h[k][i], y[k]) {
                    let t = b.product(lki, yk);
                    y[i] = Some(match y[i] {
                        Some(x) => b.difference(x, t),
                        None => b.add(Expr::Neg(t)),
                    });
                }
            }
        }
        // z = D⁻¹ y, then L x = z from the first coordinate down.
        let mut x: Vec<Entry> = (0..n)
            .map(|i| y[i].map(|yi| b.product(yi, recip[i])))
            .collect();
        for i in 0..n {
            for j in 0..i {
                if let (Some(lij), Some(xj)) = (h[i][j], x[j]) {
                    let t = b.product(lij, xj);
                    x[i] = Some(match x[i] {
                        Some(v) => b.difference(v, t),
                        None => b.add(Expr::Neg(t)),
                    });
                }
            }
        }
        x
    }
}

/// Replaces the outputs named by `solve` with the solution output.
pub fn lower_solve(
    b: &mut Builder,
    outputs: Vec<OutputArray>,
    solve: &Solve,
) -> Result<Vec<OutputArray>> {
    let find = |name: &str| {
        outputs
            .iter()
            .position(|o| o.name == name)
            .ok_or_else(|| Error::Solve(SolveError::MissingOutput(name.to_string())))
    };
    let (mi, ri) = (find(&solve.matrix)?, find(&solve.bias)?);
    let n = outputs[ri].values.len();
    if outputs[mi].shape != [n, n] {
        return Err(SolveError::Disagree.into());
    }
    let fi = b
        .inputs()
        .iter()
        .position(|i| i.name == solve.forces && i.len == n)
        .ok_or_else(|| {
            Error::Solve(SolveError::Forces {
                name: solve.forces.clone(),
                len: n,
            })
        })?;
    // rhs = forces − bias (built before the factorisation: node order as ever)
    let mut rhs: Vec<Entry> = Vec::with_capacity(n);
    for (i, &v) in outputs[ri].values.iter().enumerate() {
        let f = b.input(fi, i);
        rhs.push(Some(match zero_or(b, v) {
            Some(bias) => b.difference(f, bias),
            None => f,
        }));
    }
    let fact = Factorisation::new(b, &outputs[mi].values, n)?;
    let x = fact.solve(b, rhs);
    let zero = b.constant(0.0);
    let result = OutputArray {
        name: solve.result.clone(),
        shape: vec![n],
        values: x.into_iter().map(|e| e.unwrap_or(zero)).collect(),
        symmetric: false,
    };
    let mut rest: Vec<OutputArray> = outputs
        .into_iter()
        .enumerate()
        .filter(|&(k, _)| k != mi && k != ri)
        .map(|(_, o)| o)
        .collect();
    rest.push(result);
    Ok(rest)
}

//! The polynomial type and its canonical form.

use crate::monomial::{checked_exponent, Monomial};
use crate::var::Var;

/// Relative zero tolerance of merged coefficients.
///
/// When terms with equal monomials are summed (in `+`, `-`, `*`,
/// [`Poly::add_product`], …) the result `r = Σ c_k` is dropped when
/// `|r| <= ZERO_TOLERANCE · Σ |c_k|`. The rule is relative to the summands
/// of that one sum, so a genuinely small coefficient (say `1e-20` standing
/// alone, or `1e-9` from `1 - 0.999999999`) survives, while the rounding
/// residue of a symbolic cancellation (`0.1·0.3 - 0.3·0.1` computed along two
/// paths, off by a few ulps) vanishes. The bound is 64 ulps so residue of
/// coefficients that each went through a few dozen rounded operations is
/// caught.
pub const ZERO_TOLERANCE: f64 = 64.0 * f64::EPSILON;

/// A sparse polynomial in trig pairs `c_i, s_i` and plain variables `x_i`, with
/// `f64` coefficients, always in canonical form: terms sorted by decreasing
/// [`Monomial`], equal monomials merged, no zero coefficients and no
/// `Sin(i)^2` (rewritten as `1 - Cos(i)^2`). Each value has exactly one
/// representation, so `==` is value equality.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Poly {
    /// Terms in decreasing monomial order.
    terms: Vec<(Monomial, f64)>,
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Poly {
        Poly::default()
    }

    /// The constant `1`.
    pub fn one() -> Poly {
        Poly::constant(1.0)
    }

    /// The constant `c` (zero when `c == 0`).
    pub fn constant(c: f64) -> Poly {
        Poly::term(c, Monomial::one())
    }

    /// The polynomial consisting of variable `v`.
    pub fn var(v: Var) -> Poly {
        Poly::term(1.0, Monomial::var_pow(v, 1))
    }

    /// `cos q_i`.
    pub fn cos(i: u16) -> Poly {
        Poly::var(Var::Cos(i))
    }

    /// `sin q_i`.
    pub fn sin(i: u16) -> Poly {
        Poly::var(Var::Sin(i))
    }

    /// Plain variable `x_i`.
    pub fn plain(i: u16) -> Poly {
        Poly::var(Var::Plain(i))
    }

    /// The single term `c · m`, canonicalised (`Sin(i)^2` rewritten).
    pub fn term(c: f64, m: Monomial) -> Poly {
        Poly::from_terms([(c, m)])
    }

    /// The sum of the given terms, canonicalised.
    pub fn from_terms(terms: impl IntoIterator<Item = (f64, Monomial)>) -> Poly {
        let mut raw = Vec::new();
        for (c, m) in terms {
            push_reduced(&mut raw, c, m);
        }
        Poly::from_raw(raw)
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there are no terms (the zero polynomial).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// `Some(c)` when the polynomial is the constant `c` (`Some(0.0)` for zero).
    pub fn as_constant(&self) -> Option<f64> {
        match self.terms.as_slice() {
            [] => Some(0.0),
            [(m, c)] if m.is_one() => Some(*c),
            _ => None,
        }
    }

    /// `k · self`.
    pub fn scale(&self, k: f64) -> Poly {
        if k == 0.0 {
            return Poly::zero();
        }
        Poly {
            terms: self
                .terms
                .iter()
                .map(|(m, c)| (m.clone(), c * k))
                .filter(|&(_, c)| c != 0.0)
                .collect(),
        }
    }

    /// `self^e` by repeated squaring (`self^0 = 1`).
    pub fn pow(&self, e: u32) -> Poly {
        let mut result = Poly::one();
        let mut base = self.clone();
        let mut e = e;
        while e > 0 {
            if e & 1 == 1 {
                result = &result * &base;
            }
            e >>= 1;
            if e > 0 {
                base = &base * &base;
            }
        }
        result
    }

    /// `self += a · b`, without materialising `a · b` separately.
    pub fn add_product(&mut self, a: &Poly, b: &Poly) {
        let mut raw: Vec<(Monomial, f64)> = self.terms.drain(..).collect();
        for (ma, ca) in &a.terms {
            for (mb, cb) in &b.terms {
                push_reduced(&mut raw, ca * cb, ma.mul(mb));
            }
        }
        *self = Poly::from_raw(raw);
    }

    /// `self += k · a`.
    pub fn add_scaled(&mut self, a: &Poly, k: f64) {
        *self = Poly::combine(self, 1.0, a, k);
    }

    /// The terms as `(coefficient, monomial)`, in canonical (decreasing) order.
    pub fn terms(&self) -> impl Iterator<Item = (f64, Monomial)> + '_ {
        self.terms.iter().map(|(m, c)| (*c, m.clone()))
    }

    /// The variables that occur, sorted.
    pub fn vars(&self) -> Vec<Var> {
        let mut vars: Vec<Var> = self
            .terms
            .iter()
            .flat_map(|(m, _)| m.exponents().map(|(v, _)| v))
            .collect();
        vars.sort_unstable();
        vars.dedup();
        vars
    }

    /// `ka · a + kb · b`.
    pub(crate) fn combine(a: &Poly, ka: f64, b: &Poly, kb: f64) -> Poly {
        let (x, y) = (&a.terms, &b.terms);
        let mut out = Vec::with_capacity(x.len() + y.len());
        let (mut i, mut j) = (0, 0);
        while i < x.len() && j < y.len() {
            match x[i].0.cmp(&y[j].0) {
                std::cmp::Ordering::Greater => {
                    push_nonzero(&mut out, x[i].0.clone(), ka * x[i].1);
                    i += 1;
                }
                std::cmp::Ordering::Less => {
                    push_nonzero(&mut out, y[j].0.clone(), kb * y[j].1);
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    let (p, q) = (ka * x[i].1, kb * y[j].1);
                    if let Some(c) = settle(p + q, p.abs() + q.abs()) {
                        out.push((x[i].0.clone(), c));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        for (m, c) in &x[i..] {
            push_nonzero(&mut out, m.clone(), ka * c);
        }
        for (m, c) in &y[j..] {
            push_nonzero(&mut out, m.clone(), kb * c);
        }
        Poly { terms: out }
    }

    /// The product `a · b`.
    pub(crate) fn product(a: &Poly, b: &Poly) -> Poly {
        let mut raw = Vec::with_capacity(a.len() * b.len());
        for (ma, ca) in &a.terms {
            for (mb, cb) in &b.terms {
                push_reduced(&mut raw, ca * cb, ma.mul(mb));
            }
        }
        Poly::from_raw(raw)
    }

    /// Sorts and merges terms whose monomials are already reduced.
    fn from_raw(mut raw: Vec<(Monomial, f64)>) -> Poly {
        raw.sort_by(|x, y| y.0.cmp(&x.0));
        let mut terms: Vec<(Monomial, f64)> = Vec::with_capacity(raw.len());
        let mut iter = raw.into_iter().peekable();
        while let Some((m, c)) = iter.next() {
            let (mut sum, mut mag) = (c, c.abs());
            while let Some((_, c2)) = iter.next_if(|(m2, _)| *m2 == m) {
                sum += c2;
                mag += c2.abs();
            }
            if let Some(c) = settle(sum, mag) {
                terms.push((m, c));
            }
        }
        Poly { terms }
    }
}

/// Applies the zero tolerance to a sum `sum` of summands with `Σ|c| = mag`.
pub(crate) fn settle(sum: f64, mag: f64) -> Option<f64> {
    if sum == 0.0 || sum.abs() <= ZERO_TOLERANCE * mag {
        None
    } else {
        Some(sum)
    }
}

fn push_nonzero(out: &mut Vec<(Monomial, f64)>, m: Monomial, c: f64) {
    if c != 0.0 {
        out.push((m, c));
    }
}

/// Pushes `c · m` with every `Sin(i)^e` (`e >= 2`) rewritten through
/// `s² = 1 - c²`, i.e. `s^e = s^(e mod 2) · Σ_j C(k,j) (-1)^j c^(2j)`, `k = e/2`.
pub(crate) fn push_reduced(out: &mut Vec<(Monomial, f64)>, c: f64, m: Monomial) {
    if c == 0.0 {
        return;
    }
    if !m
        .exponents()
        .any(|(v, e)| matches!(v, Var::Sin(_)) && e >= 2)
    {
        out.push((m, c));
        return;
    }
    // Expand pair by pair.
    let mut partial: Vec<(Vec<(Var, u32)>, f64)> = vec![(Vec::new(), c)];
    let factors = m.factors();
    let mut k = 0;
    while k < factors.len() {
        let (v, e) = factors[k];
        if let Var::Sin(i) = v {
            if e >= 2 {
                let half = e / 2;
                let cos_e = factors
                    .iter()
                    .find(|&&(w, _)| w == Var::Cos(i))
                    .map_or(0, |&(_, e)| e);
                let mut next = Vec::with_capacity(partial.len() * (half as usize + 1));
                for (base, coef) in &partial {
                    let mut binom = 1.0f64;
                    for j in 0..=half {
                        let mut f = base.clone();
                        let ce = checked_exponent(cos_e as u64 + 2 * j as u64);
                        f.push((Var::Cos(i), ce));
                        if e % 2 == 1 {
                            f.push((v, 1));
                        }
                        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                        next.push((f, coef * binom * sign));
                        binom = binom * (half - j) as f64 / (j + 1) as f64;
                    }
                }
                partial = next;
                k += 1;
                continue;
            }
        }
        // Cos(i) of a pair whose Sin(i)^2 gets rewritten is folded in there.
        let rewritten_later = match v {
            Var::Cos(i) => factors.iter().any(|&(w, we)| w == Var::Sin(i) && we >= 2),
            _ => false,
        };
        if !rewritten_later {
            for (base, _) in partial.iter_mut() {
                base.push((v, e));
            }
        }
        k += 1;
    }
    for (f, coef) in partial {
        if coef != 0.0 {
            out.push((Monomial::from_exponents(f), coef));
        }
    }
}

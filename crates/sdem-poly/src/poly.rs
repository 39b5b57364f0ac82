//! The polynomial type, its packed representation and canonical form.

use std::collections::BTreeMap;
use std::fmt;
use std::sync::Arc;

use crate::kernel::{self, by_stride, Flat, Rewrite};
use crate::layout::{bit_len, Layout};
use crate::monomial::{checked_exponent, Monomial};
use crate::var::Var;

/// A sparse polynomial in trig pairs `c_i, s_i` and plain variables `x_i`, with
/// `f64` coefficients, always in canonical form: terms sorted by decreasing
/// [`Monomial`], equal monomials merged, no zero coefficients and no
/// `Sin(i)^2` (rewritten as `1 - Cos(i)^2`). Each value has exactly one
/// representation, so `==` is value equality.
///
/// Internally the terms are packed keys in a per-polynomial layout (see the
/// crate documentation); the layout is canonical too (exactly the variables
/// that occur, each field exactly as wide as its largest exponent needs).
#[derive(Clone, PartialEq)]
pub struct Poly {
    pub(crate) layout: Arc<Layout>,
    /// Packed keys, `layout.stride` words per term, decreasing.
    pub(crate) keys: Vec<u64>,
    pub(crate) coefs: Vec<f64>,
}

impl Default for Poly {
    fn default() -> Poly {
        Poly::zero()
    }
}

impl fmt::Debug for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Poly({self})")
    }
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Poly {
        Poly {
            layout: Layout::empty(),
            keys: Vec::new(),
            coefs: Vec::new(),
        }
    }

    /// The constant `1`.
    pub fn one() -> Poly {
        Poly::constant(1.0)
    }

    /// The constant `c` (zero when `c == 0`).
    pub fn constant(c: f64) -> Poly {
        if c == 0.0 {
            return Poly::zero();
        }
        Poly {
            layout: Layout::empty(),
            keys: vec![0],
            coefs: vec![c],
        }
    }

    /// The polynomial consisting of variable `v`.
    pub fn var(v: Var) -> Poly {
        let layout = Layout::new(vec![v], vec![1]);
        let mut key = vec![0; layout.stride];
        layout.add(&mut key, 0, 1);
        Poly {
            layout: Arc::new(layout),
            keys: key,
            coefs: vec![1.0],
        }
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
        let mut max: BTreeMap<Var, u32> = BTreeMap::new();
        for (m, _) in &raw {
            for (v, e) in m.exponents() {
                let slot = max.entry(v).or_insert(0);
                *slot = (*slot).max(e);
            }
        }
        let layout = Layout::new(
            max.keys().copied().collect(),
            max.values().map(|&e| bit_len(e as u64)).collect(),
        );
        let mut keys = vec![0u64; raw.len() * layout.stride];
        let mut coefs = Vec::with_capacity(raw.len());
        for ((m, c), key) in raw.iter().zip(keys.chunks_exact_mut(layout.stride)) {
            for (v, e) in m.exponents() {
                let k = layout.index(v).expect("layout covers every variable");
                layout.add(key, k, e as u64);
            }
            coefs.push(*c);
        }
        let flat = by_stride!(layout.stride, kernel::collect(&keys, &coefs));
        Poly::from_flat(Arc::new(layout), flat)
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.coefs.is_empty()
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.coefs.len()
    }

    /// Whether there are no terms (the zero polynomial).
    pub fn is_empty(&self) -> bool {
        self.coefs.is_empty()
    }

    /// `Some(c)` when the polynomial is the constant `c` (`Some(0.0)` for zero).
    pub fn as_constant(&self) -> Option<f64> {
        match self.coefs.as_slice() {
            [] => Some(0.0),
            [c] if self.layout.vars.is_empty() => Some(*c),
            _ => None,
        }
    }

    /// `k · self`.
    pub fn scale(&self, k: f64) -> Poly {
        if k == 0.0 || self.is_zero() {
            return Poly::zero();
        }
        let coefs: Vec<f64> = self.coefs.iter().map(|c| c * k).collect();
        if coefs.iter().all(|&c| c != 0.0) {
            return Poly {
                layout: self.layout.clone(),
                keys: self.keys.clone(),
                coefs,
            };
        }
        // Some products underflowed to zero: drop them.
        let stride = self.layout.stride;
        let mut keys = Vec::with_capacity(self.keys.len());
        let mut kept = Vec::with_capacity(coefs.len());
        for (key, c) in self.keys.chunks_exact(stride).zip(coefs) {
            if c != 0.0 {
                keys.extend_from_slice(key);
                kept.push(c);
            }
        }
        Poly::from_flat(self.layout.clone(), (keys, kept))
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

    /// `self += a · b`: the product is formed in a hash table and merged into
    /// `self` in one linear pass.
    pub fn add_product(&mut self, a: &Poly, b: &Poly) {
        let p = Poly::product(a, b);
        *self = Poly::combine(self, 1.0, &p, 1.0);
    }

    /// `self += k · a`.
    pub fn add_scaled(&mut self, a: &Poly, k: f64) {
        *self = Poly::combine(self, 1.0, a, k);
    }

    /// The coefficients, in the order of [`Poly::terms`], without building monomials.
    ///
    /// ```
    /// use sdem_poly::Poly;
    /// let p = Poly::plain(0).scale(2.0) + Poly::constant(3.0);
    /// let mut c = p.coefficients().to_vec();
    /// c.sort_by(f64::total_cmp);
    /// assert_eq!(c, [2.0, 3.0]);
    /// ```
    pub fn coefficients(&self) -> &[f64] {
        &self.coefs
    }

    /// The terms as `(coefficient, monomial)`, in canonical (decreasing) order.
    pub fn terms(&self) -> impl Iterator<Item = (f64, Monomial)> + '_ {
        let layout = &*self.layout;
        let mut factors: Vec<(Var, u32)> = Vec::with_capacity(layout.vars.len());
        self.keys
            .chunks_exact(layout.stride)
            .zip(&self.coefs)
            .map(move |(key, &c)| {
                factors.clear();
                for (k, &v) in layout.vars.iter().enumerate() {
                    let e = layout.get(key, k);
                    if e > 0 {
                        factors.push((v, e as u32));
                    }
                }
                (c, Monomial::from_sorted(&factors))
            })
    }

    /// The variables that occur, sorted.
    pub fn vars(&self) -> Vec<Var> {
        self.layout.vars.clone()
    }

    /// The largest exponent of each variable that occurs, sorted by variable.
    pub(crate) fn max_exponents(&self) -> Vec<(Var, u32)> {
        let l = &*self.layout;
        let mut max = vec![0u64; l.vars.len()];
        for key in self.keys.chunks_exact(l.stride) {
            for (k, m) in max.iter_mut().enumerate() {
                *m = (*m).max(l.get(key, k));
            }
        }
        l.vars
            .iter()
            .copied()
            .zip(max.into_iter().map(|m| m as u32))
            .collect()
    }

    /// `ka · a + kb · b`.
    pub(crate) fn combine(a: &Poly, ka: f64, b: &Poly, kb: f64) -> Poly {
        if b.is_zero() || kb == 0.0 {
            return a.scale(ka);
        }
        if a.is_zero() || ka == 0.0 {
            return b.scale(kb);
        }
        let layout = if a.layout == b.layout {
            a.layout.clone()
        } else {
            Arc::new(a.layout.union(&b.layout))
        };
        let ra = a.layout.repack(&a.keys, &layout);
        let rb = b.layout.repack(&b.keys, &layout);
        let flat = by_stride!(
            layout.stride,
            kernel::merge(&ra, &a.coefs, ka, &rb, &b.coefs, kb)
        );
        Poly::from_flat(layout, flat)
    }

    /// The product `a · b`.
    pub(crate) fn product(a: &Poly, b: &Poly) -> Poly {
        if a.is_zero() || b.is_zero() {
            return Poly::zero();
        }
        if let Some(c) = a.as_constant() {
            return b.scale(c);
        }
        if let Some(c) = b.as_constant() {
            return a.scale(c);
        }
        let (la, lb) = (&*a.layout, &*b.layout);
        // Field bounds: the sum of the factors' capacities; a pair whose sine
        // occurs in both may also gain c^2 from s^2 = 1 - c^2.
        let mut bound: BTreeMap<Var, u64> = BTreeMap::new();
        for l in [la, lb] {
            for k in 0..l.vars.len() {
                *bound.entry(l.vars[k]).or_insert(0) += l.capacity(k);
            }
        }
        let shared: Vec<u16> = la
            .vars
            .iter()
            .filter_map(|&v| match v {
                Var::Sin(i) if lb.index(v).is_some() => Some(i),
                _ => None,
            })
            .collect();
        for &i in &shared {
            *bound.entry(Var::Cos(i)).or_insert(0) += 2;
        }
        let layout = Layout::new(
            bound.keys().copied().collect(),
            bound.values().map(|&e| bit_len(e)).collect(),
        );
        let rw: Vec<Rewrite> = shared
            .iter()
            .map(|&i| {
                let ks = layout.index(Var::Sin(i)).expect("sine in layout");
                let kc = layout.index(Var::Cos(i)).expect("cosine in layout");
                Rewrite {
                    sin_word: layout.word[ks],
                    sin_hi: 2 << layout.shift[ks],
                    cos_word: layout.word[kc],
                    cos_two: 2 << layout.shift[kc],
                }
            })
            .collect();
        let ka = la.repack(&a.keys, &layout);
        let kb = lb.repack(&b.keys, &layout);
        let flat = by_stride!(
            layout.stride,
            kernel::product(&ka, &a.coefs, &kb, &b.coefs, &rw)
        );
        Poly::from_flat(Arc::new(layout), flat)
    }

    /// Wraps sorted, merged terms in `layout`, tightening the layout to the
    /// variables and exponents that remain.
    pub(crate) fn from_flat(layout: Arc<Layout>, (keys, coefs): Flat) -> Poly {
        if coefs.is_empty() {
            return Poly::zero();
        }
        let stride = layout.stride;
        let mut or = vec![0u64; stride];
        for key in keys.chunks_exact(stride) {
            for (o, w) in or.iter_mut().zip(key) {
                *o |= w;
            }
        }
        match layout.tightened(&or) {
            None => Poly {
                layout,
                keys,
                coefs,
            },
            Some(tight) => {
                let keys = layout.repack(&keys, &tight).into_owned();
                Poly {
                    layout: Arc::new(tight),
                    keys,
                    coefs,
                }
            }
        }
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
    let factors = m.factors();
    let cos_of = |i: u16| {
        factors
            .iter()
            .find(|&&(w, _)| w == Var::Cos(i))
            .map_or(0, |&(_, e)| e)
    };
    let rewritten = |i: u16| factors.iter().any(|&(w, e)| w == Var::Sin(i) && e >= 2);
    // Expand pair by pair.
    let mut partial: Vec<(Vec<(Var, u32)>, f64)> = vec![(Vec::new(), c)];
    for &(v, e) in factors {
        match v {
            Var::Sin(i) if e >= 2 => {
                let half = e / 2;
                let mut next = Vec::with_capacity(partial.len() * (half as usize + 1));
                for (base, coef) in &partial {
                    let mut binom = 1.0f64;
                    for j in 0..=half {
                        let mut f = base.clone();
                        f.push((
                            Var::Cos(i),
                            checked_exponent(cos_of(i) as u64 + 2 * j as u64),
                        ));
                        if e % 2 == 1 {
                            f.push((v, 1));
                        }
                        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                        next.push((f, coef * binom * sign));
                        binom = binom * (half - j) as f64 / (j + 1) as f64;
                    }
                }
                partial = next;
            }
            // The cosine of a pair whose sine is rewritten is folded in there.
            Var::Cos(i) if rewritten(i) => {}
            _ => {
                for (base, _) in partial.iter_mut() {
                    base.push((v, e));
                }
            }
        }
    }
    for (f, coef) in partial {
        if coef != 0.0 {
            out.push((Monomial::from_exponents(f), coef));
        }
    }
}

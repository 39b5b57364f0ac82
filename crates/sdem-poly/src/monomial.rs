//! Monomials: products of variables with exponents.

use std::cmp::Ordering;

use crate::var::{Var, MAX_EXPONENT};

/// A monomial: a product of variables with positive exponents.
///
/// The order of monomials (`Ord`) is the ring's term order: lexicographic on
/// exponent vectors with the variables in [`Var`] order, so `c0 > c1 > s0 >
/// x0 > 1` and `c0^2 > c0*c1`. A [`crate::Poly`] lists its terms from the
/// greatest monomial down.
#[derive(Clone, Default)]
pub struct Monomial {
    /// Nonzero exponents, sorted by variable.
    factors: Factors,
}

/// Factors held inline without allocation up to this many.
const INLINE: usize = 6;

/// The factor list of a monomial: inline when short, on the heap otherwise.
#[derive(Clone)]
enum Factors {
    Inline(u8, [(Var, u32); INLINE]),
    Heap(Vec<(Var, u32)>),
}

impl Default for Factors {
    fn default() -> Factors {
        Factors::Inline(0, [(Var::Cos(0), 0); INLINE])
    }
}

impl Factors {
    fn from_slice(f: &[(Var, u32)]) -> Factors {
        if f.len() <= INLINE {
            let mut items = [(Var::Cos(0), 0); INLINE];
            items[..f.len()].copy_from_slice(f);
            Factors::Inline(f.len() as u8, items)
        } else {
            Factors::Heap(f.to_vec())
        }
    }

    fn as_slice(&self) -> &[(Var, u32)] {
        match self {
            Factors::Inline(n, items) => &items[..*n as usize],
            Factors::Heap(v) => v,
        }
    }
}

impl PartialEq for Monomial {
    fn eq(&self, other: &Monomial) -> bool {
        self.factors.as_slice() == other.factors.as_slice()
    }
}

impl Eq for Monomial {}

impl std::hash::Hash for Monomial {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.factors.as_slice().hash(state);
    }
}

impl std::fmt::Debug for Monomial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.factors.as_slice()).finish()
    }
}

impl Monomial {
    /// The empty product, `1`.
    pub fn one() -> Monomial {
        Monomial::default()
    }

    /// The monomial `v^e` (`1` when `e == 0`).
    ///
    /// # Panics
    /// If `e` exceeds [`MAX_EXPONENT`].
    pub fn var_pow(v: Var, e: u32) -> Monomial {
        Monomial::from_exponents([(v, e)])
    }

    /// The product of the given powers; repeated variables add up, zero
    /// exponents vanish.
    ///
    /// # Panics
    /// If an exponent exceeds [`MAX_EXPONENT`].
    pub fn from_exponents(powers: impl IntoIterator<Item = (Var, u32)>) -> Monomial {
        let mut factors: Vec<(Var, u32)> = powers.into_iter().filter(|&(_, e)| e > 0).collect();
        factors.sort_unstable_by_key(|&(v, _)| v);
        let mut merged: Vec<(Var, u32)> = Vec::with_capacity(factors.len());
        for (v, e) in factors {
            match merged.last_mut() {
                Some((last, le)) if *last == v => *le = checked_exponent(*le as u64 + e as u64),
                _ => merged.push((v, checked_exponent(e as u64))),
            }
        }
        Monomial {
            factors: Factors::from_slice(&merged),
        }
    }

    /// The nonzero exponents, sorted by variable.
    pub fn exponents(&self) -> impl Iterator<Item = (Var, u32)> + '_ {
        self.factors.as_slice().iter().copied()
    }

    /// The exponent of `v` (0 when absent).
    pub fn exponent(&self, v: Var) -> u32 {
        let f = self.factors.as_slice();
        match f.binary_search_by_key(&v, |&(w, _)| w) {
            Ok(k) => f[k].1,
            Err(_) => 0,
        }
    }

    /// Total degree: the sum of the exponents.
    pub fn degree(&self) -> u32 {
        self.factors.as_slice().iter().map(|&(_, e)| e).sum()
    }

    /// Whether this is the empty product `1`.
    pub fn is_one(&self) -> bool {
        self.factors.as_slice().is_empty()
    }

    /// The product of two monomials (exponents add; no `Sin(i)^2` rewriting).
    ///
    /// # Panics
    /// If an exponent of the product exceeds [`MAX_EXPONENT`].
    pub fn mul(&self, other: &Monomial) -> Monomial {
        Monomial::from_exponents(self.exponents().chain(other.exponents()))
    }

    /// From factors already sorted by variable with nonzero exponents.
    pub(crate) fn from_sorted(factors: &[(Var, u32)]) -> Monomial {
        debug_assert!(factors.windows(2).all(|w| w[0].0 < w[1].0));
        Monomial {
            factors: Factors::from_slice(factors),
        }
    }

    pub(crate) fn factors(&self) -> &[(Var, u32)] {
        self.factors.as_slice()
    }
}

/// Checks an exponent against [`MAX_EXPONENT`].
pub(crate) fn checked_exponent(e: u64) -> u32 {
    assert!(
        e <= MAX_EXPONENT as u64,
        "sdem-poly: exponent {e} exceeds MAX_EXPONENT ({MAX_EXPONENT})"
    );
    e as u32
}

impl Ord for Monomial {
    fn cmp(&self, other: &Monomial) -> Ordering {
        let (a, b) = (self.factors.as_slice(), other.factors.as_slice());
        for k in 0..a.len().min(b.len()) {
            let ((va, ea), (vb, eb)) = (a[k], b[k]);
            if va != vb {
                // The one holding the earlier variable has the larger exponent there.
                return if va < vb {
                    Ordering::Greater
                } else {
                    Ordering::Less
                };
            }
            if ea != eb {
                return ea.cmp(&eb);
            }
        }
        a.len().cmp(&b.len())
    }
}

impl PartialOrd for Monomial {
    fn partial_cmp(&self, other: &Monomial) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_lexicographic_in_var_order() {
        let c0 = Monomial::var_pow(Var::Cos(0), 1);
        let c1 = Monomial::var_pow(Var::Cos(1), 1);
        let s0 = Monomial::var_pow(Var::Sin(0), 1);
        let x0 = Monomial::var_pow(Var::Plain(0), 1);
        let c0sq = Monomial::var_pow(Var::Cos(0), 2);
        let c0c1 = c0.mul(&c1);
        assert!(c0 > c1 && c1 > s0 && s0 > x0 && x0 > Monomial::one());
        assert!(c0sq > c0c1 && c0c1 > c0);
        assert_eq!(c0c1.exponent(Var::Cos(1)), 1);
        assert_eq!(c0c1.degree(), 2);
        assert!(Monomial::var_pow(x0.factors()[0].0, 0).is_one());
    }
}

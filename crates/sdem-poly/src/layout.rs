//! Packed exponent layouts.
//!
//! A [`Layout`] lists the variables of one polynomial (sorted in [`Var`]
//! order) and gives each a bit field in a key of `stride` 64-bit words. Fields
//! are placed from the most significant bit of word 0 downwards and never
//! straddle a word, so comparing keys word by word as unsigned integers is the
//! lexicographic order of exponent vectors — the monomial order — whatever
//! the widths are. Multiplying monomials is word-wise addition as long as no
//! field overflows, which the product layout guarantees by sizing fields for
//! the sum of the factors' largest exponents.

use std::borrow::Cow;
use std::sync::{Arc, OnceLock};

use crate::var::{Var, MAX_EXPONENT};

/// Key sizes (in words) the kernels are compiled for; a layout's stride is
/// rounded up to one of them.
pub(crate) const STRIDES: [usize; 9] = [1, 2, 3, 4, 6, 8, 16, 32, 64];

/// Variables, field widths and field positions of packed keys.
#[derive(Clone, PartialEq, Eq, Debug)]
pub(crate) struct Layout {
    /// Variables in increasing order.
    pub vars: Vec<Var>,
    /// Field width in bits of each variable.
    pub widths: Vec<u8>,
    /// Word index of each field.
    pub word: Vec<usize>,
    /// Shift of each field's lowest bit within its word.
    pub shift: Vec<u32>,
    /// Words per key.
    pub stride: usize,
}

/// Number of bits needed to hold `e`.
pub(crate) fn bit_len(e: u64) -> u8 {
    (64 - e.leading_zeros()) as u8
}

impl Layout {
    /// Places fields of the given widths for `vars` (sorted, distinct).
    ///
    /// # Panics
    /// When the fields need more than 64 words (4096 bits).
    pub fn new(vars: Vec<Var>, widths: Vec<u8>) -> Layout {
        debug_assert!(vars.windows(2).all(|w| w[0] < w[1]));
        let mut word = Vec::with_capacity(vars.len());
        let mut shift = Vec::with_capacity(vars.len());
        let (mut current, mut free) = (0usize, 64u32);
        for &w in &widths {
            let w = w as u32;
            if w > free {
                current += 1;
                free = 64;
            }
            free -= w;
            word.push(current);
            shift.push(free);
        }
        let needed = current + 1;
        let stride = *STRIDES.iter().find(|&&s| s >= needed).unwrap_or_else(|| {
            panic!("sdem-poly: a polynomial's exponents need {needed} words, more than 64")
        });
        Layout {
            vars,
            widths,
            word,
            shift,
            stride,
        }
    }

    /// The shared layout without variables.
    pub fn empty() -> Arc<Layout> {
        static EMPTY: OnceLock<Arc<Layout>> = OnceLock::new();
        EMPTY
            .get_or_init(|| Arc::new(Layout::new(Vec::new(), Vec::new())))
            .clone()
    }

    /// Index of `v` among the fields.
    pub fn index(&self, v: Var) -> Option<usize> {
        self.vars.binary_search(&v).ok()
    }

    /// Field `k` of `key`.
    #[inline]
    pub fn get(&self, key: &[u64], k: usize) -> u64 {
        (key[self.word[k]] >> self.shift[k]) & ((1u64 << self.widths[k]) - 1)
    }

    /// Adds `value` to field `k` of `key` (the field must have room).
    #[inline]
    pub fn add(&self, key: &mut [u64], k: usize, value: u64) {
        key[self.word[k]] += value << self.shift[k];
    }

    /// Sets field `k` of `key` to zero.
    #[inline]
    pub fn clear(&self, key: &mut [u64], k: usize) {
        key[self.word[k]] &= !(((1u64 << self.widths[k]) - 1) << self.shift[k]);
    }

    /// Largest exponent field `k` can hold.
    pub fn capacity(&self, k: usize) -> u64 {
        (1u64 << self.widths[k]) - 1
    }

    /// The tightest layout for keys whose bitwise OR is `or`: variables whose
    /// field is zero everywhere go, the others get exactly the bits their
    /// largest exponent needs. `None` when that is this layout.
    ///
    /// # Panics
    /// When an exponent exceeds [`MAX_EXPONENT`].
    pub fn tightened(&self, or: &[u64]) -> Option<Layout> {
        if (0..self.vars.len()).all(|k| bit_len(self.get(or, k)) == self.widths[k]) {
            return None;
        }
        let mut vars = Vec::with_capacity(self.vars.len());
        let mut widths = Vec::with_capacity(self.vars.len());
        let mut same = true;
        for k in 0..self.vars.len() {
            let w = bit_len(self.get(or, k));
            assert!(
                w <= bit_len(MAX_EXPONENT as u64),
                "sdem-poly: an exponent of {} exceeds MAX_EXPONENT ({MAX_EXPONENT})",
                match self.vars[k] {
                    Var::Cos(i) => format!("c{i}"),
                    Var::Sin(i) => format!("s{i}"),
                    Var::Plain(i) => format!("x{i}"),
                }
            );
            same &= w == self.widths[k];
            if w > 0 {
                vars.push(self.vars[k]);
                widths.push(w);
            }
        }
        (!same).then(|| Layout::new(vars, widths))
    }

    /// The layout holding both `self` and `other` (union of variables, wider
    /// field of each).
    pub fn union(&self, other: &Layout) -> Layout {
        self.merged(other, |wa, wb| wa.max(wb))
    }

    /// Union of variables with field widths `f(width_self, width_other)`
    /// (width 0 for a variable that is absent).
    pub fn merged(&self, other: &Layout, f: impl Fn(u8, u8) -> u8) -> Layout {
        let (mut i, mut j) = (0, 0);
        let mut vars = Vec::with_capacity(self.vars.len() + other.vars.len());
        let mut widths = Vec::with_capacity(self.vars.len() + other.vars.len());
        while i < self.vars.len() || j < other.vars.len() {
            let a = self.vars.get(i).copied();
            let b = other.vars.get(j).copied();
            let (v, wa, wb) = match (a, b) {
                (Some(x), Some(y)) if x == y => {
                    i += 1;
                    j += 1;
                    (x, self.widths[i - 1], other.widths[j - 1])
                }
                (Some(x), Some(y)) if x < y => {
                    i += 1;
                    (x, self.widths[i - 1], 0)
                }
                (Some(x), None) => {
                    i += 1;
                    (x, self.widths[i - 1], 0)
                }
                (_, Some(y)) => {
                    j += 1;
                    (y, 0, other.widths[j - 1])
                }
                (None, None) => unreachable!(),
            };
            vars.push(v);
            widths.push(f(wa, wb));
        }
        Layout::new(vars, widths)
    }

    /// Moves keys from layout `self` to layout `to`, which must hold the
    /// exponents present; variables missing from `to` must be zero in `keys`.
    /// Borrows the keys when the layouts are the same.
    pub fn repack<'a>(&self, keys: &'a [u64], to: &Layout) -> Cow<'a, [u64]> {
        if self == to {
            return Cow::Borrowed(keys);
        }
        // Runs of fields that sit next to each other in both layouts (the
        // lower ones exactly as wide in `to`) move as one masked chunk.
        let mut runs: Vec<(usize, u32, u32, usize, u32)> = Vec::with_capacity(self.vars.len());
        for k in 0..self.vars.len() {
            let Some(t) = to.index(self.vars[k]) else {
                continue;
            };
            let (sw, ss, w, dw, ds) = (
                self.word[k],
                self.shift[k],
                self.widths[k] as u32,
                to.word[t],
                to.shift[t],
            );
            match runs.last_mut() {
                Some(r)
                    if r.0 == sw
                        && r.3 == dw
                        && ss + w == r.1
                        && ds + w == r.4
                        && to.widths[t] as u32 == w =>
                {
                    r.1 = ss;
                    r.2 += w;
                    r.4 = ds;
                }
                _ => runs.push((sw, ss, w, dw, ds)),
            }
        }
        let moves: Vec<(usize, u32, u64, usize, u32)> = runs
            .into_iter()
            .map(|(sw, ss, len, dw, ds)| (sw, ss, u64::MAX >> (64 - len), dw, ds))
            .collect();
        let n = keys.len() / self.stride;
        let mut out = vec![0u64; n * to.stride];
        for (src, dst) in keys
            .chunks_exact(self.stride)
            .zip(out.chunks_exact_mut(to.stride))
        {
            for &(sw, ss, mask, dw, ds) in &moves {
                dst[dw] |= ((src[sw] >> ss) & mask) << ds;
            }
        }
        Cow::Owned(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_fill_words_from_the_top_without_straddling() {
        let vars: Vec<Var> = (0..30).map(Var::Cos).collect();
        let l = Layout::new(vars, vec![3; 30]);
        assert_eq!((l.word[0], l.shift[0]), (0, 61));
        assert_eq!((l.word[20], l.shift[20]), (0, 1));
        assert_eq!((l.word[21], l.shift[21]), (1, 61));
        assert_eq!(l.stride, 2);
        let wide = Layout::new((0..100).map(Var::Plain).collect(), vec![16; 100]);
        assert_eq!(wide.stride, 32);
    }

    #[test]
    fn repack_and_tighten_round_trip() {
        let a = Layout::new(vec![Var::Cos(0), Var::Sin(3)], vec![2, 1]);
        let b = Layout::new(vec![Var::Cos(0), Var::Sin(1), Var::Sin(3)], vec![5, 4, 1]);
        let mut key = vec![0u64; a.stride];
        a.add(&mut key, 0, 3);
        a.add(&mut key, 1, 1);
        let moved = a.repack(&key, &b);
        assert_eq!(
            (b.get(&moved, 0), b.get(&moved, 1), b.get(&moved, 2)),
            (3, 0, 1)
        );
        let tight = b.tightened(&moved).unwrap();
        // Inserting a variable moves the fields below it as one run.
        let many: Vec<Var> = (0..12).map(|i| Var::Plain(2 * i)).collect();
        let c = Layout::new(many.clone(), vec![3; 12]);
        let mut with_new = many.clone();
        with_new.insert(4, Var::Plain(7));
        let d = Layout::new(with_new.clone(), [vec![3; 4], vec![2], vec![3; 8]].concat());
        let mut key12 = vec![0u64; c.stride];
        for k in 0..12 {
            c.add(&mut key12, k, (k as u64 * 5) % 8);
        }
        let moved12 = c.repack(&key12, &d);
        for (k, &v) in many.iter().enumerate() {
            let t = d.index(v).unwrap();
            assert_eq!(d.get(&moved12, t), (k as u64 * 5) % 8);
        }
        assert_eq!(d.get(&moved12, 4), 0);
        assert_eq!(&*d.repack(&moved12, &c), &key12[..]);
        assert_eq!(tight, a);
        assert!(a.tightened(&key).is_none());
    }
}

//! The hot loops on packed keys, compiled once per key size `N` (in words).
//!
//! Keys arrive as flat `&[u64]` slices of stride `N` and are viewed as
//! `[u64; N]` arrays, so comparisons, hashing and the word-wise addition that
//! multiplies monomials unroll completely.

/// Relative zero tolerance of merged coefficients.
///
/// When terms with equal monomials are summed (in `+`, `-`, `*`,
/// [`crate::Poly::add_product`], …) the result `r = Σ c_k` is dropped when
/// `|r| <= ZERO_TOLERANCE · Σ |c_k|`. The rule is relative to the summands
/// of that one sum, so a genuinely small coefficient (say `1e-20` standing
/// alone, or `1e-9` from `1 - 0.999999999`) survives, while the rounding
/// residue of a symbolic cancellation (`0.1·3 - 0.3`, off by an ulp, or
/// products of rounded constants summed along different paths) vanishes.
/// The bound is 64 ulps so that residue of coefficients that each went
/// through a few dozen rounded operations is caught.
pub const ZERO_TOLERANCE: f64 = 64.0 * f64::EPSILON;

/// Applies the zero tolerance to a sum `sum` of summands with `Σ|c| = mag`.
#[inline(always)]
pub(crate) fn settle(sum: f64, mag: f64) -> Option<f64> {
    if sum == 0.0 || sum.abs() <= ZERO_TOLERANCE * mag {
        None
    } else {
        Some(sum)
    }
}

/// Calls `$f::<N>(args)` with `N` the given stride (one of `layout::STRIDES`).
macro_rules! by_stride {
    ($stride:expr, $($f:ident)::+($($arg:expr),* $(,)?)) => {
        match $stride {
            1 => $($f)::+::<1>($($arg),*),
            2 => $($f)::+::<2>($($arg),*),
            3 => $($f)::+::<3>($($arg),*),
            4 => $($f)::+::<4>($($arg),*),
            6 => $($f)::+::<6>($($arg),*),
            8 => $($f)::+::<8>($($arg),*),
            16 => $($f)::+::<16>($($arg),*),
            32 => $($f)::+::<32>($($arg),*),
            64 => $($f)::+::<64>($($arg),*),
            other => unreachable!("stride {other} is not one of layout::STRIDES"),
        }
    };
}
pub(crate) use by_stride;

/// Flat keys and their coefficients.
pub(crate) type Flat = (Vec<u64>, Vec<f64>);

/// How to rewrite `Sin(i)^2` of one pair in a product layout: when the high
/// bit `sin_hi` of the sine field is set (exponent 2), clear it (`s^0`) and
/// emit the term again with `cos_two` (`c^2`) added and the sign flipped.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rewrite {
    pub sin_word: usize,
    pub sin_hi: u64,
    pub cos_word: usize,
    pub cos_two: u64,
}

#[derive(Clone, Copy)]
struct Slot<const N: usize> {
    key: [u64; N],
    sum: f64,
    /// Σ|c| of the summands; negative marks an empty slot.
    mag: f64,
}

impl<const N: usize> Slot<N> {
    #[inline(always)]
    fn is_empty(&self) -> bool {
        self.mag < 0.0
    }
}

/// Open-addressing hash table summing coefficients by key.
struct Accumulator<const N: usize> {
    slots: Vec<Slot<N>>,
    len: usize,
    bits: u32,
}

const EMPTY_MAG: f64 = -1.0;

/// Multiplier of word `w` in the key hash.
#[inline(always)]
const fn multiplier(w: usize) -> u64 {
    (0x9E37_79B9_7F4A_7C15u64 ^ (w as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93)) | 1
}

/// A hash that is linear in the key words: `hash(x + y) = hash(x) + hash(y)`
/// (wrapping), so the hash of a product key is one addition. The table
/// index takes the top bits, which depend on every bit of every word.
#[inline(always)]
fn hash<const N: usize>(key: &[u64; N]) -> u64 {
    let mut h = 0u64;
    for (w, &k) in key.iter().enumerate() {
        h = h.wrapping_add(k.wrapping_mul(multiplier(w)));
    }
    h
}

/// Hints the processor to fetch `slot` into the cache.
#[inline(always)]
fn prefetch<T>(slot: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        // SAFETY: SSE is part of the x86_64 baseline, and a prefetch is a
        // hint that never faults nor touches memory contents; the pointer
        // comes from a live reference.
        unsafe { _mm_prefetch::<_MM_HINT_T0>((slot as *const T).cast()) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = slot;
}

impl<const N: usize> Accumulator<N> {
    fn with_capacity(entries: usize) -> Self {
        let bits = (2 * entries.max(8)).next_power_of_two().trailing_zeros();
        Accumulator {
            slots: vec![Self::empty_slot(); 1 << bits],
            len: 0,
            bits,
        }
    }

    fn empty_slot() -> Slot<N> {
        Slot {
            key: [0; N],
            sum: 0.0,
            mag: EMPTY_MAG,
        }
    }

    #[inline(always)]
    fn add(&mut self, key: [u64; N], c: f64) {
        self.add_hashed(key, hash(&key), c);
    }

    #[inline(always)]
    fn slot_index(&self, h: u64) -> usize {
        (h >> (64 - self.bits)) as usize
    }

    #[inline(always)]
    fn prefetch(&self, h: u64) {
        prefetch(&self.slots[self.slot_index(h)]);
    }

    /// Adds `c` at `key`, whose hash is `h`.
    #[inline(always)]
    fn add_hashed(&mut self, key: [u64; N], h: u64, c: f64) {
        let mask = (1usize << self.bits) - 1;
        let mut s = self.slot_index(h);
        loop {
            let slot = &mut self.slots[s];
            if slot.is_empty() {
                *slot = Slot {
                    key,
                    sum: c,
                    mag: c.abs(),
                };
                self.len += 1;
                if 2 * self.len > self.slots.len() {
                    self.grow();
                }
                return;
            }
            if slot.key == key {
                slot.sum += c;
                slot.mag += c.abs();
                return;
            }
            s = (s + 1) & mask;
        }
    }

    #[cold]
    fn grow(&mut self) {
        // Large tables grow fourfold: fewer rehashes of big outputs.
        let step = if self.bits >= 16 { 2 } else { 1 };
        let old = std::mem::replace(
            &mut self.slots,
            vec![Self::empty_slot(); 1 << (self.bits + step)],
        );
        self.bits += step;
        let mask = (1usize << self.bits) - 1;
        for slot in old.into_iter().filter(|s| !s.is_empty()) {
            let mut s = (hash(&slot.key) >> (64 - self.bits)) as usize;
            while !self.slots[s].is_empty() {
                s = (s + 1) & mask;
            }
            self.slots[s] = slot;
        }
    }

    /// The surviving terms, sorted by decreasing key.
    fn finish(self) -> Flat {
        let mut terms: Vec<([u64; N], f64)> = self
            .slots
            .into_iter()
            .filter(|s| !s.is_empty())
            .filter_map(|s| settle(s.sum, s.mag).map(|c| (s.key, c)))
            .collect();
        terms.sort_unstable_by_key(|t| std::cmp::Reverse(t.0));
        unzip(terms)
    }
}

fn unzip<const N: usize>(terms: Vec<([u64; N], f64)>) -> Flat {
    let mut keys = Vec::with_capacity(terms.len() * N);
    let mut coefs = Vec::with_capacity(terms.len());
    for (k, c) in terms {
        keys.extend_from_slice(&k);
        coefs.push(c);
    }
    (keys, coefs)
}

fn view<const N: usize>(keys: &[u64]) -> &[[u64; N]] {
    let (chunks, rest) = keys.as_chunks::<N>();
    debug_assert!(rest.is_empty());
    chunks
}

/// Emits `c · key` with every flagged `Sin^2` rewritten as `1 - Cos^2`.
fn expand<const N: usize>(acc: &mut Accumulator<N>, key: [u64; N], h: u64, c: f64, rw: &[Rewrite]) {
    for (k, r) in rw.iter().enumerate() {
        if key[r.sin_word] & r.sin_hi != 0 {
            let mut without = key;
            without[r.sin_word] ^= r.sin_hi;
            let h_without = h.wrapping_sub(r.sin_hi.wrapping_mul(multiplier(r.sin_word)));
            let mut with_cos = without;
            with_cos[r.cos_word] += r.cos_two;
            let h_with = h_without.wrapping_add(r.cos_two.wrapping_mul(multiplier(r.cos_word)));
            expand(acc, without, h_without, c, &rw[k + 1..]);
            expand(acc, with_cos, h_with, -c, &rw[k + 1..]);
            return;
        }
    }
    acc.add_hashed(key, h, c);
}

/// `Σ_ij ca_i cb_j · (ka_i + kb_j)`: both operands already in the product
/// layout, whose fields have room for every sum; `rw` lists the pairs whose
/// sine may reach exponent 2.
pub(crate) fn product<const N: usize>(
    ka: &[u64],
    ca: &[f64],
    kb: &[u64],
    cb: &[f64],
    rw: &[Rewrite],
) -> Flat {
    let (ka, kb) = (view::<N>(ka), view::<N>(kb));
    let mut sin_hi = [0u64; N];
    for r in rw {
        sin_hi[r.sin_word] |= r.sin_hi;
    }
    let estimate = (ka.len() * kb.len()).min(16 * (ka.len() + kb.len()) + 1024);
    let mut acc = Accumulator::<N>::with_capacity(estimate);
    let hb: Vec<u64> = kb.iter().map(hash).collect();
    // How many products ahead the table slot is prefetched.
    const AHEAD: usize = 8;
    for (x, &cx) in ka.iter().zip(ca) {
        let hx = hash(x);
        for j in 0..kb.len() {
            if let Some(&hn) = hb.get(j + AHEAD) {
                acc.prefetch(hx.wrapping_add(hn));
            }
            let y = &kb[j];
            let mut key = [0u64; N];
            let mut hit = 0u64;
            for w in 0..N {
                key[w] = x[w] + y[w];
                hit |= key[w] & sin_hi[w];
            }
            let h = hx.wrapping_add(hb[j]);
            let c = cx * cb[j];
            if hit == 0 {
                acc.add_hashed(key, h, c);
            } else {
                expand(&mut acc, key, h, c, rw);
            }
        }
    }
    acc.finish()
}

/// Sums unsorted terms with equal keys; sorted result.
pub(crate) fn collect<const N: usize>(keys: &[u64], coefs: &[f64]) -> Flat {
    let keys = view::<N>(keys);
    let mut acc = Accumulator::<N>::with_capacity(keys.len());
    for (k, &c) in keys.iter().zip(coefs) {
        if c != 0.0 {
            acc.add(*k, c);
        }
    }
    acc.finish()
}

/// `xa · a + xb · b` for sorted `a`, `b` in one layout; sorted result.
pub(crate) fn merge<const N: usize>(
    ka: &[u64],
    ca: &[f64],
    xa: f64,
    kb: &[u64],
    cb: &[f64],
    xb: f64,
) -> Flat {
    let (ka, kb) = (view::<N>(ka), view::<N>(kb));
    let mut keys = Vec::with_capacity((ka.len() + kb.len()) * N);
    let mut coefs = Vec::with_capacity(ka.len() + kb.len());
    let mut push = |k: &[u64; N], c: f64| {
        if c != 0.0 {
            keys.extend_from_slice(k);
            coefs.push(c);
        }
    };
    let (mut i, mut j) = (0, 0);
    while i < ka.len() && j < kb.len() {
        match ka[i].cmp(&kb[j]) {
            std::cmp::Ordering::Greater => {
                push(&ka[i], xa * ca[i]);
                i += 1;
            }
            std::cmp::Ordering::Less => {
                push(&kb[j], xb * cb[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                let (p, q) = (xa * ca[i], xb * cb[j]);
                if let Some(c) = settle(p + q, p.abs() + q.abs()) {
                    push(&ka[i], c);
                }
                i += 1;
                j += 1;
            }
        }
    }
    for k in i..ka.len() {
        push(&ka[k], xa * ca[k]);
    }
    for k in j..kb.len() {
        push(&kb[k], xb * cb[k]);
    }
    (keys, coefs)
}

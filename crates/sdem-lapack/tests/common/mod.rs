//! Test helpers: a seeded generator, padded column-major matrices whose padding holds a
//! sentinel (NaN) so that reads or writes outside the addressed elements show, and the
//! direct computations the routines are compared with.
#![allow(dead_code)]

/// The element types under test.
pub trait Float:
    Copy
    + PartialEq
    + PartialOrd
    + core::fmt::Debug
    + core::ops::Add<Output = Self>
    + core::ops::Sub<Output = Self>
    + core::ops::Mul<Output = Self>
    + core::ops::Div<Output = Self>
    + core::ops::Neg<Output = Self>
{
    /// Converts from `f64`.
    fn of(x: f64) -> Self;
    /// Converts to `f64`.
    fn to(self) -> f64;
    /// The sentinel written into padding and unreferenced triangles.
    fn sentinel() -> Self {
        Self::of(f64::NAN)
    }
    /// Machine epsilon.
    const EPS: f64;
}

impl Float for f64 {
    fn of(x: f64) -> Self {
        x
    }
    fn to(self) -> f64 {
        self
    }
    const EPS: f64 = f64::EPSILON;
}

/// A seeded xorshift generator.
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[-1, 1)`.
    pub fn signed(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }
    /// Uniform in `lo..=hi`.
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + ((self.unit() * (hi - lo + 1) as f64) as usize).min(hi - lo)
    }
}

/// A column-major matrix with leading dimension `ld ≥ rows`; rows `rows..ld` of each
/// column hold the sentinel.
#[derive(Clone, Debug)]
pub struct Padded<T> {
    pub rows: usize,
    pub cols: usize,
    pub ld: usize,
    pub data: Vec<T>,
}

impl<T: Float> Padded<T> {
    /// A matrix of the sentinel with `pad` extra rows per column (at least one element).
    pub fn sentinel(rows: usize, cols: usize, pad: usize) -> Self {
        let ld = rows.max(1) + pad;
        Padded {
            rows,
            cols,
            ld,
            data: vec![T::sentinel(); (ld * cols).max(1)],
        }
    }
    /// A random matrix with entries in `[-1, 1)`.
    pub fn random(rows: usize, cols: usize, pad: usize, rng: &mut Rng) -> Self {
        let mut m = Self::sentinel(rows, cols, pad);
        for j in 0..cols {
            for i in 0..rows {
                m.set(i, j, T::of(rng.signed()));
            }
        }
        m
    }
    /// From a function of the indices.
    pub fn from_fn(rows: usize, cols: usize, pad: usize, f: impl Fn(usize, usize) -> f64) -> Self {
        let mut m = Self::sentinel(rows, cols, pad);
        for j in 0..cols {
            for i in 0..rows {
                m.set(i, j, T::of(f(i, j)));
            }
        }
        m
    }
    pub fn get(&self, i: usize, j: usize) -> T {
        self.data[i + j * self.ld]
    }
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.get(i, j).to()
    }
    pub fn set(&mut self, i: usize, j: usize, v: T) {
        self.data[i + j * self.ld] = v;
    }
    pub fn ld(&self) -> i32 {
        self.ld as i32
    }
    pub fn ptr(&self) -> *const T {
        self.data.as_ptr()
    }
    pub fn ptr_mut(&mut self) -> *mut T {
        self.data.as_mut_ptr()
    }
    /// Whether the padding still holds the sentinel everywhere.
    pub fn padding_intact(&self) -> bool {
        (0..self.cols).all(|j| (self.rows..self.ld).all(|i| self.get(i, j).to().is_nan()))
    }
    /// The transpose (same padding).
    pub fn transposed(&self) -> Self {
        Self::from_fn(self.cols, self.rows, self.ld - self.rows.max(1), |i, j| {
            self.at(j, i)
        })
    }
}

/// `A B` of the addressed parts, in f64.
pub fn product<T: Float>(a: &Padded<T>, b: &Padded<T>) -> Vec<Vec<f64>> {
    assert_eq!(a.cols, b.rows);
    (0..a.rows)
        .map(|i| {
            (0..b.cols)
                .map(|j| (0..a.cols).map(|l| a.at(i, l) * b.at(l, j)).sum())
                .collect()
        })
        .collect()
}

/// The tolerance for a result of size ~`scale` from sums of `terms` products.
pub fn tolerance<T: Float>(terms: usize, scale: f64) -> f64 {
    64.0 * T::EPS * (terms.max(1) as f64) * scale.max(1.0)
}

/// `max |x − y|` over the addressed parts of a matrix and a reference.
pub fn max_diff<T: Float>(got: &Padded<T>, want: &[Vec<f64>]) -> f64 {
    let mut d: f64 = 0.0;
    for (i, row) in want.iter().enumerate() {
        for (j, &w) in row.iter().enumerate() {
            d = d.max((got.at(i, j) - w).abs());
        }
    }
    d
}

/// A random orthogonal `n × n` matrix (Gram–Schmidt of a random one), as rows.
pub fn orthogonal(n: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
    let mut q: Vec<Vec<f64>> = Vec::new();
    while q.len() < n {
        let mut v: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
        for _ in 0..2 {
            for u in &q {
                let d: f64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
                for (x, y) in v.iter_mut().zip(u) {
                    *x -= d * y;
                }
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-3 {
            q.push(v.iter().map(|x| x / norm).collect());
        }
    }
    // The vectors are columns of Q: return Q by rows.
    (0..n).map(|i| (0..n).map(|j| q[j][i]).collect()).collect()
}

/// An option character as the routines take it.
pub fn ch(c: u8) -> core::ffi::c_char {
    c as core::ffi::c_char
}

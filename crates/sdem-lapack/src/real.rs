//! The element type the routines are written over (`f64` for the exported `d…` ones).

use faer::traits::RealField;

/// A real floating-point type BLAS and LAPACK routines are written for.
pub trait Real: RealField + Copy + core::fmt::Debug {
    /// `0`.
    const ZERO: Self;
    /// `1`.
    const ONE: Self;
    /// A workspace size as LAPACK reports it in `WORK(1)`.
    fn from_count(count: usize) -> Self;
    /// The absolute value.
    fn magnitude(self) -> Self;
    /// Whether the value is neither infinite nor NaN.
    fn finite(self) -> bool;
    /// The square root.
    fn root(self) -> Self;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    fn from_count(count: usize) -> Self {
        count as f64
    }
    fn magnitude(self) -> Self {
        self.abs()
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn root(self) -> Self {
        self.sqrt()
    }
}

//! Reading Fortran arguments: option characters, dimensions, leading dimensions, and
//! column-major arrays as faer views or strided vectors.

use core::ptr::NonNull;

use faer::{MatMut, MatRef};

use crate::real::Real;

/// Why a routine stopped before finishing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stop {
    /// The argument at this 1-based position has an illegal value (`INFO = -position`).
    Argument(i32),
    /// A numerical failure, with LAPACK's positive `INFO` for it.
    Numerical(i32),
}

impl Stop {
    /// LAPACK's `INFO` for this stop.
    pub(crate) fn info(self) -> i32 {
        match self {
            Stop::Argument(position) => -position,
            Stop::Numerical(code) => code,
        }
    }
}

/// The outcome of a routine: `Ok` is `INFO = 0`.
pub(crate) type Outcome = Result<(), Stop>;

/// `INFO` of an outcome.
pub(crate) fn info_of(outcome: Outcome) -> i32 {
    outcome.err().map_or(0, Stop::info)
}

/// An option character, upper-cased: LAPACK compares them ignoring case.
pub(crate) fn flag(c: core::ffi::c_char) -> u8 {
    (c as u8).to_ascii_uppercase()
}

/// Which triangle of a symmetric (or triangular) matrix is referenced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Uplo {
    /// `'U'`: the upper triangle.
    Upper,
    /// `'L'`: the lower triangle.
    Lower,
}

impl Uplo {
    /// `'U'` or `'L'`; anything else is an illegal argument at `position`.
    pub(crate) fn parse(c: u8, position: i32) -> Result<Self, Stop> {
        match c {
            b'U' => Ok(Uplo::Upper),
            b'L' => Ok(Uplo::Lower),
            _ => Err(Stop::Argument(position)),
        }
    }
}

/// Whether a matrix operand enters as stored or transposed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Trans {
    /// `'N'`: as stored.
    No,
    /// `'T'`, or `'C'` (the conjugate transpose, the same for real matrices).
    Yes,
}

impl Trans {
    /// `'N'`, `'T'` or `'C'`; anything else is an illegal argument at `position`.
    pub(crate) fn parse(c: u8, position: i32) -> Result<Self, Stop> {
        match c {
            b'N' => Ok(Trans::No),
            b'T' | b'C' => Ok(Trans::Yes),
            _ => Err(Stop::Argument(position)),
        }
    }

    /// The shape of the stored operand whose `op` is `rows × cols`.
    pub(crate) fn stored(self, rows: usize, cols: usize) -> (usize, usize) {
        match self {
            Trans::No => (rows, cols),
            Trans::Yes => (cols, rows),
        }
    }
}

/// A dimension: not negative.
pub(crate) fn dim(value: i32, position: i32) -> Result<usize, Stop> {
    usize::try_from(value).map_err(|_| Stop::Argument(position))
}

/// A leading dimension of an array with `rows` rows: at least `max(1, rows)`.
pub(crate) fn lead(value: i32, rows: usize, position: i32) -> Result<usize, Stop> {
    match usize::try_from(value) {
        Ok(ld) if ld >= rows.max(1) => Ok(ld),
        _ => Err(Stop::Argument(position)),
    }
}

/// A vector increment: not zero.
pub(crate) fn increment(value: i32, position: i32) -> Result<isize, Stop> {
    if value == 0 {
        Err(Stop::Argument(position))
    } else {
        Ok(value as isize)
    }
}

/// The column-major `rows × cols` array at `ptr` with leading dimension `ld`.
///
/// # Safety
/// When both dimensions are positive, `ptr` must address `(cols − 1)·ld + rows` elements
/// that stay valid and unwritten through other paths for `'a`. With a zero dimension
/// `ptr` is not used (it may be null).
pub(crate) unsafe fn mat_ref<'a, T>(
    ptr: *const T,
    rows: usize,
    cols: usize,
    ld: usize,
) -> MatRef<'a, T> {
    let ptr = if rows == 0 || cols == 0 {
        NonNull::dangling().as_ptr()
    } else {
        ptr
    };
    // SAFETY: the caller's contract, and a dangling pointer is never read.
    unsafe { MatRef::from_raw_parts(ptr, rows, cols, 1, ld as isize) }
}

/// The writable column-major `rows × cols` array at `ptr` with leading dimension `ld`.
///
/// # Safety
/// As [`mat_ref`], and no other path reads or writes the elements during `'a`.
pub(crate) unsafe fn mat_mut<'a, T>(
    ptr: *mut T,
    rows: usize,
    cols: usize,
    ld: usize,
) -> MatMut<'a, T> {
    let ptr = if rows == 0 || cols == 0 {
        NonNull::dangling().as_ptr()
    } else {
        ptr
    };
    // SAFETY: the caller's contract, and a dangling pointer is never touched.
    unsafe { MatMut::from_raw_parts_mut(ptr, rows, cols, 1, ld as isize) }
}

/// A BLAS vector: `len` elements `inc` apart; a negative `inc` walks the array from its
/// far end (element `i` is at `(len − 1 − i)·|inc|`), as BLAS defines it.
#[derive(Clone, Copy)]
pub(crate) struct Strided<T> {
    ptr: *mut T,
    inc: isize,
    len: usize,
}

impl<T: Real> Strided<T> {
    /// The vector at `ptr`.
    ///
    /// # Safety
    /// When `len > 0`, `ptr` must address `(len − 1)·|inc| + 1` elements valid for as long
    /// as the vector is used (written only through it when it is written).
    pub(crate) unsafe fn new(ptr: *const T, inc: isize, len: usize) -> Self {
        Strided {
            ptr: ptr as *mut T,
            inc,
            len,
        }
    }

    fn offset(&self, i: usize) -> isize {
        debug_assert!(i < self.len);
        if self.inc > 0 {
            i as isize * self.inc
        } else {
            (self.len - 1 - i) as isize * -self.inc
        }
    }

    /// The number of elements.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Element `i`.
    ///
    /// # Safety
    /// `i < len`, and the contract of [`Strided::new`].
    pub(crate) unsafe fn get(&self, i: usize) -> T {
        // SAFETY: in bounds by the contract.
        unsafe { *self.ptr.offset(self.offset(i)) }
    }

    /// Sets element `i`.
    ///
    /// # Safety
    /// `i < len`, and the contract of [`Strided::new`] for a written vector.
    pub(crate) unsafe fn set(&self, i: usize, value: T) {
        // SAFETY: in bounds by the contract.
        unsafe { *self.ptr.offset(self.offset(i)) = value }
    }
}

/// `C := β C` on the whole matrix; `β = 0` writes zeros without reading `C` (so that
/// NaN in an output that is not an input does not propagate, as BLAS promises).
pub(crate) fn scale<T: Real>(c: MatMut<'_, T>, beta: T) {
    scale_part(c, beta, None);
}

/// `C := β C` on one triangle (with the diagonal) of a square matrix, or on all of it.
pub(crate) fn scale_part<T: Real>(mut c: MatMut<'_, T>, beta: T, part: Option<Uplo>) {
    if beta == T::ONE {
        return;
    }
    let (rows, cols) = (c.nrows(), c.ncols());
    for j in 0..cols {
        let range = match part {
            None => 0..rows,
            Some(Uplo::Upper) => 0..(j + 1).min(rows),
            Some(Uplo::Lower) => j.min(rows)..rows,
        };
        for i in range {
            let entry = &mut c[(i, j)];
            *entry = if beta == T::ZERO {
                T::ZERO
            } else {
                beta * *entry
            };
        }
    }
}

//! The level-2 and level-3 BLAS routines: `gemm`, `syrk`, `syr2k` on faer's matrix
//! products, `gemv` and `symv` as plain loops (one pass over the matrix, which is all
//! they do).
//!
//! Each takes the Fortran arguments already read from their pointers and returns the
//! position of the first illegal argument, checked in the reference BLAS order.

use faer::linalg::matmul::{matmul, triangular, triangular::BlockStructure};
use faer::reborrow::ReborrowMut;
use faer::{Accum, MatRef, Par};

use crate::args::{
    dim, increment, lead, mat_mut, mat_ref, scale, scale_part, Outcome, Strided, Trans, Uplo,
};
use crate::real::Real;

/// `op(A)` from the stored operand.
fn op<T>(stored: MatRef<'_, T>, trans: Trans) -> MatRef<'_, T> {
    match trans {
        Trans::No => stored,
        Trans::Yes => stored.transpose(),
    }
}

/// faer's name for a triangle.
fn structure(uplo: Uplo) -> BlockStructure {
    match uplo {
        Uplo::Upper => BlockStructure::TriangularUpper,
        Uplo::Lower => BlockStructure::TriangularLower,
    }
}

/// `C := α op(A) op(B) + β C` with `C` `m × n` (`?gemm`).
///
/// # Safety
/// The arrays hold the elements their dimensions and leading dimensions address (BLAS's
/// contract); `C` does not overlap `A` or `B`.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn gemm<T: Real>(
    transa: u8,
    transb: u8,
    m: i32,
    n: i32,
    k: i32,
    alpha: T,
    a: *const T,
    lda: i32,
    b: *const T,
    ldb: i32,
    beta: T,
    c: *mut T,
    ldc: i32,
) -> Outcome {
    let ta = Trans::parse(transa, 1)?;
    let tb = Trans::parse(transb, 2)?;
    let m = dim(m, 3)?;
    let n = dim(n, 4)?;
    let k = dim(k, 5)?;
    let (a_rows, a_cols) = ta.stored(m, k);
    let (b_rows, b_cols) = tb.stored(k, n);
    let lda = lead(lda, a_rows, 8)?;
    let ldb = lead(ldb, b_rows, 10)?;
    let ldc = lead(ldc, m, 13)?;
    if m == 0 || n == 0 || ((alpha == T::ZERO || k == 0) && beta == T::ONE) {
        return Ok(());
    }
    // SAFETY: the caller's contract for C.
    let mut c = unsafe { mat_mut(c, m, n, ldc) };
    scale(c.rb_mut(), beta);
    if alpha == T::ZERO || k == 0 {
        return Ok(());
    }
    // SAFETY: the caller's contract for A and B.
    let (a, b) = unsafe {
        (
            mat_ref(a, a_rows, a_cols, lda),
            mat_ref(b, b_rows, b_cols, ldb),
        )
    };
    matmul(c, Accum::Add, op(a, ta), op(b, tb), alpha, Par::Seq);
    Ok(())
}

/// `C := α op(A) op(A)ᵀ + β C` on the `uplo` triangle of the `n × n` matrix `C`, with
/// `op(A)` `n × k` (`?syrk`); the other triangle is not referenced.
///
/// # Safety
/// As [`gemm`].
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn syrk<T: Real>(
    uplo: u8,
    trans: u8,
    n: i32,
    k: i32,
    alpha: T,
    a: *const T,
    lda: i32,
    beta: T,
    c: *mut T,
    ldc: i32,
) -> Outcome {
    let uplo = Uplo::parse(uplo, 1)?;
    let trans = Trans::parse(trans, 2)?;
    let n = dim(n, 3)?;
    let k = dim(k, 4)?;
    let (a_rows, a_cols) = trans.stored(n, k);
    let lda = lead(lda, a_rows, 7)?;
    let ldc = lead(ldc, n, 10)?;
    if n == 0 || ((alpha == T::ZERO || k == 0) && beta == T::ONE) {
        return Ok(());
    }
    // SAFETY: the caller's contract for C.
    let mut c = unsafe { mat_mut(c, n, n, ldc) };
    scale_part(c.rb_mut(), beta, Some(uplo));
    if alpha == T::ZERO || k == 0 {
        return Ok(());
    }
    // SAFETY: the caller's contract for A.
    let a = op(unsafe { mat_ref(a, a_rows, a_cols, lda) }, trans);
    triangular::matmul(
        c,
        structure(uplo),
        Accum::Add,
        a,
        BlockStructure::Rectangular,
        a.transpose(),
        BlockStructure::Rectangular,
        alpha,
        Par::Seq,
    );
    Ok(())
}

/// `C := α (op(A) op(B)ᵀ + op(B) op(A)ᵀ) + β C` on the `uplo` triangle of the `n × n`
/// matrix `C`, with `op(A)`, `op(B)` `n × k` (`?syr2k`).
///
/// # Safety
/// As [`gemm`].
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn syr2k<T: Real>(
    uplo: u8,
    trans: u8,
    n: i32,
    k: i32,
    alpha: T,
    a: *const T,
    lda: i32,
    b: *const T,
    ldb: i32,
    beta: T,
    c: *mut T,
    ldc: i32,
) -> Outcome {
    let uplo = Uplo::parse(uplo, 1)?;
    let trans = Trans::parse(trans, 2)?;
    let n = dim(n, 3)?;
    let k = dim(k, 4)?;
    let (rows, cols) = trans.stored(n, k);
    let lda = lead(lda, rows, 7)?;
    let ldb = lead(ldb, rows, 9)?;
    let ldc = lead(ldc, n, 12)?;
    if n == 0 || ((alpha == T::ZERO || k == 0) && beta == T::ONE) {
        return Ok(());
    }
    // SAFETY: the caller's contract for C.
    let mut c = unsafe { mat_mut(c, n, n, ldc) };
    scale_part(c.rb_mut(), beta, Some(uplo));
    if alpha == T::ZERO || k == 0 {
        return Ok(());
    }
    // SAFETY: the caller's contract for A and B.
    let (a, b) = unsafe { (mat_ref(a, rows, cols, lda), mat_ref(b, rows, cols, ldb)) };
    let (a, b) = (op(a, trans), op(b, trans));
    for (left, right) in [(a, b), (b, a)] {
        triangular::matmul(
            c.rb_mut(),
            structure(uplo),
            Accum::Add,
            left,
            BlockStructure::Rectangular,
            right.transpose(),
            BlockStructure::Rectangular,
            alpha,
            Par::Seq,
        );
    }
    Ok(())
}

/// `y := α op(A) x + β y` with `A` `m × n` (`?gemv`).
///
/// # Safety
/// As [`gemm`]; `y` does not overlap `A` or `x`.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn gemv<T: Real>(
    trans: u8,
    m: i32,
    n: i32,
    alpha: T,
    a: *const T,
    lda: i32,
    x: *const T,
    incx: i32,
    beta: T,
    y: *mut T,
    incy: i32,
) -> Outcome {
    let trans = Trans::parse(trans, 1)?;
    let m = dim(m, 2)?;
    let n = dim(n, 3)?;
    let lda = lead(lda, m, 6)?;
    let incx = increment(incx, 8)?;
    let incy = increment(incy, 11)?;
    if m == 0 || n == 0 || (alpha == T::ZERO && beta == T::ONE) {
        return Ok(());
    }
    let (x_len, y_len) = match trans {
        Trans::No => (n, m),
        Trans::Yes => (m, n),
    };
    // SAFETY: the caller's contract for A, x and y.
    let (a, x, y) = unsafe {
        (
            mat_ref(a, m, n, lda),
            Strided::new(x, incx, x_len),
            Strided::new(y, incy, y_len),
        )
    };
    // SAFETY (all element accesses below): indices are below the vectors' lengths.
    unsafe {
        scale_vector(y, beta);
        if alpha == T::ZERO {
            return Ok(());
        }
        match trans {
            Trans::No => {
                for j in 0..n {
                    let t = alpha * x.get(j);
                    for i in 0..m {
                        y.set(i, y.get(i) + t * a[(i, j)]);
                    }
                }
            }
            Trans::Yes => {
                for j in 0..n {
                    let mut t = T::ZERO;
                    for i in 0..m {
                        t += a[(i, j)] * x.get(i);
                    }
                    y.set(j, y.get(j) + alpha * t);
                }
            }
        }
    }
    Ok(())
}

/// `y := α A x + β y` with `A` symmetric `n × n`, only its `uplo` triangle referenced
/// (`?symv`).
///
/// # Safety
/// As [`gemv`].
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn symv<T: Real>(
    uplo: u8,
    n: i32,
    alpha: T,
    a: *const T,
    lda: i32,
    x: *const T,
    incx: i32,
    beta: T,
    y: *mut T,
    incy: i32,
) -> Outcome {
    let uplo = Uplo::parse(uplo, 1)?;
    let n = dim(n, 2)?;
    let lda = lead(lda, n, 5)?;
    let incx = increment(incx, 7)?;
    let incy = increment(incy, 10)?;
    if n == 0 || (alpha == T::ZERO && beta == T::ONE) {
        return Ok(());
    }
    // SAFETY: the caller's contract for A, x and y.
    let (a, x, y) = unsafe {
        (
            mat_ref(a, n, n, lda),
            Strided::new(x, incx, n),
            Strided::new(y, incy, n),
        )
    };
    // SAFETY (all element accesses below): indices are below n.
    unsafe {
        scale_vector(y, beta);
        if alpha == T::ZERO {
            return Ok(());
        }
        // Column j contributes A[i][j]·x[j] to y[i] and A[i][j]·x[i] to y[j] for the
        // stored entries off the diagonal.
        for j in 0..n {
            let t = alpha * x.get(j);
            let off_diagonal = match uplo {
                Uplo::Upper => 0..j,
                Uplo::Lower => j + 1..n,
            };
            let mut dot = T::ZERO;
            for i in off_diagonal {
                y.set(i, y.get(i) + t * a[(i, j)]);
                dot += a[(i, j)] * x.get(i);
            }
            y.set(j, y.get(j) + t * a[(j, j)] + alpha * dot);
        }
    }
    Ok(())
}

/// `y := β y`; `β = 0` writes zeros without reading `y`.
///
/// # Safety
/// The contract of [`Strided::new`] for a written vector.
unsafe fn scale_vector<T: Real>(y: Strided<T>, beta: T) {
    if beta == T::ONE {
        return;
    }
    for i in 0..y.len() {
        let value = if beta == T::ZERO {
            T::ZERO
        } else {
            // SAFETY: i < len.
            beta * unsafe { y.get(i) }
        };
        // SAFETY: i < len.
        unsafe { y.set(i, value) };
    }
}

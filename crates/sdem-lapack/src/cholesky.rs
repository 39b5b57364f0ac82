//! `?potrf` (Cholesky factorisation) and `?potrs` (solving with it), on faer's blocked
//! Cholesky and triangular solves.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    cholesky_in_place, cholesky_in_place_scratch, LltError, LltRegularization,
};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::reborrow::ReborrowMut;
use faer::{MatMut, MatRef, Par};

use crate::args::{dim, lead, mat_mut, mat_ref, Outcome, Stop, Uplo};
use crate::real::Real;

/// The triangle as a lower-triangular matrix: `A` itself for `'L'`, `Aᵀ` for `'U'` (whose
/// lower triangle is `A`'s upper one, so `L = Uᵀ` lands where LAPACK puts `U`).
fn as_lower<T>(a: MatMut<'_, T>, uplo: Uplo) -> MatMut<'_, T> {
    match uplo {
        Uplo::Lower => a,
        Uplo::Upper => a.transpose_mut(),
    }
}

/// Factors the symmetric positive definite `n × n` matrix `A` as `A = Uᵀ U` (`'U'`) or
/// `A = L Lᵀ` (`'L'`), in place in that triangle; the other
/// triangle is not referenced. `INFO = k > 0`: the leading minor of order `k` is not
/// positive definite (a pivot not greater than zero, or NaN).
///
/// # Safety
/// `A` holds the elements `n` and `lda` address.
pub(crate) unsafe fn potrf<T: Real>(uplo: u8, n: i32, a: *mut T, lda: i32) -> Outcome {
    let uplo = Uplo::parse(uplo, 1)?;
    let n = dim(n, 2)?;
    let lda = lead(lda, n, 4)?;
    if n == 0 {
        return Ok(());
    }
    // SAFETY: the caller's contract.
    let a = as_lower(unsafe { mat_mut(a, n, n, lda) }, uplo);
    let mut scratch = MemBuffer::new(cholesky_in_place_scratch::<T>(
        n,
        Par::Seq,
        Default::default(),
    ));
    match cholesky_in_place(
        a,
        LltRegularization::default(),
        Par::Seq,
        MemStack::new(&mut scratch),
        Default::default(),
    ) {
        Ok(_) => Ok(()),
        Err(LltError::NonPositivePivot { index }) => Err(Stop::Numerical(index as i32 + 1)),
    }
}

/// Solves `A X = B` for the `n × nrhs` matrix `B` in place, with `A` factored by
/// [`potrf`] with the same `uplo`.
///
/// # Safety
/// `A` and `B` hold the elements their dimensions address and do not overlap.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn potrs<T: Real>(
    uplo: u8,
    n: i32,
    nrhs: i32,
    a: *const T,
    lda: i32,
    b: *mut T,
    ldb: i32,
) -> Outcome {
    let uplo = Uplo::parse(uplo, 1)?;
    let n = dim(n, 2)?;
    let nrhs = dim(nrhs, 3)?;
    let lda = lead(lda, n, 5)?;
    let ldb = lead(ldb, n, 7)?;
    if n == 0 || nrhs == 0 {
        return Ok(());
    }
    // SAFETY: the caller's contract.
    let (a, mut b) = unsafe { (mat_ref(a, n, n, lda), mat_mut(b, n, nrhs, ldb)) };
    let lower: MatRef<'_, T> = match uplo {
        Uplo::Lower => a,
        Uplo::Upper => a.transpose(),
    };
    // A = L Lᵀ: L Y = B, then Lᵀ X = Y.
    solve_lower_triangular_in_place(lower, b.rb_mut(), Par::Seq);
    solve_upper_triangular_in_place(lower.transpose(), b, Par::Seq);
    Ok(())
}

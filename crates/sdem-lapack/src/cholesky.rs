//! `?potrf` (Cholesky factorisation) as LAPACK's unblocked column algorithm in plain
//! loops, and `?potrs` (solving with it) on faer's triangular solves.
//!
//! faer's blocked `cholesky_in_place` passed the same random tests, but with it clarabel
//! stopped with a numerical error on the PUMA 560 consistent identification (10,000
//! samples) that OpenBLAS solves in 28 iterations; with these loops it solves it in 30,
//! to the same residual (the cause inside faer is not pinned down). The cones' matrices
//! are 4 × 4.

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
    let mut a = as_lower(unsafe { mat_mut(a, n, n, lda) }, uplo);
    // Column by column (LAPACK's unblocked order): L[j][j] = sqrt(A[j][j] − Σ L[j][l]²),
    // then L[i][j] = (A[i][j] − Σ L[i][l] L[j][l]) / L[j][j] below it.
    for j in 0..n {
        let mut d = a[(j, j)];
        for l in 0..j {
            d -= a[(j, l)] * a[(j, l)];
        }
        // Not positive, or NaN.
        if d.partial_cmp(&T::ZERO) != Some(core::cmp::Ordering::Greater) {
            return Err(Stop::Numerical(j as i32 + 1));
        }
        let d = d.root();
        a[(j, j)] = d;
        for l in 0..j {
            let t = a[(j, l)];
            for i in j + 1..n {
                let v = a[(i, l)];
                a[(i, j)] -= v * t;
            }
        }
        for i in j + 1..n {
            a[(i, j)] /= d;
        }
    }
    Ok(())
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

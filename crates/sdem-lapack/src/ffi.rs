//! The exported symbols, the `f64` (`d…`) routines, named and called as Fortran
//! compilers on Linux, macOS and Windows (MinGW) name and call them: a
//! lower-case name with a trailing underscore, every argument by reference, option
//! characters as single bytes without hidden length arguments (what clarabel's `blas` and
//! `lapack` declarations pass).
//!
//! A BLAS routine given an illegal argument writes one line naming it on standard error
//! and returns without touching its outputs (BLAS has no error result; this is what
//! OpenBLAS does). A LAPACK routine returns `INFO = −position` and writes nothing else.

use core::ffi::c_char;

use crate::args::{flag, info_of, Outcome, Stop};
use crate::{blas, cholesky, eigen, lu, svd};

/// Reports a BLAS routine's illegal argument.
fn report(routine: &str, outcome: Outcome) {
    if let Err(Stop::Argument(position)) = outcome {
        eprintln!("sdem-lapack: {routine} called with an illegal value in argument {position}; nothing computed");
    }
}

macro_rules! exports {
    ($t:ty, $gemm:ident, $gemv:ident, $symv:ident, $syrk:ident, $syr2k:ident, $potrf:ident,
     $potrs:ident, $gesv:ident, $syevr:ident, $gesdd:ident, $gesvd:ident) => {
        #[doc = concat!("BLAS `", stringify!($gemm), "`: `C := α op(A) op(B) + β C`.")]
        ///
        /// # Safety
        /// Every pointer is valid for the scalar or the array BLAS documents for it, and
        /// `C` does not overlap `A` or `B`.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $gemm(
            transa: *const c_char, transb: *const c_char, m: *const i32, n: *const i32,
            k: *const i32, alpha: *const $t, a: *const $t, lda: *const i32, b: *const $t,
            ldb: *const i32, beta: *const $t, c: *mut $t, ldc: *const i32,
        ) {
            // SAFETY: the caller's contract.
            let outcome = unsafe {
                blas::gemm(flag(*transa), flag(*transb), *m, *n, *k, *alpha, a, *lda, b, *ldb,
                    *beta, c, *ldc)
            };
            report(stringify!($gemm), outcome);
        }

        #[doc = concat!("BLAS `", stringify!($gemv), "`: `y := α op(A) x + β y`.")]
        ///
        /// # Safety
        /// As for the matrix product: valid pointers, `y` overlapping neither `A` nor `x`.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $gemv(
            trans: *const c_char, m: *const i32, n: *const i32, alpha: *const $t,
            a: *const $t, lda: *const i32, x: *const $t, incx: *const i32, beta: *const $t,
            y: *mut $t, incy: *const i32,
        ) {
            // SAFETY: the caller's contract.
            let outcome = unsafe {
                blas::gemv(flag(*trans), *m, *n, *alpha, a, *lda, x, *incx, *beta, y, *incy)
            };
            report(stringify!($gemv), outcome);
        }

        #[doc = concat!("BLAS `", stringify!($symv), "`: `y := α A x + β y`, `A` symmetric.")]
        ///
        /// # Safety
        /// As for the matrix product: valid pointers, `y` overlapping neither `A` nor `x`.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $symv(
            uplo: *const c_char, n: *const i32, alpha: *const $t, a: *const $t,
            lda: *const i32, x: *const $t, incx: *const i32, beta: *const $t, y: *mut $t,
            incy: *const i32,
        ) {
            // SAFETY: the caller's contract.
            let outcome = unsafe {
                blas::symv(flag(*uplo), *n, *alpha, a, *lda, x, *incx, *beta, y, *incy)
            };
            report(stringify!($symv), outcome);
        }

        #[doc = concat!("BLAS `", stringify!($syrk), "`: `C := α op(A) op(A)ᵀ + β C`, one triangle.")]
        ///
        /// # Safety
        /// As for the matrix product.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $syrk(
            uplo: *const c_char, trans: *const c_char, n: *const i32, k: *const i32,
            alpha: *const $t, a: *const $t, lda: *const i32, beta: *const $t, c: *mut $t,
            ldc: *const i32,
        ) {
            // SAFETY: the caller's contract.
            let outcome = unsafe {
                blas::syrk(flag(*uplo), flag(*trans), *n, *k, *alpha, a, *lda, *beta, c, *ldc)
            };
            report(stringify!($syrk), outcome);
        }

        #[doc = concat!("BLAS `", stringify!($syr2k), "`: `C := α (op(A) op(B)ᵀ + op(B) op(A)ᵀ) + β C`, one triangle.")]
        ///
        /// # Safety
        /// As for the matrix product.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $syr2k(
            uplo: *const c_char, trans: *const c_char, n: *const i32, k: *const i32,
            alpha: *const $t, a: *const $t, lda: *const i32, b: *const $t, ldb: *const i32,
            beta: *const $t, c: *mut $t, ldc: *const i32,
        ) {
            // SAFETY: the caller's contract.
            let outcome = unsafe {
                blas::syr2k(flag(*uplo), flag(*trans), *n, *k, *alpha, a, *lda, b, *ldb, *beta,
                    c, *ldc)
            };
            report(stringify!($syr2k), outcome);
        }

        #[doc = concat!("LAPACK `", stringify!($potrf), "`: Cholesky factorisation in place.")]
        ///
        /// # Safety
        /// Every pointer is valid for the scalar or the array LAPACK documents for it.
        #[no_mangle]
        pub unsafe extern "C" fn $potrf(
            uplo: *const c_char, n: *const i32, a: *mut $t, lda: *const i32, info: *mut i32,
        ) {
            // SAFETY: the caller's contract.
            unsafe { *info = info_of(cholesky::potrf(flag(*uplo), *n, a, *lda)) };
        }

        #[doc = concat!("LAPACK `", stringify!($potrs), "`: solves with a Cholesky factor.")]
        ///
        /// # Safety
        /// Every pointer is valid for the scalar or the array LAPACK documents for it.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $potrs(
            uplo: *const c_char, n: *const i32, nrhs: *const i32, a: *const $t,
            lda: *const i32, b: *mut $t, ldb: *const i32, info: *mut i32,
        ) {
            // SAFETY: the caller's contract.
            unsafe {
                *info = info_of(cholesky::potrs(flag(*uplo), *n, *nrhs, a, *lda, b, *ldb))
            };
        }

        #[doc = concat!("LAPACK `", stringify!($gesv), "`: `A X = B` by LU with partial pivoting.")]
        ///
        /// # Safety
        /// Every pointer is valid for the scalar or the array LAPACK documents for it.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $gesv(
            n: *const i32, nrhs: *const i32, a: *mut $t, lda: *const i32, ipiv: *mut i32,
            b: *mut $t, ldb: *const i32, info: *mut i32,
        ) {
            // SAFETY: the caller's contract.
            unsafe { *info = info_of(lu::gesv(*n, *nrhs, a, *lda, ipiv, b, *ldb)) };
        }

        #[doc = concat!("LAPACK `", stringify!($syevr), "`: symmetric eigenvalues and eigenvectors.")]
        ///
        /// # Safety
        /// Every pointer is valid for the scalar or the array LAPACK documents for it.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $syevr(
            jobz: *const c_char, range: *const c_char, uplo: *const c_char, n: *const i32,
            a: *mut $t, lda: *const i32, vl: *const $t, vu: *const $t, il: *const i32,
            iu: *const i32, _abstol: *const $t, m: *mut i32, w: *mut $t, z: *mut $t,
            ldz: *const i32, isuppz: *mut i32, work: *mut $t, lwork: *const i32,
            iwork: *mut i32, liwork: *const i32, info: *mut i32,
        ) {
            // SAFETY: the caller's contract.
            unsafe {
                *info = info_of(eigen::syevr(flag(*jobz), flag(*range), flag(*uplo), *n, a,
                    *lda, *vl, *vu, *il, *iu, m, w, z, *ldz, isuppz, work, *lwork, iwork,
                    *liwork));
            }
        }

        #[doc = concat!("LAPACK `", stringify!($gesdd), "`: SVD by divide and conquer.")]
        ///
        /// # Safety
        /// Every pointer is valid for the scalar or the array LAPACK documents for it.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $gesdd(
            jobz: *const c_char, m: *const i32, n: *const i32, a: *mut $t, lda: *const i32,
            s: *mut $t, u: *mut $t, ldu: *const i32, vt: *mut $t, ldvt: *const i32,
            work: *mut $t, lwork: *const i32, _iwork: *mut i32, info: *mut i32,
        ) {
            // SAFETY: the caller's contract.
            unsafe {
                *info = info_of(svd::gesdd(flag(*jobz), *m, *n, a, *lda, s, u, *ldu, vt, *ldvt,
                    work, *lwork));
            }
        }

        #[doc = concat!("LAPACK `", stringify!($gesvd), "`: SVD with separate jobs for `U` and `Vᵀ`.")]
        ///
        /// # Safety
        /// Every pointer is valid for the scalar or the array LAPACK documents for it.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $gesvd(
            jobu: *const c_char, jobvt: *const c_char, m: *const i32, n: *const i32,
            a: *mut $t, lda: *const i32, s: *mut $t, u: *mut $t, ldu: *const i32, vt: *mut $t,
            ldvt: *const i32, work: *mut $t, lwork: *const i32, info: *mut i32,
        ) {
            // SAFETY: the caller's contract.
            unsafe {
                *info = info_of(svd::gesvd(flag(*jobu), flag(*jobvt), *m, *n, a, *lda, s, u,
                    *ldu, vt, *ldvt, work, *lwork));
            }
        }
    };
}

exports!(
    f64, dgemm_, dgemv_, dsymv_, dsyrk_, dsyr2k_, dpotrf_, dpotrs_, dgesv_, dsyevr_, dgesdd_,
    dgesvd_
);

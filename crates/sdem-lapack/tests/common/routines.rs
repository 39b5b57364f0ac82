//! The exported routines behind one trait, so that the tests are written over the
//! element type (the crate exports the `f64` ones).

use core::ffi::c_char;

use sdem_lapack::ffi;

use super::Float;

/// The routines for one element type, with the exported symbols' signatures.
#[allow(clippy::too_many_arguments, missing_docs)]
pub trait Routines: Float {
    unsafe fn gemm(
        ta: *const c_char,
        tb: *const c_char,
        m: *const i32,
        n: *const i32,
        k: *const i32,
        alpha: *const Self,
        a: *const Self,
        lda: *const i32,
        b: *const Self,
        ldb: *const i32,
        beta: *const Self,
        c: *mut Self,
        ldc: *const i32,
    );
    unsafe fn gemv(
        t: *const c_char,
        m: *const i32,
        n: *const i32,
        alpha: *const Self,
        a: *const Self,
        lda: *const i32,
        x: *const Self,
        incx: *const i32,
        beta: *const Self,
        y: *mut Self,
        incy: *const i32,
    );
    unsafe fn symv(
        uplo: *const c_char,
        n: *const i32,
        alpha: *const Self,
        a: *const Self,
        lda: *const i32,
        x: *const Self,
        incx: *const i32,
        beta: *const Self,
        y: *mut Self,
        incy: *const i32,
    );
    unsafe fn syrk(
        uplo: *const c_char,
        t: *const c_char,
        n: *const i32,
        k: *const i32,
        alpha: *const Self,
        a: *const Self,
        lda: *const i32,
        beta: *const Self,
        c: *mut Self,
        ldc: *const i32,
    );
    unsafe fn syr2k(
        uplo: *const c_char,
        t: *const c_char,
        n: *const i32,
        k: *const i32,
        alpha: *const Self,
        a: *const Self,
        lda: *const i32,
        b: *const Self,
        ldb: *const i32,
        beta: *const Self,
        c: *mut Self,
        ldc: *const i32,
    );
    unsafe fn potrf(
        uplo: *const c_char,
        n: *const i32,
        a: *mut Self,
        lda: *const i32,
        info: *mut i32,
    );
    unsafe fn potrs(
        uplo: *const c_char,
        n: *const i32,
        nrhs: *const i32,
        a: *const Self,
        lda: *const i32,
        b: *mut Self,
        ldb: *const i32,
        info: *mut i32,
    );
    unsafe fn gesv(
        n: *const i32,
        nrhs: *const i32,
        a: *mut Self,
        lda: *const i32,
        ipiv: *mut i32,
        b: *mut Self,
        ldb: *const i32,
        info: *mut i32,
    );
    unsafe fn syevr(
        jobz: *const c_char,
        range: *const c_char,
        uplo: *const c_char,
        n: *const i32,
        a: *mut Self,
        lda: *const i32,
        vl: *const Self,
        vu: *const Self,
        il: *const i32,
        iu: *const i32,
        abstol: *const Self,
        m: *mut i32,
        w: *mut Self,
        z: *mut Self,
        ldz: *const i32,
        isuppz: *mut i32,
        work: *mut Self,
        lwork: *const i32,
        iwork: *mut i32,
        liwork: *const i32,
        info: *mut i32,
    );
    unsafe fn gesdd(
        jobz: *const c_char,
        m: *const i32,
        n: *const i32,
        a: *mut Self,
        lda: *const i32,
        s: *mut Self,
        u: *mut Self,
        ldu: *const i32,
        vt: *mut Self,
        ldvt: *const i32,
        work: *mut Self,
        lwork: *const i32,
        iwork: *mut i32,
        info: *mut i32,
    );
    unsafe fn gesvd(
        jobu: *const c_char,
        jobvt: *const c_char,
        m: *const i32,
        n: *const i32,
        a: *mut Self,
        lda: *const i32,
        s: *mut Self,
        u: *mut Self,
        ldu: *const i32,
        vt: *mut Self,
        ldvt: *const i32,
        work: *mut Self,
        lwork: *const i32,
        info: *mut i32,
    );
}

macro_rules! routines {
    ($t:ty, $gemm:ident, $gemv:ident, $symv:ident, $syrk:ident, $syr2k:ident, $potrf:ident,
     $potrs:ident, $gesv:ident, $syevr:ident, $gesdd:ident, $gesvd:ident) => {
        impl Routines for $t {
            unsafe fn gemm(
                ta: *const c_char,
                tb: *const c_char,
                m: *const i32,
                n: *const i32,
                k: *const i32,
                alpha: *const Self,
                a: *const Self,
                lda: *const i32,
                b: *const Self,
                ldb: *const i32,
                beta: *const Self,
                c: *mut Self,
                ldc: *const i32,
            ) {
                unsafe { ffi::$gemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc) }
            }
            unsafe fn gemv(
                t: *const c_char,
                m: *const i32,
                n: *const i32,
                alpha: *const Self,
                a: *const Self,
                lda: *const i32,
                x: *const Self,
                incx: *const i32,
                beta: *const Self,
                y: *mut Self,
                incy: *const i32,
            ) {
                unsafe { ffi::$gemv(t, m, n, alpha, a, lda, x, incx, beta, y, incy) }
            }
            unsafe fn symv(
                uplo: *const c_char,
                n: *const i32,
                alpha: *const Self,
                a: *const Self,
                lda: *const i32,
                x: *const Self,
                incx: *const i32,
                beta: *const Self,
                y: *mut Self,
                incy: *const i32,
            ) {
                unsafe { ffi::$symv(uplo, n, alpha, a, lda, x, incx, beta, y, incy) }
            }
            unsafe fn syrk(
                uplo: *const c_char,
                t: *const c_char,
                n: *const i32,
                k: *const i32,
                alpha: *const Self,
                a: *const Self,
                lda: *const i32,
                beta: *const Self,
                c: *mut Self,
                ldc: *const i32,
            ) {
                unsafe { ffi::$syrk(uplo, t, n, k, alpha, a, lda, beta, c, ldc) }
            }
            unsafe fn syr2k(
                uplo: *const c_char,
                t: *const c_char,
                n: *const i32,
                k: *const i32,
                alpha: *const Self,
                a: *const Self,
                lda: *const i32,
                b: *const Self,
                ldb: *const i32,
                beta: *const Self,
                c: *mut Self,
                ldc: *const i32,
            ) {
                unsafe { ffi::$syr2k(uplo, t, n, k, alpha, a, lda, b, ldb, beta, c, ldc) }
            }
            unsafe fn potrf(
                uplo: *const c_char,
                n: *const i32,
                a: *mut Self,
                lda: *const i32,
                info: *mut i32,
            ) {
                unsafe { ffi::$potrf(uplo, n, a, lda, info) }
            }
            unsafe fn potrs(
                uplo: *const c_char,
                n: *const i32,
                nrhs: *const i32,
                a: *const Self,
                lda: *const i32,
                b: *mut Self,
                ldb: *const i32,
                info: *mut i32,
            ) {
                unsafe { ffi::$potrs(uplo, n, nrhs, a, lda, b, ldb, info) }
            }
            unsafe fn gesv(
                n: *const i32,
                nrhs: *const i32,
                a: *mut Self,
                lda: *const i32,
                ipiv: *mut i32,
                b: *mut Self,
                ldb: *const i32,
                info: *mut i32,
            ) {
                unsafe { ffi::$gesv(n, nrhs, a, lda, ipiv, b, ldb, info) }
            }
            unsafe fn syevr(
                jobz: *const c_char,
                range: *const c_char,
                uplo: *const c_char,
                n: *const i32,
                a: *mut Self,
                lda: *const i32,
                vl: *const Self,
                vu: *const Self,
                il: *const i32,
                iu: *const i32,
                abstol: *const Self,
                m: *mut i32,
                w: *mut Self,
                z: *mut Self,
                ldz: *const i32,
                isuppz: *mut i32,
                work: *mut Self,
                lwork: *const i32,
                iwork: *mut i32,
                liwork: *const i32,
                info: *mut i32,
            ) {
                unsafe {
                    ffi::$syevr(
                        jobz, range, uplo, n, a, lda, vl, vu, il, iu, abstol, m, w, z, ldz, isuppz,
                        work, lwork, iwork, liwork, info,
                    )
                }
            }
            unsafe fn gesdd(
                jobz: *const c_char,
                m: *const i32,
                n: *const i32,
                a: *mut Self,
                lda: *const i32,
                s: *mut Self,
                u: *mut Self,
                ldu: *const i32,
                vt: *mut Self,
                ldvt: *const i32,
                work: *mut Self,
                lwork: *const i32,
                iwork: *mut i32,
                info: *mut i32,
            ) {
                unsafe {
                    ffi::$gesdd(
                        jobz, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork, iwork, info,
                    )
                }
            }
            unsafe fn gesvd(
                jobu: *const c_char,
                jobvt: *const c_char,
                m: *const i32,
                n: *const i32,
                a: *mut Self,
                lda: *const i32,
                s: *mut Self,
                u: *mut Self,
                ldu: *const i32,
                vt: *mut Self,
                ldvt: *const i32,
                work: *mut Self,
                lwork: *const i32,
                info: *mut i32,
            ) {
                unsafe {
                    ffi::$gesvd(
                        jobu, jobvt, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork, info,
                    )
                }
            }
        }
    };
}

routines!(
    f64, dgemm_, dgemv_, dsymv_, dsyrk_, dsyr2k_, dpotrf_, dpotrs_, dgesv_, dsyevr_, dgesdd_,
    dgesvd_
);

/// An option character as the routines take it.
pub fn ch(c: u8) -> c_char {
    c as c_char
}

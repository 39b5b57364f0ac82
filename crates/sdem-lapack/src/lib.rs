//! The BLAS and LAPACK routines that clarabel's semidefinite cones call, written in Rust
//! on faer and exported with the Fortran ABI, so that `sdem` links no system library.
//!
//! clarabel's `sdp` feature declares the routines (through the `blas` and `lapack`
//! crates) and leaves the provider to the final link. Linking this crate provides them:
//! a crate that uses clarabel's cones names it once (`use sdem_lapack as _;`) so that it
//! is linked. The exported symbols (`f64`, with the `d` prefix; clarabel's `f32` twins
//! are only referenced from code sdem never reaches, which the linker drops):
//!
//! | routine | computes |
//! |---|---|
//! | `?gemm_` | `C := α op(A) op(B) + β C` |
//! | `?gemv_` | `y := α op(A) x + β y` |
//! | `?symv_` | `y := α A x + β y`, `A` symmetric (one triangle stored) |
//! | `?syrk_` | `C := α op(A) op(A)ᵀ + β C` on one triangle |
//! | `?syr2k_` | `C := α (op(A) op(B)ᵀ + op(B) op(A)ᵀ) + β C` on one triangle |
//! | `?potrf_` | Cholesky factorisation `A = Uᵀ U` or `L Lᵀ` |
//! | `?potrs_` | `A X = B` with that factor |
//! | `?gesv_` | `A X = B` by LU with partial pivoting |
//! | `?syevr_` | symmetric eigenvalues (all, by index, by interval), eigenvectors |
//! | `?gesdd_`, `?gesvd_` | singular value decomposition |
//!
//! Each follows LAPACK's reference contract: column-major arrays with leading dimensions,
//! the option characters in either case, vector increments (negative ones included),
//! `β = 0` not reading the output, workspace queries (`LWORK = −1`) and `INFO` codes
//! (`−k` for an illegal `k`-th argument, LAPACK's positive codes for numerical failures).
//! The workspace the LAPACK drivers ask for and check is LAPACK's documented minimum;
//! they allocate their own scratch. Where a routine departs from the reference (what it
//! leaves in an input LAPACK may destroy, `ABSTOL`), its documentation says so. All run
//! on one thread.
#![deny(missing_docs)]

mod args;
mod blas;
mod cholesky;
mod eigen;
pub mod ffi;
mod lu;
mod real;
mod svd;

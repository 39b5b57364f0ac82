//! Links the system OpenBLAS library, which provides the BLAS and LAPACK routines
//! that clarabel's positive-semidefinite cones call. It has no Rust items: depending
//! on it (as blas-src and lapack-src do) is what puts `-lopenblas` on the link line.
#![no_std]

//! Sparse multivariate polynomials in `cos q_i`, `sin q_i` and plain variables.
#![deny(missing_docs)]

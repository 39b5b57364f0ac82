//! Sparse multivariate polynomials in `cos q_i`, `sin q_i` and plain variables:
//! the ring sdem derives robot dynamics in.
//!
//! Every entry of a joint transform, and of the mass matrix, Coriolis and
//! gravity terms, is a polynomial in `c_i = cos q_i`, `s_i = sin q_i` (trig
//! pair `i` of a revolute joint) and plain variables (prismatic `q_i`, joint
//! velocities, accelerations, parameters) with `f64` coefficients.
//!
//! # Canonical form
//!
//! A [`Poly`] is always canonical: its terms are sorted by decreasing
//! [`Monomial`] (lexicographic in [`Var`] order), equal monomials are merged,
//! zero coefficients are dropped and `Sin(i)^2` never occurs: it is rewritten
//! through `c_i² + s_i² = 1` as `1 - c_i²`. Monomials with `Sin(i)` exponent at
//! most 1 form a basis of the quotient ring, so every value has exactly one
//! representation and structural equality (`==`) is value equality.
//!
//! Merged coefficients are subject to the relative [`ZERO_TOLERANCE`]: a sum
//! of like terms `r = Σ c_k` is dropped when `|r| <= ZERO_TOLERANCE · Σ|c_k|`.
//!
//! # Example
//!
//! ```
//! use sdem_poly::{Point, Poly};
//!
//! let (c1, s1) = (Poly::cos(1), Poly::sin(1));
//! // c1² + s1² is exactly 1.
//! assert_eq!(&c1 * &c1 + &s1 * &s1, Poly::one());
//!
//! let p: Poly = "0.4318*c2*s3 - 1.2*x3^2".parse().unwrap();
//! assert_eq!(p.to_string(), "0.4318*c2*s3 - 1.2*x3^2");
//! // d/dq3 (0.4318 c2 s3) = 0.4318 c2 c3
//! assert_eq!(p.diff_trig(3).to_string(), "0.4318*c2*c3");
//!
//! let at = Point::new(&[0.0, 0.0, 0.0, 0.0], &[0.0, 0.0, 0.0, 2.0]);
//! assert_eq!(p.eval(&at), -4.8);
//! ```
#![deny(missing_docs)]

mod calculus;
mod display;
mod eval;
mod monomial;
mod names;
mod ops;
mod parse;
mod poly;
mod term_matrix;
mod var;

pub use display::PolyDisplay;
pub use eval::Point;
pub use monomial::Monomial;
pub use names::Names;
pub use parse::ParseError;
pub use poly::{Poly, ZERO_TOLERANCE};
pub use term_matrix::{tree_sdem_columns, TermMatrix, TermMatrixError};
pub use var::{Var, MAX_EXPONENT, MAX_PLAIN, MAX_TRIG};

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
//! # Representation
//!
//! Each polynomial owns a *layout*: the variables that occur in it, sorted,
//! each with a bit field just wide enough for its largest exponent (a sine
//! needs one bit). Fields are packed from the top bit of the first 64-bit
//! word down and never straddle a word, so a monomial is a key of one or a
//! few words (7 revolute joints: one word; 14: two), and comparing keys as
//! unsigned integers is the monomial order. Terms are stored as a flat array
//! of keys plus an array of coefficients, sorted by decreasing key.
//!
//! * `a * b`: the operands are repacked into a product layout whose fields
//!   hold the sum of both operands' largest exponents (plus 2 for a cosine
//!   whose sine occurs in both), so multiplying monomials is word-wise
//!   addition with no overflow; a set high bit of a sine field flags
//!   `s_i^2`, which is rewritten on the spot. Products are summed in an
//!   open-addressing hash table and sorted once at the end.
//! * `a + b`: both in the union layout, one linear merge.
//! * Results are repacked into the tightest layout, which is therefore
//!   canonical as well.
//!
//! Kernels are compiled for keys of 1, 2, 3, 4, 6, 8, 16, 32 and 64 words; a
//! single polynomial may use at most 64 words (4096 bits) of exponent fields,
//! e.g. every one of 64 trig pairs and 192 plain variables with exponents up
//! to 2^14 - 1. Exponents are limited to [`MAX_EXPONENT`]; operations that
//! would exceed either limit panic, like integer overflow.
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
mod kernel;
mod layout;
mod monomial;
mod names;
mod ops;
mod parse;
mod poly;
mod term_matrix;
mod var;

pub use display::PolyDisplay;
pub use eval::Point;
pub use kernel::ZERO_TOLERANCE;
pub use monomial::Monomial;
pub use names::Names;
pub use parse::{ParseError, MAX_NESTING};
pub use poly::Poly;
pub use term_matrix::{tree_sdem_columns, TermMatrix, TermMatrixError};
pub use var::{Var, MAX_EXPONENT, MAX_PLAIN, MAX_TRIG};

//! Differentiation: of polynomials in the ring ([`derivatives`]) and of programs
//! on the expression DAG, in forward mode ([`tangent`]) and reverse mode
//! ([`adjoint`]).

pub mod adjoint;
pub mod derivatives;
pub mod tangent;

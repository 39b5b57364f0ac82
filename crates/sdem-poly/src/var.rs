//! The variables of the ring.

/// Number of trig pairs the ring supports: every `u16` index is a valid pair.
pub const MAX_TRIG: usize = 1 << 16;

/// Number of plain variables the ring supports: every `u16` index is valid.
pub const MAX_PLAIN: usize = 1 << 16;

/// Largest exponent a variable may carry in a monomial.
///
/// Operations whose result would exceed it panic (like integer overflow);
/// the parser reports [`crate::ParseError::ExponentOutOfRange`] instead.
pub const MAX_EXPONENT: u32 = (1 << 16) - 1;

/// A variable of the ring.
///
/// `Cos(i)` and `Sin(i)` are `cos q_i` and `sin q_i` of trig pair `i`, tied by
/// `Cos(i)² + Sin(i)² = 1`; `Plain(i)` is an ordinary variable. The order
/// (all cosines, then all sines, then all plain variables, each by index) is
/// the variable order of the monomial order, see [`crate::Monomial`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// `cos q_i` of trig pair `i`.
    Cos(u16),
    /// `sin q_i` of trig pair `i`.
    Sin(u16),
    /// Plain variable `i`.
    Plain(u16),
}

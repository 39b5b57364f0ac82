//! Numeric robot dynamics for sdem.
#![deny(missing_docs)]

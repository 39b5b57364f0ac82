//! `dce`: dead-code elimination: drop expressions no output reaches.
//!
//! Rewrites leave expressions behind that nothing uses any more; this pass
//! rebuilds the arena from the outputs, so the program holds live code only.

use super::{OptLevel, PassInfo};
use crate::ir::{Builder, Program};

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "dce",
    purpose: "dead-code elimination: drop expressions no output reaches",
    level: OptLevel::O1,
};

/// Runs the pass.
pub fn run(p: &Program) -> Program {
    Builder::rebuild(p, |b, e| b.add(e))
}

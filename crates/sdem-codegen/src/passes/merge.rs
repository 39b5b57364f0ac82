//! `merge`: merge like terms and drop zero terms of every output polynomial.
//!
//! ```text
//! a·m + b·m  ==  (a + b)·m
//! 0·m        ==  0
//! ```

use super::{OptLevel, PassInfo};
use crate::sop::SopFunction;

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "merge",
    purpose: "merge like terms and drop zero terms of the output polynomials",
    level: OptLevel::O1,
};

/// Runs the pass.
pub fn run(f: &SopFunction) -> SopFunction {
    let mut g = f.clone();
    for out in &mut g.outputs {
        for p in &mut out.polys {
            p.normalize();
        }
    }
    g
}

//! `structure`: exploit the symmetry of symmetric outputs (the mass matrix).
//!
//! ```text
//! M symmetric  ⇒  M[j][i] := M[i][j] for i < j   (the upper triangle is computed once)
//! ```
//!
//! Lowering then gives both elements one expression. Structural zeros (a tree's
//! `D_ik = 0` when neither joint is an ancestor of the other) are zero
//! polynomials already and cost nothing.

use super::{OptLevel, PassInfo};
use crate::sop::SopFunction;

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "structure",
    purpose: "symmetric outputs: compute the upper triangle once, copy it to the lower",
    level: OptLevel::O1,
};

/// Runs the pass.
pub fn run(f: &SopFunction) -> SopFunction {
    let mut g = f.clone();
    for out in &mut g.outputs {
        if !(out.symmetric && out.shape.len() == 2 && out.shape[0] == out.shape[1]) {
            continue;
        }
        let n = out.shape[0];
        for i in 0..n {
            for j in 0..i {
                out.polys[i * n + j] = out.polys[j * n + i].clone();
            }
        }
    }
    g
}

//! The potential energy of gravity from composite first moments, written into the
//! DAG: the recursive route of `potential_energy`.
//!
//! `V = −g · h_0`, with `h_0` the first moment (`Σ m c`) of the whole tree in the
//! root frame, where gravity is given. In the link frames of [`crate::chain`],
//! leaves first, each link's composite first moment and mass reach its parent as
//!
//! ```text
//! h_p += R_k Rot(z, q_k) h_k + m_k t_k        (prismatic: R_k h_k + m_k (t_k + R_k z q_k))
//! m_p += m_k
//! ```
//!
//! starting from each link's own (regrouped) parameters and, at the root, from the
//! root's. The regrouping moves only rods on a joint's axis and rotational inertia,
//! whose potential energy the joint's motion does not change, so `V` is the same.
//! A joint costs at most 4 + 9 products and 3 for the mass term, against the
//! Lagrange–Euler polynomial's `3^depth` terms when no coefficient vanishes.

use sdem_dynamics::Robot;

use crate::chain::{Chain, Motion, Sym, V};
use crate::ir::{OutputArray, Program};

/// The table entry of this lowering in the pass statistics.
pub const INFO: crate::passes::info::PassInfo = crate::passes::info::PassInfo {
    name: "recursive-potential",
    purpose: "potential_energy from composite first moments, when cheaper",
    level: crate::passes::info::OptLevel::O2,
};

/// `potential_energy` (input `q`, output `V` of one element) of a tree without
/// couplings; `None` with couplings.
pub fn potential_energy(robot: &Robot) -> Option<Program> {
    let chain = Chain::with_root(robot)?;
    let n = chain.links.len();
    let mut s = Sym::program("potential_energy", &["q"], n);
    let motions: Vec<Motion> = (0..n).map(|k| s.motion(&chain, k)).collect();
    let mut mass: Vec<f64> = chain.links.iter().map(|l| l.params.mass).collect();
    let mut first: Vec<V> = chain
        .links
        .iter()
        .map(|l| s.constant_vec(&l.params.moment))
        .collect();
    let mut root = s.constant_vec(&chain.root.moment);
    for k in (0..n).rev() {
        let m = &motions[k];
        let turned = match m.trig {
            Some(cs) => s.rot_z(cs, &first[k]),
            None => first[k],
        };
        let rotated = s.constant_mat_vec(&m.rotation, &turned);
        let mk = s.c(mass[k]);
        let shift = s.scale_vec(&m.origin, mk);
        let seen = s.add_vec(&rotated, &shift);
        match chain.links[k].parent {
            Some(p) => {
                first[p] = s.add_vec(&first[p], &seen);
                mass[p] += mass[k];
            }
            None => root = s.add_vec(&root, &seen),
        }
    }
    let g = s.constant_vec(&(-chain.gravity));
    let v = s.dot(&g, &root);
    s.b.output(OutputArray {
        name: "V".into(),
        shape: vec![1],
        values: vec![v],
        symmetric: false,
    });
    Some(crate::passes::dce::run(&s.b.finish()))
}

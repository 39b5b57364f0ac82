//! `sum-order`: re-associate sums so that `f32` code rounds less (f32 targets only).
//!
//! ```text
//! ((((a + b) + c) + d) + e)   ==  ((a + c) + (b + e)) + d     (any association, any order)
//! (−a) + (−b)                 ==  −(a + b)                     (signs carried, never added)
//! ```
//!
//! Every maximal sum (additions, subtractions and negations whose intermediate
//! results are used only inside it) is flattened into signed terms. The terms
//! are then added back by magnitude, Huffman-style: the two partial sums of
//! smallest magnitude are combined first, the result joins the others, until
//! one is left. Magnitudes are root-mean-square values at sample states
//! ([`Samples`]: the program evaluated in `f64`), and a partial sum's magnitude
//! is that of its own sampled values, so terms that cancel are combined early
//! and stay small. The tree this gives is balanced where the terms are alike
//! (depth log₂ n instead of n − 1) and adds small terms among themselves before
//! they meet large ones: the rounding error of a sum is about the unit roundoff
//! times the sum of the magnitudes of its partial sums, which this order keeps
//! small.
//!
//! A sum of n terms costs n − 1 additions or subtractions however it is
//! associated; a negation is written only where all terms of a sum are negated,
//! which the original needed one for as well. So the operation count never
//! grows (the pipeline checks it). Values are equal in exact arithmetic; in
//! `f64` they differ by rounding only, which is why this pass runs for `f32`
//! targets (WGSL, `--precision f32`) and leaves `f64` code as it was.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::{OptLevel, PassInfo, PassStat, Pipeline, Report, Size};
use crate::backend::{JointKind, Unit, UnitJoint};
use crate::ir::{Builder, Expr, Handle, InputArray, OutputArray, Program};

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "sum-order",
    purpose: "f32 only: re-associate sums, smallest magnitudes first (sampled in f64)",
    level: OptLevel::O2,
};

/// Sample states drawn by [`Samples::draw`] unless told otherwise.
pub const DEFAULT_SAMPLES: usize = 24;

/// The range each input element is drawn from, by input array name.
///
/// `q`: a joint's position limits if it has both, else `[−π, π]` (revolute) or
/// `[−0.5, 0.5]` m (prismatic); `qd` `[−2, 2]`, `qdd` `[−4, 4]`, `tau` `[−20, 20]`;
/// `base_pose` a position in `[−1, 1]` and a quaternion with `w` in `[0.5, 1]`;
/// anything else `[−1, 1]`. Floating-base programs whose `q` is shorter than the
/// joint list take its tail (the base's six coordinates come first).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Ranges {
    /// `(lower, upper)` of each coordinate, in joint order.
    pub q: Vec<(f64, f64)>,
}

impl Ranges {
    /// Ranges for these joints, with position limits where known (`None`: default).
    pub fn new(joints: &[UnitJoint], limits: &[Option<(f64, f64)>]) -> Ranges {
        let q = joints
            .iter()
            .enumerate()
            .map(|(i, j)| match limits.get(i).copied().flatten() {
                Some((lo, hi)) if lo < hi && lo.is_finite() && hi.is_finite() => (lo, hi),
                _ => match j.kind {
                    JointKind::Revolute => (-std::f64::consts::PI, std::f64::consts::PI),
                    JointKind::Prismatic => (-0.5, 0.5),
                },
            })
            .collect();
        Ranges { q }
    }

    /// Ranges for a robot's independent coordinates, with its joints' limits.
    pub fn for_robot(robot: &sdem_dynamics::Robot, joints: &[UnitJoint]) -> Ranges {
        let limits: Vec<Option<(f64, f64)>> = robot
            .independent_joints()
            .into_iter()
            .map(|j| {
                let l = robot.joints[j].limits;
                l.lower.zip(l.upper)
            })
            .collect();
        if limits.len() == joints.len() {
            Ranges::new(joints, &limits)
        } else {
            Ranges::new(joints, &[])
        }
    }

    /// The range of element `index` of an input array.
    pub fn range(&self, input: &InputArray, index: usize) -> (f64, f64) {
        match input.name.as_str() {
            "q" => {
                let skip = self.q.len().saturating_sub(input.len);
                self.q
                    .get(skip + index)
                    .copied()
                    .unwrap_or((-std::f64::consts::PI, std::f64::consts::PI))
            }
            "qd" => (-2.0, 2.0),
            "qdd" => (-4.0, 4.0),
            "tau" => (-20.0, 20.0),
            "base_pose" if index == 3 => (0.5, 1.0),
            "base_pose" if index > 3 => (-0.5, 0.5),
            _ => (-1.0, 1.0),
        }
    }
}

/// Input states at which the pass estimates magnitudes: `states[s][k]` is input
/// array `k` of state `s`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Samples {
    /// The states.
    pub states: Vec<Vec<Vec<f64>>>,
}

impl Samples {
    /// `count` states for `program`, drawn uniformly from `ranges` with a fixed
    /// seed (the pass is deterministic).
    pub fn draw(program: &Program, ranges: &Ranges, count: usize) -> Samples {
        let mut rng: u64 = 0x05ee_df32;
        let mut next = || {
            // SplitMix64.
            rng = rng.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = rng;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let states = (0..count)
            .map(|_| {
                program
                    .inputs
                    .iter()
                    .map(|a| {
                        (0..a.len)
                            .map(|i| {
                                let (lo, hi) = ranges.range(a, i);
                                lo + (hi - lo) * next()
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        Samples { states }
    }
}

/// Runs the pass on every function of a unit compiled with `pipeline` (when its
/// level runs it), then `schedule` again, and appends what it did to the
/// function's report; a result that would cost more is not kept. This is how
/// f32 targets finish a unit (`sdem build --target wgsl` or `--precision f32`,
/// [`crate::Builder`] likewise).
pub fn apply(unit: &mut Unit, reports: &mut [Report], ranges: &Ranges, pipeline: &Pipeline) {
    if pipeline.level < INFO.level {
        return;
    }
    for (k, f) in unit.functions.iter_mut().enumerate() {
        let before = Size::of(&f.program);
        let t = std::time::Instant::now();
        let samples = Samples::draw(&f.program, ranges, DEFAULT_SAMPLES);
        let q = super::schedule::run(&run(&f.program, &samples));
        let time = t.elapsed();
        let after = Size::of(&q);
        let kept = after.ops.cost() <= before.ops.cost();
        if kept {
            f.program = q;
        }
        if let Some(report) = reports.get_mut(k) {
            report.passes.push(PassStat {
                info: INFO,
                before,
                after: if kept { after } else { before },
                time,
                kept,
            });
            report.result = if kept { after } else { before };
            report.time += time;
        }
    }
}

/// Runs the pass with magnitudes sampled at `samples` (with no samples, every
/// term weighs the same and sums become balanced trees in their written order).
pub fn run(p: &Program, samples: &Samples) -> Program {
    let n = p.exprs.len();
    let live = p.live();
    let uses = p.use_counts();
    let values = sample_values(p, samples, &live);
    let k = samples.states.len();
    let is_sum = |i: usize| {
        matches!(
            p.exprs[Handle::new(i)],
            Expr::Add(..) | Expr::Sub(..) | Expr::Neg(_)
        )
    };
    let mut output = vec![false; n];
    for out in &p.outputs {
        for v in &out.values {
            output[v.index()] = true;
        }
    }
    // A sum node used once, by a sum node, and not an output, is inside that sum.
    let mut inner = vec![false; n];
    for (h, e) in p.exprs.iter() {
        if live[h.index()] && is_sum(h.index()) {
            for op in e.operands() {
                let o = op.index();
                if is_sum(o) && uses[o] == 1 && !output[o] {
                    inner[o] = true;
                }
            }
        }
    }
    let mut b = Builder::new(p.name.clone(), p.inputs.clone());
    let mut map: Vec<Option<Handle<Expr>>> = vec![None; n];
    let mut terms: Vec<(Handle<Expr>, bool)> = Vec::new();
    for (h, e) in p.exprs.iter() {
        let i = h.index();
        if !live[i] || inner[i] {
            continue;
        }
        let mapped = |map: &[Option<Handle<Expr>>], op: Handle<Expr>| {
            map[op.index()].expect("operands precede users")
        };
        if !is_sum(i) {
            map[i] = Some(b.add(e.map_operands(|op| mapped(&map, op))));
            continue;
        }
        terms.clear();
        flatten(p, &inner, h, true, &mut terms);
        let leaves: Vec<Leaf> = terms
            .iter()
            .enumerate()
            .map(|(order, &(t, positive))| {
                let v = &values[t.index() * k..(t.index() + 1) * k];
                Leaf {
                    handle: mapped(&map, t),
                    positive,
                    values: v.iter().map(|x| if positive { *x } else { -*x }).collect(),
                    order,
                }
            })
            .collect();
        map[i] = Some(combine(&mut b, leaves));
    }
    for out in &p.outputs {
        b.output(OutputArray {
            values: out
                .values
                .iter()
                .map(|v| map[v.index()].expect("outputs are live"))
                .collect(),
            ..out.clone()
        });
    }
    b.finish()
}

/// One term (or partial sum) waiting to be added: `±handle`, and its signed
/// value at each sample state.
struct Leaf {
    handle: Handle<Expr>,
    positive: bool,
    values: Vec<f64>,
    /// A tie-breaker: the term's position in the written sum.
    order: usize,
}

impl Leaf {
    fn magnitude(&self) -> f64 {
        if self.values.is_empty() {
            return 1.0;
        }
        let s: f64 = self.values.iter().map(|v| v * v).sum();
        (s / self.values.len() as f64).sqrt()
    }
}

/// A heap entry: the smallest magnitude first, then the earliest term.
struct Entry {
    magnitude: f64,
    order: usize,
    index: usize,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: reverse so that the smallest comes out first.
        other
            .magnitude
            .total_cmp(&self.magnitude)
            .then(other.order.cmp(&self.order))
    }
}

/// Adds the leaves, the two smallest first, and returns the sum's handle.
fn combine(b: &mut Builder, leaves: Vec<Leaf>) -> Handle<Expr> {
    let mut pool: Vec<Option<Leaf>> = Vec::with_capacity(2 * leaves.len());
    let mut heap = BinaryHeap::new();
    let mut next_order = leaves.len();
    for leaf in leaves {
        heap.push(Entry {
            magnitude: leaf.magnitude(),
            order: leaf.order,
            index: pool.len(),
        });
        pool.push(Some(leaf));
    }
    loop {
        let first = heap.pop().expect("at least one term");
        let Some(second) = heap.pop() else {
            let last = pool[first.index].take().expect("each leaf once");
            return if last.positive {
                last.handle
            } else {
                b.add(Expr::Neg(last.handle))
            };
        };
        let x = pool[first.index].take().expect("each leaf once");
        let y = pool[second.index].take().expect("each leaf once");
        let (handle, positive) = match (x.positive, y.positive) {
            (true, true) => (b.sum(x.handle, y.handle), true),
            (true, false) => (b.difference(x.handle, y.handle), true),
            (false, true) => (b.difference(y.handle, x.handle), true),
            (false, false) => (b.sum(x.handle, y.handle), false),
        };
        let values = x.values.iter().zip(&y.values).map(|(u, v)| u + v).collect();
        let leaf = Leaf {
            handle,
            positive,
            values,
            order: next_order,
        };
        next_order += 1;
        heap.push(Entry {
            magnitude: leaf.magnitude(),
            order: leaf.order,
            index: pool.len(),
        });
        pool.push(Some(leaf));
    }
}

/// The signed terms of the sum rooted at `root` (through inner sum nodes), in
/// written order.
fn flatten(
    p: &Program,
    inner: &[bool],
    root: Handle<Expr>,
    positive: bool,
    terms: &mut Vec<(Handle<Expr>, bool)>,
) {
    let mut stack = vec![(root, positive)];
    while let Some((h, positive)) = stack.pop() {
        if h != root && !inner[h.index()] {
            terms.push((h, positive));
            continue;
        }
        // Pushed in reverse so that terms come out in written order.
        match p.exprs[h] {
            Expr::Add(x, y) => {
                stack.push((y, positive));
                stack.push((x, positive));
            }
            Expr::Sub(x, y) => {
                stack.push((y, !positive));
                stack.push((x, positive));
            }
            Expr::Neg(x) => stack.push((x, !positive)),
            _ => terms.push((h, positive)),
        }
    }
}

/// The value of every live expression at every sample state, `values[i·k + s]`.
fn sample_values(p: &Program, samples: &Samples, live: &[bool]) -> Vec<f64> {
    let k = samples.states.len();
    let mut v = vec![0.0f64; p.exprs.len() * k];
    for (h, e) in p.exprs.iter() {
        let i = h.index();
        if !live[i] {
            continue;
        }
        for s in 0..k {
            let at = |h: Handle<Expr>| v[h.index() * k + s];
            v[i * k + s] = match *e {
                Expr::Const(c) => c,
                Expr::Input { array, index } => samples.states[s]
                    .get(array as usize)
                    .and_then(|a| a.get(index as usize))
                    .copied()
                    .unwrap_or(0.0),
                Expr::Cos(x) => at(x).cos(),
                Expr::Sin(x) => at(x).sin(),
                Expr::Sqrt(x) => at(x).sqrt(),
                Expr::Sign(x) => sdem_dynamics::robot::sign(at(x)),
                Expr::Neg(x) => -at(x),
                Expr::Add(x, y) => at(x) + at(y),
                Expr::Sub(x, y) => at(x) - at(y),
                Expr::Mul(x, y) => at(x) * at(y),
                Expr::Div(x, y) => at(x) / at(y),
            };
        }
    }
    // Non-finite samples (a square root of a negative, a division by zero) say
    // nothing about magnitudes: count them as zero.
    for x in &mut v {
        if !x.is_finite() {
            *x = 0.0;
        }
    }
    v
}

//! A cheap prediction of the size (number of polynomial terms) of the
//! Lagrange–Euler outputs, before anything is expanded.
//!
//! The deriver's outputs grow like products of the joint transforms' term counts
//! along paths: with no vanishing coefficient, every entry of a world pose
//! at depth `d` has about `3^d` terms. [`estimate_terms`] replays the deriver's
//! constructions (world poses, body twists, composite inertias, the mass matrix
//! by composite momenta, Christoffel symbols, gravity, the body-frame
//! Newton–Euler regressor) on *size descriptors* instead of polynomials. A
//! descriptor bounds a polynomial's monomials two ways and keeps the smaller:
//!
//! - a *box*: for each variable slot (a joint's `cos`/`sin` pair, a plain variable)
//!   the set of exponents that occur (for a trig pair, the monomials `c^a s^b`,
//!   `a ≤ 3`, `b ≤ 1`, with `s² = 1 − c²` as in the ring); a product multiplies the
//!   sets slot by slot, a sum unites them, and the size is the product of the set
//!   sizes. Tight when no coefficient vanishes (the explosive case).
//! - a *count*: `|a·b| ≤ |a|·|b|`, `|a + b| ≤ |a| + |b|`, `|∂a| ≤ 2|a|`. Tight for
//!   sparse polynomials (exact right angles).
//!
//! Both are upper bounds when no two terms cancel; cancellations (rotations
//! orthonormal to rounding, exact angle sums) only make the real polynomials
//! smaller. A descriptor has one slot per joint on its path, and the constructions
//! make O(n²) of them (O(n³) small sums for the Coriolis vector), so the estimate
//! takes microseconds to milliseconds where the expansion takes seconds to hours.
//! Couplings are not projected: the estimate is that of the full-coordinate tree.
//!
//! Two facts the products cannot see are applied to the outputs: a joint's
//! `(cos, sin)` pair enters world poses, Jacobians, gravity and the potential
//! energy with degree at most 1, and the mass matrix, Coriolis vector and
//! regressor with degree at most 2 (as `R · Rᵀ`); and velocities and
//! accelerations enter as `1`, `q̈_x`, `q̇_x q̇_y` only.
//!
//! Measured (the test `estimate_bounds_and_predicts_the_lagrange_euler_sizes` of
//! `tests/tests/recursive_kinematics.rs`, every example up to 7 joints, random
//! chains and trees, and the corpus arms xarm7, UR5, Z1): the estimate is never
//! below the actual count; for outputs of 100 terms or more it is at most 100
//! times it (the test's bound). On the dense-angle xarm7: D, h, g, τ, V and fk
//! within 1.5×, the Jacobian 3.6×, the regressor 30×; on exact-angle DH robots
//! (PUMA 560, Stanford arm) up to 25×, where the polynomials are small anyway.

// Index loops mirror the deriver's component formulas.
#![allow(clippy::needless_range_loop)]

use std::collections::HashMap;

use nalgebra::Vector3;
use sdem_poly::{Poly, Var};

use crate::kinematics::{joint_axis_twists, PolyTransform};
use crate::robot::{JointKind, Robot, Transform};
use crate::symbols::{SymbolError, Symbols};

/// Predicted term counts of one frame's outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameEstimate {
    /// The frame's name.
    pub name: String,
    /// Terms of its world transform (16 entries).
    pub transform: f64,
    /// Terms of its world-aligned Jacobian (6 × n).
    pub jacobian: f64,
}

/// Predicted term counts of the Lagrange–Euler outputs (upper bounds up to
/// cancellation; see the module documentation). `f64` because they can exceed any
/// integer type long before they are expanded.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The mass matrix, every entry (both triangles).
    pub mass_matrix: f64,
    /// The Coriolis vector `h(q, q̇)`.
    pub coriolis: f64,
    /// The gravity vector.
    pub gravity: f64,
    /// The potential energy.
    pub potential_energy: f64,
    /// `τ = D q̈ + h + g`.
    pub inverse_dynamics: f64,
    /// The regressor (inertial columns).
    pub regressor: f64,
    /// The robot's named frames, in order.
    pub frames: Vec<FrameEstimate>,
}

impl Estimate {
    /// The predicted term count of the Lagrange–Euler form of the function named
    /// `function` (the names of the generated API: `inverse_dynamics`, `mass_matrix`,
    /// `coriolis`, `gravity`, `forward_dynamics`, `potential_energy`, `regressor`,
    /// `fk_FRAME`, `jacobian_FRAME`, `jacobian_dot_FRAME`); `None` for other names.
    pub fn function_terms(&self, function: &str) -> Option<f64> {
        let frame = |prefix: &str| {
            let name = function.strip_prefix(prefix)?;
            self.frames.iter().find(|f| f.name == name)
        };
        Some(match function {
            "inverse_dynamics" | "inverse_dynamics_derivatives" => self.inverse_dynamics,
            "mass_matrix" => self.mass_matrix,
            "coriolis" => self.coriolis,
            "gravity" => self.gravity,
            "forward_dynamics" => self.mass_matrix + self.coriolis + self.gravity,
            "potential_energy" => self.potential_energy,
            "regressor" => self.regressor,
            _ => {
                if let Some(f) = frame("jacobian_dot_") {
                    // Each term of J gives at most one term per joint variable it holds.
                    f.jacobian * 2.0
                } else if let Some(f) = frame("jacobian_") {
                    f.jacobian
                } else {
                    frame("fk_")?.transform
                }
            }
        })
    }
}

/// The predicted term counts of `robot`'s Lagrange–Euler outputs (see the module
/// documentation); fails only where the deriver's symbol layout would.
pub fn estimate_terms(robot: &Robot) -> Result<Estimate, SymbolError> {
    let symbols = Symbols::new(robot)?;
    let kin = Tree::new(robot, &symbols);
    let comps = kin.composites(robot);
    let (d, mass_matrix) = kin.mass_matrix(robot, &comps);
    let g_body = kin.gravity_in_bodies(robot);
    let gravity_terms: Vec<f64> = robot
        .joints
        .iter()
        .map(|joint| {
            let b = joint.child;
            let own = kin.twists[b].last().expect("own joint on the path");
            let c = &comps[b];
            let m = add3(&cross(&own.0, &c.first), &scale3(&own.1, c.mass));
            dot(&g_body[b], &m).output(1, robot.joints.len())
        })
        .collect();
    let potential_energy =
        dot(&constant3(&robot.gravity), &comps[0].first).output(1, robot.joints.len());
    let coriolis_terms = kin.coriolis(robot, &symbols, &d);
    let n = robot.joints.len();
    let inverse_dynamics = (0..n)
        .map(|i| {
            (0..n).map(|k| d[i][k].output(2, n)).sum::<f64>() + coriolis_terms[i] + gravity_terms[i]
        })
        .sum();
    let frames = robot
        .frames
        .iter()
        .map(|f| {
            let (transform, jacobian) = kin.frame(robot, f.body, &f.transform);
            FrameEstimate {
                name: f.name.clone(),
                transform,
                jacobian,
            }
        })
        .collect();
    Ok(Estimate {
        mass_matrix,
        coriolis: coriolis_terms.iter().sum(),
        gravity: gravity_terms.iter().sum(),
        potential_energy,
        inverse_dynamics,
        regressor: kin.regressor(robot, &symbols, &g_body),
        frames,
    })
}

/// A slot key: `2 i` for trig pair `i`, `2 i + 1` for plain variable `i`.
type Slot = u32;

fn slot_of(v: Var) -> (Slot, u8) {
    match v {
        Var::Cos(i) => (2 * i as u32, 0),
        Var::Sin(i) => (2 * i as u32, 1),
        Var::Plain(i) => (2 * i as u32 + 1, 2),
    }
}

/// The slot of joint `j`'s position: its trig pair (revolute) or its plain
/// variable (prismatic).
fn position_slot(robot: &Robot, symbols: &Symbols, j: usize) -> Slot {
    match robot.joints[j].kind {
        JointKind::Revolute => slot_of(Var::Cos(j as u16)).0,
        JointKind::Prismatic => slot_of(symbols.q(j)).0,
    }
}

/// The bit of trig monomial `c^a s^b` (exponents capped at 3).
fn trig_bit(a: u32, b: u32) -> u8 {
    1 << (a.min(3) + 4 * b)
}

fn bits(mask: u8) -> impl Iterator<Item = u32> {
    (0..8).filter(move |i| mask >> i & 1 == 1)
}

fn trig_mul(x: u8, y: u8) -> u8 {
    let mut out = 0;
    for i in bits(x) {
        for j in bits(y) {
            let (a, b) = (i % 4 + j % 4, i / 4 + j / 4);
            out |= if b == 2 {
                trig_bit(a, 0) | trig_bit(a + 2, 0)
            } else {
                trig_bit(a, b)
            };
        }
    }
    out
}

fn plain_mul(x: u8, y: u8) -> u8 {
    let mut out = 0;
    for i in bits(x) {
        for j in bits(y) {
            out |= 1 << (i + j).min(7);
        }
    }
    out
}

/// `d/dq c^a s^b = −a c^(a−1) s^(b+1) + b c^(a+1) s^(b−1)`.
fn trig_diff(x: u8) -> u8 {
    let mut out = 0;
    for i in bits(x) {
        let (a, b) = (i % 4, i / 4);
        if a > 0 {
            out |= if b == 1 {
                trig_bit(a - 1, 0) | trig_bit(a + 1, 0)
            } else {
                trig_bit(a - 1, 1)
            };
        }
        if b == 1 {
            out |= trig_bit(a + 1, 0);
        }
    }
    out
}

/// The size descriptor of a polynomial (see the module documentation).
#[derive(Clone, Debug, Default)]
struct Terms {
    /// The box: per slot (sorted), the set of exponents; absent slots hold `{0}`.
    slots: Vec<(Slot, u8)>,
    /// The count bound; 0 for the zero polynomial.
    bound: f64,
}

impl Terms {
    fn zero() -> Terms {
        Terms::default()
    }
    fn one() -> Terms {
        Terms {
            slots: Vec::new(),
            bound: 1.0,
        }
    }
    fn constant(c: f64) -> Terms {
        if c.abs() < 1e-14 {
            Terms::zero()
        } else {
            Terms::one()
        }
    }
    fn of(p: &Poly) -> Terms {
        let mut slots: Vec<(Slot, u8)> = Vec::new();
        let mut seen: HashMap<Slot, u8> = HashMap::new();
        let terms: Vec<_> = p.terms().collect();
        for (_, m) in &terms {
            let mut here: HashMap<Slot, (u32, u32, bool)> = HashMap::new();
            for (v, e) in m.exponents() {
                let (slot, kind) = slot_of(v);
                let entry = here.entry(slot).or_insert((0, 0, kind == 2));
                match kind {
                    0 | 2 => entry.0 = e,
                    _ => entry.1 = e,
                }
            }
            for (slot, (a, b, plain)) in here {
                let bit = if plain { 1 << a.min(7) } else { trig_bit(a, b) };
                *seen.entry(slot).or_insert(0) |= bit;
            }
        }
        for (slot, mask) in seen {
            // Terms without the slot hold its exponent 0.
            let holders = terms
                .iter()
                .filter(|(_, m)| m.exponents().any(|(v, _)| slot_of(v).0 == slot))
                .count();
            let zero = if holders < terms.len() { 1 } else { 0 };
            slots.push((slot, mask | zero));
        }
        slots.sort_unstable();
        Terms {
            slots,
            bound: terms.len() as f64,
        }
    }
    fn is_zero(&self) -> bool {
        self.bound == 0.0
    }
    /// The size bound of an output whose entries have degree at most `degree` in each
    /// joint's `(cos, sin)` pair (1 for world poses, Jacobians, gravity and the
    /// potential energy, which a joint's rotation enters once; 2 for the mass matrix,
    /// the Coriolis vector and the regressor, which it enters as `R · Rᵀ`): the box
    /// keeps only the monomials `c^a s^b` with `a + b ≤ degree`, which the
    /// intermediate products cannot see (they do not know `R Rᵀ = 1`).
    ///
    /// The joint velocities and accelerations (plain variables `N..3N` of the ring, for
    /// `N = joints`) enter the dynamics as `1`, `q̈_x` or `q̇_x q̇_y`, never as a product
    /// set: they count as those monomials, not as the product of their exponent sets.
    fn output(&self, degree: u32, joints: usize) -> f64 {
        let allowed: u8 = (0..8)
            .filter(|i| i % 4 + i / 4 <= degree)
            .fold(0, |acc, i| acc | 1 << i);
        let (first_qd, first_qdd) = (2 * joints as u32 + 1, 4 * joints as u32 + 1);
        let (mut qd1, mut qd2, mut qdd1) = (0.0, 0.0, 0.0);
        let mut boxed = 1.0;
        for &(s, m) in &self.slots {
            if s.is_multiple_of(2) {
                boxed *= (m & allowed).count_ones().max(1) as f64;
            } else if s >= first_qdd {
                qdd1 += f64::from(m >> 1 & 1);
            } else if s >= first_qd {
                qd1 += f64::from(m >> 1 & 1);
                qd2 += f64::from(m >> 2 & 1);
            } else {
                boxed *= m.count_ones() as f64;
            }
        }
        let velocities = 1.0 + qdd1 + qd1 * (qd1 - 1.0) / 2.0 + qd2;
        self.bound.min(boxed * velocities)
    }
    fn count(&self) -> f64 {
        let boxed: f64 = self
            .slots
            .iter()
            .map(|&(_, m)| m.count_ones() as f64)
            .product();
        self.bound.min(boxed)
    }
    /// Merges the slots of `a` and `b` through `both` (slots in both) and `one`
    /// (a slot in one of them).
    fn merge(a: &Terms, b: &Terms, both: impl Fn(Slot, u8, u8) -> u8, one: u8) -> Vec<(Slot, u8)> {
        let (mut i, mut j) = (0, 0);
        let mut out = Vec::with_capacity(a.slots.len().max(b.slots.len()));
        while i < a.slots.len() || j < b.slots.len() {
            let x = a.slots.get(i).copied();
            let y = b.slots.get(j).copied();
            match (x, y) {
                (Some((s, m)), Some((t, _))) if s < t => {
                    out.push((s, m | one));
                    i += 1;
                }
                (Some((s, m)), None) => {
                    out.push((s, m | one));
                    i += 1;
                }
                (Some((s, m)), Some((t, k))) if s == t => {
                    out.push((s, both(s, m, k)));
                    i += 1;
                    j += 1;
                }
                (_, Some((t, k))) => {
                    out.push((t, k | one));
                    j += 1;
                }
                (None, None) => break,
            }
        }
        out
    }
    fn add(&self, other: &Terms) -> Terms {
        if self.is_zero() {
            return other.clone();
        }
        if other.is_zero() {
            return self.clone();
        }
        Terms {
            slots: Terms::merge(self, other, |_, m, k| m | k, 1),
            bound: self.count() + other.count(),
        }
    }
    fn mul(&self, other: &Terms) -> Terms {
        if self.is_zero() || other.is_zero() {
            return Terms::zero();
        }
        let product = |s: Slot, m: u8, k: u8| {
            if s.is_multiple_of(2) {
                trig_mul(m, k)
            } else {
                plain_mul(m, k)
            }
        };
        Terms {
            slots: Terms::merge(self, other, product, 0),
            bound: self.count() * other.count(),
        }
    }
    /// The derivative along the variable(s) of `slot`.
    fn diff(&self, slot: Slot) -> Terms {
        let Some(k) = self.slots.iter().position(|&(s, _)| s == slot) else {
            return Terms::zero();
        };
        let m = self.slots[k].1;
        let (dm, growth) = if slot.is_multiple_of(2) {
            (trig_diff(m), 2.0)
        } else {
            (
                bits(m)
                    .filter(|&e| e > 0)
                    .fold(0, |acc, e| acc | 1 << (e - 1)),
                1.0,
            )
        };
        if dm == 0 {
            return Terms::zero();
        }
        let mut slots = self.slots.clone();
        slots[k].1 = dm;
        Terms {
            slots,
            bound: self.count() * growth,
        }
    }
}

type Vec3 = [Terms; 3];
type Mat3 = [[Terms; 3]; 3];
/// A twist: angular, linear.
type Twist = (Vec3, Vec3);

fn zero3() -> Vec3 {
    [Terms::zero(), Terms::zero(), Terms::zero()]
}
fn constant3(v: &Vector3<f64>) -> Vec3 {
    [0, 1, 2].map(|i| Terms::constant(v[i]))
}
fn add3(a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| a[i].add(&b[i]))
}
fn scale3(a: &Vec3, k: f64) -> Vec3 {
    if k == 0.0 {
        zero3()
    } else {
        a.clone()
    }
}
fn dot(a: &Vec3, b: &Vec3) -> Terms {
    (0..3).fold(Terms::zero(), |acc, i| acc.add(&a[i].mul(&b[i])))
}
fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        a[j].mul(&b[k]).add(&a[k].mul(&b[j]))
    })
}
fn rotate(r: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| dot(&r[i], v))
}
fn rotate_back(r: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| (0..3).fold(Terms::zero(), |acc, k| acc.add(&r[k][i].mul(&v[k]))))
}

/// A transform of descriptors.
#[derive(Clone)]
struct Frame {
    rotation: Mat3,
    translation: Vec3,
}

impl Frame {
    fn of(t: &PolyTransform) -> Frame {
        Frame {
            rotation: t.rotation.each_ref().map(|r| r.each_ref().map(Terms::of)),
            translation: t.translation.each_ref().map(Terms::of),
        }
    }
    fn constant(t: &Transform) -> Frame {
        Frame {
            rotation: [0, 1, 2].map(|i| [0, 1, 2].map(|j| Terms::constant(t.rotation[(i, j)]))),
            translation: constant3(&t.translation),
        }
    }
    fn compose(&self, other: &Frame) -> Frame {
        let rotation = [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                (0..3).fold(Terms::zero(), |acc, k| {
                    acc.add(&self.rotation[i][k].mul(&other.rotation[k][j]))
                })
            })
        });
        let translation = add3(
            &rotate(&self.rotation, &other.translation),
            &self.translation,
        );
        Frame {
            rotation,
            translation,
        }
    }
    /// A twist of the parent frame in the child frame: `ω' = Rᵀ ω`, `v' = Rᵀ (v − p × ω)`.
    fn to_child(&self, (w, v): &Twist) -> Twist {
        let pw = cross(&self.translation, w);
        (
            rotate_back(&self.rotation, w),
            rotate_back(&self.rotation, &add3(v, &pw)),
        )
    }
    /// A twist of the child frame in the parent frame: `ω' = R ω`, `v' = R v + p × ω'`.
    fn to_parent(&self, (w, v): &Twist) -> Twist {
        let rw = rotate(&self.rotation, w);
        let lin = add3(&rotate(&self.rotation, v), &cross(&self.translation, &rw));
        (rw, lin)
    }
}

/// A subtree's inertia in one body frame: mass, first and second moments.
#[derive(Clone)]
struct Composite {
    mass: f64,
    first: Vec3,
    second: Mat3,
}

/// The kinematic tree in descriptors.
struct Tree {
    joints: Vec<Frame>,
    paths: Vec<Vec<usize>>,
    /// Per body, the twists of its path's joints in its frame.
    twists: Vec<Vec<Twist>>,
    /// Per joint, its constant twist in the parent body frame.
    parent_twists: Vec<Twist>,
}

impl Tree {
    fn new(robot: &Robot, symbols: &Symbols) -> Tree {
        let nb = robot.bodies.len();
        let mut tree = Tree {
            joints: Vec::new(),
            paths: vec![Vec::new(); nb],
            twists: vec![Vec::new(); nb],
            parent_twists: Vec::new(),
        };
        for (k, joint) in robot.joints.iter().enumerate() {
            let x = Frame::of(&PolyTransform::joint(joint, k, symbols));
            let (in_parent, in_child) = joint_axis_twists(joint);
            let as_terms = |t: &crate::kinematics::Twist| {
                let f = |p: &[Poly; 3]| p.each_ref().map(Terms::of);
                (f(&t.angular), f(&t.linear))
            };
            tree.parent_twists.push(as_terms(&in_parent));
            let (b, p) = (joint.child, joint.parent);
            let mut path = tree.paths[p].clone();
            path.push(k);
            tree.paths[b] = path;
            let mut in_body: Vec<Twist> = tree.twists[p].iter().map(|t| x.to_child(t)).collect();
            in_body.push(as_terms(&in_child));
            tree.twists[b] = in_body;
            tree.joints.push(x);
        }
        tree
    }

    fn composites(&self, robot: &Robot) -> Vec<Composite> {
        let mut comps: Vec<Composite> = robot
            .bodies
            .iter()
            .map(|b| {
                let j = b.inertia.pseudo_inertia();
                Composite {
                    mass: b.inertia.mass,
                    first: [0, 1, 2].map(|r| Terms::constant(j[(r, 3)])),
                    second: [0, 1, 2].map(|r| [0, 1, 2].map(|c| Terms::constant(j[(r, c)]))),
                }
            })
            .collect();
        for k in (0..robot.joints.len()).rev() {
            let joint = &robot.joints[k];
            let (child, x) = (comps[joint.child].clone(), &self.joints[k]);
            let rh = rotate(&x.rotation, &child.first);
            let p = &x.translation;
            let parent = &mut comps[joint.parent];
            for a in 0..3 {
                for b in 0..3 {
                    let rs: Vec3 = [0, 1, 2].map(|c| {
                        (0..3).fold(Terms::zero(), |acc, m| {
                            acc.add(&x.rotation[a][m].mul(&child.second[m][c]))
                        })
                    });
                    let mut e = dot(&rs, &x.rotation[b]);
                    e = e.add(&rh[a].mul(&p[b])).add(&p[a].mul(&rh[b]));
                    if child.mass != 0.0 {
                        e = e.add(&p[a].mul(&p[b]));
                    }
                    parent.second[a][b] = parent.second[a][b].add(&e);
                }
                let shift = scale3(p, child.mass);
                parent.first[a] = parent.first[a].add(&rh[a]).add(&shift[a]);
            }
            parent.mass += child.mass;
        }
        comps
    }

    /// The mass matrix's descriptors and its total count (both triangles).
    fn mass_matrix(&self, robot: &Robot, comps: &[Composite]) -> (Vec<Vec<Terms>>, f64) {
        let n = robot.joints.len();
        let mut d = vec![vec![Terms::zero(); n]; n];
        for k in 0..n {
            let b = robot.joints[k].child;
            let (w, v) = self.twists[b].last().expect("own joint");
            let c = &comps[b];
            let trace = c.second[0][0].add(&c.second[1][1]).add(&c.second[2][2]);
            let sw = rotate(&c.second, w);
            let nk: Vec3 = [0, 1, 2].map(|r| trace.mul(&w[r]).add(&sw[r]));
            let nk = add3(&nk, &cross(&c.first, v));
            let fk = add3(&scale3(v, c.mass), &cross(w, &c.first));
            for (pos, &i) in self.paths[b].iter().enumerate() {
                let (sw, sv) = &self.twists[b][pos];
                let e = dot(sw, &nk).add(&dot(sv, &fk));
                d[k][i] = e.clone();
                d[i][k] = e;
            }
        }
        let total = d.iter().flatten().map(|t| t.output(2, n)).sum();
        (d, total)
    }

    /// The Coriolis vector's count per row, from the Christoffel symbols of `d`.
    fn coriolis(&self, robot: &Robot, symbols: &Symbols, d: &[Vec<Terms>]) -> Vec<f64> {
        let n = robot.joints.len();
        let slot = |j: usize| position_slot(robot, symbols, j);
        let mut derivs: HashMap<(usize, usize, usize), Terms> = HashMap::new();
        for a in 0..n {
            for b in a..n {
                for m in 0..n {
                    let t = d[a][b].diff(slot(m));
                    if !t.is_zero() {
                        derivs.insert((a, b, m), t);
                    }
                }
            }
        }
        let get = |a: usize, b: usize, m: usize| derivs.get(&(a.min(b), a.max(b), m));
        (0..n)
            .map(|i| {
                let mut total = 0.0;
                for k in 0..n {
                    for m in k..n {
                        let c = [get(i, k, m), get(i, m, k), get(k, m, i)]
                            .into_iter()
                            .flatten()
                            .fold(Terms::zero(), |acc, t| acc.add(t));
                        total += c.output(2, n);
                    }
                }
                total
            })
            .collect()
    }

    fn gravity_in_bodies(&self, robot: &Robot) -> Vec<Vec3> {
        let mut out = vec![constant3(&robot.gravity)];
        for (k, joint) in robot.joints.iter().enumerate() {
            let g = rotate_back(&self.joints[k].rotation, &out[joint.parent]);
            out.push(g);
        }
        out
    }

    /// The counts of a frame's transform and world-aligned Jacobian.
    fn frame(&self, robot: &Robot, body: usize, local: &Transform) -> (f64, f64) {
        let mut poses: Vec<Frame> = vec![Frame::constant(&Transform::identity())];
        for (k, joint) in robot.joints.iter().enumerate() {
            let t = poses[joint.parent].compose(&self.joints[k]);
            poses.push(t);
        }
        let pose = poses[body].compose(&Frame::constant(local));
        let transform = pose
            .rotation
            .iter()
            .flatten()
            .chain(&pose.translation)
            .map(|t| t.output(1, robot.joints.len()))
            .sum::<f64>()
            + 1.0;
        let mut jacobian = 0.0;
        for &k in &self.paths[body] {
            let (w, v) = poses[robot.joints[k].parent].to_parent(&self.parent_twists[k]);
            let lin = add3(&cross(&w, &pose.translation), &v);
            jacobian += lin
                .iter()
                .chain(&w)
                .map(|t| t.output(1, robot.joints.len()))
                .sum::<f64>();
        }
        (transform, jacobian)
    }

    /// The regressor's count: per body, its unit wrenches carried up its path.
    fn regressor(&self, robot: &Robot, symbols: &Symbols, g_body: &[Vec3]) -> f64 {
        let plain = |v: Var| {
            let (s, _) = slot_of(v);
            Terms {
                slots: vec![(s, 0b10)],
                bound: 1.0,
            }
        };
        let mut total = 0.0;
        for b in 1..robot.bodies.len() {
            let path = &self.paths[b];
            let tw = &self.twists[b];
            let (mut w, mut v) = (zero3(), zero3());
            for (pos, &x) in path.iter().enumerate() {
                let qd = plain(symbols.qd(x));
                w = add3(&w, &tw[pos].0.each_ref().map(|t| t.mul(&qd)));
                v = add3(&v, &tw[pos].1.each_ref().map(|t| t.mul(&qd)));
            }
            let (mut alpha, mut accel) = (zero3(), zero3());
            for (pos, &x) in path.iter().enumerate() {
                let (qd, qdd) = (plain(symbols.qd(x)), plain(symbols.qdd(x)));
                let s = position_slot(robot, symbols, x);
                alpha = add3(&alpha, &tw[pos].0.each_ref().map(|t| t.mul(&qdd)));
                accel = add3(&accel, &tw[pos].1.each_ref().map(|t| t.mul(&qdd)));
                alpha = add3(&alpha, &w.each_ref().map(|t| t.diff(s).mul(&qd)));
                accel = add3(&accel, &v.each_ref().map(|t| t.diff(s).mul(&qd)));
            }
            accel = add3(&add3(&accel, &cross(&w, &v)), &g_body[b]);
            for (moment, force) in unit_wrenches(&w, &alpha, &accel) {
                total += self.column(robot, path, moment, force);
            }
        }
        total
    }

    /// One column's count: the wrench carried up `path`, projected on each joint.
    fn column(&self, robot: &Robot, path: &[usize], mut moment: Vec3, mut force: Vec3) -> f64 {
        let mut total = 0.0;
        for (step, &k) in path.iter().rev().enumerate() {
            let child = robot.joints[k].child;
            let (sw, sv) = self.twists[child].last().expect("own joint");
            total += dot(sw, &moment)
                .add(&dot(sv, &force))
                .output(2, robot.joints.len());
            if step + 1 < path.len() {
                let x = &self.joints[k];
                let f = rotate(&x.rotation, &force);
                moment = add3(&rotate(&x.rotation, &moment), &cross(&x.translation, &f));
                force = f;
            }
        }
        total
    }
}

/// The ten unit wrenches `(n, f)` of a body with motion `(ω, α, a)` (the
/// deriver's regressor construction).
fn unit_wrenches(w: &Vec3, alpha: &Vec3, accel: &Vec3) -> Vec<(Vec3, Vec3)> {
    let unit_cross = |r: usize, u: &Vec3| {
        let mut out = zero3();
        out[(r + 1) % 3] = u[(r + 2) % 3].clone();
        out[(r + 2) % 3] = u[(r + 1) % 3].clone();
        out
    };
    let mut out = vec![(zero3(), accel.clone())];
    let ww = dot(w, w);
    for r in 0..3 {
        let mut f = unit_cross(r, alpha);
        for (k, fk) in f.iter_mut().enumerate() {
            *fk = fk.add(&w[k].mul(&w[r]));
        }
        f[r] = f[r].add(&ww);
        out.push((unit_cross(r, accel), f));
    }
    for (r, s) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)] {
        let apply = |u: &Vec3| {
            let mut e = zero3();
            e[r] = u[s].clone();
            if r != s {
                e[s] = e[s].add(&u[r]);
            }
            e
        };
        let moment = add3(&apply(alpha), &cross(w, &apply(w)));
        out.push((moment, zero3()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descriptors_bound_products_sums_and_derivatives() {
        let (c, s) = (Poly::cos(0), Poly::sin(0));
        let p = &(&c + &s) * &(&c + &Poly::one());
        let t = Terms::of(&(&c + &s)).mul(&Terms::of(&(&c + &Poly::one())));
        assert!(t.count() >= p.len() as f64, "{} < {}", t.count(), p.len());
        assert!(t.diff(0).count() >= p.diff_trig(0).len() as f64);
        let q1 = Poly::cos(1);
        let x = Terms::of(&(&c + &s)).mul(&Terms::of(&(&q1 + &Poly::one())));
        assert_eq!(x.count(), 4.0);
        assert!(Terms::of(&Poly::zero()).is_zero());
    }
}

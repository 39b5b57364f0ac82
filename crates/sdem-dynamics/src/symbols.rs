//! Which ring variable means what (CONTRACTS §3).
//!
//! For a robot with `N` joints (all joints of the tree, coupling followers
//! included, in coordinate order):
//!
//! | variable | meaning | joints |
//! | --- | --- | --- |
//! | `Cos(i)`, `Sin(i)` | cos/sin of joint `i`'s angle | revolute |
//! | `Plain(i)` | `q_i` | prismatic |
//! | `Plain(N + i)` | `qd_i` (velocity) | all |
//! | `Plain(2N + i)` | `qdd_i` (acceleration) | all |
//!
//! Outputs are expressed in the *independent* coordinates (the joints that
//! are not coupling followers). A follower `f` of leader `l`
//! (`q_f = k·q_l + o`) is substituted away when it is prismatic, or revolute
//! with `k = ±1` (angle sum with the constant offset). Other revolute
//! followers keep their own trig pair `f`, whose value is `cos/sin(k·q_l + o)`;
//! see [`Symbol`]. Display names are 1-based: `c1`/`s1`, `q1`, `qd1`, `qdd1`.

use sdem_poly::{Names, Point, Poly, Var, MAX_PLAIN, MAX_TRIG};

use crate::robot::{JointId, JointKind, Robot};

/// Errors in the symbol layout of a robot.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SymbolError {
    /// The robot has more joints than the polynomial ring has variables for.
    #[error("{joints} joints exceed the ring's capacity of {max} joints")]
    TooManyJoints {
        /// Joints in the robot.
        joints: usize,
        /// The most the ring supports.
        max: usize,
    },
    /// A coupling that cannot be expressed in the ring.
    #[error("coupling of joint `{follower}` to `{leader}`: {reason}")]
    Coupling {
        /// Name of the follower joint.
        follower: String,
        /// Name of the leader joint.
        leader: String,
        /// What is wrong.
        reason: String,
    },
    /// A state slice of the wrong length.
    #[error("{what} has {got} entries, the model has {expected} coordinates")]
    StateLength {
        /// Which slice (`q`, `qd`, `qdd`).
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of independent coordinates.
        expected: usize,
    },
}

/// What a ring variable stands for, in terms of the generated code's inputs
/// `q`, `qd`, `qdd` (arrays over the independent coordinates, in joint order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Symbol {
    /// `cos(multiplier · q[coordinate] + offset)`.
    Cos {
        /// Index into `q`.
        coordinate: usize,
        /// Gear ratio (1 for an independent joint).
        multiplier: f64,
        /// Offset in radians (0 for an independent joint).
        offset: f64,
    },
    /// `sin(multiplier · q[coordinate] + offset)`.
    Sin {
        /// Index into `q`.
        coordinate: usize,
        /// Gear ratio (1 for an independent joint).
        multiplier: f64,
        /// Offset in radians (0 for an independent joint).
        offset: f64,
    },
    /// `q[coordinate]` (a prismatic joint's displacement).
    Position {
        /// Index into `q`.
        coordinate: usize,
    },
    /// `qd[coordinate]`.
    Velocity {
        /// Index into `qd`.
        coordinate: usize,
    },
    /// `qdd[coordinate]`.
    Acceleration {
        /// Index into `qdd`.
        coordinate: usize,
    },
}

/// How one joint's coordinate follows from the independent coordinates:
/// `q_joint = multiplier · q[coordinate] + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointCoordinate {
    /// Index of the independent coordinate.
    pub coordinate: usize,
    /// Gear ratio (1 for an independent joint).
    pub multiplier: f64,
    /// Offset (0 for an independent joint).
    pub offset: f64,
}

/// The symbol layout of one robot: ring variables, independent coordinates,
/// coupling substitutions.
#[derive(Clone, Debug, PartialEq)]
pub struct Symbols {
    kinds: Vec<JointKind>,
    joint_names: Vec<String>,
    map: Vec<JointCoordinate>,
    independent: Vec<JointId>,
}

impl Symbols {
    /// The layout for `robot`; fails for more than [`MAX_TRIG`] joints or a
    /// coupling the ring cannot express (mixed revolute/prismatic, cycles,
    /// a joint following twice).
    pub fn new(robot: &Robot) -> Result<Symbols, SymbolError> {
        let n = robot.joints.len();
        let max = MAX_TRIG.min(MAX_PLAIN / 3);
        if n > max {
            return Err(SymbolError::TooManyJoints { joints: n, max });
        }
        let name = |j: JointId| {
            robot
                .joints
                .get(j)
                .map_or_else(|| format!("#{j}"), |jt| jt.name.clone())
        };
        let mut leader_of: Vec<Option<(JointId, f64, f64)>> = vec![None; n];
        for c in &robot.couplings {
            let bad = |reason: &str| SymbolError::Coupling {
                follower: name(c.follower),
                leader: name(c.leader),
                reason: reason.to_string(),
            };
            if c.follower >= n || c.leader >= n {
                return Err(bad("joint index out of range"));
            }
            if c.follower == c.leader {
                return Err(bad("a joint cannot follow itself"));
            }
            if leader_of[c.follower].is_some() {
                return Err(bad("the follower has more than one coupling"));
            }
            if robot.joints[c.follower].kind != robot.joints[c.leader].kind {
                return Err(bad(
                    "follower and leader must both be revolute or both prismatic",
                ));
            }
            if !(c.multiplier.is_finite() && c.offset.is_finite()) {
                return Err(bad("multiplier and offset must be finite"));
            }
            leader_of[c.follower] = Some((c.leader, c.multiplier, c.offset));
        }
        let independent: Vec<JointId> = (0..n).filter(|&j| leader_of[j].is_none()).collect();
        let mut index = vec![usize::MAX; n];
        for (i, &j) in independent.iter().enumerate() {
            index[j] = i;
        }
        let mut map = Vec::with_capacity(n);
        for j in 0..n {
            let (mut joint, mut k, mut o) = (j, 1.0, 0.0);
            let mut steps = 0;
            while let Some((l, kl, ol)) = leader_of[joint] {
                // q_joint = kl·q_l + ol, so q_j = k·(kl·q_l + ol) + o.
                o += k * ol;
                k *= kl;
                joint = l;
                steps += 1;
                if steps > n {
                    return Err(SymbolError::Coupling {
                        follower: name(j),
                        leader: name(l),
                        reason: "the couplings form a cycle".into(),
                    });
                }
            }
            map.push(JointCoordinate {
                coordinate: index[joint],
                multiplier: k,
                offset: o,
            });
        }
        Ok(Symbols {
            kinds: robot.joints.iter().map(|j| j.kind).collect(),
            joint_names: robot.joints.iter().map(|j| j.name.clone()).collect(),
            map,
            independent,
        })
    }

    /// Number of joints `N` (followers included).
    pub fn joint_count(&self) -> usize {
        self.kinds.len()
    }

    /// Number of independent coordinates (the model's degrees of freedom).
    pub fn dof(&self) -> usize {
        self.independent.len()
    }

    /// The joints that are independent coordinates, in order.
    pub fn independent_joints(&self) -> &[JointId] {
        &self.independent
    }

    /// The names of the independent coordinates' joints, in coordinate order.
    pub fn coordinate_names(&self) -> Vec<&str> {
        self.independent
            .iter()
            .map(|&j| self.joint_names[j].as_str())
            .collect()
    }

    /// The kind of joint `j`.
    pub fn kind(&self, j: JointId) -> JointKind {
        self.kinds[j]
    }

    /// How joint `j`'s coordinate follows from the independent coordinates.
    pub fn joint_coordinate(&self, j: JointId) -> JointCoordinate {
        self.map[j]
    }

    /// Whether joint `j` is a coupling follower.
    pub fn is_follower(&self, j: JointId) -> bool {
        self.independent.binary_search(&j).is_err()
    }

    fn plain(&self, block: usize, j: JointId) -> Var {
        Var::Plain((block * self.joint_count() + j) as u16)
    }

    /// `Plain(j)`: the displacement of prismatic joint `j`.
    pub fn q(&self, j: JointId) -> Var {
        self.plain(0, j)
    }

    /// `Plain(N + j)`: the velocity of joint `j`.
    pub fn qd(&self, j: JointId) -> Var {
        self.plain(1, j)
    }

    /// `Plain(2N + j)`: the acceleration of joint `j`.
    pub fn qdd(&self, j: JointId) -> Var {
        self.plain(2, j)
    }

    /// What variable `v` means in terms of the independent coordinates, or
    /// `None` if it is not part of this layout or is substituted away (it then
    /// never occurs in an output).
    pub fn meaning(&self, v: Var) -> Option<Symbol> {
        let n = self.joint_count();
        match v {
            Var::Cos(i) | Var::Sin(i) => {
                let j = i as usize;
                if j >= n || self.kinds[j] != JointKind::Revolute || self.substituted_trig(j) {
                    return None;
                }
                let c = self.map[j];
                let (coordinate, multiplier, offset) = (c.coordinate, c.multiplier, c.offset);
                Some(if matches!(v, Var::Cos(_)) {
                    Symbol::Cos {
                        coordinate,
                        multiplier,
                        offset,
                    }
                } else {
                    Symbol::Sin {
                        coordinate,
                        multiplier,
                        offset,
                    }
                })
            }
            Var::Plain(p) => {
                let p = p as usize;
                let (block, j) = (p / n.max(1), p % n.max(1));
                if n == 0 || block > 2 || self.is_follower(j) {
                    return None;
                }
                let coordinate = self.map[j].coordinate;
                match block {
                    0 if self.kinds[j] == JointKind::Prismatic => {
                        Some(Symbol::Position { coordinate })
                    }
                    0 => None,
                    1 => Some(Symbol::Velocity { coordinate }),
                    _ => Some(Symbol::Acceleration { coordinate }),
                }
            }
        }
    }

    /// Whether follower `j`'s trig pair is replaced by its leader's.
    fn substituted_trig(&self, j: JointId) -> bool {
        self.is_follower(j) && self.map[j].multiplier.abs() == 1.0
    }

    /// Display and parse names: `c{i+1}`/`s{i+1}`, `q{i+1}`, `qd{i+1}`, `qdd{i+1}`.
    pub fn names(&self) -> Names {
        let mut names = Names::new();
        for j in 0..self.joint_count() {
            let one = j + 1;
            names.set_trig(j as u16, &one.to_string());
            names.set_plain(self.q(j).plain_index(), &format!("q{one}"));
            names.set_plain(self.qd(j).plain_index(), &format!("qd{one}"));
            names.set_plain(self.qdd(j).plain_index(), &format!("qdd{one}"));
        }
        names
    }

    /// The evaluation point for independent coordinates `q`, velocities `qd`
    /// and accelerations `qdd` (each of length [`Symbols::dof`]; an empty
    /// slice stands for zeros).
    pub fn point(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Point, SymbolError> {
        let n = self.joint_count();
        let dof = self.dof();
        let get = |what: &'static str, s: &[f64]| -> Result<Vec<f64>, SymbolError> {
            if s.is_empty() {
                Ok(vec![0.0; dof])
            } else if s.len() != dof {
                Err(SymbolError::StateLength {
                    what,
                    got: s.len(),
                    expected: dof,
                })
            } else {
                Ok(s.to_vec())
            }
        };
        let (q, qd, qdd) = (get("q", q)?, get("qd", qd)?, get("qdd", qdd)?);
        let mut angles = vec![0.0; n];
        let mut plain = vec![0.0; 3 * n];
        for j in 0..n {
            let c = self.map[j];
            let value = c.multiplier * q[c.coordinate] + c.offset;
            match self.kinds[j] {
                JointKind::Revolute => angles[j] = value,
                JointKind::Prismatic => plain[j] = value,
            }
            plain[n + j] = c.multiplier * qd[c.coordinate];
            plain[2 * n + j] = c.multiplier * qdd[c.coordinate];
        }
        Ok(Point::new(&angles, &plain))
    }

    /// The substitutions that express follower variables through their leaders.
    pub(crate) fn substitutions(&self) -> Vec<(Var, Poly)> {
        let n = self.joint_count();
        let mut subs = Vec::new();
        for j in 0..n {
            if !self.is_follower(j) {
                continue;
            }
            let c = self.map[j];
            let l = self.independent[c.coordinate];
            let k = c.multiplier;
            match self.kinds[j] {
                JointKind::Prismatic => {
                    let by = Poly::var(self.q(l)).scale(k) + Poly::constant(c.offset);
                    subs.push((self.q(j), by));
                }
                JointKind::Revolute if self.substituted_trig(j) => {
                    // cos(±θ + o) = cos o·cos θ ∓ sin o·sin θ;
                    // sin(±θ + o) = sin o·cos θ ± cos o·sin θ.
                    let (so, co) = c.offset.sin_cos();
                    let (cl, sl) = (Poly::cos(l as u16), Poly::sin(l as u16));
                    let cos_by = cl.scale(co) + sl.scale(-k * so);
                    let sin_by = cl.scale(so) + sl.scale(k * co);
                    subs.push((Var::Cos(j as u16), cos_by));
                    subs.push((Var::Sin(j as u16), sin_by));
                }
                JointKind::Revolute => {}
            }
            subs.push((self.qd(j), Poly::var(self.qd(l)).scale(k)));
            subs.push((self.qdd(j), Poly::var(self.qdd(l)).scale(k)));
        }
        subs
    }

    /// `∂p/∂q_j` for joint `j` in the full (all-joint) coordinates: `d/dθ_j`
    /// through its trig pair for a revolute joint, `∂/∂q_j` for a prismatic one.
    pub fn diff_joint(&self, p: &Poly, j: JointId) -> Poly {
        match self.kinds[j] {
            JointKind::Revolute => p.diff_trig(j as u16),
            JointKind::Prismatic => p.diff_plain(self.q(j).plain_index()),
        }
    }

    /// `∂p/∂q[coordinate]` for an output `p` in the independent coordinates,
    /// by the chain rule through the followers that keep their own trig pair
    /// (`d/dq_l = d/dq_l + Σ_f k_f·d/dq_f`).
    pub fn diff_coordinate(&self, p: &Poly, coordinate: usize) -> Poly {
        let mut out = Poly::zero();
        for j in 0..self.joint_count() {
            let c = self.map[j];
            if c.coordinate != coordinate {
                continue;
            }
            let kept = !self.is_follower(j)
                || (self.kinds[j] == JointKind::Revolute && !self.substituted_trig(j));
            if kept {
                out.add_scaled(&self.diff_joint(p, j), c.multiplier);
            }
        }
        out
    }
}

/// The index of a plain variable.
trait PlainIndex {
    fn plain_index(self) -> u16;
}

impl PlainIndex for Var {
    fn plain_index(self) -> u16 {
        match self {
            Var::Plain(i) => i,
            Var::Cos(i) | Var::Sin(i) => i,
        }
    }
}

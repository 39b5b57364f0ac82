//! Robots built in code, for tests and benchmarks here and in other crates.
//!
//! - [`Pendulum`] and [`PlanarTwoLink`]: textbook mechanisms with their closed-form
//!   `M`, `h`, `g` (independent of any recursive algorithm);
//! - [`random_tree`], [`random_chain`], [`random_coupled_tree`], [`random_tree_with_loops`],
//!   [`random_floating_tree`]: random, physically valid robots from a seed, deterministic
//!   across platforms (they use [`SplitMix64`], not a dependency);
//! - [`SplitMix64`]: a small deterministic random number generator for states.
//!
//! Every random body has a mass in [0.5, 3] kg, a centre of mass within 0.2 m of its
//! origin and the inertia of a box of random size (so the triangle inequality holds), in
//! random principal axes. Every body `k ≥ 1` carries a frame named `f{k}` at a random
//! placement. Bodies are named `b{k}` (the root `base`), joints `j{k}`.
//!
//! ```
//! use sdem_num::{fixtures, Oracle};
//!
//! let robot = fixtures::random_tree(7, 12);
//! assert_eq!(robot.joints.len(), 12);
//! let mut oracle = Oracle::new(&robot).unwrap();
//! let mut rng = fixtures::SplitMix64::new(1);
//! let q = rng.vector(12, -3.0, 3.0);
//! let m = oracle.mass_matrix(&q).unwrap();
//! assert!(m.cholesky().is_some());
//! ```

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sdem_dynamics::{
    Base, Body, Coupling, Frame, Inertia, Joint, JointKind, Limits, LoopClosure, LoopKind, Robot,
    Transform,
};

/// Standard gravity used by the fixtures, m/s².
pub const G: f64 = 9.81;

/// The SplitMix64 generator (Steele, Lea and Flood, 2014): 64 bits of state, full period.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform number in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.unit() * n as f64) as usize % n.max(1)
    }

    /// `n` uniform numbers in `[lo, hi)`.
    pub fn vector(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }

    /// A random unit vector (uniform on the sphere).
    pub fn unit_vector(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }

    /// A random rotation matrix (random axis, angle uniform in `[−π, π)`).
    pub fn rotation(&mut self) -> Matrix3<f64> {
        let axis = self.unit_vector();
        Transform::rotation_about(&axis, self.uniform(-PI, PI)).rotation
    }

    /// A random rigid transform with translation components in `[−reach, reach)`.
    pub fn transform(&mut self, reach: f64) -> Transform {
        Transform {
            rotation: self.rotation(),
            translation: Vector3::new(
                self.uniform(-reach, reach),
                self.uniform(-reach, reach),
                self.uniform(-reach, reach),
            ),
        }
    }

    /// A random physical inertia (see the module docs).
    pub fn inertia(&mut self) -> Inertia {
        let mass = self.uniform(0.5, 3.0);
        let (a, b, c) = (
            self.uniform(0.05, 0.5),
            self.uniform(0.05, 0.5),
            self.uniform(0.05, 0.5),
        );
        let d = Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b))
            * (mass / 12.0);
        let r = self.rotation();
        Inertia {
            mass,
            com: Vector3::new(
                self.uniform(-0.2, 0.2),
                self.uniform(-0.2, 0.2),
                self.uniform(-0.2, 0.2),
            ),
            inertia_com: r * d * r.transpose(),
        }
    }

    /// A random joint axis: a coordinate axis (either sign) a third of the time, otherwise
    /// a general unit vector.
    pub fn axis(&mut self) -> Vector3<f64> {
        if self.below(3) == 0 {
            let mut v = Vector3::zeros();
            v[self.below(3)] = if self.below(2) == 0 { 1.0 } else { -1.0 };
            v
        } else {
            self.unit_vector()
        }
    }
}

fn body(name: String, inertia: Inertia) -> Body {
    Body { name, inertia }
}

fn joint(
    name: String,
    kind: JointKind,
    parent: usize,
    child: usize,
    origin: Transform,
    axis: Vector3<f64>,
) -> Joint {
    Joint {
        name,
        kind,
        parent,
        child,
        origin,
        axis,
        post: Transform::identity(),
        limits: Limits::default(),
        actuated: true,
        friction: None,
    }
}

fn empty_robot(name: &str, base: Base) -> Robot {
    Robot {
        name: name.to_string(),
        gravity: Vector3::new(0.0, 0.0, -G),
        base,
        bodies: vec![body("base".to_string(), Inertia::zero())],
        joints: Vec::new(),
        frames: Vec::new(),
        couplings: Vec::new(),
        loops: Vec::new(),
    }
}

/// Appends `n` random joints (and their bodies and frames) to `robot`; each new body hangs
/// from a body chosen by `pick_parent(rng, first, next)` among `first..next`.
fn grow(
    robot: &mut Robot,
    rng: &mut SplitMix64,
    n: usize,
    first: usize,
    pick_parent: impl Fn(&mut SplitMix64, usize, usize) -> usize,
) {
    for _ in 0..n {
        let child = robot.bodies.len();
        let parent = pick_parent(rng, first, child);
        let kind = if rng.below(4) == 0 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let mut j = joint(
            format!("j{child}"),
            kind,
            parent,
            child,
            rng.transform(0.4),
            rng.axis(),
        );
        if rng.below(2) == 0 {
            j.post = rng.transform(0.3);
        }
        robot.joints.push(j);
        robot.bodies.push(body(format!("b{child}"), rng.inertia()));
        robot.frames.push(Frame {
            name: format!("f{child}"),
            body: child,
            transform: rng.transform(0.3),
        });
    }
}

/// A random tree of `n_joints` joints (about a quarter prismatic) with random parents,
/// axes, origins, posts (half of them non-identity) and inertias; fixed base, gravity
/// `(0, 0, −9.81)`.
pub fn random_tree(seed: u64, n_joints: usize) -> Robot {
    let mut rng = SplitMix64::new(seed);
    let mut robot = empty_robot(&format!("random_tree_{seed}"), Base::Fixed);
    grow(&mut robot, &mut rng, n_joints, 0, |rng, first, next| {
        first + rng.below(next - first)
    });
    robot
}

/// A random serial chain of `n_joints` joints (each body carries the next), otherwise like
/// [`random_tree`].
pub fn random_chain(seed: u64, n_joints: usize) -> Robot {
    let mut rng = SplitMix64::new(seed);
    let mut robot = empty_robot(&format!("random_chain_{seed}"), Base::Fixed);
    grow(&mut robot, &mut rng, n_joints, 0, |_, _, next| next - 1);
    robot
}

/// A [`random_tree`] where about a quarter of the joints (never joint 0) follow an earlier
/// independent joint of the same kind, with gains from {1, −1, 2, −0.5, 1.5} and random
/// offsets.
pub fn random_coupled_tree(seed: u64, n_joints: usize) -> Robot {
    let mut robot = random_tree(seed, n_joints);
    let mut rng = SplitMix64::new(seed ^ 0xC0FF_EE00);
    robot.name = format!("random_coupled_tree_{seed}");
    let gains = [1.0, -1.0, 2.0, -0.5, 1.5];
    for f in 1..n_joints {
        if rng.below(4) != 0 {
            continue;
        }
        let kind = robot.joints[f].kind;
        let leaders: Vec<usize> = (0..f)
            .filter(|&l| {
                robot.joints[l].kind == kind && !robot.couplings.iter().any(|c| c.follower == l)
            })
            .collect();
        if leaders.is_empty() {
            continue;
        }
        let leader = leaders[rng.below(leaders.len())];
        robot.couplings.push(Coupling {
            follower: f,
            leader,
            multiplier: gains[rng.below(gains.len())],
            offset: rng.uniform(-0.5, 0.5),
        });
    }
    robot
}

/// A [`random_tree`] (`n_joints ≥ 2`) with three loop closures between the frames of
/// distinct random bodies: a point, a revolute and a weld closure, in that order. The
/// residual is not zero at `q = 0`; these robots test the loop equations, not assembly.
pub fn random_tree_with_loops(seed: u64, n_joints: usize) -> Robot {
    let mut robot = random_tree(seed, n_joints.max(2));
    let mut rng = SplitMix64::new(seed ^ 0x100B_5EED);
    robot.name = format!("random_tree_with_loops_{seed}");
    let frames = robot.frames.len();
    for (k, kind) in [LoopKind::Point, LoopKind::Revolute, LoopKind::Weld]
        .into_iter()
        .enumerate()
    {
        let a = rng.below(frames);
        let b = (a + 1 + rng.below(frames - 1)) % frames;
        robot.loops.push(LoopClosure {
            name: format!("loop{k}"),
            frame_a: a,
            frame_b: b,
            kind,
        });
    }
    robot
}

/// A floating-base robot: the free joint (prismatic x, y, z then revolute x, y, z, all
/// through the root origin, massless intermediate bodies `b1`–`b5`), a random base body
/// `b6` and a random tree of `n_joints` more joints below it.
pub fn random_floating_tree(seed: u64, n_joints: usize) -> Robot {
    let mut rng = SplitMix64::new(seed);
    let mut robot = empty_robot(&format!("random_floating_tree_{seed}"), Base::Floating);
    for k in 0..6 {
        let child = k + 1;
        let kind = if k < 3 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let mut axis = Vector3::zeros();
        axis[k % 3] = 1.0;
        robot.joints.push(joint(
            format!("j{child}"),
            kind,
            k,
            child,
            Transform::identity(),
            axis,
        ));
        let inertia = if child == 6 {
            rng.inertia()
        } else {
            Inertia::zero()
        };
        robot.bodies.push(body(format!("b{child}"), inertia));
    }
    robot.frames.push(Frame {
        name: "f6".to_string(),
        body: 6,
        transform: rng.transform(0.3),
    });
    grow(&mut robot, &mut rng, n_joints, 6, |rng, first, next| {
        first + rng.below(next - first)
    });
    robot
}

/// A single pendulum swinging in the x–y plane about the world z axis, gravity `−9.81` along
/// y; `q = 0` points the arm along +x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pendulum {
    /// Mass, kg.
    pub mass: f64,
    /// Distance from the pivot to the centre of mass, m.
    pub com: f64,
    /// Inertia about the centre of mass, about z, kg·m².
    pub inertia: f64,
}

impl Pendulum {
    /// The robot: one revolute joint about z at the world origin, the centre of mass at
    /// `(com, 0, 0)` in the body frame; a frame `tip` at `(2·com, 0, 0)`.
    pub fn robot(&self) -> Robot {
        let mut robot = empty_robot("pendulum", Base::Fixed);
        robot.gravity = Vector3::new(0.0, -G, 0.0);
        robot.joints.push(joint(
            "j1".to_string(),
            JointKind::Revolute,
            0,
            1,
            Transform::identity(),
            Vector3::z(),
        ));
        robot.bodies.push(body(
            "b1".to_string(),
            planar_inertia(self.mass, self.com, self.inertia),
        ));
        robot.frames.push(Frame {
            name: "tip".to_string(),
            body: 1,
            transform: Transform::translation(2.0 * self.com, 0.0, 0.0),
        });
        robot
    }

    /// Closed form `M = I + m l²`.
    pub fn mass_matrix(&self) -> f64 {
        self.inertia + self.mass * self.com * self.com
    }

    /// Closed form `g(q) = m g l cos q`.
    pub fn gravity(&self, q: f64) -> f64 {
        self.mass * G * self.com * q.cos()
    }
}

/// A planar two-link arm in the x–y plane, both joints about z, gravity `−9.81` along y;
/// the textbook model (e.g. Spong, Hutchinson and Vidyasagar, *Robot Modeling and Control*,
/// §7.4), with each link's centre of mass on the line of the link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarTwoLink {
    /// Length of link 1, m.
    pub l1: f64,
    /// Distance from joint 1 to the centre of mass of link 1, m.
    pub lc1: f64,
    /// Distance from joint 2 to the centre of mass of link 2, m.
    pub lc2: f64,
    /// Mass of link 1, kg.
    pub m1: f64,
    /// Mass of link 2, kg.
    pub m2: f64,
    /// Inertia of link 1 about its centre of mass, about z, kg·m².
    pub i1: f64,
    /// Inertia of link 2 about its centre of mass, about z, kg·m².
    pub i2: f64,
}

/// The inertia of a planar link: `izz` about z, and x/y moments that satisfy the triangle
/// inequality.
fn planar_inertia(mass: f64, com: f64, izz: f64) -> Inertia {
    Inertia {
        mass,
        com: Vector3::new(com, 0.0, 0.0),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(0.1 * izz, 0.95 * izz, izz)),
    }
}

impl PlanarTwoLink {
    /// The robot: joint 1 at the world origin, joint 2 at `(l1, 0, 0)` of body 1, both about
    /// z; a frame `tip` at `(2·lc2, 0, 0)` of body 2.
    pub fn robot(&self) -> Robot {
        let mut robot = empty_robot("planar_two_link", Base::Fixed);
        robot.gravity = Vector3::new(0.0, -G, 0.0);
        robot.joints.push(joint(
            "j1".to_string(),
            JointKind::Revolute,
            0,
            1,
            Transform::identity(),
            Vector3::z(),
        ));
        robot.joints.push(joint(
            "j2".to_string(),
            JointKind::Revolute,
            1,
            2,
            Transform::translation(self.l1, 0.0, 0.0),
            Vector3::z(),
        ));
        robot.bodies.push(body(
            "b1".to_string(),
            planar_inertia(self.m1, self.lc1, self.i1),
        ));
        robot.bodies.push(body(
            "b2".to_string(),
            planar_inertia(self.m2, self.lc2, self.i2),
        ));
        robot.frames.push(Frame {
            name: "tip".to_string(),
            body: 2,
            transform: Transform::translation(2.0 * self.lc2, 0.0, 0.0),
        });
        robot
    }

    /// Closed-form mass matrix.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let c2 = q[1].cos();
        let d22 = self.m2 * self.lc2 * self.lc2 + self.i2;
        let d12 = d22 + self.m2 * self.l1 * self.lc2 * c2;
        let d11 = self.m1 * self.lc1 * self.lc1
            + self.i1
            + self.m2 * (self.l1 * self.l1 + self.lc2 * self.lc2 + 2.0 * self.l1 * self.lc2 * c2)
            + self.i2;
        DMatrix::from_row_slice(2, 2, &[d11, d12, d12, d22])
    }

    /// Closed-form velocity-product torques `h(q, q̇)`.
    pub fn coriolis(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        let h = -self.m2 * self.l1 * self.lc2 * q[1].sin();
        DVector::from_column_slice(&[
            h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            -h * qd[0] * qd[0],
        ])
    }

    /// Closed-form gravity torques `g(q)`.
    pub fn gravity(&self, q: &[f64]) -> DVector<f64> {
        let c1 = q[0].cos();
        let c12 = (q[0] + q[1]).cos();
        DVector::from_column_slice(&[
            (self.m1 * self.lc1 + self.m2 * self.l1) * G * c1 + self.m2 * self.lc2 * G * c12,
            self.m2 * self.lc2 * G * c12,
        ])
    }
}

/// A [`PlanarTwoLink`] with centres of mass at mid-link and slender-rod inertias
/// `m l²/12`: the quick planar arm used by doc examples.
pub fn planar_two_link(l1: f64, l2: f64, m1: f64, m2: f64) -> Robot {
    PlanarTwoLink {
        l1,
        lc1: l1 / 2.0,
        lc2: l2 / 2.0,
        m1,
        m2,
        i1: m1 * l1 * l1 / 12.0,
        i2: m2 * l2 * l2 / 12.0,
    }
    .robot()
}

//! The symbolic tree Lagrange–Euler deriver: `Robot` in, [`Model`] out.
//!
//! Every output is a polynomial (or a vector/matrix of them) in the ring of
//! [`crate::symbols`], expressed in the independent coordinates. The
//! derivation runs in the full coordinates (every joint of the tree, coupling
//! followers included); with couplings `q_full = S q + o` (constant `S`) the
//! outputs are then projected (`D ← SᵀDS`, `g ← Sᵀg`, `J ← JS`, …) and the
//! follower variables substituted through their leaders.
//!
//! ```
//! use nalgebra::{Matrix3, Vector3};
//! use sdem_dynamics::{Base, Body, DeriveOptions, Inertia, Joint, JointKind, Limits, Model, Robot, Transform};
//!
//! // A pendulum: one revolute joint about y, a point mass 2 kg at 0.5 m along -z.
//! let robot = Robot {
//!     name: "pendulum".into(),
//!     gravity: Vector3::new(0.0, 0.0, -9.81),
//!     base: Base::Fixed,
//!     bodies: vec![
//!         Body { name: "base".into(), inertia: Inertia::zero() },
//!         Body {
//!             name: "bob".into(),
//!             inertia: Inertia { mass: 2.0, com: Vector3::new(0.0, 0.0, -0.5), inertia_com: Matrix3::zeros() },
//!         },
//!     ],
//!     joints: vec![Joint {
//!         name: "swing".into(),
//!         kind: JointKind::Revolute,
//!         parent: 0,
//!         child: 1,
//!         origin: Transform::identity(),
//!         axis: Vector3::y(),
//!         post: Transform::identity(),
//!         limits: Limits::default(),
//!         actuated: true,
//!         friction: None,
//!     }],
//!     frames: vec![],
//!     couplings: vec![],
//!     loops: vec![],
//! };
//! let model = Model::derive(&robot, &DeriveOptions::default()).unwrap();
//! let names = model.symbols.names();
//! // D = m l² = 0.5; g = m g l sin q.
//! assert_eq!(model.mass_matrix.as_ref().unwrap()[(0, 0)].to_string(), "0.5");
//! assert_eq!(model.gravity.as_ref().unwrap()[0].display_with(&names).to_string(), "9.81*s1");
//! let at = model.symbols.point(&[0.3], &[0.0], &[1.0]).unwrap();
//! let tau = model.inverse_dynamics.as_ref().unwrap()[0].eval(&at);
//! assert!((tau - (0.5 + 9.81 * 0.3f64.sin())).abs() < 1e-12);
//! ```

// Index loops mirror the component formulas they implement.
#![allow(clippy::needless_range_loop)]

mod coriolis;
mod frames;
mod gravity;
mod groups;
mod loops;
mod mass;
mod parallel;
mod regressor;

use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::ScopedJoinHandle;
use std::time::{Duration, Instant};

use sdem_poly::{Poly, Var};

pub use coriolis::Christoffel;
pub use regressor::PARAMETERS_PER_BODY;

use crate::kinematics::{Kinematics, PolyTransform};
use crate::poly_matrix::PolyMatrix;
use crate::report::{DeriveReport, OutputGroup, Progress};
use crate::robot::{BodyId, LoopKind, Robot, Transform};
use crate::symbols::{SymbolError, Symbols};

/// Errors of the derivation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DeriveError {
    /// The symbol layout cannot be built.
    #[error(transparent)]
    Symbols(#[from] SymbolError),
    /// A requested frame is neither a frame nor a body of the robot.
    #[error("no frame or body named `{0}`")]
    UnknownFrame(String),
    /// The robot violates an invariant of the IR.
    #[error("invalid robot: {0}")]
    InvalidRobot(String),
    /// A derived polynomial has more terms than [`DeriveOptions::max_terms`]: the
    /// derivation stopped there.
    #[error(
        "{} entry {entry} has {terms} terms, over the limit of {limit} (--max-terms)",
        .group.name()
    )]
    TermLimit {
        /// The output it belongs to.
        group: OutputGroup,
        /// Which entry (e.g. `D[2][3]`, `h[1]`).
        entry: String,
        /// Its number of terms.
        terms: usize,
        /// The limit.
        limit: usize,
    },
    /// A part of the derivation run beside another was stopped because the other
    /// failed; the other's error is the one reported.
    #[error("the derivation was stopped")]
    Cancelled,
}

/// Fails with [`DeriveError::TermLimit`] when `p` has more terms than `limit`.
pub(crate) fn within(
    limit: Option<usize>,
    group: OutputGroup,
    entry: impl FnOnce() -> String,
    p: &Poly,
) -> Result<()> {
    match limit {
        Some(limit) if p.len() > limit => Err(DeriveError::TermLimit {
            group,
            entry: entry(),
            terms: p.len(),
            limit,
        }),
        _ => Ok(()),
    }
}

/// Result alias of the deriver.
pub type Result<T, E = DeriveError> = std::result::Result<T, E>;

/// How the velocity terms `h_ikm` are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CoriolisMethod {
    /// Christoffel symbols of the mass matrix (the cheaper; default).
    #[default]
    Christoffel,
    /// Directly by eq. (3), from the second derivatives of the body transforms.
    Direct,
}

/// Which frames get forward kinematics (and Jacobians).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum FrameSelection {
    /// Every named frame of the robot.
    #[default]
    All,
    /// These names: robot frames, or body names (the body's own frame).
    Named(Vec<String>),
}

/// What to derive.
#[derive(Clone, Debug, PartialEq)]
pub struct DeriveOptions {
    /// The mass matrix `D`.
    pub mass_matrix: bool,
    /// The velocity vector `h(q, q̇)`.
    pub coriolis: bool,
    /// The tensor `h_ikm` (kept in the model).
    pub christoffel_tensor: bool,
    /// How `h_ikm` is computed.
    pub coriolis_method: CoriolisMethod,
    /// The gravity vector `g`.
    pub gravity: bool,
    /// `τ = D q̈ + h + g`.
    pub inverse_dynamics: bool,
    /// Frames for forward kinematics.
    pub frames: FrameSelection,
    /// Jacobians of those frames (world- and body-aligned).
    pub jacobians: bool,
    /// The regressor `Y`.
    pub regressor: bool,
    /// Loop-closure equations.
    pub loops: bool,
    /// The most terms one polynomial of `D`, `h`, `g` or `τ` may have: the
    /// derivation stops with [`DeriveError::TermLimit`] at the first entry over
    /// it, before the next group is expanded (`None`: no limit).
    pub max_terms: Option<usize>,
}

impl Default for DeriveOptions {
    /// Everything except the `h_ikm` tensor.
    fn default() -> Self {
        DeriveOptions {
            mass_matrix: true,
            coriolis: true,
            christoffel_tensor: false,
            coriolis_method: CoriolisMethod::Christoffel,
            gravity: true,
            inverse_dynamics: true,
            frames: FrameSelection::All,
            jacobians: true,
            regressor: true,
            loops: true,
            max_terms: None,
        }
    }
}

impl DeriveOptions {
    /// Nothing selected; enable fields one by one.
    pub fn none() -> Self {
        DeriveOptions {
            mass_matrix: false,
            coriolis: false,
            christoffel_tensor: false,
            coriolis_method: CoriolisMethod::Christoffel,
            gravity: false,
            inverse_dynamics: false,
            frames: FrameSelection::Named(Vec::new()),
            jacobians: false,
            regressor: false,
            loops: false,
            max_terms: None,
        }
    }

    /// `D`, `h`, `g` and `τ` only.
    pub fn dynamics() -> Self {
        DeriveOptions {
            mass_matrix: true,
            coriolis: true,
            gravity: true,
            inverse_dynamics: true,
            ..DeriveOptions::none()
        }
    }
}

/// Forward kinematics of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameKinematics {
    /// The frame's (or body's) name.
    pub name: String,
    /// The body it is fixed on.
    pub body: BodyId,
    /// Its world pose, 4×4 homogeneous.
    pub pose: PolyMatrix,
    /// World-aligned Jacobian, 6 × dof (rows: linear velocity, angular velocity).
    pub jacobian_world: Option<PolyMatrix>,
    /// Body-aligned Jacobian, 6 × dof.
    pub jacobian_body: Option<PolyMatrix>,
}

/// Equations of one loop closure.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopEquations {
    /// The closure's name.
    pub name: String,
    /// Its kind.
    pub kind: LoopKind,
    /// `Φ(q)`.
    pub residual: Vec<Poly>,
    /// `Φ_q`, equations × dof.
    pub jacobian: PolyMatrix,
    /// `γ(q, q̇) = −(Φ_q q̇)_q q̇`.
    pub gamma: Vec<Poly>,
}

/// The derived symbolic model. `None` / empty marks a group not asked for.
#[derive(Clone, Debug)]
pub struct Model {
    /// The robot's name.
    pub name: String,
    /// What each ring variable means.
    pub symbols: Symbols,
    /// `D(q)`, dof × dof, symmetric.
    pub mass_matrix: Option<PolyMatrix>,
    /// `h(q, q̇) = Σ h_ikm q̇_k q̇_m`, length dof.
    pub coriolis: Option<Vec<Poly>>,
    /// `h_ikm` (if [`DeriveOptions::christoffel_tensor`]).
    pub christoffel: Option<Christoffel>,
    /// `g(q)`, length dof.
    pub gravity: Option<Vec<Poly>>,
    /// The potential energy of gravity `V(q) = −g·Σ_b m_b c_b` (c_b the world centres
    /// of mass), derived with the gravity vector (`g = ∂V/∂q`).
    pub potential_energy: Option<Poly>,
    /// `τ(q, q̇, q̈) = D q̈ + h + g`, length dof.
    pub inverse_dynamics: Option<Vec<Poly>>,
    /// Forward kinematics of the selected frames, in selection order.
    pub frames: Vec<FrameKinematics>,
    /// `Y(q, q̇, q̈)`, dof × 10·(bodies − 1); see [`PARAMETERS_PER_BODY`].
    pub regressor: Option<PolyMatrix>,
    /// Loop-closure equations, in the robot's order.
    pub loops: Vec<LoopEquations>,
    /// Term counts and timings.
    pub report: DeriveReport,
}

/// The regressor's job, run beside the other groups: its matrix and time.
type RegressorJob<'s> = ScopedJoinHandle<'s, Result<(PolyMatrix, Duration)>>;

/// The regressor's error once it has stopped the derivation (it sets `cancel` when
/// it fails); `Ok` while it runs or when there is none.
fn regressor_failure(cancel: &AtomicBool, job: &mut Option<RegressorJob<'_>>) -> Result<()> {
    if !cancel.load(Ordering::Relaxed) {
        return Ok(());
    }
    match job.take().map(|j| j.join().expect("the regressor thread")) {
        Some(Err(e)) => Err(e),
        _ => Err(DeriveError::Cancelled),
    }
}

/// Sets its flag when dropped: a derivation that returns early with an error
/// stops the regressor beside it instead of waiting for it (on success the
/// regressor has been joined by then).
struct CancelOnDrop<'a>(&'a AtomicBool);

impl Drop for CancelOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// The joints' transforms (and twists where anything needs them), reported as
/// the kinematics group.
fn kinematics(
    robot: &Robot,
    symbols: &Symbols,
    options: &DeriveOptions,
    needs: groups::Needs,
    frames: bool,
    report: &mut DeriveReport,
    tick: &mut groups::Tick<'_>,
) -> Kinematics {
    let start = Instant::now();
    tick(OutputGroup::Kinematics, 0, 1);
    let twists = needs.d || needs.g || options.regressor || (options.jacobians && frames);
    let kin = if twists {
        Kinematics::new(robot, symbols)
    } else {
        Kinematics::transforms_only(robot, symbols)
    };
    tick(OutputGroup::Kinematics, 1, 1);
    let terms: usize = kin
        .joint_transforms
        .iter()
        .map(PolyTransform::term_count)
        .sum();
    report.push(
        OutputGroup::Kinematics,
        12 * kin.joint_transforms.len(),
        terms,
        start.elapsed(),
    );
    kin
}

impl Model {
    /// Derives the selected outputs.
    pub fn derive(robot: &Robot, options: &DeriveOptions) -> Result<Model> {
        Self::derive_with_progress(robot, options, &mut |_| {})
    }

    /// Derives the selected outputs, reporting progress to `progress`.
    ///
    /// Independent pieces (the regressor's columns, the Coriolis vector's rows)
    /// are derived on all cores, and the regressor beside the other groups; its
    /// progress is reported after theirs. The result does not depend on the
    /// number of threads.
    pub fn derive_with_progress(
        robot: &Robot,
        options: &DeriveOptions,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<Model> {
        let started = Instant::now();
        validate(robot)?;
        let symbols = Symbols::new(robot)?;
        let frames_wanted = resolve_frames(robot, &options.frames)?;
        let reducer = Reducer::new(&symbols);
        let mut report = DeriveReport::default();
        let mut tick = |group: OutputGroup, done: usize, total: usize| {
            progress(&Progress { group, done, total });
        };
        let needs = groups::Needs::of(options);
        let kin = kinematics(
            robot,
            &symbols,
            options,
            needs,
            !frames_wanted.is_empty(),
            &mut report,
            &mut tick,
        );
        // The regressor needs only the kinematics: it runs beside the other groups.
        // Whichever side fails first stops the other: the regressor through
        // `cancel` at its next column, the other groups at the next group.
        let (tick_regressor, regressor_ticks) = std::sync::mpsc::channel();
        let cancel = AtomicBool::new(false);
        std::thread::scope(|scope| {
            let _stop_on_failure = CancelOnDrop(&cancel);
            let mut regressor_job = options.regressor.then(|| {
                let (kin, symbols, reducer) = (&kin, &symbols, &reducer);
                let bounds = regressor::Bounds {
                    max_terms: options.max_terms,
                    cancel: &cancel,
                };
                scope.spawn(move || {
                    let start = Instant::now();
                    let y = regressor::regressor(robot, symbols, kin, bounds, |a, b| {
                        let _ = tick_regressor.send((a, b));
                    })?;
                    Ok((reducer.matrix_rows(&y), start.elapsed()))
                })
            });
            let ctx = groups::Context {
                robot,
                options,
                symbols: &symbols,
                kin: &kin,
                reducer: &reducer,
            };
            // Composite inertias are charged to the mass matrix (or to gravity without it),
            // world poses to the frames (or to the loops without them).
            let start = Instant::now();
            let comps = (needs.d || needs.g).then(|| mass::composites(robot, &kin));
            let comp_time = start.elapsed();
            let start = Instant::now();
            let with_loops = options.loops && !robot.loops.is_empty();
            let poses = (!frames_wanted.is_empty() || with_loops).then(|| kin.body_poses(robot));
            let mut pose_time = Some(start.elapsed());
            let dynamics = ctx.dynamics(
                needs,
                comps.as_deref(),
                comp_time,
                &mut report,
                &mut tick,
                &mut || regressor_failure(&cancel, &mut regressor_job),
            )?;
            regressor_failure(&cancel, &mut regressor_job)?;
            let mut frames_out = Vec::new();
            let mut loops_out = Vec::new();
            if let Some(poses) = poses.as_ref() {
                if !frames_wanted.is_empty() {
                    let time = pose_time.take().unwrap_or_default();
                    frames_out = ctx.frames(poses, &frames_wanted, time, &mut report, &mut tick);
                }
                if with_loops {
                    let time = pose_time.take().unwrap_or_default();
                    loops_out = ctx.loops(poses, time, &mut report, &mut tick);
                }
            }
            let mut regressor_out = None;
            if let Some(job) = regressor_job {
                // Its progress, held back while the groups above ran, then live.
                for (done, total) in regressor_ticks {
                    tick(OutputGroup::Regressor, done, total);
                }
                let (y, time) = job.join().expect("the regressor thread")?;
                report.push_matrix(OutputGroup::Regressor, &y, time);
                regressor_out = Some(y);
            }
            report.wall = started.elapsed();
            Ok(Model {
                name: robot.name.clone(),
                symbols: symbols.clone(),
                mass_matrix: dynamics.mass_matrix,
                coriolis: dynamics.coriolis,
                christoffel: dynamics.christoffel,
                gravity: dynamics.gravity,
                potential_energy: dynamics.potential_energy,
                inverse_dynamics: dynamics.inverse_dynamics,
                frames: frames_out,
                regressor: regressor_out,
                loops: loops_out,
                report,
            })
        })
    }

    /// The frame outputs named `name`.
    pub fn frame(&self, name: &str) -> Option<&FrameKinematics> {
        self.frames.iter().find(|f| f.name == name)
    }

    /// The loop equations named `name`.
    pub fn loop_equations(&self, name: &str) -> Option<&LoopEquations> {
        self.loops.iter().find(|l| l.name == name)
    }

    /// What each ring variable of the outputs means (see [`Symbols::meaning`]).
    pub fn symbols(&self) -> &Symbols {
        &self.symbols
    }

    /// Degrees of freedom (independent coordinates).
    pub fn dof(&self) -> usize {
        self.symbols.dof()
    }
}

/// Checks the structural invariants the deriver relies on.
fn validate(robot: &Robot) -> Result<()> {
    let bad = |m: String| Err(DeriveError::InvalidRobot(m));
    if robot.bodies.len() != robot.joints.len() + 1 {
        return bad(format!(
            "{} bodies for {} joints (expected one more body than joints)",
            robot.bodies.len(),
            robot.joints.len()
        ));
    }
    for (k, j) in robot.joints.iter().enumerate() {
        if j.child != k + 1 || j.parent > k {
            return bad(format!(
                "joint `{}` must carry body {} from a body before it (has parent {}, child {})",
                j.name,
                k + 1,
                j.parent,
                j.child
            ));
        }
    }
    for f in &robot.frames {
        if f.body >= robot.bodies.len() {
            return bad(format!(
                "frame `{}` is on body {}, which does not exist",
                f.name, f.body
            ));
        }
    }
    for l in &robot.loops {
        if l.frame_a >= robot.frames.len() || l.frame_b >= robot.frames.len() {
            return bad(format!(
                "loop `{}` refers to a frame that does not exist",
                l.name
            ));
        }
    }
    Ok(())
}

fn resolve_frames(robot: &Robot, sel: &FrameSelection) -> Result<Vec<(String, BodyId, Transform)>> {
    match sel {
        FrameSelection::All => Ok(robot
            .frames
            .iter()
            .map(|f| (f.name.clone(), f.body, f.transform))
            .collect()),
        FrameSelection::Named(names) => names
            .iter()
            .map(|name| {
                if let Some(f) = robot.frames.iter().find(|f| &f.name == name) {
                    Ok((f.name.clone(), f.body, f.transform))
                } else if let Some(b) = robot.bodies.iter().position(|b| &b.name == name) {
                    Ok((name.clone(), b, Transform::identity()))
                } else {
                    Err(DeriveError::UnknownFrame(name.clone()))
                }
            })
            .collect(),
    }
}

/// Coefficients smaller than this, relative to the largest coefficient of the
/// same output polynomial, are rounding residue of symbolic cancellations
/// (orthogonality of rotations computed in floating point) and are dropped.
pub const RESIDUE: f64 = 1e-12;

/// Drops the residue terms of `p` (see [`RESIDUE`]).
pub(crate) fn chop(p: Poly) -> Poly {
    let coefs = p.coefficients();
    let max = coefs.iter().map(|c| c.abs()).fold(0.0, f64::max);
    let bound = RESIDUE * max;
    if coefs.iter().all(|c| c.abs() >= bound) {
        return p;
    }
    Poly::from_terms(p.terms().filter(|(c, _)| c.abs() >= bound))
}

/// Sums polynomials pairwise, so that large sums merge in balanced steps.
pub(crate) fn sum_tree(mut parts: Vec<Poly>) -> Poly {
    parts.retain(|p| !p.is_zero());
    while parts.len() > 1 {
        let mut next = Vec::with_capacity(parts.len().div_ceil(2));
        let mut it = parts.into_iter();
        while let Some(a) = it.next() {
            match it.next() {
                Some(b) => next.push(a + b),
                None => next.push(a),
            }
        }
        parts = next;
    }
    parts.pop().unwrap_or_default()
}

/// Projection onto the independent coordinates and substitution of followers.
struct Reducer<'a> {
    symbols: &'a Symbols,
    subs: Vec<(Var, Poly)>,
}

impl<'a> Reducer<'a> {
    fn new(symbols: &'a Symbols) -> Reducer<'a> {
        Reducer {
            symbols,
            subs: symbols.substitutions(),
        }
    }

    fn trivial(&self) -> bool {
        self.symbols.dof() == self.symbols.joint_count()
    }

    /// Substitutes the follower variables.
    fn poly(&self, p: &Poly) -> Poly {
        if self.subs.is_empty() {
            return p.clone();
        }
        let vars = p.vars();
        let mut out = p.clone();
        for (v, by) in &self.subs {
            if vars.binary_search(v).is_ok() {
                out = out.subs(*v, by);
            }
        }
        out
    }

    /// `Sᵀ v` for a vector over the joints, substituted.
    fn vector(&self, v: &[Poly]) -> Vec<Poly> {
        if self.trivial() {
            return v.iter().map(|p| self.poly(p)).collect();
        }
        let mut out = vec![Poly::zero(); self.symbols.dof()];
        for (j, p) in v.iter().enumerate() {
            let c = self.symbols.joint_coordinate(j);
            out[c.coordinate].add_scaled(p, c.multiplier);
        }
        out.iter().map(|p| self.poly(p)).collect()
    }

    /// A vector not indexed by joints, substituted.
    fn vector_plain(&self, v: &[Poly]) -> Vec<Poly> {
        v.iter().map(|p| self.poly(p)).collect()
    }

    /// `M S` (columns over the joints).
    fn matrix_cols(&self, m: &PolyMatrix) -> PolyMatrix {
        if self.trivial() {
            return m.map(|p| self.poly(p));
        }
        let mut out = PolyMatrix::zeros(m.rows(), self.symbols.dof());
        for r in 0..m.rows() {
            for j in 0..m.cols() {
                let c = self.symbols.joint_coordinate(j);
                out.get_mut(r, c.coordinate)
                    .add_scaled(m.get(r, j), c.multiplier);
            }
        }
        out.map(|p| self.poly(p))
    }

    /// `Sᵀ M` (rows over the joints).
    fn matrix_rows(&self, m: &PolyMatrix) -> PolyMatrix {
        if self.trivial() {
            return m.map(|p| self.poly(p));
        }
        let mut out = PolyMatrix::zeros(self.symbols.dof(), m.cols());
        for j in 0..m.rows() {
            let c = self.symbols.joint_coordinate(j);
            for col in 0..m.cols() {
                out.get_mut(c.coordinate, col)
                    .add_scaled(m.get(j, col), c.multiplier);
            }
        }
        out.map(|p| self.poly(p))
    }

    /// `Sᵀ M S`.
    fn matrix_both(&self, m: &PolyMatrix) -> PolyMatrix {
        if self.trivial() {
            return m.map(|p| self.poly(p));
        }
        let mut out = self.matrix_rows(&self.matrix_cols(m));
        // The sums ran in different orders above and below the diagonal.
        for r in 0..out.rows() {
            for c in 0..r {
                *out.get_mut(r, c) = out.get(c, r).clone();
            }
        }
        out
    }

    /// `h_ikm ← Σ S_ai S_bk S_cm h_abc`.
    fn tensor(&self, t: &Christoffel) -> Christoffel {
        let n = self.symbols.dof();
        let mut acc: Vec<Poly> = vec![Poly::zero(); n * n * n];
        let full = t.dim();
        for a in 0..full {
            for b in 0..full {
                for c in 0..full {
                    let p = t.get(a, b, c);
                    if p.is_zero() {
                        continue;
                    }
                    let (ca, cb, cc) = (
                        self.symbols.joint_coordinate(a),
                        self.symbols.joint_coordinate(b),
                        self.symbols.joint_coordinate(c),
                    );
                    let idx = (ca.coordinate * n + cb.coordinate) * n + cc.coordinate;
                    acc[idx].add_scaled(p, ca.multiplier * cb.multiplier * cc.multiplier);
                }
            }
        }
        let mut out = Christoffel::zeros(n);
        for i in 0..n {
            for k in 0..n {
                for m in k..n {
                    let p = self.poly(&acc[(i * n + k) * n + m]);
                    out.set(i, k, m, p);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests;

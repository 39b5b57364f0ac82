//! The [`Oracle`]: the precomputed model of one robot and its preallocated workspace.

use nalgebra::{DMatrix, Matrix3, Vector3};
use sdem_dynamics::{Friction, Joint, JointKind, LoopKind, Robot};

use super::error::{OracleError, Result};
use super::spatial::{Force, Motion, Placement, RigidInertia};

/// One joint of the full tree, preprocessed.
#[derive(Clone, Debug)]
pub(super) struct JointModel {
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Joint frame in the parent body frame.
    pub origin: Placement,
    /// Child body frame in the moved joint frame.
    pub post: Placement,
    /// Motion subspace in the child body frame (constant).
    pub s: Motion,
    /// Parent body.
    pub parent: usize,
    /// `origin.r · post.r`.
    pub fixed_rotation: Matrix3<f64>,
    /// The axis in the child body frame, `post.rᵀ · axis`.
    pub post_axis: Vector3<f64>,
}

/// How one joint of the full tree depends on the independent coordinates:
/// `q_full[j] = gain · q[column] + offset`.
#[derive(Clone, Copy, Debug)]
pub(super) struct CoordinateMap {
    pub column: usize,
    pub gain: f64,
    pub offset: f64,
}

/// A named frame, preprocessed.
#[derive(Clone, Debug)]
pub(super) struct FrameModel {
    pub name: String,
    pub body: usize,
    pub placement: Placement,
}

/// A loop closure, preprocessed.
#[derive(Clone, Copy, Debug)]
pub(super) struct LoopModel {
    pub frame_a: usize,
    pub frame_b: usize,
    pub kind: LoopKind,
}

/// Buffers reused by every call.
#[derive(Clone, Debug)]
pub(super) struct Workspace {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    /// Per body: its frame in its parent body's frame (index 0 unused).
    pub local: Vec<Placement>,
    /// Per body: its frame in the world frame.
    pub world: Vec<Placement>,
    pub vel: Vec<Motion>,
    pub acc: Vec<Motion>,
    pub force: Vec<Force>,
    pub composite: Vec<RigidInertia>,
    pub tau: Vec<f64>,
    pub mass: DMatrix<f64>,
    pub jac_a: DMatrix<f64>,
    pub jac_b: DMatrix<f64>,
}

/// The numeric reference for one robot: spatial-algebra kinematics, RNEA, CRBA, Jacobians
/// and loop-closure equations, in `f64`.
///
/// Built once per robot with [`Oracle::new`]; every call afterwards works in preallocated
/// buffers (only the returned vectors and matrices are allocated, and the `*_into`
/// variants allocate nothing). Calls take `&mut self` because they use those buffers.
///
/// Inputs `q`, `qd`, `qdd` and outputs are in the robot's **independent coordinates**
/// ([`Robot::independent_joints`], in that order, length [`Oracle::dof`]). Couplings
/// `q_f = k·q_l + o` are expanded to the full tree (`q̇_f = k·q̇_l`, `q̈_f = k·q̈_l`, chains of
/// couplings resolved), everything is computed on the full tree, and results are projected
/// with the constant coupling matrix `G` (`q_full = G·q + o`): `τ = Gᵀ τ_full`,
/// `M = Gᵀ M_full G`, `J = J_full G`.
///
/// ```
/// use sdem_num::fixtures;
/// use sdem_num::reference::Oracle;
///
/// let robot = fixtures::planar_two_link(1.0, 0.8, 2.0, 1.5);
/// let mut oracle = Oracle::new(&robot).unwrap();
/// let q = [0.3, -0.7];
/// let qd = [0.5, 1.0];
/// let qdd = [0.2, -0.4];
/// let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
/// // τ = M q̈ + h(q, q̇) + g(q)
/// let m = oracle.mass_matrix(&q).unwrap();
/// let h = oracle.bias(&q, &qd).unwrap();
/// let rebuilt = m * nalgebra::DVector::from_column_slice(&qdd) + h;
/// assert!((tau - rebuilt).norm() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct Oracle {
    pub(super) joints: Vec<JointModel>,
    pub(super) inertia: Vec<RigidInertia>,
    pub(super) gravity: Vector3<f64>,
    pub(super) coords: Vec<CoordinateMap>,
    /// Whether there are no couplings (`G` is the identity).
    pub(super) uncoupled: bool,
    pub(super) dof: usize,
    pub(super) frames: Vec<FrameModel>,
    pub(super) loops: Vec<LoopModel>,
    /// The joint friction that enters the dynamics and the regressor: `(column,
    /// friction)` in coordinate order; empty unless [`Oracle::with_friction`].
    pub(super) friction: Vec<(usize, Friction)>,
    /// The joint friction the robot models (what [`Oracle::friction`] returns).
    pub(super) modelled: Vec<(usize, Friction)>,
    pub(super) ws: Workspace,
}

fn placement(t: &sdem_dynamics::Transform) -> Placement {
    Placement {
        r: t.rotation,
        p: t.translation,
    }
}

fn invalid(msg: String) -> OracleError {
    OracleError::InvalidRobot(msg)
}

/// Joint `k`'s model: its placements and motion subspace in the child frame; the
/// joint must connect body `k + 1` to a body below it about a unit axis.
fn joint_model(k: usize, j: &Joint) -> Result<JointModel> {
    if j.child != k + 1 || j.parent > k {
        return Err(invalid(format!(
            "joint {k} (`{}`) connects body {} to body {}; expected child {} and a parent below it",
            j.name,
            j.parent,
            j.child,
            k + 1
        )));
    }
    let norm = j.axis.norm();
    if !norm.is_finite() || (norm - 1.0).abs() > 1e-9 {
        return Err(invalid(format!(
            "joint {k} (`{}`) has an axis of length {norm}, expected a unit vector",
            j.name
        )));
    }
    let post = placement(&j.post);
    let rt = post.r.transpose();
    let s = match j.kind {
        JointKind::Revolute => Motion {
            w: rt * j.axis,
            v: rt * j.axis.cross(&post.p),
        },
        JointKind::Prismatic => Motion {
            w: Vector3::zeros(),
            v: rt * j.axis,
        },
    };
    let origin = placement(&j.origin);
    Ok(JointModel {
        kind: j.kind,
        axis: j.axis,
        fixed_rotation: origin.r * post.r,
        post_axis: rt * j.axis,
        origin,
        post,
        s,
        parent: j.parent,
    })
}

impl Workspace {
    /// The zeroed workspace of a tree of `n` joints.
    fn new(n: usize) -> Workspace {
        Workspace {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            local: vec![Placement::IDENTITY; n + 1],
            world: vec![Placement::IDENTITY; n + 1],
            vel: vec![Motion::ZERO; n + 1],
            acc: vec![Motion::ZERO; n + 1],
            force: vec![Force::ZERO; n + 1],
            composite: vec![RigidInertia::ZERO; n + 1],
            tau: vec![0.0; n],
            mass: DMatrix::zeros(n, n),
            jac_a: DMatrix::zeros(6, n),
            jac_b: DMatrix::zeros(6, n),
        }
    }
}

impl Oracle {
    /// Preprocesses `robot`: spatial inertias, joint motion subspaces, the tree structure
    /// and the coupling map; allocates the workspace.
    ///
    /// Fails with [`OracleError::InvalidRobot`] if the robot breaks a structural invariant
    /// of the IR (joint/body numbering, non-unit axis, coupling indices or cycles, frame or
    /// loop indices).
    pub fn new(robot: &Robot) -> Result<Oracle> {
        let n = robot.joints.len();
        if robot.bodies.len() != n + 1 {
            return Err(invalid(format!(
                "{} bodies for {} joints (expected one more body than joints)",
                robot.bodies.len(),
                n
            )));
        }
        let joints = robot
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| joint_model(k, j))
            .collect::<Result<Vec<_>>>()?;
        let inertia = robot
            .bodies
            .iter()
            .map(|b| RigidInertia::from_com(b.inertia.mass, &b.inertia.com, &b.inertia.inertia_com))
            .collect();
        let (coords, dof) = resolve_couplings(robot)?;
        let mut frames = Vec::with_capacity(robot.frames.len());
        for (k, f) in robot.frames.iter().enumerate() {
            if f.body > n {
                return Err(invalid(format!(
                    "frame {k} (`{}`) is on body {}, which does not exist",
                    f.name, f.body
                )));
            }
            frames.push(FrameModel {
                name: f.name.clone(),
                body: f.body,
                placement: placement(&f.transform),
            });
        }
        let mut loops = Vec::with_capacity(robot.loops.len());
        for (k, l) in robot.loops.iter().enumerate() {
            if l.frame_a >= frames.len() || l.frame_b >= frames.len() {
                return Err(invalid(format!(
                    "loop {k} (`{}`) names frames {} and {}, but there are {} frames",
                    l.name,
                    l.frame_a,
                    l.frame_b,
                    frames.len()
                )));
            }
            loops.push(LoopModel {
                frame_a: l.frame_a,
                frame_b: l.frame_b,
                kind: l.kind,
            });
        }
        let mut friction = Vec::new();
        for j in robot.friction_joints() {
            let f = robot.joints[j].friction.unwrap_or_default();
            let c = coords[j];
            if robot.couplings.iter().any(|c| c.follower == j) || c.gain != 1.0 {
                return Err(invalid(format!(
                    "joint {j} (`{}`) has friction but follows a coupling",
                    robot.joints[j].name
                )));
            }
            friction.push((c.column, f));
        }
        let ws = Workspace::new(n);
        Ok(Oracle {
            joints,
            inertia,
            gravity: robot.gravity,
            uncoupled: robot.couplings.is_empty(),
            coords,
            dof,
            frames,
            loops,
            friction: Vec::new(),
            modelled: friction,
            ws,
        })
    }

    /// Whether the joint friction the robot models enters the dynamics
    /// (inverse dynamics, bias, forward dynamics) and the regressor (its friction
    /// columns). Off (the default of [`Oracle::new`]), they are the rigid-body
    /// equations, as Pinocchio's `rnea`/`aba`/`crba`; [`Oracle::friction`] gives
    /// the modelled friction either way.
    pub fn with_friction(mut self, on: bool) -> Oracle {
        self.friction = if on {
            self.modelled.clone()
        } else {
            Vec::new()
        };
        self
    }

    /// Number of independent coordinates (the length of `q`, `qd`, `qdd` and `τ`).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Number of joints of the full tree, coupling followers included.
    pub fn tree_joints(&self) -> usize {
        self.joints.len()
    }

    /// Number of bodies, the root included.
    pub fn bodies(&self) -> usize {
        self.joints.len() + 1
    }

    /// Number of loop-closure equations (the length of [`Oracle::loop_residual`]).
    pub fn loop_equations(&self) -> usize {
        self.loops.iter().map(|l| l.kind.equations()).sum()
    }

    /// The full-tree coordinates `G·q + o` for independent coordinates `q`.
    pub fn expand_positions(&self, q: &[f64]) -> Result<Vec<f64>> {
        check_len("q", q, self.dof)?;
        Ok(self
            .coords
            .iter()
            .map(|c| c.gain * q[c.column] + c.offset)
            .collect())
    }

    /// The constant coupling matrix `G` (full joints × independent coordinates).
    pub fn coupling_matrix(&self) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(self.joints.len(), self.dof);
        for (j, c) in self.coords.iter().enumerate() {
            g[(j, c.column)] = c.gain;
        }
        g
    }

    /// The index of the frame with this name.
    pub(super) fn frame_index(&self, name: &str) -> Result<usize> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| OracleError::UnknownFrame(name.to_string()))
    }

    /// Loads `q` (and optionally `qd`, `qdd`; absent means zero) into the full-tree
    /// workspace, checking lengths.
    pub(super) fn load(
        &mut self,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
    ) -> Result<()> {
        check_len("q", q, self.dof)?;
        if let Some(qd) = qd {
            check_len("qd", qd, self.dof)?;
        }
        if let Some(qdd) = qdd {
            check_len("qdd", qdd, self.dof)?;
        }
        for (j, c) in self.coords.iter().enumerate() {
            self.ws.q[j] = c.gain * q[c.column] + c.offset;
            self.ws.qd[j] = qd.map_or(0.0, |v| c.gain * v[c.column]);
            self.ws.qdd[j] = qdd.map_or(0.0, |v| c.gain * v[c.column]);
        }
        Ok(())
    }
}

pub(super) fn check_len(what: &'static str, v: &[f64], expected: usize) -> Result<()> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(OracleError::WrongLength {
            what,
            expected,
            got: v.len(),
        })
    }
}

pub(super) fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    expected: (usize, usize),
) -> Result<()> {
    if m.shape() == expected {
        Ok(())
    } else {
        Err(OracleError::WrongShape {
            what,
            expected,
            got: m.shape(),
        })
    }
}

/// Resolves couplings (including chains of them) into one affine map per joint.
fn resolve_couplings(robot: &Robot) -> Result<(Vec<CoordinateMap>, usize)> {
    let n = robot.joints.len();
    let mut leader: Vec<Option<(usize, f64, f64)>> = vec![None; n];
    for (k, c) in robot.couplings.iter().enumerate() {
        if c.follower >= n || c.leader >= n {
            return Err(invalid(format!(
                "coupling {k} joins joints {} and {}, but there are {n} joints",
                c.follower, c.leader
            )));
        }
        if c.follower == c.leader || leader[c.follower].is_some() {
            return Err(invalid(format!(
                "coupling {k}: joint {} is coupled to itself or twice",
                c.follower
            )));
        }
        if !(c.multiplier.is_finite() && c.offset.is_finite()) {
            return Err(invalid(format!(
                "coupling {k} has a non-finite gain or offset"
            )));
        }
        leader[c.follower] = Some((c.leader, c.multiplier, c.offset));
    }
    let mut column = vec![usize::MAX; n];
    let mut dof = 0;
    for j in 0..n {
        if leader[j].is_none() {
            column[j] = dof;
            dof += 1;
        }
    }
    let mut coords = Vec::with_capacity(n);
    for j in 0..n {
        let (mut gain, mut offset, mut at) = (1.0, 0.0, j);
        let mut steps = 0;
        while let Some((l, k, o)) = leader[at] {
            // q_at = k q_l + o, and q_j = gain q_at + offset.
            offset += gain * o;
            gain *= k;
            at = l;
            steps += 1;
            if steps > n {
                return Err(invalid(format!("the couplings of joint {j} form a cycle")));
            }
        }
        coords.push(CoordinateMap {
            column: column[at],
            gain,
            offset,
        });
    }
    Ok((coords, dof))
}

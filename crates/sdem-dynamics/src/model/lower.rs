//! Lowering: a valid [`Description`] → the canonical [`Robot`].
//!
//! 1. Fixed joints are merged: each link is assigned to its *host*, the nearest
//!    ancestor reached through fixed joints only; the host's inertia becomes the
//!    combination of its links' inertias (parallel-axis theorem, see
//!    [`combine_inertias`]); each merged link survives as a frame of its own name.
//! 2. Joints are ordered: declaration order when it is topological, otherwise the
//!    stable topological order (repeatedly the first declared joint whose parent is
//!    placed). With a floating base, a free joint between `world` and the root comes
//!    first.
//! 3. Each joint becomes single-DOF joints: composite kinds decompose into chains with
//!    massless intermediate bodies named after their component joints; DH and
//!    modified-DH geometry become `origin`/`post` transforms; offsets are folded into
//!    `origin`. Friction on a joint without one coordinate is dropped (validation
//!    warned).
//! 4. Couplings between two single-DOF joints are kept (validation warned about the
//!    others, which are left out). A follower's friction is carried onto its leader
//!    exactly: with `q_f = k·q_l + o`, the follower's friction torque
//!    `d·q̇_f + c·sign(q̇_f)` does virtual work `k·δq_l` times it, so the leader gains
//!    `k²·d` viscous and `|k|·c` Coulomb (`k·c·sign(k·q̇_l) = |k|·c·sign(q̇_l)`).
//!
//! Lowering expects [`validate`](super::validate::validate) to have passed. It does not
//! panic on other input: what it cannot resolve it reports as an error.

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};

use super::description::{Description, DhParams, Geometry, JointDesc, JointType};
use super::diagnostic::Diagnostic;
use super::validate::{component_suffixes, coupling_applies, WORLD};
use crate::robot::{
    Base, Body, Coupling, Frame, Friction, Inertia, Joint, JointKind, Limits, LoopClosure, Robot,
    Transform,
};

/// Rotation about x by `a` radians.
pub fn rot_x(a: f64) -> Transform {
    Transform::rotation_about(&Vector3::x(), a)
}

/// Rotation about z by `a` radians.
pub fn rot_z(a: f64) -> Transform {
    Transform::rotation_about(&Vector3::z(), a)
}

/// Standard DH: `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
pub fn dh_standard(p: &DhParams) -> Transform {
    rot_z(p.theta)
        .compose(&Transform::translation(0.0, 0.0, p.d))
        .compose(&Transform::translation(p.a, 0.0, 0.0))
        .compose(&rot_x(p.alpha))
}

/// Modified DH: `Rx(α)·Tx(a)·Rz(θ)·Tz(d)`.
pub fn dh_modified(p: &DhParams) -> Transform {
    rot_x(p.alpha)
        .compose(&Transform::translation(p.a, 0.0, 0.0))
        .compose(&rot_z(p.theta))
        .compose(&Transform::translation(0.0, 0.0, p.d))
}

/// Combines rigidly attached bodies into one: `parts` are inertias each in its own
/// frame with that frame's pose in the common frame. Masses add, the centre of mass is
/// the mass-weighted mean, and the inertias are rotated into the common frame and
/// shifted to the new centre of mass by the parallel-axis theorem,
/// `I = Σ R Iᵢ Rᵀ + mᵢ(|dᵢ|²·1 − dᵢdᵢᵀ)` with `dᵢ` from the new COM to part i's COM.
pub fn combine_inertias(parts: &[(Inertia, Transform)]) -> Inertia {
    let mass: f64 = parts.iter().map(|(i, _)| i.mass).sum();
    let coms: Vec<Vector3<f64>> = parts
        .iter()
        .map(|(i, t)| t.rotation * i.com + t.translation)
        .collect();
    let com = if mass > 0.0 {
        parts
            .iter()
            .zip(&coms)
            .map(|((i, _), c)| c * i.mass)
            .sum::<Vector3<f64>>()
            / mass
    } else {
        Vector3::zeros()
    };
    let mut inertia_com = Matrix3::zeros();
    for ((i, t), c) in parts.iter().zip(&coms) {
        let d = c - com;
        inertia_com += t.rotation * i.inertia_com * t.rotation.transpose()
            + (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * i.mass;
    }
    Inertia {
        mass,
        com,
        inertia_com,
    }
}

/// The transform a fixed joint places its child with.
fn fixed_transform(joint: &JointDesc) -> Transform {
    match &joint.geometry {
        Geometry::Origin { xyz, rpy, .. } => Transform::from_xyz_rpy(xyz.value, rpy.value),
        Geometry::Dh(p) => dh_standard(&p.value),
        Geometry::ModifiedDh(p) => dh_modified(&p.value),
    }
}

fn unit(axis: [f64; 3]) -> Vector3<f64> {
    let v = Vector3::from(axis);
    let n = v.norm();
    if n > 0.0 {
        v / n
    } else {
        Vector3::z()
    }
}

fn motion(kind: JointKind, axis: &Vector3<f64>, q: f64) -> Transform {
    match kind {
        JointKind::Revolute => Transform::rotation_about(axis, q),
        JointKind::Prismatic => {
            let t = axis * q;
            Transform::translation(t.x, t.y, t.z)
        }
    }
}

/// One single-DOF joint produced from a described joint.
struct Component {
    name: String,
    kind: JointKind,
    origin: Transform,
    axis: Vector3<f64>,
    post: Transform,
}

/// The single-DOF components of a non-fixed joint, the first origin preceded by `prefix`.
fn components(joint: &JointDesc, prefix: &Transform) -> Vec<Component> {
    let name = &joint.name.value;
    let offset = joint.offset.as_ref().map_or(0.0, |o| o.value);
    let z = Vector3::z();
    let single = |kind: JointKind| match &joint.geometry {
        Geometry::Origin { xyz, rpy, axes } => {
            let axis = axes.first().map_or(z, |a| unit(a.value));
            Component {
                name: name.clone(),
                kind,
                origin: prefix
                    .compose(&Transform::from_xyz_rpy(xyz.value, rpy.value))
                    .compose(&motion(kind, &axis, offset)),
                axis,
                post: Transform::identity(),
            }
        }
        Geometry::Dh(p) => {
            let p = p.value;
            let (origin, post) = match kind {
                JointKind::Revolute => (
                    rot_z(p.theta + offset),
                    Transform::translation(0.0, 0.0, p.d)
                        .compose(&Transform::translation(p.a, 0.0, 0.0))
                        .compose(&rot_x(p.alpha)),
                ),
                JointKind::Prismatic => (
                    rot_z(p.theta).compose(&Transform::translation(0.0, 0.0, p.d + offset)),
                    Transform::translation(p.a, 0.0, 0.0).compose(&rot_x(p.alpha)),
                ),
            };
            Component {
                name: name.clone(),
                kind,
                origin: prefix.compose(&origin),
                axis: z,
                post,
            }
        }
        Geometry::ModifiedDh(p) => {
            let mut p = p.value;
            match kind {
                JointKind::Revolute => p.theta += offset,
                JointKind::Prismatic => p.d += offset,
            }
            Component {
                name: name.clone(),
                kind,
                origin: prefix.compose(&dh_modified(&p)),
                axis: z,
                post: Transform::identity(),
            }
        }
    };
    let (r, p) = (JointKind::Revolute, JointKind::Prismatic);
    let (x, y) = (Vector3::x(), Vector3::y());
    let parts: Vec<(JointKind, Vector3<f64>)> = match joint.kind.value {
        JointType::Revolute => return vec![single(r)],
        JointType::Prismatic => return vec![single(p)],
        JointType::Fixed => return Vec::new(),
        JointType::Spherical => vec![(r, x), (r, y), (r, z)],
        JointType::Universal | JointType::Cylindrical => {
            let axes: Vec<Vector3<f64>> = match &joint.geometry {
                Geometry::Origin { axes, .. } => axes.iter().map(|a| unit(a.value)).collect(),
                _ => Vec::new(),
            };
            let first = axes.first().copied().unwrap_or(x);
            if joint.kind.value == JointType::Universal {
                vec![(r, first), (r, axes.get(1).copied().unwrap_or(y))]
            } else {
                vec![(p, first), (r, first)]
            }
        }
        JointType::Planar => vec![(p, x), (p, y), (r, z)],
        JointType::Free => vec![(p, x), (p, y), (p, z), (r, x), (r, y), (r, z)],
    };
    let frame = match &joint.geometry {
        Geometry::Origin { xyz, rpy, .. } => Transform::from_xyz_rpy(xyz.value, rpy.value),
        Geometry::Dh(d) => dh_standard(&d.value),
        Geometry::ModifiedDh(d) => dh_modified(&d.value),
    };
    free_chain(
        name,
        component_suffixes(joint.kind.value),
        &parts,
        prefix.compose(&frame),
    )
}

fn free_chain(
    name: &str,
    suffixes: &[&str],
    parts: &[(JointKind, Vector3<f64>)],
    first_origin: Transform,
) -> Vec<Component> {
    parts
        .iter()
        .zip(suffixes)
        .enumerate()
        .map(|(i, ((kind, axis), suffix))| Component {
            name: format!("{name}_{suffix}"),
            kind: *kind,
            origin: if i == 0 {
                first_origin
            } else {
                Transform::identity()
            },
            axis: *axis,
            post: Transform::identity(),
        })
        .collect()
}

fn internal(message: String) -> Diagnostic {
    Diagnostic::error(format!("internal error while lowering: {message}"))
        .help("the description should have been rejected by validation; please report this")
}

/// The links' tree as the joints draw it, and each link's host (step 1).
struct Tree<'d> {
    desc: &'d Description,
    link_index: HashMap<&'d str, usize>,
    /// Each joint's (parent link, child link).
    joint_ends: Vec<(usize, usize)>,
    /// The link without a parent joint.
    root: usize,
    /// Each link's host and its pose in the host.
    host: Vec<(usize, Transform)>,
}

impl<'d> Tree<'d> {
    fn new(desc: &'d Description) -> Result<Self, Diagnostic> {
        let n = desc.links.len();
        let link_index: HashMap<&str, usize> = desc
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.value.as_str(), i))
            .collect();
        let mut tree = Tree {
            desc,
            link_index,
            joint_ends: Vec::with_capacity(desc.joints.len()),
            root: 0,
            host: Vec::new(),
        };
        let mut parent_joint: Vec<Option<usize>> = vec![None; n];
        for (j, joint) in desc.joints.iter().enumerate() {
            let (p, c) = (
                tree.find(&joint.parent.value)?,
                tree.find(&joint.child.value)?,
            );
            parent_joint[c] = Some(j);
            tree.joint_ends.push((p, c));
        }
        tree.root = (0..n)
            .find(|&l| parent_joint[l].is_none())
            .ok_or_else(|| internal("no root link".to_string()))?;
        tree.host = tree.hosts(&parent_joint)?;
        Ok(tree)
    }

    /// The index of the link called `name`.
    fn find(&self, name: &str) -> Result<usize, Diagnostic> {
        self.link_index
            .get(name)
            .copied()
            .ok_or_else(|| internal(format!("unknown link `{name}`")))
    }

    /// Each link's nearest ancestor through fixed joints, and its pose there.
    fn hosts(&self, parent_joint: &[Option<usize>]) -> Result<Vec<(usize, Transform)>, Diagnostic> {
        let n = parent_joint.len();
        let mut host: Vec<Option<(usize, Transform)>> = vec![None; n];
        for start in 0..n {
            let mut chain = Vec::new();
            let mut at = start;
            let (base_host, mut pose) = loop {
                if let Some(h) = host[at] {
                    break h;
                }
                match parent_joint[at] {
                    Some(j) if self.desc.joints[j].kind.value == JointType::Fixed => {
                        if chain.len() > n {
                            return Err(internal("cycle of fixed joints".to_string()));
                        }
                        chain.push((at, fixed_transform(&self.desc.joints[j])));
                        at = self.joint_ends[j].0;
                    }
                    _ => {
                        host[at] = Some((at, Transform::identity()));
                        break (at, Transform::identity());
                    }
                }
            };
            for (link, t) in chain.into_iter().rev() {
                pose = pose.compose(&t);
                host[link] = Some((base_host, pose));
            }
        }
        Ok(host
            .into_iter()
            .map(|h| h.unwrap_or((0, Transform::identity())))
            .collect())
    }

    /// Each host's combined inertia (the links' inertias in the host's frame).
    fn inertias(&self) -> Vec<Inertia> {
        let mut parts: Vec<Vec<(Inertia, Transform)>> = vec![Vec::new(); self.host.len()];
        for (l, link) in self.desc.links.iter().enumerate() {
            parts[self.host[l].0].push((link.inertial.inertia(), self.host[l].1));
        }
        parts.iter().map(|p| combine_inertias(p)).collect()
    }
}

/// Lowers a validated description to a [`Robot`].
pub fn lower(desc: &Description) -> Result<Robot, Diagnostic> {
    let tree = Tree::new(desc)?;
    let inertias = tree.inertias();
    let mut robot = Robot {
        name: desc.name.value.clone(),
        gravity: Vector3::from(desc.gravity.value),
        base: desc.base.value,
        bodies: Vec::new(),
        joints: Vec::new(),
        frames: Vec::new(),
        couplings: Vec::new(),
        loops: Vec::new(),
    };
    let mut body_of: HashMap<usize, usize> = HashMap::new();
    place_root(&mut robot, &tree, inertias[tree.root]);
    body_of.insert(tree.root, robot.bodies.len() - 1);
    place_joints(&mut robot, &tree, &inertias, &mut body_of)?;
    place_frames(&mut robot, &tree, &body_of)?;
    place_couplings(&mut robot, desc)?;
    place_loops(&mut robot, desc)?;
    Ok(robot)
}

/// The root body: the root link itself on a fixed base, behind a free joint from
/// `world` on a floating one.
fn place_root(robot: &mut Robot, tree: &Tree<'_>, inertia: Inertia) {
    let root_name = tree.desc.links[tree.root].name.value.clone();
    match tree.desc.base.value {
        Base::Fixed => robot.bodies.push(Body {
            name: root_name,
            inertia,
        }),
        Base::Floating => {
            robot.bodies.push(Body {
                name: WORLD.to_string(),
                inertia: Inertia::zero(),
            });
            let (r, p) = (JointKind::Revolute, JointKind::Prismatic);
            let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
            let chain = free_chain(
                &root_name,
                component_suffixes(JointType::Free),
                &[(p, x), (p, y), (p, z), (r, x), (r, y), (r, z)],
                Transform::identity(),
            );
            let drive = Drive {
                limits: Limits::default(),
                actuated: false,
                friction: None,
            };
            attach(robot, 0, chain, &root_name, inertia, drive);
        }
    }
}

/// The moving joints in stable topological order (step 2), each decomposed into
/// single-DOF joints (step 3).
fn place_joints(
    robot: &mut Robot,
    tree: &Tree<'_>,
    inertias: &[Inertia],
    body_of: &mut HashMap<usize, usize>,
) -> Result<(), Diagnostic> {
    let desc = tree.desc;
    let moving: Vec<usize> = (0..desc.joints.len())
        .filter(|&j| desc.joints[j].kind.value != JointType::Fixed)
        .collect();
    let mut placed = vec![false; desc.joints.len()];
    for _ in 0..moving.len() {
        let next = moving
            .iter()
            .copied()
            .find(|&j| !placed[j] && body_of.contains_key(&tree.host[tree.joint_ends[j].0].0))
            .ok_or_else(|| internal("joints do not form a tree".to_string()))?;
        placed[next] = true;
        let joint = &desc.joints[next];
        let (parent_link, child_link) = tree.joint_ends[next];
        let (parent_host, prefix) = tree.host[parent_link];
        let drive = Drive {
            limits: joint
                .limits
                .as_ref()
                .map_or_else(Limits::default, |l| l.value),
            actuated: joint
                .actuated
                .as_ref()
                .map_or(joint.kind.value.actuated_by_default(), |a| a.value),
            friction: joint
                .friction
                .as_ref()
                .filter(|_| joint.kind.value.is_single_dof())
                .map(|f| f.value),
        };
        attach(
            robot,
            body_of[&parent_host],
            components(joint, &prefix),
            &joint.child.value,
            inertias[child_link],
            drive,
        );
        body_of.insert(child_link, robot.bodies.len() - 1);
    }
    Ok(())
}

/// The declared frames, then one frame for each merged link.
fn place_frames(
    robot: &mut Robot,
    tree: &Tree<'_>,
    body_of: &HashMap<usize, usize>,
) -> Result<(), Diagnostic> {
    let desc = tree.desc;
    let body_for = |link: usize| {
        body_of.get(&tree.host[link].0).copied().ok_or_else(|| {
            internal(format!(
                "link `{}` is not placed",
                desc.links[link].name.value
            ))
        })
    };
    for frame in &desc.frames {
        let l = tree.find(&frame.link.value)?;
        robot.frames.push(Frame {
            name: frame.name.value.clone(),
            body: body_for(l)?,
            transform: tree.host[l]
                .1
                .compose(&Transform::from_xyz_rpy(frame.xyz.value, frame.rpy.value)),
        });
    }
    for (l, link) in desc.links.iter().enumerate() {
        if tree.host[l].0 != l {
            robot.frames.push(Frame {
                name: link.name.value.clone(),
                body: body_for(l)?,
                transform: tree.host[l].1,
            });
        }
    }
    Ok(())
}

/// The couplings between single-DOF joints (step 4), friction carried to leaders.
fn place_couplings(robot: &mut Robot, desc: &Description) -> Result<(), Diagnostic> {
    let kind_of = |name: &str| {
        desc.joints
            .iter()
            .find(|j| j.name.value == name)
            .map(|j| j.kind.value)
    };
    for c in &desc.couplings {
        match (kind_of(&c.follower.value), kind_of(&c.leader.value)) {
            (Some(f), Some(l)) if coupling_applies(f, l) => {}
            _ => continue,
        }
        let id = |name: &str| {
            robot
                .joints
                .iter()
                .position(|j| j.name == name)
                .ok_or_else(|| internal(format!("unknown joint `{name}`")))
        };
        let coupling = Coupling {
            follower: id(&c.follower.value)?,
            leader: id(&c.leader.value)?,
            multiplier: c.multiplier.value,
            offset: c.offset.value,
        };
        carry_friction(robot, &coupling);
        robot.couplings.push(coupling);
    }
    Ok(())
}

/// The loop closures, between frames already placed.
fn place_loops(robot: &mut Robot, desc: &Description) -> Result<(), Diagnostic> {
    for lp in &desc.loops {
        let frame = |name: &str| {
            robot
                .frame(name)
                .ok_or_else(|| internal(format!("unknown frame `{name}`")))
        };
        let closure = LoopClosure {
            name: lp.name.value.clone(),
            frame_a: frame(&lp.frame_a.value)?,
            frame_b: frame(&lp.frame_b.value)?,
            kind: lp.kind.value,
        };
        robot.loops.push(closure);
    }
    Ok(())
}

/// Moves a coupling follower's friction onto its leader (see the module header).
fn carry_friction(robot: &mut Robot, coupling: &Coupling) {
    let Some(f) = robot.joints[coupling.follower].friction.take() else {
        return;
    };
    let k = coupling.multiplier;
    let leader = robot.joints[coupling.leader]
        .friction
        .get_or_insert(Friction {
            viscous: 0.0,
            coulomb: 0.0,
        });
    leader.viscous += k * k * f.viscous;
    leader.coulomb += k.abs() * f.coulomb;
}

/// What every component of a joint carries: its limits, actuation and friction.
#[derive(Clone, Copy)]
struct Drive {
    limits: Limits,
    actuated: bool,
    friction: Option<Friction>,
}

/// Appends a chain of components below `parent`: intermediate bodies are massless and
/// named after their joint; the last body is `child_name` with `inertia`.
fn attach(
    robot: &mut Robot,
    parent: usize,
    chain: Vec<Component>,
    child_name: &str,
    inertia: Inertia,
    drive: Drive,
) {
    let Drive {
        limits,
        actuated,
        friction,
    } = drive;
    let count = chain.len();
    let mut parent = parent;
    for (i, c) in chain.into_iter().enumerate() {
        let last = i + 1 == count;
        let child = robot.bodies.len();
        robot.bodies.push(Body {
            name: if last {
                child_name.to_string()
            } else {
                c.name.clone()
            },
            inertia: if last { inertia } else { Inertia::zero() },
        });
        robot.joints.push(Joint {
            name: c.name,
            kind: c.kind,
            parent,
            child,
            origin: c.origin,
            axis: c.axis,
            post: c.post,
            limits,
            actuated,
            friction,
        });
        parent = child;
    }
}

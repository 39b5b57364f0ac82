//! The URDF front end: reads a URDF document into a [`Description`], which the
//! shared validation and lowering turn into a [`Robot`](crate::Robot), exactly as
//! for robot.toml.
//!
//! The text is parsed once, by roxmltree, into an index of byte positions
//! (`source`), from which `document` reads the values, so every diagnostic points
//! at the element or attribute at fault and every part the specification makes
//! optional is optional (the loading policy is in docs/urdf.md). What URDF means,
//! and how it is mapped:
//!
//! - A link's `<inertial>` gives the mass, the centre of mass (`origin/xyz`) and
//!   the inertia tensor about the COM in the inertial frame, which `origin/rpy`
//!   rotates: the tensor in the link frame is `R·I·Rᵀ`. A link without
//!   `<inertial>` is massless; an `<inertial>` without `<origin>` is at the link
//!   frame.
//! - `fixed` joints stay fixed joints; lowering merges them into the parent body
//!   (masses add, the COM is the mass-weighted mean, inertias combine by the
//!   parallel-axis theorem), keeps the merged link's frame as a named frame and
//!   re-attaches the joints below it with composed origins.
//! - `revolute` and `prismatic` joints keep their limits (URDF requires a
//!   `<limit>` on them; `effort` and `velocity` may be absent); `continuous` is a
//!   revolute joint without position limits. Axes (default `1 0 0`) are
//!   normalised here, silently, as URDF readers do; any direction is allowed, not
//!   only x, y or z. Joint `rpy` reaches the model as written (unless a planar
//!   joint turns the frame, or `snap_angles` is asked for).
//! - `floating` is a `free` joint (prismatic x, y, z, then revolute x, y, z,
//!   XYZ intrinsic Euler angles). When the root link is massless and its only
//!   joint is floating (a URDF `world` link), the robot gets a floating base
//!   instead, rooted at the floating joint's child.
//! - `planar` moves in the plane normal to its axis. robot.toml's planar joint
//!   moves in its joint frame's x-y plane, so the joint frame is turned to put
//!   its z on the axis, and the child link's contents (inertia, joints below)
//!   are turned back, so every link frame stays where URDF puts it.
//! - `spherical` (an urdf-rs extension) is robot.toml's spherical joint.
//! - `mimic` becomes a coupling (multiplier 1 and offset 0 by default); a chain
//!   of mimics is resolved to its first leader. A mimic on a joint that is not
//!   revolute or prismatic, or whose leader is not, is ignored with a warning
//!   (validation), and the joint moves as its type says.
//! - `<dynamics damping="…" friction="…"/>` is the joint's friction: `damping` the
//!   viscous and `friction` the Coulomb coefficient (absent attributes are 0).
//!   Validation ignores it, with a warning when non-zero, on joints without one
//!   coordinate, and lowering carries a mimic follower's exactly onto its leader.
//! - Joints are listed depth first over the kinematic tree, children in file
//!   order, from the one root link (the link that is no joint's child): the order
//!   Pinocchio and RBDL use, which becomes the coordinate order.
//! - Names are kept as written (`base-link`, `0`): reports, CSV headers and
//!   `JOINT_NAMES` use them; backends mangle them where they become identifiers.

mod document;
mod source;

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};

use self::document::Kind as U;
use super::description::{
    CouplingDesc, Description, Geometry, InertialDesc, JointDesc, JointType, LinkDesc, Located,
};
use super::diagnostic::{Diagnostic, Diagnostics, SourceFile};
use super::options::LoadOptions;
use super::snap;
use super::{finish, Loaded};
use crate::robot::{Base, Friction, Limits, Transform};

/// The gravity of a URDF robot (URDF has no gravity element), m/s².
pub const GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// What reading a URDF document produced, before validation.
#[derive(Clone, Debug)]
pub struct Read {
    /// The description, unless the document could not be read at all.
    pub description: Option<Description>,
    /// Errors and warnings met while reading.
    pub diagnostics: Vec<Diagnostic>,
    /// False when links or joints had to be left out.
    pub complete: bool,
}

/// Reads URDF text into a validated robot with the default [`LoadOptions`]; `name`
/// is the file name shown in diagnostics.
///
/// ```
/// let text = r#"<robot name="pendulum">
///   <link name="base"/>
///   <link name="bob">
///     <inertial><origin xyz="0 0 -1"/><mass value="2"/>
///       <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
///   </link>
///   <joint name="swing" type="continuous">
///     <parent link="base"/><child link="bob"/><axis xyz="0 1 0"/>
///   </joint>
/// </robot>"#;
/// let loaded = sdem_dynamics::model::urdf::from_str("pendulum.urdf", text).unwrap();
/// assert_eq!(loaded.robot.dof(), 1);
/// assert_eq!(loaded.robot.bodies[1].inertia.mass, 2.0);
/// ```
pub fn from_str(name: &str, text: &str) -> Result<Loaded, Diagnostics> {
    from_str_with(name, text, &LoadOptions::default())
}

/// Reads URDF text into a validated robot under `options`.
pub fn from_str_with(name: &str, text: &str, options: &LoadOptions) -> Result<Loaded, Diagnostics> {
    let read = read_with(text, options);
    let source = SourceFile {
        name: name.to_string(),
        text: text.to_string(),
    };
    finish(
        source,
        read.description,
        read.diagnostics,
        read.complete,
        options,
    )
}

/// Reads URDF text into a [`Description`] (not yet validated), with the
/// diagnostics met on the way, under the default options.
pub fn read(text: &str) -> Read {
    read_with(text, &LoadOptions::default())
}

/// Reads URDF text into a [`Description`] under `options` (angles are snapped here,
/// where they are still as written).
pub fn read_with(text: &str, options: &LoadOptions) -> Read {
    let index = match source::index(text) {
        Ok(index) => index,
        Err(e) => {
            return Read {
                description: None,
                diagnostics: vec![Diagnostic::error(e.message).at(Some(e.span), e.label)],
                complete: false,
            }
        }
    };
    let (mut links, mut joints) = document::read(&index);
    let mut diagnostics = Vec::new();
    if let Some(tol) = options.snap_angles {
        for (link, spans) in links.iter_mut().zip(&index.links) {
            if let Some(inertial) = &mut link.inertial {
                let what = format!("the inertial `rpy` of link `{}`", link.name);
                let span = spans.attribute_of("inertial/origin", "rpy");
                diagnostics.extend(snap::rpy(&mut inertial.pose.rpy, tol, &what, span));
            }
        }
        for (joint, spans) in joints.iter_mut().zip(&index.joints) {
            let what = format!("`rpy` of joint `{}`", joint.name);
            let span = spans.attribute_of("origin", "rpy");
            diagnostics.extend(snap::rpy(&mut joint.origin.rpy, tol, &what, span));
        }
    }
    Reader {
        links: &links,
        joints: &joints,
        index: &index,
        diagnostics,
    }
    .run()
}

/// The state of reading one URDF model.
struct Reader<'a> {
    links: &'a [document::Link],
    joints: &'a [document::Joint],
    index: &'a source::SourceIndex,
    diagnostics: Vec<Diagnostic>,
}

impl<'a> Reader<'a> {
    fn run(mut self) -> Read {
        let order = self.joint_order();
        let floating_root = self.floating_root(&order);

        // Each joint's frame correction (planar joints about axes other than z) and,
        // from it, each link's: the rotation from URDF's link frame to the lowered one.
        let corrections: Vec<Matrix3<f64>> = self.joints.iter().map(planar_correction).collect();
        let mut link_turn = vec![Matrix3::identity(); self.links.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            if let Some(c) = self.links.iter().position(|l| l.name == joint.child) {
                link_turn[c] = corrections[j].transpose();
            }
        }
        let link_of: HashMap<&str, usize> = self
            .links
            .iter()
            .enumerate()
            .rev()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();

        let links: Vec<LinkDesc> = (0..self.links.len())
            .filter(|&l| Some(l) != floating_root.map(|(root, _)| root))
            .map(|l| self.link(l, &link_turn[l]))
            .collect();
        let mut joints = Vec::new();
        for &j in &order {
            if Some(j) == floating_root.map(|(_, joint)| joint) {
                continue;
            }
            let parent_turn = link_of
                .get(self.joints[j].parent.as_str())
                .map_or_else(Matrix3::identity, |&p| link_turn[p]);
            joints.push(self.joint(j, &parent_turn, &corrections[j]));
        }
        let couplings = self.couplings();
        let description = Description {
            name: Located::new(
                self.index.robot_name_text.clone(),
                Some(self.index.robot_name.clone()),
            ),
            gravity: Located::unlocated(GRAVITY),
            base: Located::unlocated(if floating_root.is_some() {
                Base::Floating
            } else {
                Base::Fixed
            }),
            links,
            joints,
            frames: Vec::new(),
            couplings,
            loops: Vec::new(),
        };
        Read {
            description: Some(description),
            diagnostics: self.diagnostics,
            complete: true,
        }
    }

    /// Joints depth first from the root, children in file order; file order when
    /// the joints do not form one tree (validation then says why).
    fn joint_order(&mut self) -> Vec<usize> {
        let file_order: Vec<usize> = (0..self.joints.len()).collect();
        let mut link_of = HashMap::new();
        for (i, link) in self.links.iter().enumerate() {
            if link_of.insert(link.name.as_str(), i).is_some() {
                return file_order;
            }
        }
        let mut children = vec![Vec::new(); self.links.len()];
        let mut has_parent = vec![false; self.links.len()];
        let mut child_of = Vec::with_capacity(self.joints.len());
        for (j, joint) in self.joints.iter().enumerate() {
            let (Some(&p), Some(&c)) = (
                link_of.get(joint.parent.as_str()),
                link_of.get(joint.child.as_str()),
            ) else {
                return file_order;
            };
            if has_parent[c] {
                return file_order;
            }
            has_parent[c] = true;
            children[p].push(j);
            child_of.push(c);
        }
        let roots: Vec<usize> = (0..has_parent.len()).filter(|&l| !has_parent[l]).collect();
        let [root] = roots.as_slice() else {
            return file_order;
        };
        let mut order = Vec::new();
        let mut stack: Vec<usize> = children[*root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            order.push(j);
            stack.extend(children[child_of[j]].iter().rev());
        }
        if order.len() == self.joints.len() {
            order
        } else {
            file_order
        }
    }

    /// `(root link, joint)` when the root is a massless link whose only joint is
    /// a floating joint at the identity: the robot then has a floating base.
    fn floating_root(&self, order: &[usize]) -> Option<(usize, usize)> {
        let &first = order.first()?;
        let joint = &self.joints[first];
        if joint.kind != U::Floating || joint.origin != document::Pose::default() {
            return None;
        }
        let root = self.links.iter().position(|l| l.name == joint.parent)?;
        let from_root = self
            .joints
            .iter()
            .filter(|j| j.parent == joint.parent)
            .count();
        let massless = self.links[root]
            .inertial
            .is_none_or(|i| i.mass == 0.0 && i.inertia.iter().all(|x| *x == 0.0));
        (from_root == 1 && massless && self.links.len() > 1).then_some((root, first))
    }

    /// Link `l` with its inertial data turned by `turn`.
    fn link(&self, l: usize, turn: &Matrix3<f64>) -> LinkDesc {
        let link = &self.links[l];
        let spans = &self.index.links[l];
        let inertial = match (&link.inertial, spans.child("inertial")) {
            (Some(i), Some(element)) => {
                let pose = Transform::from_xyz_rpy(i.pose.xyz, i.pose.rpy);
                let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
                let tensor = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
                // The tensor is given in the inertial frame: R·I·Rᵀ in the link frame.
                let r = turn * pose.rotation;
                let m = r * tensor * r.transpose();
                let com = turn * pose.translation;
                let whole = Some(element.element.clone());
                InertialDesc::Parameters {
                    mass: Located::new(
                        i.mass,
                        spans
                            .attribute_of("inertial/mass", "value")
                            .or(whole.clone()),
                    ),
                    com: Located::new(
                        [com.x, com.y, com.z],
                        spans
                            .attribute_of("inertial/origin", "xyz")
                            .or(whole.clone()),
                    ),
                    inertia: Located::new(
                        [
                            m[(0, 0)],
                            m[(1, 1)],
                            m[(2, 2)],
                            m[(0, 1)],
                            m[(0, 2)],
                            m[(1, 2)],
                        ],
                        spans
                            .child("inertial/inertia")
                            .map(|c| c.element.clone())
                            .or(whole),
                    ),
                }
            }
            _ => InertialDesc::massless(),
        };
        LinkDesc {
            name: Located::new(link.name.clone(), Some(spans.name.clone())),
            inertial,
            span: Some(spans.element.clone()),
        }
    }

    /// Whether joint `j`'s mimic couples two single-DOF joints (otherwise validation
    /// warns that it is ignored).
    fn mimic_applies(&self, j: usize) -> bool {
        let joint = &self.joints[j];
        let Some(mimic) = &joint.mimic else {
            return false;
        };
        joint.kind.is_single_dof()
            && self
                .joints
                .iter()
                .find(|l| l.name == mimic.joint)
                .is_some_and(|l| l.kind.is_single_dof())
    }

    /// Joint `j`; `parent_turn` turns its parent link's frame, `correction` its own
    /// joint frame (planar joints).
    fn joint(
        &mut self,
        j: usize,
        parent_turn: &Matrix3<f64>,
        correction: &Matrix3<f64>,
    ) -> JointDesc {
        let joint = &self.joints[j];
        let spans = &self.index.joints[j];
        let kind = match joint.kind {
            U::Revolute | U::Continuous => JointType::Revolute,
            U::Prismatic => JointType::Prismatic,
            U::Fixed => JointType::Fixed,
            U::Floating => JointType::Free,
            U::Planar => JointType::Planar,
            U::Spherical => JointType::Spherical,
        };
        let origin = Transform::from_xyz_rpy(joint.origin.xyz, joint.origin.rpy);
        let turned = Transform {
            rotation: parent_turn * origin.rotation * correction,
            translation: parent_turn * origin.translation,
        };
        // The written angles stay as written unless a planar joint turned a frame.
        let rpy = if *parent_turn == Matrix3::identity() && *correction == Matrix3::identity() {
            joint.origin.rpy
        } else {
            rpy_of(&turned.rotation)
        };
        let axis = Vector3::from(joint.axis);
        let norm = axis.norm();
        let unit = if norm > 1e-12 { axis / norm } else { axis };
        let axes = if kind.axis_count() == 1 {
            vec![Located::new(
                [unit.x, unit.y, unit.z],
                spans
                    .attribute_of("axis", "xyz")
                    .or(Some(spans.name.clone())),
            )]
        } else {
            Vec::new()
        };
        let t = turned.translation;
        // A mimic follower is driven through its leader, not by a motor of its own.
        let actuated = self
            .mimic_applies(j)
            .then(|| Located::new(false, spans.child("mimic").map(|c| c.element.clone())));
        JointDesc {
            name: Located::new(joint.name.clone(), Some(spans.name.clone())),
            kind: Located::new(
                kind,
                spans.own.attribute("type").or(Some(spans.name.clone())),
            ),
            parent: Located::new(joint.parent.clone(), Some(spans.at("parent", "link"))),
            child: Located::new(joint.child.clone(), Some(spans.at("child", "link"))),
            geometry: Geometry::Origin {
                xyz: Located::new(
                    [t.x, t.y, t.z],
                    spans
                        .attribute_of("origin", "xyz")
                        .or(Some(spans.name.clone())),
                ),
                rpy: Located::new(
                    rpy,
                    spans
                        .attribute_of("origin", "rpy")
                        .or(Some(spans.name.clone())),
                ),
                axes,
            },
            offset: None,
            limits: self.limits(j, kind),
            friction: joint.dynamics.map(|(damping, friction)| {
                Located::new(
                    Friction {
                        viscous: damping,
                        coulomb: friction,
                    },
                    spans.child("dynamics").map(|c| c.element.clone()),
                )
            }),
            actuated,
            span: Some(spans.element.clone()),
        }
    }

    /// The limits of joint `j`, taken from the attributes actually written.
    fn limits(&mut self, j: usize, kind: JointType) -> Option<Located<Limits>> {
        let joint = &self.joints[j];
        let spans = &self.index.joints[j];
        if !kind.is_single_dof() {
            return None;
        }
        let positional = joint.kind != U::Continuous;
        let Some(limit) = spans.child("limit") else {
            if positional {
                let word = if kind == JointType::Revolute {
                    "revolute"
                } else {
                    "prismatic"
                };
                self.diagnostics.push(
                    Diagnostic::error(format!("{word} joint `{}` has no <limit>", joint.name))
                        .at(Some(spans.name.clone()), "needs a <limit>")
                        .help(if kind == JointType::Revolute {
                            "URDF requires <limit lower=… upper=…/> here; a revolute joint without limits is type=\"continuous\""
                        } else {
                            "URDF requires <limit lower=… upper=…/> on prismatic joints"
                        }),
                );
            }
            return None;
        };
        let read = |name: &str| -> Option<f64> {
            limit
                .value(name)
                .and_then(|v| v.trim().parse::<f64>().ok())
                .filter(|v| v.is_finite())
        };
        Some(Located::new(
            Limits {
                lower: if positional { read("lower") } else { None },
                upper: if positional { read("upper") } else { None },
                velocity: read("velocity"),
                effort: read("effort"),
            },
            Some(limit.element.clone()),
        ))
    }

    /// `mimic` elements as couplings, chains resolved to their first leader through
    /// the mimics that apply (see [`Reader::mimic_applies`]).
    fn couplings(&self) -> Vec<CouplingDesc> {
        let by_name: HashMap<&str, usize> = self
            .joints
            .iter()
            .enumerate()
            .rev()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let direct = |j: usize| {
            let mimic = self.joints[j].mimic.as_ref()?;
            Some((
                mimic.joint.as_str(),
                mimic.multiplier.unwrap_or(1.0),
                mimic.offset.unwrap_or(0.0),
            ))
        };
        let mut out = Vec::new();
        for (f, joint) in self.joints.iter().enumerate() {
            let Some((mut leader, mut k, mut offset)) = direct(f) else {
                continue;
            };
            // q_f = k·q_l + o with q_l = k2·q_m + o2 gives q_f = k·k2·q_m + (k·o2 + o).
            let mut steps = 0;
            while let Some(&l) = by_name.get(leader) {
                if !self.mimic_applies(l) {
                    break;
                }
                let Some((next, k2, o2)) = direct(l) else {
                    break;
                };
                if steps > self.joints.len() || next == joint.name {
                    break;
                }
                offset += k * o2;
                k *= k2;
                leader = next;
                steps += 1;
            }
            let spans = &self.index.joints[f];
            out.push(CouplingDesc {
                follower: Located::new(joint.name.clone(), Some(spans.name.clone())),
                leader: Located::new(leader.to_string(), Some(spans.at("mimic", "joint"))),
                multiplier: Located::new(k, Some(spans.at("mimic", "multiplier"))),
                offset: Located::new(offset, Some(spans.at("mimic", "offset"))),
                span: spans.child("mimic").map(|c| c.element.clone()),
            });
        }
        out
    }
}

/// The rotation that turns a planar joint's frame so that its z axis is the
/// joint's axis (identity for other joints and for axes along +z). robot.toml's
/// planar joint moves in its frame's x-y plane.
fn planar_correction(joint: &document::Joint) -> Matrix3<f64> {
    if joint.kind != U::Planar {
        return Matrix3::identity();
    }
    let axis = Vector3::from(joint.axis);
    let norm = axis.norm();
    if norm.is_nan() || norm <= 1e-12 {
        return Matrix3::identity();
    }
    rotation_taking_z_to(&(axis / norm))
}

/// A rotation `R` with `R·z = n` (the shortest one; a half turn about x for `n = −z`).
pub fn rotation_taking_z_to(n: &Vector3<f64>) -> Matrix3<f64> {
    let z = Vector3::z();
    let cross = z.cross(n);
    let sin = cross.norm();
    let cos = z.dot(n);
    if sin < 1e-12 {
        return if cos > 0.0 {
            Matrix3::identity()
        } else {
            Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))
        };
    }
    Transform::rotation_about(&(cross / sin), sin.atan2(cos)).rotation
}

/// Roll, pitch, yaw with `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (URDF's convention);
/// at pitch ±π/2 the roll is taken as 0.
pub fn rpy_of(r: &Matrix3<f64>) -> [f64; 3] {
    let sp = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let pitch = sp.asin();
    if sp.abs() > 1.0 - 1e-12 {
        let yaw = (-r[(0, 1)]).atan2(r[(1, 1)]);
        return [0.0, pitch, yaw];
    }
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    [roll, pitch, yaw]
}

#[cfg(test)]
mod tests;

//! The URDF front end: reads a URDF document into a [`Description`], which the
//! shared validation and lowering turn into a [`Robot`](crate::Robot), exactly as
//! for robot.toml.
//!
//! The text is read twice: by urdf-rs for the model, and by roxmltree (in
//! `source`) for byte positions, so every diagnostic points at the element or
//! attribute at fault (urdf-rs keeps no positions). What URDF means, and how it
//! is mapped:
//!
//! - A link's `<inertial>` gives the mass, the centre of mass (`origin/xyz`) and
//!   the inertia tensor about the COM in the inertial frame, which `origin/rpy`
//!   rotates: the tensor in the link frame is `R·I·Rᵀ`. A link without
//!   `<inertial>` is massless.
//! - `fixed` joints stay fixed joints; lowering merges them into the parent body
//!   (masses add, the COM is the mass-weighted mean, inertias combine by the
//!   parallel-axis theorem), keeps the merged link's frame as a named frame and
//!   re-attaches the joints below it with composed origins.
//! - `revolute` and `prismatic` joints keep their limits (URDF requires a
//!   `<limit>` on them); `continuous` is a revolute joint without position
//!   limits. Axes are normalised here, silently, as URDF readers do; any
//!   direction is allowed, not only x, y or z.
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
//!   of mimics is resolved to its first leader.
//! - `<dynamics damping="…" friction="…"/>` is the joint's friction: `damping` the
//!   viscous and `friction` the Coulomb coefficient (absent attributes are 0). It is
//!   dropped where robot.toml allows no friction (composite joints, mimic followers)
//!   when both coefficients are zero, and reported there otherwise.
//! - Joints are listed depth first over the kinematic tree, children in file
//!   order, from the one root link (the link that is no joint's child): the order
//!   Pinocchio and RBDL use, which becomes the coordinate order.
//! - Names that are not identifiers (`base-link`) are rewritten (`base_link`)
//!   with a warning, since names become identifiers in generated code.

mod source;

use std::collections::HashMap;
use std::ops::Range;

use nalgebra::{Matrix3, Vector3};

use super::description::{
    CouplingDesc, Description, Geometry, InertialDesc, JointDesc, JointType, LinkDesc, Located,
};
use super::diagnostic::{Diagnostic, Diagnostics, SourceFile, Span};
use super::validate::is_identifier;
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

/// Reads URDF text into a validated robot; `name` is the file name shown in
/// diagnostics.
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
    let read = read(text);
    let source = SourceFile {
        name: name.to_string(),
        text: text.to_string(),
    };
    finish(source, read.description, read.diagnostics, read.complete)
}

/// Reads URDF text into a [`Description`] (not yet validated), with the
/// diagnostics met on the way.
pub fn read(text: &str) -> Read {
    let fail = |d: Diagnostic| Read {
        description: None,
        diagnostics: vec![d],
        complete: false,
    };
    let index = match source::index(text) {
        Ok(index) => index,
        Err(e) => return fail(Diagnostic::error(e.message).at(Some(e.span), e.label)),
    };
    let urdf = match urdf_rs::read_from_string(text) {
        Ok(urdf) => urdf,
        Err(e) => {
            let message = e.to_string();
            let span = locate_message(&message, text, &index);
            return fail(
                Diagnostic::error(format!("invalid URDF: {message}"))
                    .at(Some(span), "in here")
                    .help("see the URDF specification of links and joints"),
            );
        }
    };
    if urdf.links.len() != index.links.len() || urdf.joints.len() != index.joints.len() {
        return fail(
            Diagnostic::error("urdf-rs and the XML reader disagree on the links and joints")
                .at(Some(index.robot.clone()), "in this robot"),
        );
    }
    Reader::new(&urdf, &index).run()
}

/// Where urdf-rs's message points: a `[name]` of a joint or link it quotes,
/// else the robot element.
fn locate_message(message: &str, text: &str, index: &source::SourceIndex) -> Range<usize> {
    let quoted = message
        .split('[')
        .skip(1)
        .filter_map(|s| s.split(']').next());
    for name in quoted {
        let mut spans = index.joints.iter().chain(&index.links);
        if let Some(s) = spans.find(|s| text.get(s.name.clone()) == Some(name)) {
            return s.element.clone();
        }
    }
    index.robot.clone()
}

/// A name made into an identifier: every other character becomes `_`, and a
/// leading digit gets a `_` in front.
pub fn identifier(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if !out.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        out.insert(0, '_');
    }
    out
}

/// The state of reading one URDF model.
struct Reader<'a> {
    urdf: &'a urdf_rs::Robot,
    index: &'a source::SourceIndex,
    diagnostics: Vec<Diagnostic>,
    /// Link names as identifiers, by link index.
    link_names: Vec<String>,
    /// Joint names as identifiers, by joint index.
    joint_names: Vec<String>,
}

impl<'a> Reader<'a> {
    fn new(urdf: &'a urdf_rs::Robot, index: &'a source::SourceIndex) -> Self {
        Reader {
            urdf,
            index,
            diagnostics: Vec::new(),
            link_names: Vec::new(),
            joint_names: Vec::new(),
        }
    }

    fn run(mut self) -> Read {
        for (link, spans) in self.urdf.links.iter().zip(&self.index.links) {
            let (name, warning) = identifier_of(&link.name, &spans.name, "link");
            self.link_names.push(name);
            self.diagnostics.extend(warning);
        }
        for (joint, spans) in self.urdf.joints.iter().zip(&self.index.joints) {
            let (name, warning) = identifier_of(&joint.name, &spans.name, "joint");
            self.joint_names.push(name);
            self.diagnostics.extend(warning);
        }
        let order = self.joint_order();
        let floating_root = self.floating_root(&order);

        // Each joint's frame correction (planar joints about axes other than z) and,
        // from it, each link's: the rotation from URDF's link frame to the lowered one.
        let corrections: Vec<Matrix3<f64>> =
            self.urdf.joints.iter().map(planar_correction).collect();
        let mut link_turn = vec![Matrix3::identity(); self.urdf.links.len()];
        for (j, joint) in self.urdf.joints.iter().enumerate() {
            if let Some(c) = self
                .urdf
                .links
                .iter()
                .position(|l| l.name == joint.child.link)
            {
                link_turn[c] = corrections[j].transpose();
            }
        }
        let link_of: HashMap<&str, usize> = self
            .urdf
            .links
            .iter()
            .enumerate()
            .rev()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();

        let links: Vec<LinkDesc> = (0..self.urdf.links.len())
            .filter(|&l| Some(l) != floating_root.map(|(root, _)| root))
            .map(|l| self.link(l, &link_turn[l]))
            .collect();
        let mut joints = Vec::new();
        for &j in &order {
            if Some(j) == floating_root.map(|(_, joint)| joint) {
                continue;
            }
            let parent_turn = link_of
                .get(self.urdf.joints[j].parent.link.as_str())
                .map_or_else(Matrix3::identity, |&p| link_turn[p]);
            if let Some(joint) = self.joint(j, &parent_turn, &corrections[j]) {
                joints.push(joint);
            }
        }
        let couplings = self.couplings();
        let description = Description {
            name: Located::new(self.urdf.name.clone(), Some(self.index.robot_name.clone())),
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
        let file_order: Vec<usize> = (0..self.urdf.joints.len()).collect();
        let mut link_of = HashMap::new();
        for (i, link) in self.urdf.links.iter().enumerate() {
            if link_of.insert(link.name.as_str(), i).is_some() {
                return file_order;
            }
        }
        let mut children = vec![Vec::new(); self.urdf.links.len()];
        let mut has_parent = vec![false; self.urdf.links.len()];
        let mut child_of = Vec::with_capacity(self.urdf.joints.len());
        for (j, joint) in self.urdf.joints.iter().enumerate() {
            let (Some(&p), Some(&c)) = (
                link_of.get(joint.parent.link.as_str()),
                link_of.get(joint.child.link.as_str()),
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
        if order.len() == self.urdf.joints.len() {
            order
        } else {
            file_order
        }
    }

    /// `(root link, joint)` when the root is a massless link whose only joint is
    /// a floating joint at the identity: the robot then has a floating base.
    fn floating_root(&self, order: &[usize]) -> Option<(usize, usize)> {
        let &first = order.first()?;
        let joint = &self.urdf.joints[first];
        if joint.joint_type != urdf_rs::JointType::Floating
            || joint.origin.xyz.0 != [0.0; 3]
            || joint.origin.rpy.0 != [0.0; 3]
        {
            return None;
        }
        let root = self
            .urdf
            .links
            .iter()
            .position(|l| l.name == joint.parent.link)?;
        let from_root = self
            .urdf
            .joints
            .iter()
            .filter(|j| j.parent.link == joint.parent.link)
            .count();
        let i = &self.urdf.links[root].inertial;
        let massless = i.mass.value == 0.0
            && [
                i.inertia.ixx,
                i.inertia.iyy,
                i.inertia.izz,
                i.inertia.ixy,
                i.inertia.ixz,
                i.inertia.iyz,
            ]
            .iter()
            .all(|x| *x == 0.0);
        (from_root == 1 && massless && self.urdf.links.len() > 1).then_some((root, first))
    }

    /// Link `l` with its inertial data turned by `turn`.
    fn link(&self, l: usize, turn: &Matrix3<f64>) -> LinkDesc {
        let link = &self.urdf.links[l];
        let spans = &self.index.links[l];
        let inertial = match spans.child("inertial") {
            None => InertialDesc::massless(),
            Some(element) => {
                let i = &link.inertial;
                let pose = Transform::from_xyz_rpy(i.origin.xyz.0, i.origin.rpy.0);
                let t = &i.inertia;
                let tensor = Matrix3::new(
                    t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
                );
                // The tensor is given in the inertial frame: R·I·Rᵀ in the link frame.
                let r = turn * pose.rotation;
                let m = r * tensor * r.transpose();
                let com = turn * pose.translation;
                let whole = Some(element.element.clone());
                InertialDesc::Parameters {
                    mass: Located::new(
                        i.mass.value,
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
        };
        LinkDesc {
            name: Located::new(self.link_names[l].clone(), Some(spans.name.clone())),
            inertial,
            span: Some(spans.element.clone()),
        }
    }

    /// Joint `j`; `parent_turn` turns its parent link's frame, `correction` its own
    /// joint frame (planar joints).
    fn joint(
        &mut self,
        j: usize,
        parent_turn: &Matrix3<f64>,
        correction: &Matrix3<f64>,
    ) -> Option<JointDesc> {
        use urdf_rs::JointType as U;
        let joint = &self.urdf.joints[j];
        let spans = &self.index.joints[j];
        let name = self.joint_names[j].clone();
        let kind = match joint.joint_type {
            U::Revolute | U::Continuous => JointType::Revolute,
            U::Prismatic => JointType::Prismatic,
            U::Fixed => JointType::Fixed,
            U::Floating => JointType::Free,
            U::Planar => JointType::Planar,
            U::Spherical => JointType::Spherical,
        };
        let origin = Transform::from_xyz_rpy(joint.origin.xyz.0, joint.origin.rpy.0);
        let turned = Transform {
            rotation: parent_turn * origin.rotation * correction,
            translation: parent_turn * origin.translation,
        };
        let axis = Vector3::from(joint.axis.xyz.0);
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
        let link_name = |link: &str| {
            self.urdf
                .links
                .iter()
                .position(|l| l.name == link)
                .map_or_else(|| identifier(link), |l| self.link_names[l].clone())
        };
        let t = turned.translation;
        Some(JointDesc {
            name: Located::new(name, Some(spans.name.clone())),
            kind: Located::new(
                kind,
                spans.own.attribute("type").or(Some(spans.name.clone())),
            ),
            parent: Located::new(
                link_name(&joint.parent.link),
                Some(spans.at("parent", "link")),
            ),
            child: Located::new(
                link_name(&joint.child.link),
                Some(spans.at("child", "link")),
            ),
            geometry: Geometry::Origin {
                xyz: Located::new(
                    [t.x, t.y, t.z],
                    spans
                        .attribute_of("origin", "xyz")
                        .or(Some(spans.name.clone())),
                ),
                rpy: Located::new(
                    rpy_of(&turned.rotation),
                    spans
                        .attribute_of("origin", "rpy")
                        .or(Some(spans.name.clone())),
                ),
                axes,
            },
            offset: None,
            limits: self.limits(j, kind),
            friction: joint
                .dynamics
                .as_ref()
                .filter(|d| {
                    (kind.is_single_dof() && joint.mimic.is_none())
                        || d.damping != 0.0
                        || d.friction != 0.0
                })
                .map(|d| {
                    Located::new(
                        Friction {
                            viscous: d.damping,
                            coulomb: d.friction,
                        },
                        spans.child("dynamics").map(|c| c.element.clone()),
                    )
                }),
            // A mimic joint is driven through its leader, not by a motor of its own.
            actuated: joint
                .mimic
                .as_ref()
                .map(|_| Located::new(false, spans.child("mimic").map(|c| c.element.clone()))),
            span: Some(spans.element.clone()),
        })
    }

    /// The limits of joint `j`, taken from the attributes actually written.
    fn limits(&mut self, j: usize, kind: JointType) -> Option<Located<Limits>> {
        use urdf_rs::JointType as U;
        let joint = &self.urdf.joints[j];
        let spans = &self.index.joints[j];
        if !kind.is_single_dof() {
            return None;
        }
        let positional = joint.joint_type != U::Continuous;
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
                            "URDF requires <limit lower=… upper=… effort=… velocity=…/> here; a revolute joint without limits is type=\"continuous\""
                        } else {
                            "URDF requires <limit lower=… upper=… effort=… velocity=…/> on prismatic joints"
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

    /// `mimic` elements as couplings, chains resolved to their first leader.
    fn couplings(&self) -> Vec<CouplingDesc> {
        let by_name: HashMap<&str, usize> = self
            .urdf
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let direct = |j: usize| {
            let mimic = self.urdf.joints[j].mimic.as_ref()?;
            Some((
                mimic.joint.as_str(),
                mimic.multiplier.unwrap_or(1.0),
                mimic.offset.unwrap_or(0.0),
            ))
        };
        let mut out = Vec::new();
        for (f, joint) in self.urdf.joints.iter().enumerate() {
            let Some((mut leader, mut k, mut offset)) = direct(f) else {
                continue;
            };
            // q_f = k·q_l + o with q_l = k2·q_m + o2 gives q_f = k·k2·q_m + (k·o2 + o).
            let mut steps = 0;
            while let Some(&l) = by_name.get(leader) {
                let Some((next, k2, o2)) = direct(l) else {
                    break;
                };
                if steps > self.urdf.joints.len() || next == joint.name {
                    break;
                }
                offset += k * o2;
                k *= k2;
                leader = next;
                steps += 1;
            }
            let spans = &self.index.joints[f];
            let leader_name = by_name
                .get(leader)
                .map_or_else(|| identifier(leader), |&l| self.joint_names[l].clone());
            out.push(CouplingDesc {
                follower: Located::new(self.joint_names[f].clone(), Some(spans.name.clone())),
                leader: Located::new(leader_name, Some(spans.at("mimic", "joint"))),
                multiplier: Located::new(k, Some(spans.at("mimic", "multiplier"))),
                offset: Located::new(offset, Some(spans.at("mimic", "offset"))),
                span: spans.child("mimic").map(|c| c.element.clone()),
            });
        }
        out
    }
}

/// `name` as an identifier, with a warning when it had to be changed.
fn identifier_of(name: &str, span: &Span, what: &str) -> (String, Option<Diagnostic>) {
    if name.is_empty() || is_identifier(name) {
        return (name.to_string(), None);
    }
    let fixed = identifier(name);
    let warning = Diagnostic::warning(format!(
        "{what} name `{name}` is not an identifier; renamed `{fixed}`"
    ))
    .at(Some(span.clone()), format!("becomes `{fixed}`"))
    .help("names become identifiers in generated code: letters, digits and `_`");
    (fixed, Some(warning))
}

/// The rotation that turns a planar joint's frame so that its z axis is the
/// joint's axis (identity for other joints and for axes along +z). robot.toml's
/// planar joint moves in its frame's x-y plane.
fn planar_correction(joint: &urdf_rs::Joint) -> Matrix3<f64> {
    if joint.joint_type != urdf_rs::JointType::Planar {
        return Matrix3::identity();
    }
    let axis = Vector3::from(joint.axis.xyz.0);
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

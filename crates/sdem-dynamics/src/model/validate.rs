//! Validation of a [`Description`]: everything that must hold before lowering.
//!
//! Checks, in order (every failure is a diagnostic; all are collected):
//!
//! 1. the robot has a non-empty name, finite gravity and at least one link;
//! 2. link, joint, frame and loop names are non-empty text that can be a CSV column
//!    (see [`name_problem`]), unique in their kind; no frame has a link's name. Names
//!    are kept as written: backends mangle them where they become identifiers;
//! 3. inertial data: finite; mass ≥ 0; a pseudo-inertia symmetric and positive
//!    semi-definite. An inertia about the COM with a negative principal moment
//!    computes (inverse dynamics is defined for any symmetric tensor) and is loaded
//!    with a warning: against the robot's inertia scale `S` (the largest principal
//!    moment of any link), one below `−INDEFINITE_WARN·S` is called not positive
//!    semi-definite (the mass matrix may be indefinite), a smaller one negligible, and
//!    one within `ROUNDING·S` of zero is rounding, not reported. Warnings, too, for principal
//!    moments breaking the triangle inequality, for a mass below `TINY_MASS` of the
//!    heaviest link's, and for zero mass with non-zero inertia;
//! 4. joints: parent and child are known links and differ; geometry finite; the axes
//!    their type needs, each non-zero and unit (normalised with a warning when clearly
//!    meant, see [`check_axis`]); DH only on revolute, prismatic and fixed joints;
//!    offsets and limits only on single-DOF joints, limits ordered and non-negative
//!    where they are magnitudes; no actuated flag on fixed joints; friction finite
//!    and non-negative; friction on a joint without one coordinate is ignored with a
//!    warning (silently when zero), and a coupling follower's friction is carried
//!    onto its leader (a note; see [`lower`](super::lower));
//! 5. the tree: every link has at most one parent joint; no cycles; exactly one root
//!    (skipped when the front end dropped items, see `complete`); names generated
//!    by decomposition collide with nothing;
//! 6. frames: on known links, finite;
//! 7. couplings: between known joints, a follower follows one leader, does not lead,
//!    and is not its own leader; finite ratio and offset. A coupling whose follower or
//!    leader is not revolute or prismatic (a URDF `<mimic>` on a fixed joint, or one
//!    whose leader does not move), or whose leader does not exist, is ignored with a
//!    warning (see [`coupling_applies`]);
//! 8. loop closures: join two known, distinct frames on different bodies (after
//!    fixed joints are merged);
//! 9. ([`lint`], warnings on a description without errors) a joint that moves only links
//!    without mass or inertia, which makes the mass matrix singular; a robot with no
//!    mass at all gets one warning instead.

use std::collections::{HashMap, HashSet};

use nalgebra::{Matrix3, Matrix4, SymmetricEigen};

use super::description::{Description, Geometry, InertialDesc, JointDesc, JointType, Located};
use super::diagnostic::{did_you_mean, Diagnostic, Span};
use crate::robot::Base;

/// Length tolerance for an axis to count as unit.
pub const UNIT_TOLERANCE: f64 = 1e-9;
/// Axes whose length is this close to 1 are normalised with a warning.
pub const NORMALISE_TOLERANCE: f64 = 1e-3;
/// A principal moment within this fraction of the robot's inertia scale of zero (or a
/// triangle-inequality margin within it) is rounding, not an error of the author.
pub const ROUNDING: f64 = 1e-12;
/// A negative principal moment up to this fraction of the robot's inertia scale is
/// negligible; beyond it, the warning says the mass matrix may be indefinite.
pub const INDEFINITE_WARN: f64 = 1e-6;
/// A positive mass below this fraction of the heaviest link's mass gets a warning.
pub const TINY_MASS: f64 = 1e-5;

/// Validates a description; `complete` is false when the front end had to leave out
/// links or joints (the root-count check is then skipped). Returns all diagnostics,
/// errors and warnings, in no particular order.
pub fn validate(desc: &Description, complete: bool) -> Vec<Diagnostic> {
    let mut v = Validator::new(desc);
    v.top(complete);
    v.names();
    v.links();
    v.joints();
    let parent_joint = v.tree(complete);
    v.generated_names();
    v.frames();
    v.couplings();
    v.loops(&parent_joint);
    v.out
}

/// Warnings about a description that has no errors (check 9 above): joints that move
/// only massless links.
pub fn lint(desc: &Description) -> Vec<Diagnostic> {
    let mut v = Validator::new(desc);
    v.names();
    let parent_joint = v.tree(true);
    v.out.clear();
    v.massless(&parent_joint);
    v.out
}

/// What is wrong with a link, joint, frame or loop name, if anything: it must be
/// non-empty, without surrounding white space, control characters, `,` or `"`, so
/// that it can stand in a CSV header (`q_<joint>`) and a report as written. Any other
/// text is a name; generated code gets a mangled identifier for it.
pub fn name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("it is empty")
    } else if name.trim() != name {
        Some("it begins or ends with white space")
    } else if name.chars().any(char::is_control) {
        Some("it holds a control character")
    } else if name.contains(',') || name.contains('"') {
        Some("it holds `,` or `\"`, which cannot stand in a CSV header")
    } else {
        None
    }
}

/// Whether a coupling between joints of these types applies: both revolute or
/// prismatic. Others are ignored with a warning, and lowering leaves them out.
pub fn coupling_applies(follower: JointType, leader: JointType) -> bool {
    follower.is_single_dof() && leader.is_single_dof()
}

/// The verdict on one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisCheck {
    /// Unit length (within [`UNIT_TOLERANCE`]).
    Unit,
    /// Not unit, but clearly meant as a direction: length within
    /// [`NORMALISE_TOLERANCE`] of 1, or integer components (`[0, 0, 2]`).
    Normalise([f64; 3]),
    /// Non-finite components.
    NonFinite,
    /// Zero (or below 1e-12).
    Zero,
    /// Some other length: rejected; the normalised vector is offered as help.
    NotUnit([f64; 3]),
}

/// Classifies an axis by the documented rule.
pub fn check_axis(axis: [f64; 3]) -> AxisCheck {
    if axis.iter().any(|x| !x.is_finite()) {
        return AxisCheck::NonFinite;
    }
    let norm = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm < 1e-12 {
        return AxisCheck::Zero;
    }
    if (norm - 1.0).abs() <= UNIT_TOLERANCE {
        return AxisCheck::Unit;
    }
    let unit = axis.map(|x| x / norm);
    if (norm - 1.0).abs() <= NORMALISE_TOLERANCE || axis.iter().all(|x| x.fract() == 0.0) {
        AxisCheck::Normalise(unit)
    } else {
        AxisCheck::NotUnit(unit)
    }
}

struct Validator<'d> {
    desc: &'d Description,
    out: Vec<Diagnostic>,
    link_index: HashMap<&'d str, usize>,
    joint_index: HashMap<&'d str, usize>,
    /// The largest principal moment of any link's inertia about its COM, kg·m².
    inertia_scale: f64,
    /// The largest link mass, kg.
    mass_scale: f64,
}

/// The principal moments of a symmetric 3×3 tensor, ascending.
fn principal_moments(m: &Matrix3<f64>) -> [f64; 3] {
    let mut moments: Vec<f64> = SymmetricEigen::new(*m)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    moments.sort_by(f64::total_cmp);
    [moments[0], moments[1], moments[2]]
}

/// A number with 4 significant digits, for messages about values of any size.
pub fn format_significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{}", x + 0.0);
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-3..4).contains(&exponent) {
        let decimals = (3 - exponent).max(0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" {
            "0".to_string()
        } else {
            s
        }
    } else {
        let s = format!("{x:.3e}");
        match s.split_once('e') {
            Some((mantissa, exponent)) if mantissa.contains('.') => {
                let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
                format!("{mantissa}e{exponent}")
            }
            _ => s,
        }
    }
}

fn fmt_significant(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format_significant(*x)).collect();
    format!("[{}]", parts.join(", "))
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|x| x.is_finite())
}

fn fmt_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format_number(*x)).collect();
    format!("[{}]", parts.join(", "))
}

/// A vector with every digit needed to read it back exactly.
fn fmt_vec_exact(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{}", x + 0.0)).collect();
    format!("[{}]", parts.join(", "))
}

/// A number in the shortest form that reads back exactly, at most 6 significant digits
/// for messages.
fn format_number(x: f64) -> String {
    let short = format!("{x:.6}");
    let short = short.trim_end_matches('0').trim_end_matches('.');
    if short == "-0" {
        "0".to_string()
    } else {
        short.to_string()
    }
}

impl<'d> Validator<'d> {
    fn new(desc: &'d Description) -> Self {
        let mut inertia_scale = 0.0f64;
        let mut mass_scale = 0.0f64;
        for link in &desc.links {
            let inertia = link.inertial.inertia();
            let m = inertia.inertia_com;
            if m.iter().all(|x| x.is_finite()) && inertia.mass.is_finite() {
                inertia_scale = inertia_scale.max(principal_moments(&m)[2]);
                mass_scale = mass_scale.max(inertia.mass);
            }
        }
        Validator {
            desc,
            out: Vec::new(),
            link_index: HashMap::new(),
            joint_index: HashMap::new(),
            inertia_scale,
            mass_scale,
        }
    }

    fn push(&mut self, d: Diagnostic) {
        self.out.push(d);
    }

    fn need_finite(&mut self, values: &[f64], span: &Option<Span>, what: &str) {
        if !finite(values) {
            self.push(
                Diagnostic::error(format!("{what} is not finite"))
                    .at(span.clone(), "NaN or infinite")
                    .help("every number must be finite (no `nan` or `inf`)"),
            );
        }
    }

    fn top(&mut self, complete: bool) {
        let d = self.desc;
        if d.name.value.trim().is_empty() && d.name.span.is_some() {
            self.push(
                Diagnostic::error("the robot's name is empty")
                    .at(d.name.span.clone(), "empty name")
                    .help(
                        "give the robot a name: `name = \"my_robot\"` in robot.toml, \
                         `<robot name=\"my_robot\">` in URDF",
                    ),
            );
        }
        self.need_finite(&d.gravity.value, &d.gravity.span, "`gravity`");
        if d.links.is_empty() && complete {
            self.push(
                Diagnostic::error("the robot has no links")
                    .at(Some(0..0), "no link in this file")
                    .help(
                        "add a link with a name for every body: a `[[link]]` table in \
                         robot.toml, a `<link name=\"…\">` element in URDF",
                    ),
            );
        }
    }

    /// Identifier syntax and uniqueness within each kind of name.
    fn names(&mut self) {
        let d = self.desc;
        let kinds: [(&str, Vec<&'d Located<String>>); 4] = [
            ("link", d.links.iter().map(|l| &l.name).collect()),
            ("joint", d.joints.iter().map(|j| &j.name).collect()),
            ("frame", d.frames.iter().map(|f| &f.name).collect()),
            ("loop closure", d.loops.iter().map(|l| &l.name).collect()),
        ];
        for (what, names) in kinds {
            let mut seen: HashMap<&str, &Located<String>> = HashMap::new();
            for name in names {
                if let Some(problem) = name_problem(&name.value) {
                    self.push(
                        Diagnostic::error(format!(
                            "{what} name `{}` cannot be used: {problem}",
                            name.value
                        ))
                        .at(name.span.clone(), "this name")
                        .help("names are kept as written in reports and CSV headers (generated code mangles them); give it a plain name"),
                    );
                }
                if let Some(first) = seen.get(name.value.as_str()) {
                    let first_span = first.span.clone();
                    self.push(
                        Diagnostic::error(format!("duplicate {what} name `{}`", name.value))
                            .at(name.span.clone(), "defined again here")
                            .also(first_span, "first defined here")
                            .help(format!("every {what} needs its own name")),
                    );
                } else {
                    seen.insert(&name.value, name);
                }
            }
        }
        for (i, link) in d.links.iter().enumerate() {
            self.link_index.entry(&link.name.value).or_insert(i);
        }
        for (i, joint) in d.joints.iter().enumerate() {
            self.joint_index.entry(&joint.name.value).or_insert(i);
        }
        for frame in &d.frames {
            if let Some(&l) = self.link_index.get(frame.name.value.as_str()) {
                self.push(
                    Diagnostic::error(format!("frame `{}` has the name of a link", frame.name.value))
                        .at(frame.name.span.clone(), "frame name")
                        .also(d.links[l].name.span.clone(), "link of that name")
                        .help("a link merged by a fixed joint becomes a frame of its name, so frame and link names must differ"),
                );
            }
        }
    }

    fn links(&mut self) {
        for link in &self.desc.links {
            let name = &link.name.value;
            match &link.inertial {
                InertialDesc::Parameters { mass, com, inertia } => {
                    self.need_finite(
                        &[mass.value],
                        &mass.span,
                        &format!("the mass of link `{name}`"),
                    );
                    self.need_finite(
                        &com.value,
                        &com.span,
                        &format!("the centre of mass of link `{name}`"),
                    );
                    self.need_finite(
                        &inertia.value,
                        &inertia.span,
                        &format!("the inertia of link `{name}`"),
                    );
                    if mass.value < 0.0 {
                        self.push(
                            Diagnostic::error(format!("link `{name}` has negative mass"))
                                .at(
                                    mass.span.clone(),
                                    format!("{} kg", format_number(mass.value)),
                                )
                                .help("a mass must be zero or positive"),
                        );
                    }
                    if finite(&inertia.value) {
                        let [xx, yy, zz, xy, xz, yz] = inertia.value;
                        let m = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
                        self.inertia_tensor(name, &m, &inertia.span);
                    }
                    self.mass_size(name, mass, inertia);
                }
                InertialDesc::PseudoInertia(j) => {
                    let flat: Vec<f64> = j.value.iter().flatten().copied().collect();
                    self.need_finite(
                        &flat,
                        &j.span,
                        &format!("the pseudo-inertia of link `{name}`"),
                    );
                    if finite(&flat) {
                        self.pseudo_inertia(name, j);
                    }
                }
            }
        }
    }

    /// The policy on one inertia about the COM (check 3): warnings when indefinite
    /// (worded by size) or breaking the triangle inequality.
    fn inertia_tensor(&mut self, link: &str, m: &Matrix3<f64>, span: &Option<Span>) {
        let scale = self.inertia_scale;
        let rounding = ROUNDING * scale;
        let moments = principal_moments(m);
        let shown = fmt_significant(&moments);
        let largest = format_significant(scale);
        if moments[0] < -INDEFINITE_WARN * scale {
            self.push(
                Diagnostic::warning(format!("the inertia of link `{link}` is not positive semi-definite"))
                    .at(span.clone(), format!("principal moments {shown}"))
                    .help(format!("not physical: principal moments cannot be negative, and this one is more than {INDEFINITE_WARN:e} × the largest link moment ({largest} kg·m²); inverse dynamics computes, but the mass matrix may be indefinite, so forward dynamics and simulation may fail; note that `ixy`, `ixz`, `iyz` are tensor elements (−∫xy dm), as in URDF")),
            );
        } else if moments[0] < -rounding {
            self.push(
                Diagnostic::warning(format!("the inertia of link `{link}` is slightly indefinite"))
                    .at(span.clone(), format!("principal moments {shown}"))
                    .help(format!("a negative principal moment is not physical, but its size is within {INDEFINITE_WARN:e} × the largest link moment ({largest} kg·m²): negligible")),
            );
        } else if moments[0] + moments[1] < moments[2] - rounding.max(1e-9 * moments[2]) {
            self.push(
                Diagnostic::warning(format!(
                    "the inertia of link `{link}` violates the triangle inequality"
                ))
                .at(span.clone(), format!("principal moments {shown}"))
                .help("no rigid body has a principal moment larger than the sum of the other two"),
            );
        }
    }

    /// Warnings on the size of a link's mass (check 3): tiny against the heaviest link,
    /// or zero while the link has inertia.
    fn mass_size(&mut self, link: &str, mass: &Located<f64>, inertia: &Located<[f64; 6]>) {
        let m = mass.value;
        if m > 0.0 && m < TINY_MASS * self.mass_scale {
            self.push(
                Diagnostic::warning(format!("link `{link}` has a tiny mass"))
                    .at(mass.span.clone(), format!("{} kg", format_significant(m)))
                    .help(format!(
                        "below {TINY_MASS:e} × the heaviest link's {} kg: a placeholder? it makes the mass matrix ill-conditioned",
                        format_significant(self.mass_scale)
                    )),
            );
        } else if m == 0.0 && inertia.value.iter().any(|x| *x != 0.0) {
            self.push(
                Diagnostic::warning(format!("link `{link}` has inertia but no mass"))
                    .at(mass.span.clone(), "0 kg")
                    .also(inertia.span.clone(), "non-zero inertia")
                    .help("a body with rotational inertia has mass"),
            );
        }
    }

    fn pseudo_inertia(&mut self, link: &str, j: &Located<[[f64; 4]; 4]>) {
        let m = Matrix4::from_fn(|r, c| j.value[r][c]);
        let scale = m.abs().max().max(1.0);
        if (m - m.transpose()).abs().max() > 1e-9 * scale {
            self.push(
                Diagnostic::error(format!(
                    "the pseudo-inertia of link `{link}` is not symmetric"
                ))
                .at(j.span.clone(), "not symmetric")
                .help("a pseudo-inertia ∫ r̄ r̄ᵀ dm is a symmetric 4×4 matrix"),
            );
            return;
        }
        if m[(3, 3)] < 0.0 {
            self.push(
                Diagnostic::error(format!("link `{link}` has negative mass"))
                    .at(
                        j.span.clone(),
                        format!(
                            "the last diagonal element, the mass, is {}",
                            format_number(m[(3, 3)])
                        ),
                    )
                    .help("a mass must be zero or positive"),
            );
            return;
        }
        let min = SymmetricEigen::new(m).eigenvalues.min();
        if min < -1e-9 * scale {
            self.push(
                Diagnostic::error(format!(
                    "the pseudo-inertia of link `{link}` is not positive semi-definite"
                ))
                .at(
                    j.span.clone(),
                    format!("smallest eigenvalue {}", format_number(min)),
                )
                .help("a physically consistent body has a positive semi-definite pseudo-inertia"),
            );
        }
    }

    /// Finds a link by name; `message` starts the error, e.g. "unknown parent link".
    fn resolve_link(&mut self, name: &Located<String>, message: &str) -> Option<usize> {
        if let Some(&i) = self.link_index.get(name.value.as_str()) {
            return Some(i);
        }
        let names: Vec<&str> = self
            .desc
            .links
            .iter()
            .map(|l| l.name.value.as_str())
            .collect();
        let help = match did_you_mean(&name.value, names.iter().copied()) {
            Some(s) => format!("did you mean `{s}`?"),
            None => "every link must be declared with a [[link]] table".to_string(),
        };
        self.push(
            Diagnostic::error(format!("{message} `{}`", name.value))
                .at(name.span.clone(), "no link of this name")
                .help(help),
        );
        None
    }

    fn resolve_joint(&mut self, name: &Located<String>, role: &str) -> Option<usize> {
        if let Some(&i) = self.joint_index.get(name.value.as_str()) {
            return Some(i);
        }
        let names: Vec<&str> = self
            .desc
            .joints
            .iter()
            .map(|j| j.name.value.as_str())
            .collect();
        let help = match did_you_mean(&name.value, names.iter().copied()) {
            Some(s) => format!("did you mean `{s}`?"),
            None => "couplings name joints declared with [[joint]] tables".to_string(),
        };
        let diagnostic = if role == "leader" {
            // A coupling to nothing cannot apply: the follower moves on its own.
            Diagnostic::warning(format!(
                "unknown leader joint `{}`; the coupling is ignored",
                name.value
            ))
            .help(format!(
                "{help}; the follower is then a coordinate of its own"
            ))
        } else {
            Diagnostic::error(format!("unknown {role} joint `{}`", name.value)).help(help)
        };
        self.push(diagnostic.at(name.span.clone(), "no joint of this name"));
        None
    }

    fn joints(&mut self) {
        for joint in &self.desc.joints {
            self.joint(joint);
        }
    }

    fn joint(&mut self, joint: &'d JointDesc) {
        let name = &joint.name.value;
        let kind = joint.kind.value;
        let word = kind.keyword();
        match &joint.geometry {
            Geometry::Origin { xyz, rpy, axes } => {
                self.need_finite(&xyz.value, &xyz.span, &format!("`xyz` of joint `{name}`"));
                self.need_finite(&rpy.value, &rpy.span, &format!("`rpy` of joint `{name}`"));
                if axes.len() != kind.axis_count() {
                    self.push(
                        Diagnostic::error(format!(
                            "joint `{name}` has {} axes; {word} joints have {}",
                            axes.len(),
                            kind.axis_count()
                        ))
                        .at(joint.name.span.clone(), "this joint")
                        .help("give the joint the axes its type needs"),
                    );
                }
                for axis in axes {
                    self.axis(name, axis);
                }
            }
            Geometry::Dh(p) | Geometry::ModifiedDh(p) => {
                let v = p.value;
                self.need_finite(
                    &[v.a, v.alpha, v.d, v.theta],
                    &p.span,
                    &format!("the DH parameters of joint `{name}`"),
                );
                if !matches!(
                    kind,
                    JointType::Revolute | JointType::Prismatic | JointType::Fixed
                ) {
                    self.push(
                        Diagnostic::error(format!("{word} joints cannot use DH geometry"))
                            .at(p.span.clone(), "DH geometry")
                            .also(joint.kind.span.clone(), "composite joint type")
                            .help(
                                "place composite joints with `xyz` and `rpy`; their axes are fixed",
                            ),
                    );
                }
            }
        }
        if let Some(offset) = &joint.offset {
            self.need_finite(
                &[offset.value],
                &offset.span,
                &format!("the offset of joint `{name}`"),
            );
            if !kind.is_single_dof() && offset.value != 0.0 {
                self.push(
                    Diagnostic::error(format!("{word} joints take no `offset`"))
                        .at(offset.span.clone(), "offset")
                        .also(joint.kind.span.clone(), format!("{word} joint"))
                        .help("offsets apply to revolute and prismatic joints; place other joints with `xyz` and `rpy`"),
                );
            }
        }
        if let Some(limits) = &joint.limits {
            self.limits(joint, limits);
        }
        if let Some(friction) = &joint.friction {
            self.friction(joint, friction);
        }
        if let (Some(actuated), JointType::Fixed) = (&joint.actuated, kind) {
            self.push(
                Diagnostic::error("a fixed joint cannot be actuated")
                    .at(actuated.span.clone(), "has no coordinate to drive")
                    .help("remove `actuated` from fixed joints"),
            );
        }
    }

    fn axis(&mut self, joint: &str, axis: &Located<[f64; 3]>) {
        let shown = fmt_vec(&axis.value);
        match check_axis(axis.value) {
            AxisCheck::Unit => {}
            AxisCheck::NonFinite => self.need_finite(&axis.value, &axis.span, &format!("the axis of joint `{joint}`")),
            AxisCheck::Zero => self.push(
                Diagnostic::error(format!("the axis of joint `{joint}` is zero"))
                    .at(axis.span.clone(), "zero vector")
                    .help("an axis is a direction: write a unit vector such as `[0, 0, 1]`"),
            ),
            AxisCheck::Normalise(unit) => self.push(
                Diagnostic::warning(format!("the axis of joint `{joint}` is not a unit vector; normalised"))
                    .at(axis.span.clone(), format!("{shown} is used as {}", fmt_vec(&unit)))
                    .help(format!("write `{}` to silence this warning", fmt_vec_exact(&unit))),
            ),
            AxisCheck::NotUnit(unit) => self.push(
                Diagnostic::error(format!("the axis of joint `{joint}` is not a unit vector"))
                    .at(axis.span.clone(), format!("length {}", format_number(axis.value.iter().map(|x| x * x).sum::<f64>().sqrt())))
                    .help(format!("did you mean `{}`? only integer axes and lengths within 1e-3 of 1 are normalised", fmt_vec_exact(&unit))),
            ),
        }
    }

    fn limits(&mut self, joint: &JointDesc, limits: &Located<crate::robot::Limits>) {
        let name = &joint.name.value;
        let word = joint.kind.value.keyword();
        if !joint.kind.value.is_single_dof() {
            self.push(
                Diagnostic::error(format!("{word} joints take no `limits`"))
                    .at(limits.span.clone(), "limits")
                    .also(joint.kind.span.clone(), format!("{word} joint"))
                    .help("limits apply to the coordinate of a revolute or prismatic joint"),
            );
            return;
        }
        let l = limits.value;
        let values: Vec<f64> = [l.lower, l.upper, l.velocity, l.effort]
            .into_iter()
            .flatten()
            .collect();
        self.need_finite(&values, &limits.span, &format!("a limit of joint `{name}`"));
        if let (Some(lo), Some(hi)) = (l.lower, l.upper) {
            if lo > hi {
                self.push(
                    Diagnostic::error(format!("joint `{name}` has `lower` > `upper`"))
                        .at(
                            limits.span.clone(),
                            format!("{} > {}", format_number(lo), format_number(hi)),
                        )
                        .help("swap the bounds"),
                );
            }
        }
        for (what, value) in [("velocity", l.velocity), ("effort", l.effort)] {
            if let Some(x) = value.filter(|x| *x < 0.0) {
                self.push(
                    Diagnostic::error(format!("joint `{name}` has a negative {what} limit"))
                        .at(
                            limits.span.clone(),
                            format!("{what} = {}", format_number(x)),
                        )
                        .help(format!("the {what} limit is a magnitude: zero or positive")),
                );
            }
        }
    }

    fn friction(&mut self, joint: &JointDesc, friction: &Located<crate::robot::Friction>) {
        let name = &joint.name.value;
        let word = joint.kind.value.keyword();
        let f = friction.value;
        if !joint.kind.value.is_single_dof() {
            if f.viscous != 0.0 || f.coulomb != 0.0 {
                self.push(
                    Diagnostic::warning(format!("{word} joint `{name}` has friction; ignored"))
                        .at(friction.span.clone(), "friction")
                        .also(joint.kind.span.clone(), format!("{word} joint"))
                        .help(
                            "friction applies to the coordinate of a revolute or prismatic joint",
                        ),
                );
            }
            return;
        }
        for (what, x) in [("viscous", f.viscous), ("coulomb", f.coulomb)] {
            if !x.is_finite() {
                self.need_finite(
                    &[x],
                    &friction.span,
                    &format!("the {what} friction of joint `{name}`"),
                );
            } else if x < 0.0 {
                self.push(
                    Diagnostic::error(format!(
                        "joint `{name}` has a negative {what} friction coefficient"
                    ))
                    .at(
                        friction.span.clone(),
                        format!("{what} = {}", format_number(x)),
                    )
                    .help("friction dissipates energy: its coefficients are zero or positive"),
                );
            }
        }
        let d = self.desc;
        let joint_index = &self.joint_index;
        let coupling = d.couplings.iter().find(|c| {
            c.follower.value == *name
                && joint_index
                    .get(c.leader.value.as_str())
                    .is_some_and(|&l| coupling_applies(joint.kind.value, d.joints[l].kind.value))
        });
        if let (Some(c), true) = (coupling, f.viscous != 0.0 || f.coulomb != 0.0) {
            let k = c.multiplier.value;
            self.push(
                Diagnostic::note(format!(
                    "the friction of joint `{name}`, which follows `{}`, acts on `{}`",
                    c.leader.value, c.leader.value
                ))
                .at(friction.span.clone(), "friction of a follower")
                .also(c.follower.span.clone(), "the coupling that determines this joint")
                .help(format!(
                    "through q_{name} = k·q_{} + o (k = {}), it adds k²·viscous = {} to the leader's viscous and |k|·coulomb = {} to its Coulomb coefficient",
                    c.leader.value,
                    format_significant(k),
                    format_significant(k * k * f.viscous),
                    format_significant(k.abs() * f.coulomb)
                )),
            );
        }
    }

    /// Resolves parents and children and checks the tree's shape. Returns, for each
    /// link, the joint that carries it (if any).
    fn tree(&mut self, complete: bool) -> Vec<Option<usize>> {
        let d = self.desc;
        let mut parent_joint: Vec<Option<usize>> = vec![None; d.links.len()];
        let mut parent_link: Vec<Option<usize>> = vec![None; d.links.len()];
        let mut references_resolved = true;
        for (j, joint) in d.joints.iter().enumerate() {
            let parent = self.resolve_link(&joint.parent, "unknown parent link");
            let child = self.resolve_link(&joint.child, "unknown child link");
            let Some(c) = child else {
                references_resolved = false;
                continue;
            };
            if parent == Some(c) {
                self.push(
                    Diagnostic::error(format!(
                        "joint `{}` connects link `{}` to itself",
                        joint.name.value, joint.child.value
                    ))
                    .at(joint.child.span.clone(), "the child is the parent")
                    .also(joint.parent.span.clone(), "parent")
                    .help("a joint moves a child link relative to a different parent link"),
                );
                continue;
            }
            if let Some(first) = parent_joint[c] {
                self.push(
                    Diagnostic::error(format!("link `{}` has two parent joints", joint.child.value))
                        .at(joint.child.span.clone(), format!("second parent joint `{}`", joint.name.value))
                        .also(d.joints[first].child.span.clone(), format!("first parent joint `{}`", d.joints[first].name.value))
                        .help("in a tree every link has one parent; close kinematic loops with a [[loop]] closure between two frames"),
                );
                continue;
            }
            parent_joint[c] = Some(j);
            parent_link[c] = parent;
        }
        // Cycles: walk up from every link; a walk that returns to a link on itself is a cycle.
        let mut state = vec![0u8; d.links.len()]; // 0 unvisited, 1 on the current walk, 2 done
        let mut in_cycle = vec![false; d.links.len()];
        for start in 0..d.links.len() {
            let mut walk = Vec::new();
            let mut at = Some(start);
            while let Some(l) = at {
                if state[l] == 2 {
                    break;
                }
                if state[l] == 1 {
                    let pos = walk.iter().position(|&x| x == l).unwrap_or(0);
                    let cycle: Vec<usize> = walk[pos..].to_vec();
                    for &c in &cycle {
                        in_cycle[c] = true;
                    }
                    let mut joints: Vec<usize> =
                        cycle.iter().filter_map(|&c| parent_joint[c]).collect();
                    joints.sort_unstable();
                    if let Some(&last) = joints.last() {
                        let names: Vec<String> = joints
                            .iter()
                            .map(|&j| format!("`{}`", d.joints[j].name.value))
                            .collect();
                        self.push(
                            Diagnostic::error(format!("the joints {} form a cycle", names.join(", ")))
                                .at(d.joints[last].child.span.clone(), "this joint closes the cycle")
                                .help("joints must form a tree: write a closed chain as a tree plus a [[loop]] closure joining two frames"),
                        );
                    }
                    break;
                }
                state[l] = 1;
                walk.push(l);
                at = parent_link[l];
            }
            for l in walk {
                state[l] = 2;
            }
        }
        if complete && references_resolved {
            // Links declared again under a used name are reported as duplicates, not roots.
            let roots: Vec<usize> = (0..d.links.len())
                .filter(|&l| {
                    parent_joint[l].is_none()
                        && self.link_index.get(d.links[l].name.value.as_str()) == Some(&l)
                })
                .collect();
            if let Some((&first, rest)) = roots.split_first() {
                for &r in rest {
                    self.push(
                        Diagnostic::error(format!("link `{}` is a second root", d.links[r].name.value))
                            .at(d.links[r].name.span.clone(), "no joint has this link as its child")
                            .also(d.links[first].name.span.clone(), "the first root")
                            .help(format!(
                                "a robot has one root link; connect `{}` with a [[joint]] whose `child` it is",
                                d.links[r].name.value
                            )),
                    );
                }
            } else if !d.links.is_empty() && !in_cycle.iter().any(|&c| c) {
                self.push(
                    Diagnostic::error("the robot has no root link")
                        .at(Some(0..0), "every link is a child"),
                );
            }
        }
        parent_joint
    }

    /// Names that decomposition generates must not collide with declared ones.
    fn generated_names(&mut self) {
        let d = self.desc;
        let mut taken: HashSet<&str> = d.joints.iter().map(|j| j.name.value.as_str()).collect();
        taken.extend(d.links.iter().map(|l| l.name.value.as_str()));
        let mut generated: HashMap<String, &Located<String>> = HashMap::new();
        let mut check = |v: &mut Self, name: String, owner: &'d Located<String>| {
            if taken.contains(name.as_str()) {
                v.push(
                    Diagnostic::error(format!("`{}` decomposes into `{name}`, a name already in use", owner.value))
                        .at(owner.span.clone(), format!("generates `{name}`"))
                        .help("composite joints name their parts `<joint>_<suffix>`; rename the joint or the link or joint it collides with"),
                );
            } else if let Some(other) = generated.get(&name) {
                let other_span = other.span.clone();
                v.push(
                    Diagnostic::error(format!(
                        "`{}` decomposes into `{name}`, which another joint also generates",
                        owner.value
                    ))
                    .at(owner.span.clone(), format!("generates `{name}`"))
                    .also(other_span, "also generated here")
                    .help("rename one of the joints"),
                );
            } else {
                generated.insert(name, owner);
            }
        };
        for joint in &d.joints {
            for suffix in component_suffixes(joint.kind.value) {
                check(self, format!("{}_{suffix}", joint.name.value), &joint.name);
            }
        }
        if d.base.value == Base::Floating {
            let children: HashSet<&str> = d.joints.iter().map(|j| j.child.value.as_str()).collect();
            if let Some(root) = d
                .links
                .iter()
                .find(|l| !children.contains(l.name.value.as_str()))
            {
                for suffix in component_suffixes(JointType::Free) {
                    let name = format!("{}_{suffix}", root.name.value);
                    if taken.contains(name.as_str()) || generated.contains_key(&name) {
                        self.push(
                            Diagnostic::error(format!("the floating base generates `{name}`, a name already in use"))
                                .at(root.name.span.clone(), "the root link")
                                .also(d.base.span.clone(), "floating base")
                                .help("the floating base's joints are named `<root>_px` … `<root>_rz`; rename the root link or the colliding joint or link"),
                        );
                    }
                }
            }
            if let Some(link) = d.links.iter().find(|l| l.name.value == WORLD) {
                self.push(
                    Diagnostic::error(format!(
                        "a floating-base robot cannot have a link named `{WORLD}`"
                    ))
                    .at(link.name.span.clone(), "reserved with a floating base")
                    .also(d.base.span.clone(), "floating base")
                    .help(format!(
                        "the world body is called `{WORLD}`; rename this link"
                    )),
                );
            }
        }
    }

    /// Warns about joints whose whole subtree has neither mass nor inertia.
    fn massless(&mut self, parent_joint: &[Option<usize>]) {
        let d = self.desc;
        let has_inertia = |l: usize| match &d.links[l].inertial {
            InertialDesc::Parameters { mass, inertia, .. } => {
                mass.value != 0.0 || inertia.value.iter().any(|x| *x != 0.0)
            }
            InertialDesc::PseudoInertia(j) => j.value.iter().flatten().any(|x| *x != 0.0),
        };
        let link_index = self.link_index.clone();
        let parent_of = |l: usize| {
            parent_joint[l].and_then(|j| link_index.get(d.joints[j].parent.value.as_str()).copied())
        };
        let mut heavy = vec![false; d.links.len()];
        for l in (0..d.links.len()).filter(|&l| has_inertia(l)) {
            let mut at = Some(l);
            let mut steps = 0;
            while let Some(x) = at {
                if heavy[x] || steps > d.links.len() {
                    break;
                }
                heavy[x] = true;
                steps += 1;
                at = parent_of(x);
            }
        }
        if !heavy.iter().any(|&h| h) {
            if !d.joints.is_empty() {
                self.push(
                    Diagnostic::warning("no link has mass or inertia")
                        .at(d.name.span.clone(), "a massless robot")
                        .help("kinematics is unaffected, but the dynamics of a massless robot are singular"),
                );
            }
            return;
        }
        let coupled: HashSet<&str> = d
            .couplings
            .iter()
            .flat_map(|c| [c.follower.value.as_str(), c.leader.value.as_str()])
            .collect();
        let moving = |j: usize| d.joints[j].kind.value != JointType::Fixed;
        // Whether link `l` lies below link `top` (or is it).
        let below = |mut l: usize, top: usize| {
            for _ in 0..=d.links.len() {
                if l == top {
                    return true;
                }
                match parent_of(l) {
                    Some(p) => l = p,
                    None => return false,
                }
            }
            false
        };
        for (c, pj) in parent_joint.iter().enumerate() {
            let Some(j) = *pj else { continue };
            let joint = &d.joints[j];
            if !moving(j) || heavy[c] || coupled.contains(joint.name.value.as_str()) {
                continue;
            }
            // Report the topmost moving joint of each massless subtree only.
            let mut at = parent_of(c);
            let mut topmost = true;
            while let Some(l) = at {
                if parent_joint[l].is_some_and(moving) {
                    topmost = heavy[l];
                    break;
                }
                at = parent_of(l);
            }
            if !topmost {
                continue;
            }
            let others: Vec<String> = (0..d.links.len())
                .filter(|&l| l != c && below(l, c))
                .filter_map(|l| parent_joint[l].filter(|&k| moving(k)))
                .map(|k| format!("`{}`", d.joints[k].name.value))
                .collect();
            let which = if others.is_empty() {
                format!("`{}`", joint.name.value)
            } else {
                format!("`{}` and {}", joint.name.value, others.join(", "))
            };
            self.push(
                Diagnostic::warning(format!("joint `{}` moves only massless links", joint.name.value))
                    .at(joint.name.span.clone(), "nothing below this joint has mass or inertia")
                    .help(format!(
                        "the mass matrix is singular in the coordinates of {which}: forward dynamics and simulation fail, inverse dynamics and kinematics do not; give `{}` (or a link below it) mass and inertia, or make the joint fixed",
                        joint.child.value
                    )),
            );
        }
    }

    fn frames(&mut self) {
        for frame in &self.desc.frames {
            let name = &frame.name.value;
            self.resolve_link(
                &frame.link,
                &format!("frame `{name}` is on an unknown link"),
            );
            self.need_finite(
                &frame.xyz.value,
                &frame.xyz.span,
                &format!("`xyz` of frame `{name}`"),
            );
            self.need_finite(
                &frame.rpy.value,
                &frame.rpy.span,
                &format!("`rpy` of frame `{name}`"),
            );
        }
    }

    fn couplings(&mut self) {
        let d = self.desc;
        let mut followed: HashMap<usize, &Located<String>> = HashMap::new();
        let mut resolved = Vec::new();
        for c in &d.couplings {
            self.need_finite(
                &[c.multiplier.value],
                &c.multiplier.span,
                "the coupling's `multiplier`",
            );
            self.need_finite(&[c.offset.value], &c.offset.span, "the coupling's `offset`");
            let follower = self.resolve_joint(&c.follower, "follower");
            let leader = self.resolve_joint(&c.leader, "leader");
            let (Some(f), Some(l)) = (follower, leader) else {
                continue;
            };
            let (fk, lk) = (d.joints[f].kind.value, d.joints[l].kind.value);
            if !coupling_applies(fk, lk) {
                let (role, name, kind) = if fk.is_single_dof() {
                    ("its leader", &c.leader, lk)
                } else {
                    ("it", &c.follower, fk)
                };
                self.push(
                    Diagnostic::warning(format!(
                        "the coupling of `{}` to `{}` is ignored: {role} is a {} joint",
                        c.follower.value,
                        c.leader.value,
                        kind.keyword()
                    ))
                    .at(c.span.clone().or(name.span.clone()), "ignored")
                    .also(name.span.clone(), format!("{} joint", kind.keyword()))
                    .help("a coupling relates the coordinates of two revolute or prismatic joints; the other joint moves (or stays) as its own type says"),
                );
                continue;
            }
            if f == l {
                self.push(
                    Diagnostic::error(format!("joint `{}` cannot follow itself", c.follower.value))
                        .at(c.leader.span.clone(), "same as the follower")
                        .help("a coupling relates two different joints"),
                );
                continue;
            }
            if let Some(first) = followed.get(&f) {
                let first_span = first.span.clone();
                self.push(
                    Diagnostic::error(format!("joint `{}` follows two leaders", c.follower.value))
                        .at(c.follower.span.clone(), "second coupling")
                        .also(first_span, "first coupling")
                        .help("a follower's coordinate is determined by one coupling"),
                );
                continue;
            }
            followed.insert(f, &c.follower);
            resolved.push((l, &c.leader));
        }
        for (l, leader) in resolved {
            if followed.contains_key(&l) {
                self.push(
                    Diagnostic::error(format!(
                        "joint `{}` leads a coupling but is itself a follower",
                        leader.value
                    ))
                    .at(leader.span.clone(), "a follower")
                    .help("couple the follower to the independent joint at the start of the chain"),
                );
            }
        }
    }

    fn loops(&mut self, parent_joint: &[Option<usize>]) {
        let d = self.desc;
        // Frames a loop may name: declared frames and links merged by fixed joints.
        let mut frame_link: HashMap<&str, usize> = HashMap::new();
        for frame in &d.frames {
            if let Some(&l) = self.link_index.get(frame.link.value.as_str()) {
                frame_link.entry(&frame.name.value).or_insert(l);
            }
        }
        for (l, pj) in parent_joint.iter().enumerate() {
            if let Some(j) = pj {
                if d.joints[*j].kind.value == JointType::Fixed {
                    frame_link.entry(&d.links[l].name.value).or_insert(l);
                }
            }
        }
        let link_index = self.link_index.clone();
        let host = |mut l: usize| {
            for _ in 0..=d.links.len() {
                match parent_joint[l] {
                    Some(j) if d.joints[j].kind.value == JointType::Fixed => {
                        match link_index.get(d.joints[j].parent.value.as_str()) {
                            Some(&p) => l = p,
                            None => break,
                        }
                    }
                    _ => break,
                }
            }
            l
        };
        for lp in &d.loops {
            let mut ends = Vec::new();
            for end in [&lp.frame_a, &lp.frame_b] {
                match frame_link.get(end.value.as_str()) {
                    Some(&l) => ends.push(l),
                    None => {
                        let help = if self.link_index.contains_key(end.value.as_str()) {
                            format!("`{}` is a link; declare a [[frame]] on it and name that frame here", end.value)
                        } else {
                            let names: Vec<&str> = frame_link.keys().copied().collect();
                            let mut names = names;
                            names.sort_unstable();
                            match did_you_mean(&end.value, names.iter().copied()) {
                                Some(s) => format!("did you mean `{s}`?"),
                                None => "loop closures join frames declared with [[frame]] tables"
                                    .to_string(),
                            }
                        };
                        self.push(
                            Diagnostic::error(format!(
                                "loop closure `{}` names an unknown frame `{}`",
                                lp.name.value, end.value
                            ))
                            .at(end.span.clone(), "no frame of this name")
                            .help(help),
                        );
                    }
                }
            }
            if lp.frame_a.value == lp.frame_b.value {
                self.push(
                    Diagnostic::error(format!(
                        "loop closure `{}` joins frame `{}` to itself",
                        lp.name.value, lp.frame_a.value
                    ))
                    .at(lp.frame_b.span.clone(), "same frame as `frame_a`")
                    .help("a loop closure joins two frames on different bodies"),
                );
                continue;
            }
            if let [a, b] = ends[..] {
                let (ha, hb) = (host(a), host(b));
                if ha == hb {
                    self.push(
                        Diagnostic::error(format!(
                            "loop closure `{}` joins body `{}` to itself",
                            lp.name.value, d.links[ha].name.value
                        ))
                        .at(lp.frame_b.span.clone(), format!("on body `{}`", d.links[ha].name.value))
                        .also(lp.frame_a.span.clone(), format!("also on body `{}`", d.links[ha].name.value))
                        .help("both frames are on one rigid body (fixed joints merge links): a loop must join two different bodies"),
                    );
                }
            }
        }
    }
}

/// The name of the world body of a floating-base robot.
pub const WORLD: &str = "world";

/// The suffixes of a composite joint's components (empty for single-DOF and fixed joints).
pub fn component_suffixes(kind: JointType) -> &'static [&'static str] {
    match kind {
        JointType::Spherical => &["x", "y", "z"],
        JointType::Universal => &["1", "2"],
        JointType::Cylindrical => &["p", "r"],
        JointType::Planar => &["x", "y", "r"],
        JointType::Free => &["px", "py", "pz", "rx", "ry", "rz"],
        JointType::Revolute | JointType::Prismatic | JointType::Fixed => &[],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_significant_digits() {
        assert_eq!(name_problem("shoulder_1"), None);
        assert_eq!(name_problem("0"), None);
        assert_eq!(name_problem("base_link-base_fixed_joint"), None);
        assert_eq!(name_problem("tip joint"), None);
        assert!(name_problem("").is_some());
        assert!(name_problem(" a").is_some());
        assert!(name_problem("a,b").is_some());
        assert!(name_problem("a\nb").is_some());
        assert_eq!(format_significant(1.23456e-8), "1.235e-8");
        assert_eq!(format_significant(-2.5e-9), "-2.5e-9");
        assert_eq!(format_significant(1e-6), "1e-6");
        assert_eq!(format_significant(0.5), "0.5");
        assert_eq!(format_significant(0.012346), "0.01235");
        assert_eq!(format_significant(1234.56), "1235");
        assert_eq!(format_significant(12345.6), "1.235e4");
        assert_eq!(format_significant(12.0), "12");
        assert_eq!(format_significant(0.0), "0");
    }

    #[test]
    fn axis_rule() {
        assert_eq!(check_axis([0.0, 0.0, 1.0]), AxisCheck::Unit);
        assert_eq!(
            check_axis([0.0, 0.0, 2.0]),
            AxisCheck::Normalise([0.0, 0.0, 1.0])
        );
        assert_eq!(
            check_axis([0.0, 0.0, 1.0005]),
            AxisCheck::Normalise([0.0, 0.0, 1.0])
        );
        assert!(matches!(check_axis([0.3, 0.4, 0.0]), AxisCheck::NotUnit(_)));
        assert_eq!(check_axis([0.0, 0.0, 0.0]), AxisCheck::Zero);
        assert_eq!(check_axis([f64::NAN, 0.0, 1.0]), AxisCheck::NonFinite);
        match check_axis([1.0, 1.0, 0.0]) {
            AxisCheck::Normalise(u) => assert!((u[0] - 0.5f64.sqrt()).abs() < 1e-15),
            other => panic!("{other:?}"),
        }
    }
}

//! Writes a [`Description`] as robot.toml text (the format of `docs/robot-toml.md`).
//!
//! The output is deterministic: items in the description's order, keys in a
//! fixed order, numbers in Rust's shortest form that reads back to the same
//! `f64`, so reading the text back gives the same description values. Defaults
//! are written out only where they carry meaning (an all-zero inertial block of
//! a massless link is left out).
//!
//! ```
//! use sdem_dynamics::model::{self, toml_writer, urdf};
//! let text = r#"<robot name="r"><link name="a"/><link name="b"/>
//!   <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
//! let description = urdf::read(text).description.unwrap();
//! let toml = toml_writer::write(&description, Some("r.urdf"));
//! assert!(toml.contains("type = \"revolute\""));
//! let robot = model::from_toml_str("r.toml", &toml).unwrap().robot;
//! assert_eq!(robot.dof(), 1);
//! ```

use std::fmt::Write;

use super::description::{
    CouplingDesc, Description, FrameDesc, Geometry, InertialDesc, JointDesc, LinkDesc, LoopDesc,
};
use crate::robot::{Base, Limits, LoopKind};

/// The robot.toml text of `description`; `origin`, if given, is named in a
/// header comment as the file it was imported from.
pub fn write(description: &Description, origin: Option<&str>) -> String {
    let mut out = String::new();
    if let Some(origin) = origin {
        let origin: String = origin.chars().filter(|c| !c.is_control()).collect();
        let _ = writeln!(out, "# Imported from {origin} by `sdem import`.");
        out.push('\n');
    }
    let _ = writeln!(out, "name = {}", string(&description.name.value));
    let _ = writeln!(out, "gravity = {}", vector(&description.gravity.value));
    let base = match description.base.value {
        Base::Fixed => "fixed",
        Base::Floating => "floating",
    };
    let _ = writeln!(out, "base = \"{base}\"");
    for link in &description.links {
        write_link(&mut out, link);
    }
    for joint in &description.joints {
        write_joint(&mut out, joint);
    }
    for frame in &description.frames {
        write_frame(&mut out, frame);
    }
    for coupling in &description.couplings {
        write_coupling(&mut out, coupling);
    }
    for closure in &description.loops {
        write_loop(&mut out, closure);
    }
    out
}

fn write_link(out: &mut String, link: &LinkDesc) {
    let _ = writeln!(out, "\n[[link]]\nname = {}", string(&link.name.value));
    match &link.inertial {
        InertialDesc::Parameters { mass, com, inertia } => {
            let massless = mass.value == 0.0
                && com.value == [0.0; 3]
                && inertia.value.iter().all(|x| *x == 0.0);
            if massless {
                return;
            }
            let [xx, yy, zz, xy, xz, yz] = inertia.value;
            let _ = writeln!(out, "mass = {}", number(mass.value));
            let _ = writeln!(out, "com = {}", vector(&com.value));
            let _ = writeln!(
                out,
                "inertia = {{ ixx = {}, iyy = {}, izz = {}, ixy = {}, ixz = {}, iyz = {} }}",
                number(xx),
                number(yy),
                number(zz),
                number(xy),
                number(xz),
                number(yz)
            );
        }
        InertialDesc::PseudoInertia(j) => {
            let rows: Vec<String> = j.value.iter().map(vector).collect();
            let _ = writeln!(out, "pseudo_inertia = [{}]", rows.join(", "));
        }
    }
}

fn write_joint(out: &mut String, joint: &JointDesc) {
    let _ = writeln!(out, "\n[[joint]]\nname = {}", string(&joint.name.value));
    let _ = writeln!(out, "type = \"{}\"", joint.kind.value.keyword());
    let _ = writeln!(out, "parent = {}", string(&joint.parent.value));
    let _ = writeln!(out, "child = {}", string(&joint.child.value));
    match &joint.geometry {
        Geometry::Origin { xyz, rpy, axes } => {
            if xyz.value != [0.0; 3] {
                let _ = writeln!(out, "xyz = {}", vector(&xyz.value));
            }
            if rpy.value != [0.0; 3] {
                let _ = writeln!(out, "rpy = {}", vector(&rpy.value));
            }
            match axes.as_slice() {
                [] => {}
                [axis] => {
                    let _ = writeln!(out, "axis = {}", vector(&axis.value));
                }
                many => {
                    let axes: Vec<String> = many.iter().map(|a| vector(&a.value)).collect();
                    let _ = writeln!(out, "axes = [{}]", axes.join(", "));
                }
            }
        }
        Geometry::Dh(p) | Geometry::ModifiedDh(p) => {
            let key = if matches!(joint.geometry, Geometry::Dh(_)) {
                "dh"
            } else {
                "mdh"
            };
            let p = p.value;
            let _ = writeln!(
                out,
                "{key} = {{ a = {}, alpha = {}, d = {}, theta = {} }}",
                number(p.a),
                number(p.alpha),
                number(p.d),
                number(p.theta)
            );
        }
    }
    if let Some(offset) = &joint.offset {
        let _ = writeln!(out, "offset = {}", number(offset.value));
    }
    if let Some(limits) = &joint.limits {
        if let Some(text) = limits_table(&limits.value) {
            let _ = writeln!(out, "limits = {text}");
        }
    }
    if let Some(actuated) = &joint.actuated {
        let _ = writeln!(out, "actuated = {}", actuated.value);
    }
    if let Some(friction) = &joint.friction {
        let f = friction.value;
        let _ = writeln!(
            out,
            "friction = {{ viscous = {}, coulomb = {} }}",
            number(f.viscous),
            number(f.coulomb)
        );
    }
}

/// `{ lower = …, … }` with the bounds that are set, or `None` if none is.
fn limits_table(limits: &Limits) -> Option<String> {
    let entries: Vec<String> = [
        ("lower", limits.lower),
        ("upper", limits.upper),
        ("velocity", limits.velocity),
        ("effort", limits.effort),
    ]
    .into_iter()
    .filter_map(|(key, value)| value.map(|v| format!("{key} = {}", number(v))))
    .collect();
    (!entries.is_empty()).then(|| format!("{{ {} }}", entries.join(", ")))
}

fn write_frame(out: &mut String, frame: &FrameDesc) {
    let _ = writeln!(out, "\n[[frame]]\nname = {}", string(&frame.name.value));
    let _ = writeln!(out, "link = {}", string(&frame.link.value));
    if frame.xyz.value != [0.0; 3] {
        let _ = writeln!(out, "xyz = {}", vector(&frame.xyz.value));
    }
    if frame.rpy.value != [0.0; 3] {
        let _ = writeln!(out, "rpy = {}", vector(&frame.rpy.value));
    }
}

fn write_coupling(out: &mut String, coupling: &CouplingDesc) {
    let _ = writeln!(
        out,
        "\n[[coupling]]\nfollower = {}",
        string(&coupling.follower.value)
    );
    let _ = writeln!(out, "leader = {}", string(&coupling.leader.value));
    let _ = writeln!(out, "multiplier = {}", number(coupling.multiplier.value));
    let _ = writeln!(out, "offset = {}", number(coupling.offset.value));
}

fn write_loop(out: &mut String, closure: &LoopDesc) {
    let _ = writeln!(out, "\n[[loop]]\nname = {}", string(&closure.name.value));
    let _ = writeln!(out, "frame_a = {}", string(&closure.frame_a.value));
    let _ = writeln!(out, "frame_b = {}", string(&closure.frame_b.value));
    let kind = match closure.kind.value {
        LoopKind::Point => "point",
        LoopKind::Revolute => "revolute",
        LoopKind::Weld => "weld",
    };
    let _ = writeln!(out, "kind = \"{kind}\"");
}

/// A TOML float that reads back to exactly `x` (`-0.0` is written `0.0`).
fn number(x: f64) -> String {
    if x == 0.0 {
        return "0.0".to_string();
    }
    // `{:?}` is the shortest text that parses back to the same f64, and always
    // has a `.` or an exponent, so TOML reads it as a float.
    format!("{x:?}")
}

fn vector<const N: usize>(v: &[f64; N]) -> String {
    let items: Vec<String> = v.iter().map(|x| number(*x)).collect();
    format!("[{}]", items.join(", "))
}

/// A TOML basic string.
fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly() {
        for x in [
            0.1,
            -1.5e-7,
            1e21,
            123456.789,
            std::f64::consts::PI,
            -0.0,
            3.0,
        ] {
            let text = number(x);
            let back: f64 = text.parse().unwrap();
            assert_eq!(back, if x == 0.0 { 0.0 } else { x }, "{text}");
            assert!(text.contains('.') || text.contains('e'), "{text}");
        }
    }

    #[test]
    fn strings_are_escaped() {
        assert_eq!(string("a\"b\\c\n"), "\"a\\\"b\\\\c\\n\"");
        assert_eq!(string("\u{1}"), "\"\\u0001\"");
    }
}

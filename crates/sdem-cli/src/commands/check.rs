//! `sdem check robot.toml`: validate a description and summarise the model.
//!
//! Prints the kinematic tree, the degrees of freedom and tables of joints, frames,
//! couplings and loop closures to stdout; diagnostics go to stderr. Exits 0 for a
//! valid model (warnings allowed), 1 otherwise.

use std::fmt::Write;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use sdem_dynamics::model::{self, RenderOptions};
use sdem_dynamics::{Base, JointKind, LoopKind, Robot};

/// Arguments of `sdem check`.
#[derive(clap::Args)]
pub struct Args {
    /// The robot description (robot.toml).
    pub path: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
}

/// Runs the command.
pub fn run(args: &Args) -> ExitCode {
    let options = RenderOptions {
        color: std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
        width: 100,
    };
    match model::load_with(&args.path, &args.load.options()) {
        Ok(loaded) => {
            if !loaded.warnings.items.is_empty() {
                eprint!("{}", loaded.warnings.render(options));
            }
            print!("{}", summary(&loaded.robot));
            ExitCode::SUCCESS
        }
        Err(diagnostics) => {
            eprint!("{}", diagnostics.render(options));
            ExitCode::from(1)
        }
    }
}

/// A number with at most 4 decimals, trailing zeros dropped.
fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn vec3(v: &nalgebra::Vector3<f64>) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

fn kind(k: JointKind) -> &'static str {
    match k {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

/// The text `sdem check` prints for a valid robot.
pub fn summary(robot: &Robot) -> String {
    let mut out = String::new();
    let base = match robot.base {
        Base::Fixed => "fixed base",
        Base::Floating => "floating base",
    };
    let _ = writeln!(
        out,
        "robot `{}`: {} DOF ({} joints), {base}, gravity {}",
        robot.name,
        robot.dof(),
        robot.joints.len(),
        vec3(&robot.gravity)
    );
    out.push_str("\nkinematic tree:\n");
    let _ = writeln!(out, "{}", robot.bodies[0].name);
    tree(robot, 0, "", &mut out);

    out.push_str("\njoints:\n");
    joints_table(robot, &mut out);

    if !robot.frames.is_empty() {
        out.push_str("\nframes:\n");
        let mut rows = vec![[
            "name".to_string(),
            "body".to_string(),
            "position".to_string(),
        ]];
        for f in &robot.frames {
            rows.push([
                f.name.clone(),
                robot.bodies[f.body].name.clone(),
                vec3(&f.transform.translation),
            ]);
        }
        table(&rows, &mut out);
    }
    if !robot.couplings.is_empty() {
        out.push_str("\ncouplings:\n");
        for c in &robot.couplings {
            let _ = writeln!(
                out,
                "  {} = {} · {} + {}",
                robot.joints[c.follower].name,
                num(c.multiplier),
                robot.joints[c.leader].name,
                num(c.offset)
            );
        }
    }
    if !robot.loops.is_empty() {
        out.push_str("\nloop closures:\n");
        for l in &robot.loops {
            let kind = match l.kind {
                LoopKind::Point => "point",
                LoopKind::Revolute => "revolute",
                LoopKind::Weld => "weld",
            };
            let _ = writeln!(
                out,
                "  {}: {} {} ↔ {} ({} equations)",
                l.name,
                kind,
                robot.frames[l.frame_a].name,
                robot.frames[l.frame_b].name,
                l.kind.equations()
            );
        }
    }
    let friction = robot.friction_joints();
    if !friction.is_empty() {
        out.push_str(
            "\njoint friction (generated as friction(qd); in the dynamics with --friction only):\n",
        );
        for j in friction {
            let f = robot.joints[j].friction.unwrap_or_default();
            let _ = writeln!(
                out,
                "  {}: viscous {}, Coulomb {}",
                robot.joints[j].name,
                num(f.viscous),
                num(f.coulomb)
            );
        }
    }
    out
}

/// The joints' table of `sdem check`: name, type, bodies, axis, limits, actuation.
fn joints_table(robot: &Robot, out: &mut String) {
    let mut rows = vec![[
        "#".to_string(),
        "name".to_string(),
        "type".to_string(),
        "parent → child".to_string(),
        "axis".to_string(),
        "limits".to_string(),
        "actuated".to_string(),
    ]];
    for (i, j) in robot.joints.iter().enumerate() {
        let l = j.limits;
        let bound = |b: Option<f64>| b.map_or("-".to_string(), num);
        let mut limits = if l.lower.is_some() || l.upper.is_some() {
            format!("[{}, {}]", bound(l.lower), bound(l.upper))
        } else {
            "-".to_string()
        };
        if let Some(v) = l.velocity {
            let _ = write!(limits, " v≤{}", num(v));
        }
        if let Some(e) = l.effort {
            let _ = write!(limits, " f≤{}", num(e));
        }
        let follows = robot.couplings.iter().find(|c| c.follower == i);
        let actuated = match (j.actuated, follows) {
            (_, Some(c)) => format!("follows {}", robot.joints[c.leader].name),
            (true, None) => "yes".to_string(),
            (false, None) => "no".to_string(),
        };
        rows.push([
            i.to_string(),
            j.name.clone(),
            kind(j.kind).to_string(),
            format!(
                "{} → {}",
                robot.bodies[j.parent].name, robot.bodies[j.child].name
            ),
            vec3(&j.axis),
            limits,
            actuated,
        ]);
    }
    table(&rows, out);
}

/// Draws the subtree below `body`.
fn tree(robot: &Robot, body: usize, indent: &str, out: &mut String) {
    let children: Vec<usize> = (0..robot.joints.len())
        .filter(|&j| robot.joints[j].parent == body)
        .collect();
    for (n, &j) in children.iter().enumerate() {
        let last = n + 1 == children.len();
        let joint = &robot.joints[j];
        let _ = writeln!(
            out,
            "{indent}{}─ {} ({}) → {}",
            if last { "└" } else { "├" },
            joint.name,
            kind(joint.kind),
            robot.bodies[joint.child].name
        );
        let deeper = format!("{indent}{}", if last { "   " } else { "│  " });
        tree(robot, joint.child, &deeper, out);
    }
}

/// Writes rows as left-aligned columns, indented by two spaces.
fn table<const N: usize>(rows: &[[String; N]], out: &mut String) {
    let mut widths = [0usize; N];
    for row in rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    for row in rows {
        let mut line = String::new();
        for (w, cell) in widths.iter().zip(row) {
            let pad = w - cell.chars().count();
            let _ = write!(line, "  {cell}{}", " ".repeat(pad));
        }
        let _ = writeln!(out, "{}", line.trim_end());
    }
}

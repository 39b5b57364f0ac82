//! Derivation time, term counts and peak memory of the symbolic model.
//!
//! `cargo bench -p sdem-dynamics` derives the full default model (D, h, g, τ,
//! FK and Jacobians of every frame, regressor Y, loops) for the PUMA 560, the
//! 7-joint arm, the 15-DOF human and a 36-joint floating-base humanoid, each
//! in a child process of its own so that its peak resident memory (VmHWM) is
//! its own, and prints one table. Times are the best of a few runs.
//!
//! The humanoid's expanded regressor is far beyond the others; it is derived
//! without the regressor when the dynamics alone exceed `TERM_BUDGET` terms,
//! and the table says so.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use nalgebra::{Matrix3, Vector3};
use sdem_dynamics::{
    model, Base, Body, DeriveOptions, Frame, Inertia, Joint, JointKind, Limits, Model, OutputGroup,
    Robot, Transform,
};

/// Above this many terms in D, h, g and τ the regressor is not expanded.
const TERM_BUDGET: usize = 2_000_000;

const GROUPS: [OutputGroup; 8] = [
    OutputGroup::Kinematics,
    OutputGroup::MassMatrix,
    OutputGroup::Coriolis,
    OutputGroup::Gravity,
    OutputGroup::InverseDynamics,
    OutputGroup::Frames,
    OutputGroup::Regressor,
    OutputGroup::Loops,
];

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn body(name: &str, mass: f64, com: [f64; 3], diag: [f64; 3]) -> Body {
    Body {
        name: name.into(),
        inertia: Inertia {
            mass,
            com: Vector3::from(com),
            inertia_com: Matrix3::from_diagonal(&Vector3::from(diag)),
        },
    }
}

/// A 36-joint humanoid: free joint (3 prismatic, 3 revolute), a 2-joint waist,
/// a 2-joint neck, 7-joint arms (shoulder 3, elbow, wrist 3) and 6-joint legs
/// (hip 3, knee, ankle 2), with rough adult segment masses.
fn humanoid() -> Robot {
    let mut robot = Robot {
        name: "humanoid36".into(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        base: Base::Floating,
        bodies: vec![body("world", 0.0, [0.0; 3], [0.0; 3])],
        joints: Vec::new(),
        frames: Vec::new(),
        couplings: Vec::new(),
        loops: Vec::new(),
    };
    let add = |robot: &mut Robot,
               parent: usize,
               name: &str,
               kind: JointKind,
               xyz: [f64; 3],
               axis: [f64; 3],
               link: Body| {
        let child = robot.bodies.len();
        robot.joints.push(Joint {
            name: name.into(),
            kind,
            parent,
            child,
            origin: Transform::translation(xyz[0], xyz[1], xyz[2]),
            axis: Vector3::from(axis),
            post: Transform::identity(),
            limits: Limits::default(),
            actuated: true,
            friction: None,
        });
        robot.bodies.push(link);
        child
    };
    let none = |n: &str| body(n, 0.0, [0.0; 3], [0.0; 3]);
    let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let mut b = 0;
    for (i, axis) in [x, y, z].into_iter().enumerate() {
        b = add(
            &mut robot,
            b,
            &format!("base_t{i}"),
            JointKind::Prismatic,
            [0.0; 3],
            axis,
            none(&format!("base_t{i}")),
        );
    }
    for (i, axis) in [x, y].into_iter().enumerate() {
        b = add(
            &mut robot,
            b,
            &format!("base_r{i}"),
            JointKind::Revolute,
            [0.0; 3],
            axis,
            none(&format!("base_r{i}")),
        );
    }
    let pelvis = add(
        &mut robot,
        b,
        "base_r2",
        JointKind::Revolute,
        [0.0; 3],
        z,
        body("pelvis", 11.0, [0.0, 0.0, 0.05], [0.10, 0.08, 0.09]),
    );
    let w = add(
        &mut robot,
        pelvis,
        "waist_y",
        JointKind::Revolute,
        [0.0, 0.0, 0.1],
        y,
        none("waist"),
    );
    let torso = add(
        &mut robot,
        w,
        "waist_z",
        JointKind::Revolute,
        [0.0; 3],
        z,
        body("torso", 30.0, [0.0, 0.0, 0.25], [0.6, 0.5, 0.3]),
    );
    let n = add(
        &mut robot,
        torso,
        "neck_y",
        JointKind::Revolute,
        [0.0, 0.0, 0.5],
        y,
        none("neck"),
    );
    let head = add(
        &mut robot,
        n,
        "neck_z",
        JointKind::Revolute,
        [0.0; 3],
        z,
        body("head", 5.0, [0.0, 0.0, 0.1], [0.03, 0.03, 0.02]),
    );
    robot.frames.push(Frame {
        name: "head".into(),
        body: head,
        transform: Transform::translation(0.0, 0.0, 0.2),
    });
    for (side, s) in [("l", 1.0), ("r", -1.0)] {
        let a = add(
            &mut robot,
            torso,
            &format!("{side}_shoulder_y"),
            JointKind::Revolute,
            [0.0, 0.2 * s, 0.45],
            y,
            none("sh1"),
        );
        let a = add(
            &mut robot,
            a,
            &format!("{side}_shoulder_x"),
            JointKind::Revolute,
            [0.0; 3],
            x,
            none("sh2"),
        );
        let upper = add(
            &mut robot,
            a,
            &format!("{side}_shoulder_z"),
            JointKind::Revolute,
            [0.0; 3],
            z,
            body("upper_arm", 2.0, [0.0, 0.0, -0.15], [0.015, 0.015, 0.002]),
        );
        let fore = add(
            &mut robot,
            upper,
            &format!("{side}_elbow"),
            JointKind::Revolute,
            [0.0, 0.0, -0.3],
            y,
            body("forearm", 1.2, [0.0, 0.0, -0.12], [0.007, 0.007, 0.001]),
        );
        let a = add(
            &mut robot,
            fore,
            &format!("{side}_wrist_z"),
            JointKind::Revolute,
            [0.0, 0.0, -0.27],
            z,
            none("wr1"),
        );
        let a = add(
            &mut robot,
            a,
            &format!("{side}_wrist_x"),
            JointKind::Revolute,
            [0.0; 3],
            x,
            none("wr2"),
        );
        let hand = add(
            &mut robot,
            a,
            &format!("{side}_wrist_y"),
            JointKind::Revolute,
            [0.0; 3],
            y,
            body("hand", 0.45, [0.0, 0.0, -0.06], [0.001, 0.001, 0.0005]),
        );
        robot.frames.push(Frame {
            name: format!("{side}_hand"),
            body: hand,
            transform: Transform::translation(0.0, 0.0, -0.1),
        });
        let l = add(
            &mut robot,
            pelvis,
            &format!("{side}_hip_z"),
            JointKind::Revolute,
            [0.0, 0.1 * s, -0.05],
            z,
            none("hip1"),
        );
        let l = add(
            &mut robot,
            l,
            &format!("{side}_hip_x"),
            JointKind::Revolute,
            [0.0; 3],
            x,
            none("hip2"),
        );
        let thigh = add(
            &mut robot,
            l,
            &format!("{side}_hip_y"),
            JointKind::Revolute,
            [0.0; 3],
            y,
            body("thigh", 8.0, [0.0, 0.0, -0.2], [0.11, 0.11, 0.02]),
        );
        let shank = add(
            &mut robot,
            thigh,
            &format!("{side}_knee"),
            JointKind::Revolute,
            [0.0, 0.0, -0.42],
            y,
            body("shank", 3.5, [0.0, 0.0, -0.19], [0.04, 0.04, 0.005]),
        );
        let l = add(
            &mut robot,
            shank,
            &format!("{side}_ankle_y"),
            JointKind::Revolute,
            [0.0, 0.0, -0.43],
            y,
            none("ankle"),
        );
        let foot = add(
            &mut robot,
            l,
            &format!("{side}_ankle_x"),
            JointKind::Revolute,
            [0.0; 3],
            x,
            body("foot", 1.0, [0.05, 0.0, -0.04], [0.001, 0.004, 0.004]),
        );
        robot.frames.push(Frame {
            name: format!("{side}_sole"),
            body: foot,
            transform: Transform::translation(0.05, 0.0, -0.08),
        });
    }
    robot
}

fn robot(name: &str) -> Robot {
    match name {
        "puma560" => model::load(examples().join("puma560.toml")).expect("puma560.toml"),
        "arm7" => model::load(examples().join("arm7.urdf")).expect("arm7.urdf"),
        "human15" => model::load(examples().join("human15.toml")).expect("human15.toml"),
        "humanoid36" => humanoid(),
        other => panic!("unknown robot {other}"),
    }
}

fn peak_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Derives one robot and prints its table row.
fn one(name: &str) {
    let robot = robot(name);
    let mut options = DeriveOptions::default();
    let mut note = String::new();
    let runs = if name == "humanoid36" { 1 } else { 5 };
    if name == "humanoid36" {
        let t = Instant::now();
        let dynamics = Model::derive(&robot, &DeriveOptions::dynamics()).expect("derive");
        let terms = dynamics.report.total_terms();
        if terms > TERM_BUDGET {
            options.regressor = false;
            note = format!(" (regressor skipped: dynamics alone {terms} terms > budget {TERM_BUDGET}, {:.0} ms)", t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let mut best: Option<Model> = None;
    for _ in 0..runs {
        let m = Model::derive(&robot, &options).expect("derive");
        if best.as_ref().is_none_or(|b| m.report.wall < b.report.wall) {
            best = Some(m);
        }
    }
    let m = best.expect("one run");
    let cells: Vec<String> = GROUPS
        .iter()
        .map(|g| {
            m.report.group(*g).map_or("-".to_string(), |r| {
                format!("{:.1}", r.time.as_secs_f64() * 1e3)
            })
        })
        .collect();
    println!(
        "| {name} | {} | {} | {} | {:.1} | {:.0} |{note}",
        m.dof(),
        cells.join(" | "),
        m.report.total_terms(),
        m.report.wall.as_secs_f64() * 1e3,
        peak_mib()
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--one") {
        one(&args[i + 1]);
        return;
    }
    let only: Vec<&String> = args
        .iter()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    println!(
        "derivation time per output group (ms, best of 5; humanoid 1 run), total terms, peak RSS"
    );
    println!("| robot | dof | kinematics | D | h | g | τ | FK+J | Y | loops | terms | total ms | peak MiB |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let exe = std::env::current_exe().expect("own path");
    for name in ["puma560", "arm7", "human15", "humanoid36"] {
        if !only.is_empty() && !only.iter().any(|o| o.as_str() == name) {
            continue;
        }
        let out = Command::new(&exe)
            .args(["--one", name])
            .output()
            .expect("child runs");
        print!("{}", String::from_utf8_lossy(&out.stdout));
        if !out.status.success() {
            println!(
                "| {name} | failed: {} |",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            );
        }
    }
}

//! The Rust backend on a small robot whose names are all hostile: a robot named
//! `crate`, joints named `fn`, `Self` and a string that tries to break out of a
//! doc comment and a string literal, frames named `type` and `super`.
//!
//! - The f64 module is compared with `tests/out/rust/` (`SDEM_BLESS=1` rewrites).
//! - Every variant (f64, f32, no_std, with the `DynamicsModel` impl, long joint
//!   lists) passes `rustfmt --check`; the impl needs the functions it calls.
//! - The f64 and f32 modules are compiled by `clippy-driver` with `-D warnings`
//!   inside a small program that calls every function at 30 random states, and
//!   the printed results equal the IR evaluator's (1e-12 relative for f64, 1e-5
//!   for f32); the joint names come back exactly as written.

mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::Rng;
use sdem_codegen::backend::rust::{self, Options};
use sdem_codegen::backend::{JointKind, Precision, Unit, UnitJoint};
use sdem_codegen::function::{Source, VarMap};
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::passes::Pipeline;
use sdem_codegen::robot::{FrameOutputs, RobotOutputs};
use sdem_poly::{Poly, Var};

const HOSTILE: &str = "x\"); } /// ```\n*/ fn evil() { é";

/// Three joints (revolute, prismatic, revolute); the polynomials are made up but
/// exercise every output shape.
fn hostile_robot() -> RobotOutputs {
    let n = 3;
    let mut vars = VarMap::new();
    for i in [0u16, 2] {
        vars.insert(Var::Cos(i), Source::cos("q", i as usize));
        vars.insert(Var::Sin(i), Source::sin("q", i as usize));
    }
    vars.insert(Var::Plain(1), Source::value("q", 1));
    for i in 0..n as u16 {
        vars.insert(Var::Plain(3 + i), Source::value("qd", i as usize));
        vars.insert(Var::Plain(6 + i), Source::value("qdd", i as usize));
    }
    let (c0, s0, q1, c2, s2) = (
        Poly::cos(0),
        Poly::sin(0),
        Poly::plain(1),
        Poly::cos(2),
        Poly::sin(2),
    );
    let qd = |i: u16| Poly::plain(3 + i);
    let k = |x: f64| Poly::constant(x);
    let m00 = k(2.5) + &q1 * &q1 * 0.7 + &c2 * 0.3;
    let m01 = &s2 * 0.1;
    let m02 = k(0.05) + &c2 * 0.02;
    let m11 = k(1.25);
    let m12 = &c2 * 0.01;
    let m22 = k(0.31);
    let mass = vec![
        m00,
        m01.clone(),
        m02.clone(),
        m01,
        m11,
        m12.clone(),
        m02,
        m12,
        m22,
    ];
    let coriolis = vec![
        &q1 * qd(0) * qd(1) * 1.4 - &s2 * qd(2) * qd(2) * 0.3,
        -(&q1 * qd(0) * qd(0) * 0.7),
        &s2 * qd(0) * qd(0) * 0.15,
    ];
    let gravity = vec![&c0 * std::f64::consts::PI, k(-9.81) * 0.5, &s2 * &c0 * 0.2];
    let z = Poly::zero;
    let transform = vec![
        &c0 * &c2,
        -(&c0 * &s2),
        s0.clone(),
        &c0 * &q1,
        s2.clone(),
        c2.clone(),
        z(),
        z(),
        -(&s0 * &c2),
        &s0 * &s2,
        c0.clone(),
        &s0 * &q1 + k(0.1),
        z(),
        z(),
        z(),
        Poly::one(),
    ];
    let jacobian: Vec<Poly> = (0..6 * n)
        .map(|i| match i % 3 {
            0 => &c0 * (i as f64 + 1.0),
            1 => &q1 * &s2,
            _ => k(i as f64 * 0.25),
        })
        .collect();
    let joints = [
        ("fn", JointKind::Revolute),
        (HOSTILE, JointKind::Prismatic),
        ("Self", JointKind::Revolute),
    ];
    RobotOutputs {
        name: "crate".into(),
        joints: joints
            .iter()
            .map(|(name, kind)| UnitJoint {
                name: (*name).into(),
                kind: *kind,
            })
            .collect(),
        vars,
        mass_matrix: mass,
        coriolis,
        gravity,
        frames: vec![
            FrameOutputs {
                name: "type".into(),
                transform: transform.clone(),
                jacobian: Some(jacobian),
            },
            FrameOutputs {
                name: "super".into(),
                transform,
                jacobian: None,
            },
        ],
        regressor: Some((
            (0..n * 4)
                .map(|i| &c0 * &qd(0) * (i as f64) + &q1)
                .collect(),
            4,
        )),
        potential_energy: None,
        loops: None,
        tree: None,
        method: Default::default(),
        max_terms: None,
        runtime_parameters: None,
        friction: Default::default(),
        friction_in_dynamics: false,
        base: None,
        runtime_base: false,
    }
}

fn unit() -> Unit {
    let robot = hostile_robot();
    robot
        .compile(&robot.kinds(), &Pipeline::default())
        .unwrap()
        .0
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-rust-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(unit: &Unit, options: &Options) -> String {
    let files = rust::write(unit, options).unwrap();
    assert_eq!(files.len(), 1);
    files[0].content.clone()
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/out/rust")
        .join(name)
}

#[test]
fn golden_module() {
    let unit = unit();
    let files = rust::write(&unit, &Options::default()).unwrap();
    assert_eq!(files[0].name, "crate.rs");
    let path = golden_path(&files[0].name);
    if std::env::var_os("SDEM_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &files[0].content).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path)
        .unwrap_or_else(|_| panic!("missing {} (run with SDEM_BLESS=1)", path.display()));
    assert!(
        want == files[0].content,
        "{} differs from the generated output (run with SDEM_BLESS=1 to accept)",
        path.display()
    );
}

#[test]
fn names_are_mangled_and_escaped() {
    let text = write(&unit(), &Options::default());
    assert!(text.starts_with("// @generated"));
    // Outside the one string literal that holds the names as written:
    let code: String = text
        .lines()
        .filter(|l| !l.contains("fn evil() { \\u{e9}\""))
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(code.lines().count() + 1, text.lines().count());
    for bad in ["fn fn", "fn evil", "```", "*/", "é", "r#"] {
        assert!(!code.contains(bad), "{bad:?} reached the output");
    }
    assert!(text.contains("pub fn fk_type("), "{text}");
    assert!(text.contains("pub fn fk_super("));
    assert!(text.contains("\"x\\\"); } /// ```\\u{a}*/ fn evil() { \\u{e9}\""));
    assert!(!text.contains("unsafe"));
    assert!(
        !text.contains("\n#!"),
        "no inner attributes in an include!-able file"
    );
}

fn rustfmt_accepts(path: &Path) {
    let out = Command::new("rustfmt")
        .args(["--check", "--edition", "2021"])
        .arg(path)
        .output()
        .expect("rustfmt is required");
    assert!(
        out.status.success(),
        "rustfmt would change {}:\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn rustfmt_accepts_every_variant() {
    let dir = scratch("fmt");
    let mut unit = unit();
    let variants = [
        (Precision::F64, false, false),
        (Precision::F32, false, false),
        (Precision::F64, true, false),
        (Precision::F32, true, false),
        (Precision::F64, false, true),
        (Precision::F32, false, true),
    ];
    for (k, (precision, no_std, model_impl)) in variants.iter().enumerate() {
        let options = Options {
            precision: *precision,
            name: None,
            no_std: *no_std,
            model_impl: *model_impl,
            ..Options::default()
        };
        let path = dir.join(format!("v{k}.rs"));
        std::fs::write(&path, write(&unit, &options)).unwrap();
        rustfmt_accepts(&path);
    }
    // Joint-name arrays that do not fit on one line: short names (filled lines)
    // and long names (one per line).
    for (k, len) in [(40, 2), (12, 14), (9, 9)] {
        unit.joints = (0..k)
            .map(|i| UnitJoint {
                name: format!("{i:0len$}"),
                kind: JointKind::Revolute,
            })
            .collect();
        unit.functions.clear();
        let path = dir.join(format!("names{k}.rs"));
        std::fs::write(&path, write(&unit, &Options::default())).unwrap();
        rustfmt_accepts(&path);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A program that includes the module, calls every function at the given inputs
/// and prints each output with `{:?}`.
fn harness(unit: &Unit, options: &Options, file: &str, states: &[Vec<Vec<f64>>]) -> String {
    let ty = match options.precision {
        Precision::F64 => "f64",
        Precision::F32 => "f32",
    };
    let sym = rust::writer::symbols(unit, options);
    let mut s = String::new();
    let _ = writeln!(s, "mod robot {{\n    include!({file:?});\n}}\n");
    let _ = writeln!(s, "fn main() {{");
    let _ = writeln!(
        s,
        "    for name in robot::JOINT_NAMES {{ println!(\"{{name:?}}\"); }}"
    );
    for (k, f) in unit.functions.iter().enumerate() {
        let p = &f.program;
        for inputs in &states[k] {
            let _ = writeln!(s, "    {{");
            let mut args = Vec::new();
            for (i, a) in p.inputs.iter().enumerate() {
                let values: Vec<String> = (0..a.len)
                    .map(|e| {
                        let x = inputs[e + offset(p, i)];
                        match options.precision {
                            Precision::F64 => format!("{x:?}_f64"),
                            Precision::F32 => format!("{:?}_f32", x as f32),
                        }
                    })
                    .collect();
                let _ = writeln!(
                    s,
                    "        let in{i}: [{ty}; {}] = [{}];",
                    a.len,
                    values.join(", ")
                );
                args.push(format!("&in{i}"));
            }
            for (j, o) in p.outputs.iter().enumerate() {
                let init = match o.shape.as_slice() {
                    [r, c] => format!("[[0.0_{ty}; {c}]; {r}]"),
                    _ => format!("[0.0_{ty}; {}]", o.len()),
                };
                let _ = writeln!(s, "        let mut out{j} = {init};");
                args.push(format!("&mut out{j}"));
            }
            let _ = writeln!(
                s,
                "        robot::{}({});",
                sym.functions[k],
                args.join(", ")
            );
            for j in 0..p.outputs.len() {
                let _ = writeln!(s, "        println!(\"{{:?}}\", out{j});");
            }
            let _ = writeln!(s, "    }}");
        }
    }
    let _ = writeln!(s, "}}");
    s
}

/// Where input array `i` starts in the flattened inputs of a call.
fn offset(p: &sdem_codegen::Program, i: usize) -> usize {
    p.inputs[..i].iter().map(|a| a.len).sum()
}

fn parse_numbers(line: &str) -> Vec<f64> {
    line.split(['[', ']', ','])
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect()
}

fn compiled_matches_evaluator(precision: Precision, tol: f64) {
    let unit = unit();
    let options = Options {
        precision,
        name: None,
        no_std: false,
        ..Options::default()
    };
    let dir = scratch(&format!("run-{precision:?}"));
    let module = dir.join("robot.rs");
    std::fs::write(&module, write(&unit, &options)).unwrap();
    let mut rng = Rng(11);
    let states: Vec<Vec<Vec<f64>>> = unit
        .functions
        .iter()
        .map(|f| {
            let len = offset(&f.program, f.program.inputs.len());
            (0..30)
                .map(|_| {
                    (0..len)
                        .map(|_| match precision {
                            Precision::F64 => rng.unit() * 2.0,
                            Precision::F32 => (rng.unit() * 2.0) as f32 as f64,
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    let main = dir.join("main.rs");
    std::fs::write(
        &main,
        harness(&unit, &options, module.to_str().unwrap(), &states),
    )
    .unwrap();
    let exe = dir.join("main");
    let out = Command::new("clippy-driver")
        .args(["--edition", "2021", "-D", "warnings", "-o"])
        .arg(&exe)
        .arg(&main)
        .output()
        .expect("clippy-driver is required");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(&exe).output().unwrap();
    assert!(run.status.success());
    let text = String::from_utf8(run.stdout).unwrap();
    let mut lines = text.lines();
    for j in &unit.joints {
        assert_eq!(lines.next().unwrap(), format!("{:?}", j.name));
    }
    for (k, f) in unit.functions.iter().enumerate() {
        let p = &f.program;
        let mut ev = Evaluator::new(p).unwrap();
        for inputs in &states[k] {
            let arrays: Vec<&[f64]> = (0..p.inputs.len())
                .map(|i| &inputs[offset(p, i)..offset(p, i + 1)])
                .collect();
            let want = ev.eval_to_vecs(&arrays).unwrap();
            for w in want {
                let got = parse_numbers(lines.next().unwrap());
                assert_eq!(got.len(), w.len());
                for (a, b) in got.iter().zip(&w) {
                    assert!(
                        (a - b).abs() <= tol * (1.0 + b.abs()),
                        "{}: {a} vs {b}",
                        p.name
                    );
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compiled_f64_module_matches_the_evaluator() {
    compiled_matches_evaluator(Precision::F64, 1e-12);
}

#[test]
fn compiled_f32_module_matches_the_evaluator() {
    compiled_matches_evaluator(Precision::F32, 1e-5);
}

#[test]
fn the_model_impl_needs_its_functions() {
    let mut unit = unit();
    let options = Options {
        model_impl: true,
        ..Options::default()
    };
    let text = write(&unit, &options);
    assert!(text.contains("impl ::sdem_num::DynamicsModel for Model {"));
    assert!(text.contains("        coriolis(&q, &qd, &mut c);"));
    unit.functions.retain(|f| f.program.name != "mass_matrix");
    let err = rust::write(&unit, &options).unwrap_err().to_string();
    assert!(err.contains("needs mass_matrix"), "{err}");
}

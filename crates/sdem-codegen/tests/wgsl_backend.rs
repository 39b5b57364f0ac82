//! The WGSL backend without a GPU: every module is parsed and validated by naga
//! (the WGSL front end wgpu itself uses).
//!
//! - Every example robot (`examples/*.toml`, `examples/*.urdf`), every function:
//!   the module validates, has one compute entry point per function with the
//!   documented workgroup size and bindings, and is written deterministically.
//! - Hostile names: a robot, joints and frames named with WGSL keywords,
//!   reserved words, predeclared names and comment/code injection strings, and
//!   functions renamed to such words, still give a valid module whose entry
//!   points are the mangled names; nothing from the input reaches the output
//!   unescaped.
//! - Options: the workgroup size reaches every entry point; out-of-range sizes
//!   are errors.

use std::path::{Path, PathBuf};

use sdem_codegen::backend::wgsl::{self, keywords::is_reserved, Options};
use sdem_codegen::backend::{JointKind, Unit, UnitJoint};
use sdem_codegen::function::{Source, VarMap};
use sdem_codegen::passes::Pipeline;
use sdem_codegen::robot::{FrameOutputs, Method, RobotOutputs};
use sdem_dynamics::{DeriveOptions, Model};
use sdem_poly::{Poly, Var};

/// Parses and validates `source` with naga; panics with the rendered diagnostic.
fn validate(source: &str, what: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{what}: WGSL does not parse:\n{}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| {
        panic!(
            "{what}: WGSL does not validate:\n{}",
            e.emit_to_string(source)
        )
    });
    module
}

/// The entry points of a validated module: (name, workgroup size).
fn entry_points(module: &naga::Module) -> Vec<(String, [u32; 3])> {
    module
        .entry_points
        .iter()
        .map(|e| {
            assert_eq!(e.stage, naga::ShaderStage::Compute, "{}", e.name);
            (e.name.clone(), e.workgroup_size)
        })
        .collect()
}

/// Checks the module's resource bindings: batch (uniform), inputs, outputs in group 0.
fn check_bindings(module: &naga::Module, what: &str) {
    let mut found: Vec<(String, u32, naga::AddressSpace)> = module
        .global_variables
        .iter()
        .filter_map(|(_, g)| {
            g.binding.as_ref().map(|b| {
                assert_eq!(b.group, 0, "{what}");
                (g.name.clone().unwrap_or_default(), b.binding, g.space)
            })
        })
        .collect();
    found.sort_by_key(|f| f.1);
    let names: Vec<(&str, u32)> = found.iter().map(|(n, b, _)| (n.as_str(), *b)).collect();
    assert_eq!(
        names,
        [("batch", 0), ("inputs", 1), ("outputs", 2)],
        "{what}"
    );
    assert_eq!(found[0].2, naga::AddressSpace::Uniform, "{what}");
    assert!(
        matches!(found[1].2, naga::AddressSpace::Storage { access } if !access.contains(naga::StorageAccess::STORE)),
        "{what}: inputs must be read-only"
    );
}

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/")
        .map(|e| e.unwrap().path())
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("toml" | "urdf")
            )
        })
        .collect();
    files.sort();
    files
}

fn example_unit(path: &Path) -> Unit {
    let robot =
        sdem_dynamics::model::load(path).unwrap_or_else(|d| panic!("{}: {d}", path.display()));
    if !sdem_codegen::api::Budget::default().lagrange_euler_fits(&robot) {
        let names: Vec<String> = sdem_codegen::floating::FUNCTIONS
            .iter()
            .map(|f| f.to_string())
            .collect();
        // Too large for the Lagrange-Euler model: the floating functions alone.
        let outputs = RobotOutputs::floating_only(&robot).unwrap();
        let kinds = outputs.select(&names).unwrap();
        return outputs.compile(&kinds, &Pipeline::default()).unwrap().0;
    }
    let options = DeriveOptions {
        loops: false,
        ..DeriveOptions::default()
    };
    let model = Model::derive(&robot, &options).unwrap();
    let outputs = RobotOutputs::from_model(&model).unwrap().with_robot(&robot);
    outputs
        .compile(&outputs.kinds(), &Pipeline::default())
        .unwrap()
        .0
}

#[test]
fn every_example_robot_validates_with_naga() {
    let paths = examples();
    assert!(paths.len() >= 4, "example robots missing: {paths:?}");
    for path in &paths {
        let what = path.display().to_string();
        let unit = example_unit(path);
        let files = wgsl::write(&unit, &Options::default()).unwrap();
        assert_eq!(files.len(), 1, "{what}");
        let source = &files[0].content;
        assert!(source.starts_with("// @generated"), "{what}");
        assert_eq!(
            wgsl::write(&unit, &Options::default()).unwrap()[0].content,
            *source,
            "{what}: output is not deterministic"
        );
        let module = validate(source, &what);
        check_bindings(&module, &what);
        let points = wgsl::entry_points(&unit, &Options::default());
        assert_eq!(points.len(), unit.functions.len(), "{what}");
        let got = entry_points(&module);
        for (p, f) in points.iter().zip(&unit.functions) {
            assert_eq!(p.function, f.program.name);
            let inputs: usize = f.program.inputs.iter().map(|i| i.len).sum();
            let outputs: usize = f.program.outputs.iter().map(|o| o.len()).sum();
            assert_eq!(
                (p.input_stride, p.output_stride),
                (inputs, outputs),
                "{what}"
            );
            assert!(
                got.contains(&(p.name.clone(), [64, 1, 1])),
                "{what}: no entry point {}",
                p.name
            );
        }
        assert_eq!(got.len(), points.len(), "{what}");
        // sin/cos once per angle: each body calls them as often as its program has
        // trig nodes, at most once per joint angle and function.
        let bodies: Vec<&str> = source.split("@compute").skip(1).collect();
        assert_eq!(bodies.len(), unit.functions.len(), "{what}");
        for (body, f) in bodies.iter().zip(&unit.functions) {
            let calls = body.matches(" sin(").count() + body.matches(" cos(").count();
            assert_eq!(
                calls,
                f.program.op_counts().trig,
                "{what} {}",
                f.program.name
            );
            assert!(
                calls <= 2 * unit.joints.len(),
                "{what} {}: {calls} sin/cos calls",
                f.program.name
            );
        }
    }
}

const INJECTION: &str = "x */ } @compute fn evil() { /* \u{e9}\r\n\u{2028}// */";

/// A small robot whose names are WGSL keywords, reserved or predeclared words
/// and injection strings.
fn hostile() -> RobotOutputs {
    let mut vars = VarMap::new();
    vars.insert(Var::Cos(0), Source::cos("q", 0));
    vars.insert(Var::Sin(0), Source::sin("q", 0));
    vars.insert(Var::Plain(1), Source::value("q", 1));
    for i in 0..2u16 {
        vars.insert(Var::Plain(2 + i), Source::value("qd", i as usize));
        vars.insert(Var::Plain(4 + i), Source::value("qdd", i as usize));
    }
    let (c0, s0, q1) = (Poly::cos(0), Poly::sin(0), Poly::plain(1));
    let k = Poly::constant;
    let m00 = k(2.0) + &q1 * &q1 * 0.5;
    let m01 = &c0 * 0.1;
    let mass = vec![m00, m01.clone(), m01, k(1.5)];
    let coriolis = vec![
        &q1 * Poly::plain(2) * Poly::plain(3),
        &s0 * Poly::plain(2) * -0.3,
    ];
    let gravity = vec![&c0 * -9.81, k(4.9)];
    let z = Poly::zero;
    let transform = vec![
        c0.clone(),
        -&s0,
        z(),
        &c0 * &q1,
        s0.clone(),
        c0.clone(),
        z(),
        &s0 * &q1,
        z(),
        z(),
        Poly::one(),
        k(0.25),
        z(),
        z(),
        z(),
        Poly::one(),
    ];
    RobotOutputs {
        name: INJECTION.into(),
        joints: [
            ("loop", JointKind::Revolute),
            (INJECTION, JointKind::Prismatic),
        ]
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
        frames: ["let", "*/ sin", "storage"]
            .iter()
            .map(|name| FrameOutputs {
                name: (*name).into(),
                transform: transform.clone(),
                jacobian: None,
            })
            .collect(),
        regressor: None,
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

#[test]
fn reserved_words_and_injection_strings_are_harmless() {
    let robot = hostile();
    let (mut unit, _) = robot.compile(&robot.kinds(), &Pipeline::default()).unwrap();
    // Functions named like the language and the module's own names.
    let renamed = [
        "fn", "sin", "inputs", "batch", "vec3f", "gid", "t3", "storage", "Self",
    ];
    let extra: Vec<_> = renamed
        .iter()
        .map(|name| {
            let mut f = unit.functions[3].clone();
            f.program.name = (*name).into();
            f.summary = INJECTION.into();
            f
        })
        .collect();
    unit.functions.extend(extra);
    let files = wgsl::write(&unit, &Options::default()).unwrap();
    let source = &files[0].content;
    assert!(
        !files[0].name.contains(['/', '*', ' ', '\u{e9}']),
        "{}",
        files[0].name
    );
    let module = validate(source, "hostile");
    check_bindings(&module, "hostile");
    let names: Vec<String> = entry_points(&module).into_iter().map(|e| e.0).collect();
    assert_eq!(names.len(), unit.functions.len());
    for n in &names {
        assert!(!is_reserved(n), "entry point {n} is reserved");
    }
    for want in [
        "fk_let",
        "fk_u2a_sin",
        "fk_storage",
        "r_fn",
        "r_sin",
        "r_inputs",
        "r_batch",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} missing from {names:?}"
        );
    }
    assert!(names.iter().any(|n| n == "gid") && names.iter().any(|n| n == "t3"));
    // Comments are the only place input text reaches, and only as safe ASCII.
    for line in source.lines() {
        assert!(line.is_ascii(), "non-ASCII line {line:?}");
        assert!(!line.contains('\r'), "{line:?}");
        assert!(!line.contains("*/") && !line.contains("/*"), "{line:?}");
        if !line.trim_start().starts_with("//") {
            assert!(!line.contains("evil"), "injected code: {line:?}");
        }
    }
    let code_lines = source.lines().filter(|l| !l.trim_start().starts_with("//"));
    assert_eq!(
        code_lines.filter(|l| l.contains("@compute")).count(),
        unit.functions.len(),
        "an injected @compute outside a comment"
    );
}

#[test]
fn workgroup_size_is_an_option_and_bounded() {
    let robot = hostile();
    let (unit, _) = robot.compile(&robot.kinds(), &Pipeline::default()).unwrap();
    for size in [1, 32, 256] {
        let options = Options {
            workgroup_size: size,
            name: Some("custom name".into()),
        };
        let files = wgsl::write(&unit, &options).unwrap();
        assert_eq!(files[0].name, "custom_name.wgsl");
        let module = validate(&files[0].content, "workgroup");
        for (name, wg) in entry_points(&module) {
            assert_eq!(wg, [size, 1, 1], "{name}");
        }
        assert!(files[0]
            .content
            .contains(&format!("num_workgroups.x * {size}")));
    }
    for size in [0, 257, 1024] {
        let options = Options {
            workgroup_size: size,
            name: None,
        };
        let err = wgsl::write(&unit, &options).unwrap_err().to_string();
        assert!(err.contains("workgroup size"), "{err}");
    }
}

#[test]
fn the_evaluator_agrees_with_a_hand_evaluation_of_the_layout() {
    // The layout the writer reports is the one the IR evaluator computes with:
    // inputs are the program's arrays back to back, outputs likewise.
    let robot = hostile();
    let (unit, _) = robot.compile(&robot.kinds(), &Pipeline::default()).unwrap();
    for (p, f) in wgsl::entry_points(&unit, &Options::default())
        .iter()
        .zip(&unit.functions)
    {
        let mut offset = 0;
        for (field, input) in p.inputs.iter().zip(&f.program.inputs) {
            assert_eq!((field.offset, field.len()), (offset, input.len));
            offset += input.len;
        }
        let mut offset = 0;
        for (field, output) in p.outputs.iter().zip(&f.program.outputs) {
            assert_eq!(
                (field.offset, field.shape.clone()),
                (offset, output.shape.clone())
            );
            offset += output.len();
        }
        assert_eq!(offset, p.output_stride);
    }
}

/// The derivative functions (`inverse_dynamics_derivatives`,
/// `forward_dynamics_derivatives`, `jacobian_dot_FRAME`) of the PUMA 560 and the
/// SCARA, by both routes of the inverse derivatives: every module validates, with
/// the documented bindings and one entry point per function whose strides are its
/// arrays' lengths (their values on a device: `examples/gpu-runner/tests/derivatives.rs`).
#[test]
fn derivative_functions_validate_with_naga() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for file in ["puma560.toml", "scara.toml"] {
        let robot = sdem_dynamics::model::load(dir.join(file)).unwrap();
        let options = DeriveOptions {
            loops: false,
            ..DeriveOptions::default()
        };
        let model = Model::derive(&robot, &options).unwrap();
        for method in [Method::LagrangeEuler, Method::Recursive] {
            let what = format!("{file} {method:?}");
            let outputs = RobotOutputs::from_model(&model)
                .unwrap()
                .with_robot(&robot)
                .with_method(method);
            let kinds = outputs.derivative_kinds();
            let (unit, _) = outputs.compile(&kinds, &Pipeline::default()).unwrap();
            let source = &wgsl::write(&unit, &Options::default()).unwrap()[0].content;
            let module = validate(source, &what);
            check_bindings(&module, &what);
            let got = entry_points(&module);
            let points = wgsl::entry_points(&unit, &Options::default());
            assert_eq!(got.len(), kinds.len(), "{what}");
            let n = unit.joints.len();
            for (p, f) in points.iter().zip(&unit.functions) {
                assert!(
                    got.contains(&(p.name.clone(), [64, 1, 1])),
                    "{what}: {}",
                    p.name
                );
                let want = match f.program.name.as_str() {
                    "inverse_dynamics_derivatives" => (3 * n, n + 2 * n * n),
                    "forward_dynamics_derivatives" => (3 * n, n + 3 * n * n),
                    _ => (2 * n, 6 * n),
                };
                assert_eq!((p.input_stride, p.output_stride), want, "{what} {}", p.name);
            }
        }
    }
}

//! Writes docs/op-counts.md to stdout: the operation counts of every generated
//! function of PUMA 560 and the 7-joint arm at -O0, -O1 and -O2, of their
//! derivative functions by both routes, of `forward_dynamics` by each of its three
//! routes (arm7, PUMA 560, human15, a 30-joint chain), and of the floating-base
//! functions of the quadruped and the humanoid; and xarm7 of the public corpus
//! (when the corpus venv is there) with its angles as written and snapped.
//!
//! Run: `cargo run --profile test -p sdem-tests --example op_counts > docs/op-counts.md`.

use std::path::Path;

use sdem_codegen::floating;
use sdem_codegen::passes::{OptLevel, Pipeline, Route};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_codegen::OpCounts;
use sdem_dynamics::{DeriveOptions, FrameSelection, Model};

const ROBOTS: [(&str, &str); 3] = [
    ("PUMA 560", "examples/puma560.toml"),
    ("7-joint arm", "examples/arm7.urdf"),
    (
        "6R arm with general inertial parameters",
        "sdem_tests::puma_like()",
    ),
];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    println!("# Operation counts of the generated code\n");
    println!("Regenerate with:\n");
    println!(
        "    cargo run --profile test -p sdem-tests --example op_counts > docs/op-counts.md\n"
    );
    println!(
        "Counts are of the optimised IR of each function (what the C backend prints, one \
         operation per IR node): mul, add (subtractions included), div, trig (each sin or \
         cos), sqrt. `-O0` is the literal sum of products, `-O1` adds cleanups, `-O2` \
         everything (Horner factoring, CSE, trig sharing, and the recursive lowerings where \
         cheaper: Newton–Euler for inverse dynamics, Coriolis, gravity and the \
         forward-dynamics bias, composite rigid body for the mass matrix, frame products for \
         fk and Jacobians, composite first moments for the potential energy, the body-frame \
         Newton–Euler construction for the regressor). `route` says which \
         derivation each function took (`sdem build --method le|ne|aba|auto`; `auto` keeps \
         the cheapest).\n"
    );
    println!(
        "Goal of the code-generation issue: 6R inverse dynamics with general inertial \
         parameters at most 300 mul and 250 add; 7-joint arm at most 400 mul.\n"
    );
    println!(
        "Note: examples/puma560.toml has zero products of inertia (Armstrong, Khatib and \
         Burdick's table), so it is easier than the goal's general-inertia 6R arm; the \
         general-inertia PUMA-like arm (`sdem_tests::puma_like`, the last table) is the \
         goal's case.\n"
    );
    let mut goal_lines = Vec::new();
    for (title, file) in ROBOTS {
        let robot = if file.starts_with("sdem_tests::") {
            sdem_tests::puma_like()
        } else {
            sdem_dynamics::model::load(root.join(file)).expect("loading the robot")
        };
        let options = DeriveOptions {
            frames: FrameSelection::All,
            jacobians: true,
            regressor: true,
            loops: false,
            ..DeriveOptions::dynamics()
        };
        let model = Model::derive(&robot, &options).expect("deriving");
        let outputs = RobotOutputs::from_model(&model)
            .expect("outputs")
            .with_robot(&robot);
        let kinds = outputs.kinds();
        println!("## {title} (`{file}`, {} DOF)\n", outputs.dof());
        println!("| function | level | mul | add | div | trig | sqrt | route |");
        println!("| --- | --- | ---: | ---: | ---: | ---: | ---: | --- |");
        let mut rows: Vec<Vec<(OptLevel, OpCounts, Route)>> = vec![Vec::new(); kinds.len()];
        for level in [OptLevel::O0, OptLevel::O1, OptLevel::O2] {
            let pipeline = Pipeline {
                level,
                verify_each: false,
            };
            let (_, reports) = outputs.compile(&kinds, &pipeline).expect("compiling");
            for (row, r) in rows.iter_mut().zip(&reports) {
                row.push((level, r.result.ops, r.route));
            }
        }
        for (kind, row) in kinds.iter().zip(&rows) {
            let name = outputs.function_name(kind);
            for (level, o, route) in row {
                println!(
                    "| {name} | -{level:?} | {} | {} | {} | {} | {} | {route} |",
                    o.mul, o.add, o.div, o.trig, o.sqrt
                );
                if name == "inverse_dynamics" && *level == OptLevel::O2 {
                    goal_lines.push((title, outputs.dof(), *o));
                }
            }
        }
        println!();
    }
    println!("## Against the goal\n");
    for (title, dof, o) in goal_lines {
        let (mul_goal, add_goal) = if dof == 6 {
            (300, Some(250))
        } else {
            (400, None)
        };
        let mul_met = if o.mul <= mul_goal { "met" } else { "not met" };
        let add = match add_goal {
            Some(g) => format!(
                ", {} add against ≤ {g} ({})",
                o.add,
                if o.add <= g { "met" } else { "not met" }
            ),
            None => format!(", {} add (no add goal)", o.add),
        };
        println!(
            "- {title} inverse dynamics at -O2: {} mul against ≤ {mul_goal} ({mul_met}){add}.",
            o.mul
        );
    }
    derivatives_section(&root);
    forward_dynamics_section(&root);
    floating_section(&root);
    snapped_section(&root);
}

/// The corpus's robots directory: `SDEM_CORPUS`, or the corpus venv's that
/// `.ci/run` makes.
fn corpus_dir(root: &Path) -> Option<std::path::PathBuf> {
    if let Some(dir) = std::env::var_os("SDEM_CORPUS") {
        return Some(dir.into());
    }
    std::fs::read_dir(root.join("target/corpus-venv/lib"))
        .ok()?
        .flatten()
        .map(|python| {
            python
                .path()
                .join("site-packages/cmeel.prefix/share/example-robot-data/robots")
        })
        .find(|dir| dir.is_dir())
}

/// xarm7 of the public corpus, every default function as `sdem build` makes it:
/// its angles as written (`1.5708`, not π/2, so no coefficient vanishes) and
/// snapped to right angles (`--snap-angles 1e-4`).
fn snapped_section(root: &Path) {
    const FILE: &str = "xarm_description/urdf/xarm7.urdf";
    println!("\n## xarm7 with and without `--snap-angles`\n");
    let Some(path) = corpus_dir(root)
        .map(|d| d.join(FILE))
        .filter(|p| p.exists())
    else {
        println!(
            "Not measured: the public corpus was not found (run `.ci/run` once, or set \
             `SDEM_CORPUS` to example-robot-data's robots directory).\n"
        );
        return;
    };
    println!(
        "`{FILE}` of PyPI's `example-robot-data` 6.0.0, the defaults of `sdem build` (-O2, \
         `auto`), loaded as written and with `--snap-angles 1e-4` (its `rpy=\"1.5708 0 0\"` \
         becomes exactly π/2, so the rotations' coefficients are 0 and ±1). Goals of the \
         one-driver issue at the defaults: `fk` of the end frame ≤ 350 mul, its Jacobian \
         ≤ 450, the regressor ≤ 10,000, τ ≤ 470; each about half with snapped angles.\n"
    );
    let build = |snap: Option<f64>| {
        let load = sdem_dynamics::model::LoadOptions {
            snap_angles: snap,
            ..Default::default()
        };
        let robot = sdem_dynamics::model::load_with(&path, &load)
            .expect("xarm7 loads")
            .robot;
        let (_, report) =
            sdem_codegen::api::generate(&robot, &sdem_codegen::api::Options::default())
                .expect("xarm7 builds");
        report.functions
    };
    let (plain, snapped) = (build(None), build(Some(1e-4)));
    println!("| function | mul | add | trig | route | snapped mul | snapped add | snapped trig | snapped route | snapped / as written (mul) |");
    println!("| --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | --- | ---: |");
    for (a, b) in plain.iter().zip(&snapped) {
        assert_eq!(a.function, b.function, "the same functions either way");
        let (o, s) = (a.result.ops, b.result.ops);
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            a.function,
            o.mul,
            o.add,
            o.trig,
            a.route,
            s.mul,
            s.add,
            s.trig,
            b.route,
            s.mul as f64 / o.mul.max(1) as f64
        );
    }
}

/// `forward_dynamics` at -O2 by each route: Lagrange–Euler (where the derivation
/// is in reach), recursive (CRBA + RNEA + factorisation) and ABA; `auto`'s pick.
fn forward_dynamics_section(root: &Path) {
    println!("\n## Forward dynamics routes\n");
    println!(
        "`forward_dynamics` at -O2 by each route (`--method le`, `ne`, `aba`; \
         `docs/generated-api.md`, *How the code is made*): mul + add (div), and the \
         route `auto` keeps. `chain30` is `sdem_num::fixtures::random_chain(30, 30)` \
         (general axes, offsets and inertias, as in `docs/scaling.md`); its \
         Lagrange-Euler derivation is out of reach.\n"
    );
    println!("| robot | DOF | le | ne | aba | auto |");
    println!("| --- | ---: | ---: | ---: | ---: | --- |");
    let pipeline = Pipeline::new(OptLevel::O2);
    let robots = [
        ("arm7", Some("examples/arm7.urdf")),
        ("puma560", Some("examples/puma560.toml")),
        ("human15", Some("examples/human15.toml")),
        ("chain30", None),
    ];
    for (name, file) in robots {
        let robot = match file {
            Some(f) => sdem_dynamics::model::load(root.join(f)).expect("loading the robot"),
            None => sdem_num::fixtures::random_chain(30, 30),
        };
        let with_le = file.is_some();
        let options = if with_le {
            DeriveOptions::dynamics()
        } else {
            let only = ["forward_dynamics".to_string()];
            sdem_codegen::builder::derive_options_for(&only, Method::Recursive, &robot)
                .expect("known functions")
        };
        let model = Model::derive(&robot, &options).expect("deriving");
        let outputs = RobotOutputs::from_model(&model)
            .expect("outputs")
            .with_robot(&robot);
        let run = |method: Method| {
            let (_, reports) = outputs
                .clone()
                .with_method(method)
                .compile(&[Kind::ForwardDynamics], &pipeline)
                .expect("compiling");
            reports.into_iter().next().expect("one report")
        };
        let cell = |o: OpCounts| format!("{} + {} ({})", o.mul, o.add, o.div);
        let le = if with_le {
            cell(run(Method::LagrangeEuler).result.ops)
        } else {
            "—".to_string()
        };
        let auto = run(Method::Auto).route;
        println!(
            "| {name} | {} | {le} | {} | {} | {auto} |",
            robot.dof(),
            cell(run(Method::Recursive).result.ops),
            cell(run(Method::Articulated).result.ops),
        );
    }
}

/// The derivative functions of PUMA 560 and the 7-joint arm at -O2 by both routes.
fn derivatives_section(root: &Path) {
    println!("\n## Derivative functions\n");
    println!(
        "`inverse_dynamics_derivatives` and `forward_dynamics_derivatives` at -O2: `le` \
         differentiates the Lagrange–Euler polynomials in the ring, `ne` the Newton–Euler \
         program on the DAG, by forward mode (a tangent per element of q and q̇) or by \
         reverse mode (an adjoint sweep per joint), whichever has fewer operations (`ne \
         mode`; `forward_dynamics_derivatives` reuses the inverse derivatives); `auto` \
         keeps the cheaper route (the `ne` columns here for both robots).\n"
    );
    println!("| robot | function | le mul | le add | ne mul | ne add | ne mode |");
    println!("| --- | --- | ---: | ---: | ---: | ---: | --- |");
    let kinds = [
        Kind::InverseDynamicsDerivatives,
        Kind::ForwardDynamicsDerivatives,
    ];
    let pipeline = Pipeline::new(OptLevel::O2);
    for (title, file) in &ROBOTS[..2] {
        let robot = sdem_dynamics::model::load(root.join(file)).expect("loading the robot");
        let model = Model::derive(&robot, &DeriveOptions::dynamics()).expect("deriving");
        let outputs = RobotOutputs::from_model(&model)
            .expect("outputs")
            .with_robot(&robot);
        let counts = |method: Method| {
            let (_, reports) = outputs
                .clone()
                .with_method(method)
                .compile(&kinds, &pipeline)
                .expect("compiling");
            reports
                .into_iter()
                .map(|r| {
                    (
                        r.result.ops,
                        r.passes.iter().any(|p| p.info.name == "adjoint" && p.kept),
                    )
                })
                .collect::<Vec<_>>()
        };
        let (le, ne) = (counts(Method::LagrangeEuler), counts(Method::Recursive));
        // The forward derivatives take the inverse ones' mode.
        let mode = if ne[0].1 { "reverse" } else { "forward" };
        for (k, kind) in kinds.iter().enumerate() {
            println!(
                "| {title} | {} | {} | {} | {} | {} | {mode} |",
                outputs.function_name(kind),
                le[k].0.mul,
                le[k].0.add,
                ne[k].0.mul,
                ne[k].0.add
            );
        }
    }
}

/// The floating-base functions of the floating examples at -O2, with the
/// Euler-coordinate inverse dynamics and mass matrix where they are generated.
fn floating_section(root: &Path) {
    println!("\n## Floating base\n");
    println!(
        "The floating functions (free root body: base pose and spatial velocity; \
         `docs/generated-api.md`, *Floating base*) at -O2, and, where the \
         Lagrange-Euler derivation is in reach, the Euler-coordinate inverse dynamics \
         and mass matrix of the same robot (six more coordinates).\n"
    );
    println!("| robot | DOF | function | mul | add | div | trig | route |");
    println!("| --- | ---: | --- | ---: | ---: | ---: | ---: | --- |");
    let pipeline = Pipeline::new(OptLevel::O2);
    for file in ["examples/quadruped.toml", "examples/humanoid.toml"] {
        let robot = sdem_dynamics::model::load(root.join(file)).expect("loading the robot");
        let names: Vec<String> = floating::FUNCTIONS.iter().map(|f| f.to_string()).collect();
        let mut rows = Vec::new();
        let outputs = RobotOutputs::floating_only(&robot).expect("a floating base");
        let kinds = outputs.select(&names).expect("floating functions");
        let (_, reports) = outputs.compile(&kinds, &pipeline).expect("compiling");
        rows.extend(reports);
        if sdem_codegen::api::Budget::default().lagrange_euler_fits(&robot) {
            let model = Model::derive(&robot, &DeriveOptions::dynamics()).expect("deriving");
            let outputs = RobotOutputs::from_model(&model)
                .expect("outputs")
                .with_robot(&robot);
            let kinds = outputs
                .select(&["inverse_dynamics".into(), "mass_matrix".into()])
                .expect("functions");
            let (_, reports) = outputs.compile(&kinds, &pipeline).expect("compiling");
            rows.extend(reports);
        }
        for r in rows {
            let o = r.result.ops;
            println!(
                "| `{file}` | {} | {} | {} | {} | {} | {} | {} |",
                robot.joints.len(),
                r.function,
                o.mul,
                o.add,
                o.div,
                o.trig,
                r.route
            );
        }
    }
}

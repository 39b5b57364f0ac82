//! End to end: derive, optimise (-O2), generate C, compile it with the system
//! compiler (`cc`, and `clang` when installed) and compare every generated
//! function with the numeric oracle (spatial-algebra RNEA/CRBA) at 1,000 random
//! states per robot: 1e-9 relative for `double`, 1e-4 for `float`. Robots: a
//! PUMA 560-like arm with general inertias, random chains and trees (with
//! prismatic joints and couplings), and every example robot of at most
//! `MAX_EXAMPLE_DOF` coordinates (`MAX_RECURSIVE_EXAMPLE_DOF` without couplings) (`examples/*.{toml,urdf}`, `tests/in/good/*.toml`),
//! closed chains with their loop functions Φ, Φ_q and γ.
//!
//! Also records the op counts of the PUMA-like arm's inverse dynamics, so a
//! regression in the optimiser shows.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use nalgebra::DVector;
use sdem_cli::verify::{expected, inputs, random_states};
use sdem_codegen::backend::c::{self, Options};
use sdem_codegen::backend::{write_files, Precision, Unit};
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_codegen::robot::{Kind, RobotOutputs};
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_num::fixtures::{random_chain, random_coupled_tree, random_tree};
use sdem_num::Oracle;
use sdem_tests::puma_like;

fn have(compiler: &str) -> bool {
    Command::new(compiler)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn compile(dir: &Path, unit: &Unit, options: &Options, compiler: &str) -> PathBuf {
    let files = c::write(unit, options).unwrap();
    write_files(dir, &files).unwrap();
    std::fs::write(dir.join("harness.c"), c::harness::source(unit, options)).unwrap();
    let exe = dir.join(format!("run-{compiler}"));
    let prefix = c::writer::symbols(unit, options).prefix;
    let out = Command::new(compiler)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-O0", "-o"])
        .arg(&exe)
        .arg(dir.join("harness.c"))
        .arg(dir.join(format!("{prefix}.c")))
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{compiler}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

fn execute(exe: &Path, input: &str) -> Vec<Vec<f64>> {
    use std::io::Write;
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let text = input.to_string();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()).unwrap());
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Checks one output against the oracle's value: `|got − want|∞ ≤ tol · max(1, |want|∞)`.
fn close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let err = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        err <= tol * scale,
        "{what}: error {err:e} (scale {scale:e})\n got  {got:?}\n want {want:?}"
    );
}

/// Generates all functions of `robot`, compiles them and checks `states` random states
/// (`double` with cc, `float` with cc, and `double` with clang too when `clang`).
fn check_robot(robot: &Robot, seed: u64, states: usize, clang: bool) {
    let model = Model::derive(robot, &DeriveOptions::default()).unwrap();
    let outputs = RobotOutputs::from_model(&model)
        .unwrap()
        .with_robot(robot)
        .with_friction(robot)
        .unwrap();
    let kinds = outputs.kinds();
    let (unit, _) = outputs
        .compile(&kinds, &Pipeline::new(OptLevel::O2))
        .unwrap();
    let mut oracle = Oracle::new(robot).unwrap().with_friction(true);
    let n = oracle.dof();
    let states = random_states(n, states, seed);
    let mut input = String::new();
    let mut calls: Vec<(usize, usize)> = Vec::new();
    for (si, st) in states.iter().enumerate() {
        for k in 0..kinds.len() {
            let arrays = inputs(&unit, k, st).expect("known input arrays");
            let _ = write!(input, "{k}");
            for a in arrays {
                for x in a {
                    let _ = write!(input, " {x:e}");
                }
            }
            input.push('\n');
            calls.push((si, k));
        }
    }
    // The oracle's values, once.
    let wants: Vec<Vec<f64>> = calls
        .iter()
        .map(|&(si, k)| {
            let generated = sdem_codegen::api::Generated::of(&outputs, Vec::new());
            expected(&mut oracle, &generated, &kinds[k], &states[si]).unwrap()
        })
        .collect();
    let mut runs: Vec<(Precision, f64, &str)> =
        vec![(Precision::F64, 1e-9, "cc"), (Precision::F32, 1e-4, "cc")];
    assert!(have("cc"), "a C compiler `cc` is required");
    if clang && have("clang") {
        runs.push((Precision::F64, 1e-9, "clang"));
    }
    for (precision, tol, compiler) in runs {
        let dir = std::env::temp_dir().join(format!(
            "sdem-e2e-{}-{precision:?}-{compiler}-{}",
            robot.name,
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let options = Options {
            precision,
            ..Options::default()
        };
        let exe = compile(&dir, &unit, &options, compiler);
        let got = execute(&exe, &input);
        assert_eq!(got.len(), calls.len());
        for ((&(si, k), g), w) in calls.iter().zip(&got).zip(&wants) {
            let what = format!(
                "{} {} state {si} ({precision:?}, {compiler})",
                robot.name, unit.functions[k].program.name
            );
            // Forward dynamics: compare the residual M·qdd − (τ − bias) (backward error),
            // which does not amplify by M's condition number.
            if kinds[k] == Kind::ForwardDynamics {
                let st = &states[si];
                let m = oracle.mass_matrix(&st.q).unwrap();
                let b = DVector::from_vec(st.tau.clone()) - oracle.bias(&st.q, &st.qd).unwrap();
                let r = &m * DVector::from_vec(g.clone()) - &b;
                let scale =
                    1.0 + b.amax() + m.amax() * g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                assert!(r.amax() <= tol * scale, "{what}: residual {:e}", r.amax());
            } else {
                close(g, w, tol, &what);
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn puma_like_generated_c_matches_oracle() {
    check_robot(&puma_like(), 1, 1000, true);
}

#[test]
fn random_robots_generated_c_matches_oracle() {
    check_robot(&random_chain(3, 4), 2, 1000, false);
    check_robot(&random_tree(5, 5), 3, 1000, false);
    check_robot(&random_coupled_tree(7, 5), 4, 1000, false);
}

/// Larger example robots take too long to compile at test time.
const MAX_EXAMPLE_DOF: usize = 7;
/// Up to this many coordinates when the recursive routes apply (a tree without
/// couplings): their code stays small (the 15-DOF human body).
const MAX_RECURSIVE_EXAMPLE_DOF: usize = 15;

#[test]
fn example_robots_generated_c_matches_oracle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut paths: Vec<PathBuf> = ["examples", "tests/in/good"]
        .iter()
        .filter_map(|d| std::fs::read_dir(root.join(d)).ok())
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty(), "no example robots found");
    for (k, path) in paths.iter().enumerate() {
        let robot =
            sdem_dynamics::model::load(path).unwrap_or_else(|_| panic!("{}", path.display()));
        let limit = if robot.couplings.is_empty() {
            MAX_RECURSIVE_EXAMPLE_DOF
        } else {
            MAX_EXAMPLE_DOF
        };
        if robot.dof() > limit {
            eprintln!(
                "{}: {} DOF, skipped (limit {limit})",
                path.display(),
                robot.dof()
            );
            continue;
        }
        check_robot(&robot, 100 + k as u64, 1000, false);
    }
}

/// Joint friction (viscous and Coulomb, on some joints, a prismatic one included) in
/// the generated C: inverse and forward dynamics, the friction function and the
/// regressor's friction columns against the oracle, which adds the same friction.
#[test]
fn friction_in_compiled_c_matches_the_oracle() {
    let mut robot = random_chain(31, 5);
    for (j, viscous, coulomb) in [(0, 0.8, 1.5), (2, 0.0, 0.4), (4, 2.0, 0.0)] {
        robot.joints[j].friction = Some(sdem_dynamics::Friction { viscous, coulomb });
    }
    check_robot(&robot, 77, 200, false);
}

/// The op counts the optimiser reaches on the PUMA-like arm (general inertias):
/// -O2 must beat -O0 by far, and must not regress past the recorded figures.
#[test]
fn puma_like_op_counts() {
    let robot = puma_like();
    let model = Model::derive(&robot, &DeriveOptions::dynamics()).unwrap();
    let outputs = RobotOutputs::from_model(&model).unwrap().with_robot(&robot);
    let count = |level| {
        let (unit, _) = outputs
            .compile(&[Kind::InverseDynamics], &Pipeline::new(level))
            .unwrap();
        unit.functions[0].program.op_counts()
    };
    let (o0, o2) = (count(OptLevel::O0), count(OptLevel::O2));
    println!("puma_like inverse_dynamics: -O0 {o0}\n                            -O2 {o2}");
    assert!(o2.mul * 4 < o0.mul && o2.add * 2 < o0.add, "{o0} vs {o2}");
    assert!(
        o2.mul <= MAX_ID_MUL && o2.add <= MAX_ID_ADD,
        "regressed: {o2}"
    );
}

/// Recorded -O2 figures for the PUMA-like inverse dynamics (update when they improve).
const MAX_ID_MUL: usize = 296;
const MAX_ID_ADD: usize = 242;

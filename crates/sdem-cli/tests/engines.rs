//! `--engine`: `sdem eval`, `sdem simulate` and `sdem verify` give the same
//! numbers on the JIT (the default) and on the interpreter (`--engine interp`),
//! within 1e-12 relative, and `verify` reports the JIT against both.

use std::path::PathBuf;

use sdem_num::fixtures::SplitMix64;

mod common;
use common::{example, sdem, text};

/// Largest difference accepted between the engines, relative to `max(1, |x|)`.
const TOL: f64 = 1e-12;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-engines-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The numbers of a CSV table after its header, row by row.
fn table(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// `args` run with the default engine and with each of `others`; every table
/// (stdout, or the file `out` where given) equal to the default's within [`TOL`].
fn same_tables(args: &[&str], others: &[&str], out: Option<&PathBuf>) {
    let run = |extra: &[&str]| -> Vec<Vec<f64>> {
        let all: Vec<&str> = args.iter().chain(extra).copied().collect();
        let o = sdem(&all);
        assert!(o.status.success(), "{all:?}: {}", text(&o));
        match out {
            Some(path) => table(&std::fs::read_to_string(path).unwrap()),
            None => table(&String::from_utf8_lossy(&o.stdout)),
        }
    };
    let jit = run(&[]);
    assert!(!jit.is_empty() && !jit[0].is_empty());
    for engine in others {
        let other = run(&["--engine", engine]);
        assert_eq!(other.len(), jit.len(), "{engine}: rows");
        for (r, (a, b)) in jit.iter().zip(&other).enumerate() {
            assert_eq!(a.len(), b.len(), "{engine}: row {r}");
            for (x, y) in a.iter().zip(b) {
                assert!(
                    (x - y).abs() <= TOL * x.abs().max(1.0),
                    "{args:?} --engine {engine}, row {r}: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn eval_gives_the_same_values_on_both_engines() {
    let joints = ["j1", "j2", "j3", "j4", "j5", "j6"];
    let header: Vec<String> = ["q", "qd", "qdd"]
        .iter()
        .flat_map(|p| joints.iter().map(move |j| format!("{p}_{j}")))
        .collect();
    let mut csv = header.join(",") + "\n";
    let mut rng = SplitMix64::new(3);
    for _ in 0..20 {
        let cells: Vec<String> = rng
            .vector(18, -3.0, 3.0)
            .iter()
            .map(|x| x.to_string())
            .collect();
        csv += &(cells.join(",") + "\n");
    }
    let states = scratch("puma_states.csv");
    std::fs::write(&states, csv).unwrap();
    let puma = example("puma560.toml");
    for function in ["inverse-dynamics", "mass-matrix", "coriolis", "gravity"] {
        same_tables(
            &[
                "eval",
                puma.to_str().unwrap(),
                "--function",
                function,
                "--states",
                states.to_str().unwrap(),
            ],
            &["interp", "jit"],
            None,
        );
    }
}

#[test]
fn simulate_gives_the_same_trajectory_on_both_engines() {
    let puma = example("puma560.toml");
    let csv = scratch("puma_trajectory.csv");
    same_tables(
        &[
            "simulate",
            puma.to_str().unwrap(),
            "--duration",
            "0.2",
            "--dt",
            "1e-3",
            "--q0",
            "0.1,-0.5,0.3,0,0.2,0",
            "--torque",
            "gravity",
            "--out",
            csv.to_str().unwrap(),
        ],
        &["interp", "jit"],
        Some(&csv),
    );
}

#[test]
fn verify_compares_the_jit_with_the_interpreter_and_the_oracle() {
    let robot = example("scara.toml");
    let path = robot.to_str().unwrap();
    let out = sdem(&["verify", path, "--states", "20"]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    for section in [
        "in process, JIT (f64)",
        "in process, interpreter (f64)",
        "JIT against the interpreter, tolerance 1e-12",
    ] {
        assert!(t.contains(section), "{section}: {t}");
    }
    let out = sdem(&["verify", path, "--states", "20", "--engine", "interp"]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(t.contains("in process, interpreter (f64)"), "{t}");
    assert!(!t.contains("JIT"), "{t}");
}

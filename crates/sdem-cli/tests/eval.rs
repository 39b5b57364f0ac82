//! `sdem eval` end to end: values against the numeric oracle, formats, errors.

use std::path::PathBuf;

use sdem_num::fixtures::SplitMix64;
use sdem_num::Oracle;

mod common;
use common::{example, sdem};

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-eval-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

const JOINTS: [&str; 6] = ["j1", "j2", "j3", "j4", "j5", "j6"];

fn header() -> String {
    let mut cols = Vec::new();
    for p in ["q", "qd", "qdd"] {
        for j in JOINTS {
            cols.push(format!("{p}_{j}"));
        }
    }
    cols.join(",")
}

#[test]
fn inverse_dynamics_matches_the_oracle() {
    let mut rng = SplitMix64::new(5);
    let mut text = header() + "\n";
    let mut states = Vec::new();
    for _ in 0..5 {
        let s = rng.vector(18, -2.0, 2.0);
        let cells: Vec<String> = s.iter().map(|x| x.to_string()).collect();
        text += &(cells.join(",") + "\n");
        states.push(s);
    }
    let csv = scratch("puma_states.csv", &text);
    let puma = example("puma560.toml");
    let out = sdem(&[
        "eval",
        puma.to_str().unwrap(),
        "--function",
        "inverse-dynamics",
        "--states",
        csv.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut lines = stdout.lines();
    assert_eq!(
        lines.next().unwrap(),
        "tau_j1,tau_j2,tau_j3,tau_j4,tau_j5,tau_j6"
    );
    let robot = sdem_dynamics::model::load(&puma).unwrap();
    let mut oracle = Oracle::new(&robot).unwrap();
    for s in &states {
        let tau = oracle
            .inverse_dynamics(&s[0..6], &s[6..12], &s[12..18])
            .unwrap();
        let row: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        for i in 0..6 {
            assert!(
                (row[i] - tau[i]).abs() <= 1e-9 * (1.0 + tau[i].abs()),
                "{row:?} vs {tau}"
            );
        }
    }
    assert!(lines.next().is_none());
}

#[test]
fn gravity_needs_only_positions_and_json_lists_the_joints() {
    let csv = scratch("q_only.csv", "q_j1,q_j2,q_j3,q_j4,q_j5,q_j6\n0,0,0,0,0,0\n");
    let puma = example("puma560.toml");
    let out = sdem(&[
        "eval",
        puma.to_str().unwrap(),
        "--function",
        "gravity",
        "--states",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("\"joints\": [\"j1\", \"j2\", \"j3\", \"j4\", \"j5\", \"j6\"]"),
        "{stdout}"
    );
    assert!(stdout.contains("\"outputs\": [\"g_j1\""), "{stdout}");
    assert!(stdout.contains("\"function\": \"gravity\""), "{stdout}");
    let fk = sdem(&[
        "eval",
        puma.to_str().unwrap(),
        "--function",
        "fk:flange",
        "--states",
        csv.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&fk.stdout);
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "T00,T01,T02,T03,T10,T11,T12,T13,T20,T21,T22,T23"
    );
    let row: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // The example's header: flange at (0.4521, -0.15005, 0.4318) at q = 0.
    assert!(
        (row[3] - 0.4521).abs() < 1e-12
            && (row[7] + 0.15005).abs() < 1e-12
            && (row[11] - 0.4318).abs() < 1e-12,
        "{row:?}"
    );
}

#[test]
fn bad_state_files_are_reported_with_line_numbers() {
    let puma = example("puma560.toml");
    let csv = scratch(
        "missing.csv",
        "q_j1,q_j2,q_j3,q_j4,q_j5,q_j6\n0,0,0,0,0,0\n",
    );
    let out = sdem(&[
        "eval",
        puma.to_str().unwrap(),
        "--function",
        "coriolis",
        "--states",
        csv.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr.contains("missing.csv:1: missing column `qd_j1`"),
        "{stderr}"
    );
    let csv = scratch(
        "bad.csv",
        "q_j1,q_j2,q_j3,q_j4,q_j5,q_j6\n0,0,0,0,0,0\n0,0,zero,0,0,0\n",
    );
    let out = sdem(&[
        "eval",
        puma.to_str().unwrap(),
        "--function",
        "mass-matrix",
        "--states",
        csv.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr.contains("bad.csv:3: column `q_j3`: `zero` is not a number"),
        "{stderr}"
    );
    let out = sdem(&[
        "eval",
        puma.to_str().unwrap(),
        "--function",
        "fk:nowhere",
        "--states",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no frame or body named `nowhere`"));
}

/// Runs `sdem eval` on the PUMA 560 with a state file of `columns`; header and rows.
fn eval_rows(
    function: &str,
    file: &str,
    columns: &[&str],
    states: &[Vec<f64>],
) -> (String, Vec<Vec<f64>>) {
    let mut cols = Vec::new();
    for p in columns {
        for j in JOINTS {
            cols.push(format!("{p}_{j}"));
        }
    }
    let mut text = cols.join(",") + "\n";
    for s in states {
        let cells: Vec<String> = s.iter().map(|x| x.to_string()).collect();
        text += &(cells.join(",") + "\n");
    }
    let csv = scratch(file, &text);
    let puma = example("puma560.toml");
    let out = sdem(&[
        "eval",
        puma.to_str().unwrap(),
        "--function",
        function,
        "--states",
        csv.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut lines = stdout.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// `∂f/∂x_k` by central differences (step 1e-6).
fn column(x: &[f64], k: usize, mut f: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let h = 1e-6;
    let mut y = x.to_vec();
    y[k] += h;
    let p = f(&y);
    y[k] -= 2.0 * h;
    let m = f(&y);
    p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
}

#[test]
fn derivative_functions_match_differences_of_the_oracle() {
    let robot = sdem_dynamics::model::load(example("puma560.toml")).unwrap();
    let mut oracle = Oracle::new(&robot).unwrap();
    let mut rng = SplitMix64::new(9);
    let states: Vec<Vec<f64>> = (0..3).map(|_| rng.vector(18, -1.5, 1.5)).collect();
    let (header, rows) = eval_rows(
        "inverse-dynamics-derivatives",
        "idd.csv",
        &["q", "qd", "qdd"],
        &states,
    );
    let names: Vec<&str> = header.split(',').collect();
    assert_eq!(names.len(), 6 + 2 * 36);
    assert_eq!(
        (names[0], names[6], names[7], names[42]),
        ("tau_j1", "dtau_dq_j1_j1", "dtau_dq_j1_j2", "dtau_dqd_j1_j1")
    );
    for (s, row) in states.iter().zip(&rows) {
        let (q, qd, qdd) = (&s[0..6], &s[6..12], &s[12..18]);
        for k in 0..6 {
            let dq = column(q, k, |x| {
                oracle
                    .inverse_dynamics(x, qd, qdd)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            });
            let dqd = column(qd, k, |x| {
                oracle
                    .inverse_dynamics(q, x, qdd)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            });
            for i in 0..6 {
                assert!(
                    (row[6 + i * 6 + k] - dq[i]).abs() < 1e-6 * (1.0 + dq[i].abs()),
                    "{row:?}"
                );
                assert!(
                    (row[42 + i * 6 + k] - dqd[i]).abs() < 1e-6 * (1.0 + dqd[i].abs()),
                    "{row:?}"
                );
            }
        }
    }
    // Forward dynamics: the columns tau_<joint>; the last block is M⁻¹.
    let (header, rows) = eval_rows(
        "forward-dynamics-derivatives",
        "fdd.csv",
        &["q", "qd", "tau"],
        &states,
    );
    let names: Vec<&str> = header.split(',').collect();
    assert_eq!(names.len(), 6 + 3 * 36);
    assert_eq!((names[0], names[6 + 72]), ("qdd_j1", "dqdd_dtau_j1_j1"));
    for (s, row) in states.iter().zip(&rows) {
        let (q, qd, tau) = (&s[0..6], &s[6..12], &s[12..18]);
        let m = oracle.mass_matrix(q).unwrap();
        let id = oracle.inverse_dynamics(q, qd, &row[0..6]).unwrap();
        for i in 0..6 {
            assert!((id[i] - tau[i]).abs() < 1e-8, "tau(qdd) {id} vs {tau:?}");
            for k in 0..6 {
                let mi: f64 = (0..6).map(|j| m[(i, j)] * row[78 + j * 6 + k]).sum();
                let want = if i == k { 1.0 } else { 0.0 };
                assert!((mi - want).abs() < 1e-8, "M dqdd_dtau [{i}][{k}] = {mi}");
            }
        }
    }
}

/// `sdem eval` of a floating function of the quadruped at four random states:
/// the robot, the states (base pose, base velocity, six base columns, then three
/// per-joint blocks), the CSV file and the output's header and rows.
struct QuadrupedEval {
    robot: sdem_dynamics::Robot,
    states: Vec<Vec<f64>>,
    csv: std::path::PathBuf,
    header: String,
    rows: Vec<Vec<f64>>,
}

impl QuadrupedEval {
    fn run(function: &str, base: [&str; 6], blocks: [&str; 3], seed: u64) -> QuadrupedEval {
        let path = example("quadruped.toml");
        let robot = sdem_dynamics::model::load(&path).unwrap();
        let joints: Vec<&str> = robot.joints[6..].iter().map(|j| j.name.as_str()).collect();
        let mut cols: Vec<String> = [
            "base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz", "base_vx",
            "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
        ]
        .iter()
        .chain(&base)
        .map(|s| s.to_string())
        .collect();
        for p in blocks {
            cols.extend(joints.iter().map(|j| format!("{p}_{j}")));
        }
        let mut rng = SplitMix64::new(seed);
        let mut text = cols.join(",") + "\n";
        let mut states = Vec::new();
        for _ in 0..4 {
            // The quaternion is not normalised: the function normalises it.
            let s = rng.vector(cols.len(), -2.0, 2.0);
            let cells: Vec<String> = s.iter().map(|x| x.to_string()).collect();
            text += &(cells.join(",") + "\n");
            states.push(s);
        }
        let csv = scratch(&format!("quadruped_{function}.csv"), &text);
        let out = sdem(&[
            "eval",
            path.to_str().unwrap(),
            "--function",
            function,
            "--states",
            csv.to_str().unwrap(),
        ]);
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(
            out.status.success(),
            "{stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut lines = stdout.lines();
        let header = lines.next().unwrap().to_string();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), states.len(), "one output row per state");
        QuadrupedEval {
            robot,
            states,
            csv,
            header,
            rows,
        }
    }
}

#[test]
fn floating_inverse_dynamics_of_the_quadruped_matches_the_oracle() {
    let run = QuadrupedEval::run(
        "floating-inverse-dynamics",
        [
            "base_dvx", "base_dvy", "base_dvz", "base_dwx", "base_dwy", "base_dwz",
        ],
        ["q", "qd", "qdd"],
        8,
    );
    let (robot, states, csv) = (&run.robot, &run.states, &run.csv);
    assert!(
        run.header
            .starts_with("base_fx,base_fy,base_fz,base_nx,base_ny,base_nz,tau_fl_hip_abduction"),
        "{}",
        run.header
    );
    let mut lines = run.rows.iter();
    let mut oracle = Oracle::new(robot).unwrap();
    for s in states {
        let want = oracle
            .floating_inverse_dynamics(
                &s[0..7],
                &s[7..13],
                &s[13..19],
                &s[19..31],
                &s[31..43],
                &s[43..55],
            )
            .unwrap();
        let row = lines.next().unwrap();
        assert_eq!(row.len(), 18);
        for (g, w) in row.iter().zip(want.iter()) {
            assert!((g - w).abs() <= 1e-9 * (1.0 + w.abs()), "{row:?} vs {want}");
        }
    }
    // A fixed-base robot has no floating functions.
    let puma = example("puma560.toml");
    let out = sdem(&[
        "eval",
        puma.to_str().unwrap(),
        "--function",
        "floating-bias",
        "--states",
        csv.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("needs a floating base"));
}

/// `sdem eval --function floating-forward-dynamics` reads the base wrench and τ
/// and writes base_acc and q̈, which the oracle's floating inverse dynamics maps
/// back to the base wrench and τ.
#[test]
fn floating_forward_dynamics_of_the_quadruped_inverts_the_oracle() {
    let run = QuadrupedEval::run(
        "floating-forward-dynamics",
        [
            "base_fx", "base_fy", "base_fz", "base_nx", "base_ny", "base_nz",
        ],
        ["q", "qd", "tau"],
        9,
    );
    assert!(
        run.header
            .starts_with("base_dvx,base_dvy,base_dvz,base_dwx,base_dwy,base_dwz,qdd_fl_hip"),
        "{}",
        run.header
    );
    let mut oracle = Oracle::new(&run.robot).unwrap();
    for (s, row) in run.states.iter().zip(&run.rows) {
        assert_eq!(row.len(), 18);
        let back = oracle
            .floating_inverse_dynamics(
                &s[0..7],
                &s[7..13],
                &row[..6],
                &s[19..31],
                &s[31..43],
                &row[6..],
            )
            .unwrap();
        let forces: Vec<f64> = s[13..19].iter().chain(&s[43..55]).copied().collect();
        for (g, w) in back.iter().zip(&forces) {
            assert!(
                (g - w).abs() <= 1e-9 * (1.0 + w.abs()),
                "{back:?} vs {forces:?}"
            );
        }
    }
}

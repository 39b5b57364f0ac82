//! `sdem simulate` end to end: CSV and SVG output, closed chains, error exits.

use std::path::PathBuf;

mod common;
use common::{example, sdem};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-simulate-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn puma_passive_writes_csv_and_svg() {
    let robot = example("puma560.toml");
    let (csv, svg) = (scratch("puma.csv"), scratch("puma.svg"));
    let out = sdem(&[
        "simulate",
        robot.to_str().unwrap(),
        "--duration",
        "0.2",
        "--dt",
        "1e-3",
        "--q0",
        "0.1,-0.5,0.3,0,0.2,0",
        "--method",
        "dopri5",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("simulated 0.2 s of `puma560`"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 3 * 6 + 4);
    assert_eq!(header[0], "t");
    assert!(
        header[1].starts_with("q_")
            && header[7].starts_with("qd_")
            && header[13].starts_with("tau_")
    );
    assert_eq!(
        &header[19..],
        ["kinetic", "potential", "energy", "residual"]
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 201);
    assert_eq!(rows[0][1..7], [0.1, -0.5, 0.3, 0.0, 0.2, 0.0]);
    assert!((rows[200][0] - 0.2).abs() < 1e-12);
    let e0 = rows[0][21];
    assert!(rows
        .iter()
        .all(|r| (r[21] - e0).abs() < 1e-6 * (1.0 + e0.abs())));
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.starts_with("<svg") && plot.trim_end().ends_with("</svg>"));
    assert!(plot.matches("<polyline").count() >= 7);
}

#[test]
fn four_bar_with_reduction_stays_closed() {
    let robot = example("fourbar.toml");
    let csv = scratch("fourbar.csv");
    let out = sdem(&[
        "simulate",
        robot.to_str().unwrap(),
        "--duration",
        "0.5",
        "--q0",
        "1.0,-0.36105209221293266,1.7892514033875249",
        "--loops",
        "reduce",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let residuals: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(residuals.len(), 501);
    assert!(
        residuals.iter().all(|r| *r < 1e-10),
        "{:?}",
        residuals.iter().fold(0.0f64, |a, b| a.max(*b))
    );
}

#[test]
fn torque_file_and_bad_input() {
    let robot = example("puma560.toml");
    let torque = scratch("torque.csv");
    std::fs::write(
        &torque,
        "t,j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0,0\n1,1,0,0,0,0,0\n",
    )
    .unwrap();
    let csv = scratch("torque-out.csv");
    let ok = sdem(&[
        "simulate",
        robot.to_str().unwrap(),
        "--duration",
        "0.01",
        "--torque",
        torque.to_str().unwrap(),
        "--method",
        "euler",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        (last[13] - 0.01).abs() < 1e-12,
        "τ_1 interpolated: {}",
        last[13]
    );
    // Wrong number of initial positions: a clear message, exit 1, no output file.
    let missing = scratch("never.csv");
    let bad = sdem(&[
        "simulate",
        robot.to_str().unwrap(),
        "--q0",
        "0.1,0.2",
        "--out",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("--q0 has 2 values, but the robot has 6 coordinates"),
        "{stderr}"
    );
    assert!(!missing.exists());
    // A torque file with the wrong width.
    std::fs::write(&torque, "0,1,2\n").unwrap();
    let bad = sdem(&[
        "simulate",
        robot.to_str().unwrap(),
        "--torque",
        torque.to_str().unwrap(),
        "--out",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("3 columns, expected 7"));
}

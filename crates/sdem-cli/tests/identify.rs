//! `sdem identify` end to end: synthetic data from the numeric oracle, the written
//! description, derivative estimation and CSV diagnostics.

use std::path::{Path, PathBuf};

use sdem_dynamics::Robot;
use sdem_num::fixtures::SplitMix64;
use sdem_num::identify::{BaseParameters, FourierTrajectory};
use sdem_num::Oracle;

mod common;
use common::{example, sdem};

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-identify-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn text_of(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

const JOINTS: [&str; 6] = ["j1", "j2", "j3", "j4", "j5", "j6"];

/// CSV of `count` samples over one period of an excitation trajectory of `robot`, torques
/// from the oracle plus uniform noise of half-width `noise`; derivatives written when
/// `derivatives`.
fn data_csv(robot: &Robot, count: usize, noise: f64, derivatives: bool) -> String {
    // The data are of the real robot: its modelled friction is in the torques.
    let mut oracle = Oracle::new(robot).unwrap().with_friction(true);
    let trajectory = FourierTrajectory::random(6, 4, 0.2, 1.5, 3);
    let mut cols = vec!["t".to_string()];
    let prefixes: &[&str] = if derivatives {
        &["q", "qd", "qdd", "tau"]
    } else {
        &["q", "tau"]
    };
    for p in prefixes {
        cols.extend(JOINTS.iter().map(|j| format!("{p}_{j}")));
    }
    let mut out = cols.join(",") + "\n";
    let mut rng = SplitMix64::new(8);
    for (t, [q, qd, qdd]) in trajectory.period_samples(count) {
        let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        let mut row = vec![t];
        row.extend(&q);
        if derivatives {
            row.extend(&qd);
            row.extend(&qdd);
        }
        row.extend(tau.iter().map(|x| x + rng.uniform(-noise, noise)));
        let cells: Vec<String> = row.iter().map(|x| x.to_string()).collect();
        out += &(cells.join(",") + "\n");
    }
    out
}

fn base_of(path: &Path) -> (BaseParameters, nalgebra::DVector<f64>) {
    let robot = sdem_dynamics::model::load(path).unwrap();
    let base = BaseParameters::find(&robot).unwrap();
    let pi = Oracle::new(&robot).unwrap().parameters();
    let values = base.to_base(pi.as_slice()).unwrap();
    (base, values)
}

#[test]
fn identifies_the_puma_and_writes_a_valid_description() {
    // The published PUMA has bodies on the boundary of physical consistency (link 1 is
    // flat: Ixx + Izz = Iyy; link 3 has Izz = Iyy − Ixx), so any least-squares change
    // to them would be refused; this copy moves them inside.
    let published = std::fs::read_to_string(example("puma560.toml")).unwrap();
    let inside = published
        .replace(
            "inertia = { ixx = 0.175, iyy = 0.35, izz = 0.175 }",
            "inertia = { ixx = 0.2, iyy = 0.35, izz = 0.2 }",
        )
        .replace(
            "inertia = { ixx = 0.066, iyy = 0.086, izz = 0.020 }",
            "inertia = { ixx = 0.066, iyy = 0.086, izz = 0.025 }",
        );
    assert_ne!(inside, published);
    let puma = scratch("puma_inside.toml", &inside);
    let robot = sdem_dynamics::model::load(&puma).unwrap();
    let csv = scratch("puma.csv", &data_csv(&robot, 1500, 1e-6, true));
    let out_toml = csv.with_file_name("identified.toml");
    let out = sdem(&[
        "identify",
        puma.to_str().unwrap(),
        csv.to_str().unwrap(),
        "-o",
        out_toml.to_str().unwrap(),
    ]);
    let stdout = text_of(&out.stdout);
    assert!(out.status.success(), "{}", text_of(&out.stderr));
    assert!(stdout.contains("36 base parameters of 60 standard, from 1500 samples"));
    assert!(stdout.contains("condition number: "));
    assert!(stdout.contains("Izz_link2 - 0.18645124 m_link2"));
    let check = sdem(&["check", out_toml.to_str().unwrap()]);
    assert!(check.status.success(), "{}", text_of(&check.stderr));
    let (base, truth) = base_of(&puma);
    let (_, identified) = base_of(&out_toml);
    for k in 0..base.count() {
        assert!(
            (identified[k] - truth[k]).abs() < 1e-4 * (1.0 + truth[k].abs()),
            "{}",
            base.expression(k)
        );
    }
}

#[test]
fn consistent_fit_of_a_changed_robot() {
    // Data from a PUMA whose link 3 is 30% heavier; the prior is the published one.
    let puma = example("puma560.toml");
    let mut robot = sdem_dynamics::model::load(&puma).unwrap();
    let link3 = &mut robot.bodies[3].inertia;
    link3.mass *= 1.3;
    link3.inertia_com *= 1.3;
    let csv = scratch("heavier.csv", &data_csv(&robot, 1500, 1e-4, true));
    let out_toml = csv.with_file_name("heavier.toml");
    let out = sdem(&[
        "identify",
        puma.to_str().unwrap(),
        csv.to_str().unwrap(),
        "--consistent",
        "-o",
        out_toml.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text_of(&out.stderr));
    assert!(text_of(&out.stdout).contains("consistent fit: torque residual RMS"));
    let identified = sdem_dynamics::model::load(&out_toml).unwrap();
    let base = BaseParameters::find(&robot).unwrap();
    let truth = base
        .to_base(Oracle::new(&robot).unwrap().parameters().as_slice())
        .unwrap();
    let got = base
        .to_base(Oracle::new(&identified).unwrap().parameters().as_slice())
        .unwrap();
    // The well-excited combinations carrying link 3's mass.
    for name in ["Izz_link2", "mx_link2", "mx_link3"] {
        let k = (0..base.count()).find(|&k| base.name(k) == name).unwrap();
        assert!(
            (got[k] - truth[k]).abs() < 0.01 * truth[k].abs(),
            "{name}: {} vs {}",
            got[k],
            truth[k]
        );
    }
}

#[test]
fn estimates_derivatives_when_the_file_has_none() {
    let puma = example("puma560.toml");
    let robot = sdem_dynamics::model::load(&puma).unwrap();
    let csv = scratch("positions.csv", &data_csv(&robot, 2000, 0.0, false));
    let out = sdem(&["identify", puma.to_str().unwrap(), csv.to_str().unwrap()]);
    let stdout = text_of(&out.stdout);
    assert!(out.status.success(), "{}", text_of(&out.stderr));
    assert!(stdout.contains("estimated from t and q (Savitzky–Golay)"));
    let rms: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("torque residual RMS: "))
        .and_then(|l| l.split_whitespace().next())
        .unwrap()
        .parse()
        .unwrap();
    // Torques are tens of N·m; the filter's error leaves a small residual.
    assert!(rms < 1e-3, "{stdout}");
}

#[test]
fn bad_data_is_reported_with_file_line_and_column() {
    let puma = example("puma560.toml");
    let puma = puma.to_str().unwrap();
    let run = |name: &str, body: &str| {
        let path = scratch(name, body);
        let out = sdem(&["identify", puma, path.to_str().unwrap()]);
        assert!(!out.status.success());
        (path.display().to_string(), text_of(&out.stderr))
    };
    let mut header = vec!["t".to_string()];
    for p in ["q", "tau"] {
        header.extend(JOINTS.iter().map(|j| format!("{p}_{j}")));
    }
    let header = header.join(",");
    let row = vec!["0"; 13].join(",");
    let (file, err) = run(
        "nan.csv",
        &format!("{header}\n{row}\n0.1,1,x,0,0,0,0,0,0,0,0,0,0\n"),
    );
    assert!(
        err.contains(&format!("{file}:3:3: column `q_j2`: `x` is not a number")),
        "{err}"
    );
    let (file, err) = run("short.csv", "t,q_j1\n0,1\n");
    assert!(
        err.contains(&format!("{file}:1: missing columns `q_j2`")),
        "{err}"
    );
    let (file, err) = run("time.csv", &format!("{header}\n{row}\n{row}\n"));
    assert!(
        err.contains(&format!("{file}:3:1: column `t`: time 0 does not increase")),
        "{err}"
    );
    let (file, err) = run("fields.csv", &format!("{header}\n0,1\n"));
    assert!(
        err.contains(&format!("{file}:2: 2 fields, the header has 13")),
        "{err}"
    );
}

#[test]
fn friction_columns_are_fitted() {
    // Data from the PUMA with viscous friction 0.5 N·m·s on every joint.
    let puma = example("puma560.toml");
    let robot = sdem_dynamics::model::load(&puma).unwrap();
    let plain = data_csv(&robot, 1500, 1e-6, true);
    let mut lines = plain.lines();
    let mut text = lines.next().unwrap().to_string() + "\n";
    for line in lines {
        let mut cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        for j in 0..6 {
            cells[19 + j] += 0.5 * cells[7 + j];
        }
        let cells: Vec<String> = cells.iter().map(|x| x.to_string()).collect();
        text += &(cells.join(",") + "\n");
    }
    let csv = scratch("friction.csv", &text);
    let out = sdem(&[
        "identify",
        puma.to_str().unwrap(),
        csv.to_str().unwrap(),
        "--friction",
    ]);
    let stdout = text_of(&out.stdout);
    assert!(out.status.success(), "{}", text_of(&out.stderr));
    for j in JOINTS {
        let row = stdout
            .lines()
            .find(|l| l.ends_with(&format!("fv_{j} (viscous friction)")))
            .unwrap();
        let value: f64 = row.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert!((value - 0.5).abs() < 1e-3, "{row}");
    }
}

#[test]
fn excite_writes_a_trajectory_that_identifies_the_robot() {
    let puma = example("puma560.toml");
    let trajectory = scratch("excite.csv", "");
    let out = sdem(&[
        "excite",
        puma.to_str().unwrap(),
        "--candidates",
        "3",
        "--frequency",
        "0.2",
        "--rate",
        "200",
        "-o",
        trajectory.to_str().unwrap(),
    ]);
    let stdout = text_of(&out.stdout);
    assert!(out.status.success(), "{}", text_of(&out.stderr));
    assert!(stdout.contains("36 base parameters; best of 3 trajectories"));
    let condition: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("condition number: "))
        .unwrap()
        .parse()
        .unwrap();
    assert!(condition.is_finite() && condition > 1.0);
    assert!(stdout.contains("j1: q in ["));
    // Torques for the written states (by the oracle) identify the robot with that
    // condition number.
    let states = std::fs::read_to_string(&trajectory).unwrap();
    let mut lines = states.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t,q_j1,"));
    let robot = sdem_dynamics::model::load(&puma).unwrap();
    let mut oracle = Oracle::new(&robot).unwrap();
    let mut data = header.to_string();
    for j in JOINTS {
        data += &format!(",tau_{j}");
    }
    data += "\n";
    let mut rows = 0;
    for line in lines {
        let x: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let tau = oracle
            .inverse_dynamics(&x[1..7], &x[7..13], &x[13..19])
            .unwrap();
        let cells: Vec<String> = tau.iter().map(|t| t.to_string()).collect();
        data += &format!("{line},{}\n", cells.join(","));
        rows += 1;
    }
    assert_eq!(rows, 1000);
    let csv = scratch("excite_data.csv", &data);
    let out = sdem(&["identify", puma.to_str().unwrap(), csv.to_str().unwrap()]);
    let stdout = text_of(&out.stdout);
    assert!(out.status.success(), "{}", text_of(&out.stderr));
    let reported: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("condition number: "))
        .unwrap()
        .parse()
        .unwrap();
    // 500 points for the search, 1000 in the file: close, not equal.
    assert!(
        (reported / condition - 1.0).abs() < 0.05,
        "{reported} vs {condition}"
    );
}

#[test]
fn modelled_friction_is_identified_weighted_and_written() {
    // The PUMA with friction on two joints in its robot.toml; torques from the oracle,
    // which adds that friction.
    let text = std::fs::read_to_string(example("puma560.toml")).unwrap();
    let marker = "name = \"j2\"\n";
    assert!(text.contains(marker));
    let with_friction = text
        .replacen(
            marker,
            "name = \"j2\"\nfriction = { viscous = 1.5, coulomb = 0.8 }\n",
            1,
        )
        .replacen(
            "name = \"j5\"\n",
            "name = \"j5\"\nfriction = { viscous = 0.25, coulomb = 0.1 }\n",
            1,
        );
    let path = scratch("puma_friction.toml", &with_friction);
    let robot = sdem_dynamics::model::load(&path).unwrap();
    assert_eq!(robot.friction_joints(), vec![1, 4]);
    let csv = scratch("puma_friction.csv", &data_csv(&robot, 1500, 1e-4, true));
    let written = std::env::temp_dir()
        .join(format!("sdem-identify-test-{}", std::process::id()))
        .join("identified_friction.toml");
    let out = sdem(&[
        "identify",
        path.to_str().unwrap(),
        csv.to_str().unwrap(),
        "--weighted",
        "--consistent",
        "--friction",
        "-o",
        written.to_str().unwrap(),
    ]);
    let stdout = text_of(&out.stdout);
    assert!(out.status.success(), "{}\n{stdout}", text_of(&out.stderr));
    assert!(
        stdout.contains("weighted least squares, joint noise estimates: j1 "),
        "{stdout}"
    );
    let value = |name: &str| -> f64 {
        let row = stdout.lines().find(|l| l.ends_with(name)).unwrap();
        row.split_whitespace().nth(1).unwrap().parse().unwrap()
    };
    for (name, want) in [
        ("fv_j2 (viscous friction)", 1.5),
        ("fc_j2 (Coulomb friction)", 0.8),
        ("fv_j5 (viscous friction)", 0.25),
        ("fc_j5 (Coulomb friction)", 0.1),
    ] {
        let got = value(name);
        assert!((got - want).abs() < 0.01 * want, "{name}: {got}");
    }
    assert!(!stdout.contains("fv_j1"), "{stdout}");
    let identified = sdem_dynamics::model::load(&written).unwrap();
    let f = identified.joints[1].friction.unwrap();
    assert!(
        (f.viscous - 1.5).abs() < 0.015 && (f.coulomb - 0.8).abs() < 0.008,
        "{f:?}"
    );
    assert_eq!(identified.joints[0].friction, None);
}

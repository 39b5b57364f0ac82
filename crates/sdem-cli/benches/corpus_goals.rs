//! The one-driver issue's goals on the public corpus, measured as a user runs
//! sdem: `cargo bench -p sdem-cli --bench corpus_goals` prints the figures;
//! `-- --write` also rewrites their part of `docs/scaling.md` (between the
//! `corpus-goals` markers; the scaling bench keeps that part when it rewrites
//! the rest).
//!
//! For every URDF of the public corpus (PyPI's `example-robot-data`, found in
//! the corpus venv `target/corpus-venv` that `.ci/run` makes, or under the
//! directory `SDEM_CORPUS` names) that sdem loads, this runs the `sdem` binary
//! built with the bench:
//! - `sdem build FILE --target c -o DIR` (the defaults), timing it and summing
//!   the size of the files written;
//! - `sdem eval FILE --function F --states CSV` for `gravity`,
//!   `inverse-dynamics`, `mass-matrix` and the deepest body's `fk:BODY`, at 20
//!   random states (the functions and states of the corpus test); the slowest
//!   of the four is reported;
//! - `sdem verify FILE` (the defaults: every default function against the
//!   numeric reference at 200 states).
//!
//! Each time is wall-clock, the fastest of two runs; memory is the child's
//! peak resident set (`wait4`'s `ru_maxrss`), the larger of the two. The
//! operation counts of xarm7's functions (as written and with
//! `--snap-angles`) come from the one generation driver in process, as
//! `sdem build` makes them.

use std::fmt::Write as _;
use std::fs;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use sdem_codegen::api::{generate, Options};
use sdem_dynamics::model::{load_with, LoadOptions};
use sdem_dynamics::Robot;

/// The markers around this bench's part of docs/scaling.md.
const BEGIN: &str =
    "<!-- corpus-goals: begin (cargo bench -p sdem-cli --bench corpus_goals -- --write) -->";
const END: &str = "<!-- corpus-goals: end -->";

/// Random states per `sdem eval`, as in the corpus test.
const STATES: usize = 20;

/// The tolerance of `--snap-angles` for the snapped column: the CLI help's example
/// (`1.5708` is 3.7e-6 from π/2).
const SNAP_TOLERANCE: f64 = 1e-4;

/// One command's cost: wall time and peak resident memory.
#[derive(Clone, Copy, Default)]
struct Cost {
    time: Duration,
    rss_kib: u64,
}

impl Cost {
    /// The fastest time and the largest memory of two measurements.
    fn merge(self, other: Cost) -> Cost {
        Cost {
            time: self.time.min(other.time),
            rss_kib: self.rss_kib.max(other.rss_kib),
        }
    }
}

/// One corpus robot's figures.
struct Row {
    file: String,
    dof: usize,
    fixed: bool,
    build: Cost,
    c_bytes: u64,
    eval: Cost,
    verify: Cost,
    failure: Option<String>,
}

fn main() {
    let write = std::env::args().any(|a| a == "--write");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let Some(corpus) = corpus_dir(&root) else {
        eprintln!(
            "corpus_goals: no corpus found (set SDEM_CORPUS to example-robot-data's robots \
             directory, or run .ci/run once to make target/corpus-venv); nothing measured"
        );
        return;
    };
    let sdem = PathBuf::from(env!("CARGO_BIN_EXE_sdem"));
    let scratch = std::env::temp_dir().join(format!("sdem-corpus-goals-{}", std::process::id()));
    fs::create_dir_all(&scratch).expect("a scratch directory");
    let mut files = Vec::new();
    urdfs(&corpus, &mut files);
    files.sort();
    let mut rows = Vec::new();
    let mut not_loaded = Vec::new();
    for file in &files {
        let rel = file
            .strip_prefix(&corpus)
            .unwrap_or(file)
            .display()
            .to_string();
        let robot = match sdem_dynamics::model::load(file) {
            Ok(robot) => robot,
            Err(_) => {
                not_loaded.push(rel);
                continue;
            }
        };
        let row = measure(&sdem, file, rel, &robot, &scratch);
        eprintln!(
            "{} ({} DOF): build {:.2} s, eval {:.2} s, verify {:.2} s{}",
            row.file,
            row.dof,
            row.build.time.as_secs_f64(),
            row.eval.time.as_secs_f64(),
            row.verify.time.as_secs_f64(),
            row.failure
                .as_ref()
                .map(|f| format!(" ({f})"))
                .unwrap_or_default()
        );
        rows.push(row);
    }
    let _ = fs::remove_dir_all(&scratch);
    let xarm7 = corpus.join("xarm_description/urdf/xarm7.urdf");
    let ops = xarm7.exists().then(|| xarm7_ops(&xarm7));
    let text = report(&rows, &not_loaded, ops.as_ref());
    println!("{text}");
    if write {
        let doc = root.join("docs/scaling.md");
        let old = fs::read_to_string(&doc).expect("docs/scaling.md");
        fs::write(&doc, splice(&old, &text)).expect("writing docs/scaling.md");
        eprintln!("wrote {}", doc.display());
    }
}

/// The corpus's robots directory: `SDEM_CORPUS`, or the corpus venv's.
fn corpus_dir(root: &Path) -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("SDEM_CORPUS") {
        return Some(PathBuf::from(dir));
    }
    let lib = root.join("target/corpus-venv/lib");
    fs::read_dir(lib).ok()?.flatten().find_map(|python| {
        let dir = python
            .path()
            .join("site-packages/cmeel.prefix/share/example-robot-data/robots");
        dir.is_dir().then_some(dir)
    })
}

/// Every `.urdf` file under `dir`.
fn urdfs(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            urdfs(&path, out);
        } else if path.extension().is_some_and(|e| e == "urdf") {
            out.push(path);
        }
    }
}

/// Builds, evaluates and verifies one robot, twice each.
fn measure(sdem: &Path, file: &Path, rel: String, robot: &Robot, scratch: &Path) -> Row {
    let mut row = Row {
        file: rel,
        dof: robot.dof(),
        fixed: matches!(robot.base, sdem_dynamics::Base::Fixed),
        build: Cost::default(),
        c_bytes: 0,
        eval: Cost::default(),
        verify: Cost::default(),
        failure: None,
    };
    let out = scratch.join("out");
    let states = scratch.join("states.csv");
    fs::write(&states, states_csv(robot)).expect("writing the states");
    let file_arg = file.display().to_string();
    let mut functions: Vec<String> = if robot.dof() > 0 {
        ["gravity", "inverse-dynamics", "mass-matrix"]
            .map(String::from)
            .to_vec()
    } else {
        Vec::new()
    };
    functions.push(format!("fk:{}", deepest_body(robot)));
    for round in 0..2 {
        let _ = fs::remove_dir_all(&out);
        let out_arg = out.display().to_string();
        let build = run(sdem, &["build", &file_arg, "--target", "c", "-o", &out_arg]);
        let mut eval = Cost::default();
        for f in &functions {
            let args = ["eval", &file_arg, "--function", f, "--states"];
            let states_arg = states.display().to_string();
            let cost = run(sdem, &[&args[..], &[&states_arg]].concat());
            eval = match cost {
                Ok(c) if c.time > eval.time => Cost {
                    time: c.time,
                    rss_kib: eval.rss_kib.max(c.rss_kib),
                },
                Ok(c) => Cost {
                    rss_kib: eval.rss_kib.max(c.rss_kib),
                    ..eval
                },
                Err(e) => {
                    row.failure = Some(format!("eval {f}: {e}"));
                    eval
                }
            };
        }
        let verify = run(sdem, &["verify", &file_arg]);
        let pick = |old: Cost, new: Cost| if round == 0 { new } else { old.merge(new) };
        match build {
            Ok(c) => row.build = pick(row.build, c),
            Err(e) => row.failure = Some(format!("build: {e}")),
        }
        row.eval = pick(row.eval, eval);
        match verify {
            Ok(c) => row.verify = pick(row.verify, c),
            Err(e) => row.failure = Some(format!("verify: {e}")),
        }
    }
    row.c_bytes = dir_size(&out);
    let _ = fs::remove_dir_all(&out);
    row
}

/// Runs `sdem ARGS`, its output discarded, and measures it; a failure is the
/// first line of its standard error.
fn run(sdem: &Path, args: &[&str]) -> Result<Cost, String> {
    let start = Instant::now();
    let child = Command::new(sdem)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", sdem.display()))?;
    let pid = child.id() as libc::pid_t;
    let mut stderr = child.stderr.expect("piped stderr");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut text);
        text
    });
    let mut status: libc::c_int = 0;
    // SAFETY: `rusage` is plain data that wait4 fills; `pid` is our own child,
    // reaped here exactly once (the `Child` handle is not waited on).
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let waited = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let time = start.elapsed();
    let text = reader.join().unwrap_or_default();
    if waited != pid {
        return Err("wait4 failed".into());
    }
    let status = std::process::ExitStatus::from_raw(status);
    if !status.success() {
        return Err(text.lines().next().unwrap_or("failed").to_string());
    }
    Ok(Cost {
        time,
        rss_kib: usage.ru_maxrss.max(0) as u64,
    })
}

/// The states CSV `sdem eval` reads: a numbering column, then `q_`, `qd_`, `qdd_`
/// of each coordinate, uniform in ±1.5 rad (positions) and ±1 (rates).
fn states_csv(robot: &Robot) -> String {
    let names: Vec<&str> = robot
        .independent_joints()
        .into_iter()
        .map(|j| robot.joints[j].name.as_str())
        .collect();
    let mut header = vec!["state".to_string()];
    for prefix in ["q", "qd", "qdd"] {
        header.extend(names.iter().map(|n| format!("{prefix}_{n}")));
    }
    let mut text = header.join(",") + "\n";
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = |scale: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        scale * (2.0 * (seed >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
    };
    for k in 0..STATES {
        let mut row = vec![k.to_string()];
        for scale in [1.5, 1.0, 1.0] {
            row.extend(names.iter().map(|_| format!("{:.6}", uniform(scale))));
        }
        text += &(row.join(",") + "\n");
    }
    text
}

/// The body farthest (in joints) from the root, the first of equals; the root
/// when there is none.
fn deepest_body(robot: &Robot) -> String {
    let parent_of = |body: usize| {
        robot
            .joints
            .iter()
            .find(|j| j.child == body)
            .map(|j| j.parent)
    };
    let depth = |mut body: usize| {
        let mut d = 0;
        while let Some(p) = parent_of(body) {
            body = p;
            d += 1;
        }
        d
    };
    let deepest = (0..robot.bodies.len()).max_by_key(|&b| (depth(b), std::cmp::Reverse(b)));
    robot.bodies[deepest.unwrap_or(0)].name.clone()
}

/// The bytes of every file under `dir`.
fn dir_size(dir: &Path) -> u64 {
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .map(|e| match e.metadata() {
            Ok(m) if m.is_dir() => dir_size(&e.path()),
            Ok(m) => m.len(),
            Err(_) => 0,
        })
        .sum()
}

/// xarm7's operation counts (mul) of the goal's functions: as written, and with
/// `--snap-angles`.
struct Xarm7Ops {
    rows: Vec<(String, Option<usize>, Option<usize>, usize)>,
}

/// The goal's functions of xarm7 and their mul goals.
const XARM7_GOALS: [(&str, usize); 4] = [
    ("fk_link_eef", 350),
    ("jacobian_link_eef", 450),
    ("regressor", 10_000),
    ("inverse_dynamics", 470),
];

fn xarm7_ops(path: &Path) -> Xarm7Ops {
    let counts = |snap: Option<f64>| -> Vec<(String, usize)> {
        let load = LoadOptions {
            snap_angles: snap,
            ..LoadOptions::default()
        };
        let robot = load_with(path, &load).expect("xarm7 loads").robot;
        let (unit, _) = generate(&robot, &Options::default()).expect("xarm7 builds");
        unit.functions
            .iter()
            .map(|f| (f.program.name.clone(), f.program.op_counts().mul))
            .collect()
    };
    let (plain, snapped) = (counts(None), counts(Some(SNAP_TOLERANCE)));
    let find = |list: &[(String, usize)], name: &str| {
        list.iter().find(|(n, _)| n == name).map(|(_, m)| *m)
    };
    Xarm7Ops {
        rows: XARM7_GOALS
            .iter()
            .map(|(name, goal)| {
                (
                    name.to_string(),
                    find(&plain, name),
                    find(&snapped, name),
                    *goal,
                )
            })
            .collect(),
    }
}

fn secs(c: Cost) -> String {
    format!("{:.2}", c.time.as_secs_f64())
}

fn mib(c: Cost) -> String {
    format!("{:.0}", c.rss_kib as f64 / 1024.0)
}

fn met(ok: bool) -> &'static str {
    if ok {
        "met"
    } else {
        "**not met**"
    }
}

/// The worst row among `rows` by `key`, if any.
fn worst<'a, K: PartialOrd>(rows: &[&'a Row], key: impl Fn(&Row) -> K) -> Option<&'a Row> {
    rows.iter()
        .copied()
        .max_by(|a, b| key(a).partial_cmp(&key(b)).expect("comparable"))
}

/// The Markdown part of docs/scaling.md: the goals with the figures beside
/// them, then the per-robot table.
/// The build this bench and the `sdem` it runs were made by.
fn build_profile() -> &'static str {
    if cfg!(debug_assertions) {
        "a build with debug assertions (the test or dev profile, not the release profile \
         that `cargo bench` uses)"
    } else {
        "an optimised build"
    }
}

/// The part of docs/scaling.md: how it was made, the goals table, one row a robot.
fn report(rows: &[Row], not_loaded: &[String], ops: Option<&Xarm7Ops>) -> String {
    let ok: Vec<&Row> = rows.iter().filter(|r| r.failure.is_none()).collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## The public corpus against the one-driver issue's goals\n\n\
         Made by `cargo bench -p sdem-cli --bench corpus_goals -- --write` ({} of \
         `sdem`, run as a user runs it; crates/sdem-cli/benches/corpus_goals.rs says how): \
         {} URDFs of PyPI's `example-robot-data` that sdem loads{}. Time: wall-clock seconds, \
         the fastest of two runs; memory: the process's peak resident set. `eval`: the \
         slowest of `gravity`, `inverse-dynamics`, `mass-matrix` and the deepest body's \
         `fk` at {STATES} states; `verify`: the defaults (200 states).\n",
        build_profile(),
        rows.len(),
        if not_loaded.is_empty() {
            String::new()
        } else {
            format!(
                " ({} more do not load: {})",
                not_loaded.len(),
                not_loaded.join(", ")
            )
        }
    );
    let _ = writeln!(s, "| goal | measured | |\n| --- | --- | --- |");
    let arms: Vec<&Row> = ok
        .iter()
        .copied()
        .filter(|r| r.fixed && (6..=7).contains(&r.dof))
        .collect();
    if let Some(r) = worst(&arms, |r| r.build.time) {
        let _ = writeln!(
            s,
            "| default `sdem build` of every 6–7-joint arm ≤ 1 s | slowest of {}: {} s ({}) | {} |",
            arms.len(),
            secs(r.build),
            r.file,
            met(r.build.time.as_secs_f64() <= 1.0)
        );
    }
    let upto50: Vec<&Row> = ok.iter().copied().filter(|r| r.dof <= 50).collect();
    if let Some(r) = worst(&upto50, |r| r.build.time) {
        let _ = writeln!(
            s,
            "| default build of every corpus robot up to 50 joints ≤ 5 s | slowest of {}: {} s ({}, {} DOF) | {} |",
            upto50.len(),
            secs(r.build),
            r.file,
            r.dof,
            met(r.build.time.as_secs_f64() <= 5.0)
        );
    }
    let sevens: Vec<&Row> = ok.iter().copied().filter(|r| r.dof == 7).collect();
    if let Some(r) = worst(&sevens, |r| r.c_bytes) {
        let _ = writeln!(
            s,
            "| generated C of a 7-joint arm's default functions ≤ 1 MB | largest of {}: {:.0} KB ({}) | {} |",
            sevens.len(),
            r.c_bytes as f64 / 1e3,
            r.file,
            met(r.c_bytes <= 1_000_000)
        );
    }
    for (what, cost) in [
        ("eval", (|r: &Row| r.eval) as fn(&Row) -> Cost),
        ("verify", |r: &Row| r.verify),
    ] {
        if let (Some(t), Some(m)) = (
            worst(&ok, |r| cost(r).time),
            worst(&ok, |r| cost(r).rss_kib),
        ) {
            let _ = writeln!(
                s,
                "| `sdem {what}` of every corpus robot ≤ 10 s, ≤ 1 GB | slowest {} s ({}); largest {} MiB ({}) | {} |",
                secs(cost(t)),
                t.file,
                mib(cost(m)),
                m.file,
                met(cost(t).time.as_secs_f64() <= 10.0 && cost(m).rss_kib <= 1024 * 1024)
            );
        }
    }
    if let Some(ops) = ops {
        for (name, plain, snapped, goal) in &ops.rows {
            let show = |m: &Option<usize>| m.map_or("—".to_string(), |m| m.to_string());
            let half = match (plain, snapped) {
                (Some(p), Some(q)) if *p > 0 => format!(", {:.2}× of it", *q as f64 / *p as f64),
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                "| xarm7 `{name}` ≤ {goal} mul (about half with `--snap-angles`) | {} mul; snapped ({SNAP_TOLERANCE}) {} mul{half} | {} |",
                show(plain),
                show(snapped),
                met(plain.is_some_and(|p| p <= *goal))
            );
        }
    }
    let failed: Vec<&Row> = rows.iter().filter(|r| r.failure.is_some()).collect();
    for r in &failed {
        let _ = writeln!(
            s,
            "\n- {} failed: {}",
            r.file,
            r.failure.as_deref().unwrap_or_default()
        );
    }
    let _ = writeln!(
        s,
        "\n| robot | DOF | build s | build MiB | C KB | eval s | eval MiB | verify s | verify MiB |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.0} | {} | {} | {} | {} |",
            r.file,
            r.dof,
            secs(r.build),
            mib(r.build),
            r.c_bytes as f64 / 1e3,
            secs(r.eval),
            mib(r.eval),
            secs(r.verify),
            mib(r.verify)
        );
    }
    s
}

/// `doc` with the part between the markers replaced by `part` (appended, with
/// the markers, when the document has none).
fn splice(doc: &str, part: &str) -> String {
    let block = format!("{BEGIN}\n\n{}\n{END}\n", part.trim_end());
    match (doc.find(BEGIN), doc.find(END)) {
        (Some(a), Some(b)) if a < b => {
            format!(
                "{}{block}{}",
                &doc[..a],
                &doc[b + END.len()..].trim_start_matches('\n')
            )
        }
        _ => format!("{}\n{block}", doc.trim_end()),
    }
}

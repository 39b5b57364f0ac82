//! How derivation and optimisation scale with the size of the robot: time, peak
//! memory and the operation counts of inverse dynamics, for serial chains of 2–30
//! joints, walker trees of 6–60 joints, random trees and the example robots, by
//! the Lagrange–Euler route (`--method le`, where it finishes in reasonable time)
//! and the recursive route (`--method ne`, which derives no polynomials for the
//! dynamics).
//!
//! Run: `cargo bench -p sdem-tests --bench scaling` prints the tables;
//! `cargo bench -p sdem-tests --bench scaling -- --write` also rewrites
//! `docs/scaling.md` and `docs/scaling.svg`.
//!
//! Each time is the fastest of up to five runs (at most about a second of
//! repeats), measured in-process the way `sdem build` runs: `Model::derive` with
//! the options of the route, then `RobotOutputs::compile` at `-O2`. Peak memory is
//! the most heap the run held above what was allocated before it, counted by this
//! binary's global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use sdem_codegen::builder::derive_options_for;
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_codegen::OpCounts;
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_num::fixtures::{random_chain, random_tree};

/// The system allocator, counting the bytes held now and the most held since the
/// last [`reset_peak`].
struct PeakAllocator;

static HELD: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let now = HELD.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: every call is forwarded to `System` unchanged; the counters are only
// bookkeeping on the side.
unsafe impl GlobalAlloc for PeakAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            HELD.fetch_sub(layout.size(), Ordering::Relaxed);
            grew(new_size);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: PeakAllocator = PeakAllocator;

/// Makes the peak the bytes held now; returns them.
fn reset_peak() -> usize {
    let now = HELD.load(Ordering::Relaxed);
    PEAK.store(now, Ordering::Relaxed);
    now
}

/// The Lagrange–Euler route is measured on a family while its builds take under this
/// many seconds (the next size would take many times longer).
const LE_LIMIT_S: u64 = 5;

/// The five dynamics functions, the ones both routes make.
const DYNAMICS: [Kind; 5] = [
    Kind::InverseDynamics,
    Kind::MassMatrix,
    Kind::Coriolis,
    Kind::Gravity,
    Kind::ForwardDynamics,
];

/// One measurement: fastest time, peak heap, and τ's operation counts.
#[derive(Clone, Copy)]
struct Run {
    time: Duration,
    peak: usize,
    tau: OpCounts,
}

/// Derives and compiles `kinds` of `robot` by `method` as `sdem build` does.
fn build(robot: &Robot, kinds: &[Kind], method: Method) -> OpCounts {
    let options = match method {
        Method::Recursive => {
            derive_options_for(&[], Method::Recursive, robot).expect("known functions")
        }
        _ => DeriveOptions {
            loops: false,
            ..DeriveOptions::dynamics()
        },
    };
    let options = DeriveOptions {
        frames: sdem_dynamics::FrameSelection::Named(Vec::new()),
        jacobians: false,
        regressor: false,
        loops: false,
        ..options
    };
    let model = Model::derive(robot, &options).expect("deriving");
    let outputs = RobotOutputs::from_model(&model)
        .expect("outputs")
        .with_robot(robot)
        .with_method(method);
    let (unit, _) = outputs
        .compile(kinds, &Pipeline::new(OptLevel::O2))
        .expect("compiling");
    unit.functions[0].program.op_counts()
}

/// Times `build` (fastest of up to five runs within about a second) and its peak heap.
fn measure(robot: &Robot, kinds: &[Kind], method: Method) -> Run {
    let base = reset_peak();
    let start = Instant::now();
    let tau = build(robot, kinds, method);
    let mut time = start.elapsed();
    let peak = PEAK.load(Ordering::Relaxed) - base;
    let budget = Instant::now();
    for _ in 0..4 {
        if budget.elapsed() > Duration::from_secs(1) {
            break;
        }
        let start = Instant::now();
        build(robot, kinds, method);
        time = time.min(start.elapsed());
    }
    Run { time, peak, tau }
}

/// A walker: a pelvis, a two-joint spine carrying the upper body, and legs of three
/// revolute joints (hip yaw about z, hip pitch and knee about y) hung alternately
/// from the pelvis and the upper body, until `n` joints; geometry along the
/// coordinate axes and diagonal inertias, as real descriptions have them.
fn walker(n: usize) -> Robot {
    let mut t = format!("name = \"walker{n}\"\n");
    let link = |t: &mut String, name: &str, mass: f64, com_z: f64| {
        let _ = write!(
            t,
            "[[link]]\nname = \"{name}\"\nmass = {mass}\ncom = [0.0, 0.0, {com_z}]\n\
             inertia = {{ ixx = {:.4}, iyy = {:.4}, izz = {:.4} }}\n",
            0.1 * mass * 0.04,
            0.1 * mass * 0.05,
            0.1 * mass * 0.02
        );
    };
    let joint =
        |t: &mut String, name: &str, parent: &str, child: &str, xyz: [f64; 3], axis: &str| {
            let _ = write!(
                t,
                "[[joint]]\nname = \"{name}\"\ntype = \"revolute\"\nparent = \"{parent}\"\n\
             child = \"{child}\"\nxyz = [{:.3}, {:.3}, {:.3}]\naxis = {axis}\n",
                xyz[0], xyz[1], xyz[2]
            );
        };
    link(&mut t, "pelvis", 10.0, 0.05);
    link(&mut t, "spine1", 8.0, 0.1);
    link(&mut t, "torso", 25.0, 0.2);
    joint(
        &mut t,
        "spine_pitch",
        "pelvis",
        "spine1",
        [0.0, 0.0, 0.15],
        "[0, 1, 0]",
    );
    joint(
        &mut t,
        "spine_yaw",
        "spine1",
        "torso",
        [0.0, 0.0, 0.2],
        "[0, 0, 1]",
    );
    let mut joints = 2;
    let mut leg = 0;
    while joints < n {
        let (parent, z) = if leg % 2 == 0 {
            ("pelvis", -0.05)
        } else {
            ("torso", 0.4)
        };
        let angle = 0.7 * leg as f64;
        let mount = [0.15 * angle.cos(), 0.15 * angle.sin(), z];
        let segments = [
            ("hip_yaw", "[0, 0, 1]", mount),
            ("hip_pitch", "[0, 1, 0]", [0.0, 0.0, -0.05]),
            ("knee", "[0, 1, 0]", [0.0, 0.0, -0.4]),
        ];
        let mut parent = parent.to_string();
        for (k, (name, axis, xyz)) in segments.iter().enumerate() {
            if joints == n {
                break;
            }
            let child = format!("leg{leg}_{k}");
            link(&mut t, &child, [1.0, 6.0, 3.0][k], -0.2);
            joint(
                &mut t,
                &format!("leg{leg}_{name}"),
                &parent,
                &child,
                *xyz,
                axis,
            );
            parent = child;
            joints += 1;
        }
        leg += 1;
    }
    sdem_dynamics::model::from_toml_str(&format!("walker{n}.toml"), &t)
        .expect("the walker is a valid description")
        .robot
}

fn example(file: &str) -> Option<Robot> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(file);
    path.exists()
        .then(|| sdem_dynamics::model::load(&path).expect("the example loads"))
}

/// One table row.
struct Row {
    robot: String,
    dof: usize,
    family: &'static str,
    le: Option<Run>,
    ne: Option<Run>,
}

/// Adds a row, saying so on stderr (a full run takes minutes).
fn push(rows: &mut Vec<Row>, row: Row) {
    eprintln!(
        "{} ({} joints): le {} | ne {}",
        row.robot,
        row.dof,
        cells(row.le),
        cells(row.ne)
    );
    rows.push(row);
}

fn ms(d: Duration) -> String {
    format!("{:.1}", d.as_secs_f64() * 1e3)
}

fn mib(bytes: usize) -> String {
    format!("{:.1}", bytes as f64 / (1024.0 * 1024.0))
}

/// `le` and `ne` columns: time ms, peak MiB, τ mul, τ add.
fn cells(run: Option<Run>) -> String {
    match run {
        Some(r) => format!(
            "{} | {} | {} | {}",
            ms(r.time),
            mib(r.peak),
            r.tau.mul,
            r.tau.add
        ),
        None => "— | — | — | —".into(),
    }
}

fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| robot | joints | le ms | le MiB | le τ mul | le τ add | ne ms | ne MiB | ne τ mul | ne τ add |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            r.robot,
            r.dof,
            cells(r.le),
            cells(r.ne)
        );
    }
    s
}

/// A log-scale plot of build time against joints: one series per family and route.
fn plot(rows: &[Row]) -> String {
    const W: f64 = 760.0;
    const H: f64 = 440.0;
    const L: f64 = 70.0;
    const R: f64 = 210.0;
    const T: f64 = 30.0;
    const B: f64 = 50.0;
    let max_dof = rows.iter().map(|r| r.dof).max().unwrap_or(1) as f64;
    let x_max = (max_dof / 10.0).ceil() * 10.0;
    let times = rows
        .iter()
        .flat_map(|r| [r.le, r.ne])
        .flatten()
        .map(|r| r.time.as_secs_f64() * 1e3);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for t in times {
        lo = lo.min(t);
        hi = hi.max(t);
    }
    let (dlo, dhi) = (
        lo.log10().floor(),
        hi.log10().ceil().max(lo.log10().floor() + 1.0),
    );
    let x = |dof: f64| L + (W - L - R) * dof / x_max;
    let y = |ms: f64| T + (H - T - B) * (dhi - ms.log10()) / (dhi - dlo);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"{W}\" height=\"{H}\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">derive + optimise time (five dynamics functions, -O2)</text>\n",
        (W - R + L) / 2.0
    );
    for d in (dlo as i32)..=(dhi as i32) {
        let yy = y(10f64.powi(d));
        let _ = writeln!(
            s,
            "<line x1=\"{L}\" y1=\"{yy:.1}\" x2=\"{:.1}\" y2=\"{yy:.1}\" stroke=\"#ddd\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            W - R,
            L - 6.0,
            yy + 4.0,
            if d >= 0 { format!("{}", 10f64.powi(d)) } else { format!("1e{d}") }
        );
    }
    let mut tick = 0.0;
    while tick <= x_max {
        let xx = x(tick);
        let _ = writeln!(
            s,
            "<line x1=\"{xx:.1}\" y1=\"{T}\" x2=\"{xx:.1}\" y2=\"{:.1}\" stroke=\"#eee\"/><text x=\"{xx:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{tick}</text>",
            H - B,
            H - B + 16.0
        );
        tick += 10.0;
    }
    let _ = writeln!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">joints</text>\n\
         <text x=\"16\" y=\"{:.1}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {:.1})\">ms (log scale)</text>",
        (L + W - R) / 2.0,
        H - 12.0,
        (T + H - B) / 2.0,
        (T + H - B) / 2.0
    );
    let series: [(&str, bool, &str, &str); 6] = [
        ("chain", true, "#d62728", "chains, le"),
        ("chain", false, "#1f77b4", "chains, ne"),
        ("walker", true, "#ff7f0e", "walkers, le"),
        ("walker", false, "#2ca02c", "walkers, ne"),
        ("random tree", false, "#9467bd", "random trees, ne"),
        ("example", false, "#7f7f7f", "examples, ne"),
    ];
    for (k, (family, le, colour, name)) in series.iter().enumerate() {
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.family == *family)
            .filter_map(|r| {
                let run = if *le { r.le } else { r.ne };
                run.map(|run| (x(r.dof as f64), y(run.time.as_secs_f64() * 1e3)))
            })
            .collect();
        if points.is_empty() {
            continue;
        }
        let path: Vec<String> = points
            .iter()
            .map(|(a, b)| format!("{a:.1},{b:.1}"))
            .collect();
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"/>",
            path.join(" ")
        );
        for (a, b) in &points {
            let _ = writeln!(
                s,
                "<circle cx=\"{a:.1}\" cy=\"{b:.1}\" r=\"3\" fill=\"{colour}\"/>"
            );
        }
        let ly = T + 10.0 + 20.0 * k as f64;
        let _ = writeln!(
            s,
            "<line x1=\"{:.1}\" y1=\"{ly:.1}\" x2=\"{:.1}\" y2=\"{ly:.1}\" stroke=\"{colour}\" stroke-width=\"2\"/><text x=\"{:.1}\" y=\"{:.1}\">{name}</text>",
            W - R + 15.0,
            W - R + 40.0,
            W - R + 46.0,
            ly + 4.0
        );
    }
    s.push_str("</svg>\n");
    s
}

/// The figures quoted against the goals of issue #9, as text.
fn goals(arm7_full: Option<Duration>, rows: &[Row], puma: Option<OpCounts>) -> String {
    let mut s = String::new();
    if let Some(t) = arm7_full {
        let _ = writeln!(
            s,
            "- The 7-joint arm's full symbolic model (`Model::derive` with every output: M, h, g, τ, \
             every frame's pose and Jacobians, the regressor, the potential energy): {} ms on {} \
             threads (the regressor's columns and the Coriolis rows run in parallel, the regressor \
             beside the other groups; goal: under 20 ms).",
            ms(t),
            std::thread::available_parallelism().map_or(1, |n| n.get())
        );
    }
    if let Some(r) = rows.iter().find(|r| r.robot == "walker60") {
        if let Some(ne) = r.ne {
            let _ = writeln!(
                s,
                "- A 60-joint tree (walker60), the five dynamics functions by `--method ne`: {} ms, \
                 inverse dynamics {} mul + {} add = {} flops (goals: τ in under 0.5 s; a 59-joint tree's τ \
                 within 3,400 flops).",
                ms(ne.time),
                ne.tau.mul,
                ne.tau.add,
                ne.tau.mul + ne.tau.add
            );
        }
    }
    if let Some(r) = rows.iter().find(|r| r.robot == "walker59") {
        if let Some(ne) = r.ne {
            let _ = writeln!(
                s,
                "- walker59 inverse dynamics: {} mul + {} add = {} flops.",
                ne.tau.mul,
                ne.tau.add,
                ne.tau.mul + ne.tau.add
            );
        }
    }
    if let Some(p) = puma {
        let _ = writeln!(
            s,
            "- PUMA 560 (6R) inverse dynamics at `-O2`, `--method auto`: {} mul, {} add (goal: at most 250 mul).",
            p.mul, p.add
        );
    }
    s
}

fn main() {
    let write = std::env::args().any(|a| a == "--write");
    let mut rows: Vec<Row> = Vec::new();
    // Lagrange–Euler grows fast with a chain's depth: stop it once a build takes this long.
    let le_limit = Duration::from_secs(LE_LIMIT_S);
    let mut le_open = true;
    for n in [2, 3, 4, 5, 6, 7, 8, 10, 12, 15, 20, 25, 30] {
        let robot = random_chain(n as u64, n);
        let le = le_open.then(|| measure(&robot, &DYNAMICS, Method::LagrangeEuler));
        le_open &= le.is_some_and(|r| r.time < le_limit);
        let ne = Some(measure(&robot, &DYNAMICS, Method::Recursive));
        push(
            &mut rows,
            Row {
                robot: format!("chain{n}"),
                dof: n,
                family: "chain",
                le,
                ne,
            },
        );
    }
    let mut le_open = true;
    for n in [6, 10, 15, 20, 30, 45, 59, 60] {
        let robot = walker(n);
        let le = le_open.then(|| measure(&robot, &DYNAMICS, Method::LagrangeEuler));
        le_open &= le.is_some_and(|r| r.time < le_limit);
        let ne = Some(measure(&robot, &DYNAMICS, Method::Recursive));
        push(
            &mut rows,
            Row {
                robot: format!("walker{n}"),
                dof: n,
                family: "walker",
                le,
                ne,
            },
        );
    }
    for n in [15, 30, 60] {
        let robot = random_tree(100 + n as u64, n);
        push(
            &mut rows,
            Row {
                robot: format!("random_tree{n}"),
                dof: n,
                family: "random tree",
                le: None,
                ne: Some(measure(&robot, &DYNAMICS, Method::Recursive)),
            },
        );
    }
    let mut puma = None;
    let mut arm7_full = None;
    for file in [
        "puma560.toml",
        "arm7.urdf",
        "human15.toml",
        "quadruped.toml",
        "humanoid.toml",
    ] {
        let Some(robot) = example(file) else {
            continue;
        };
        if !RobotOutputs::recursion_applies(&robot) {
            continue;
        }
        let n = robot.joints.len();
        let le = (n <= 15).then(|| measure(&robot, &DYNAMICS, Method::LagrangeEuler));
        let ne = Some(measure(&robot, &DYNAMICS, Method::Recursive));
        if file == "puma560.toml" {
            puma = Some(measure(&robot, &[Kind::InverseDynamics], Method::Auto).tau);
        }
        if file == "arm7.urdf" {
            let mut best = Duration::MAX;
            for _ in 0..5 {
                let start = Instant::now();
                Model::derive(&robot, &DeriveOptions::default()).expect("deriving");
                best = best.min(start.elapsed());
            }
            arm7_full = Some(best);
        }
        push(
            &mut rows,
            Row {
                robot: file
                    .rsplit_once('.')
                    .map_or(file, |(stem, _)| stem)
                    .to_string(),
                dof: n,
                family: "example",
                le,
                ne,
            },
        );
    }
    let table = table(&rows);
    let goals = goals(arm7_full, &rows, puma);
    println!("{table}\n{goals}");
    if write {
        let docs = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs");
        let doc = format!(
            "# Scaling: derivation and optimisation against the size of the robot\n\n\
             Produced by `cargo bench -p sdem-tests --bench scaling -- --write` (tests/benches/scaling.rs), \
             which rewrites this file and `scaling.svg`. Each build is what `sdem build --functions \
             inverse_dynamics,mass_matrix,coriolis,gravity,forward_dynamics -O2` does in process: \
             derive the symbolic model, lower and optimise the five dynamics functions. `le`: the \
             Lagrange–Euler polynomials (`--method le`), measured while a build takes under {LE_LIMIT_S} s; \
             `ne`: the recursive Newton–Euler and composite-rigid-body route (`--method ne`), which \
             derives no polynomials for the dynamics. Time: the fastest of up to five runs; MiB: the \
             peak heap of one run; τ mul/add: the operation counts of the optimised inverse dynamics.\n\n\
             Robots: `chainN` a random serial chain (general axes, offsets and inertias: the worst \
             case for folding); `walkerN` a pelvis, a two-joint spine and three-joint legs (hip yaw, \
             hip pitch, knee) until N joints, with geometry along the axes and diagonal inertias, as \
             descriptions have them; `random_treeN` a random tree with general geometry; and the \
             example robots.\n\n\
             Measured on a shared 2-core machine: read the growth and the ratios, not the last digit.\n\n\
             {table}\n## Against the goals\n\n{goals}\n![build time against joints](scaling.svg)\n"
        );
        let doc = doc + &corpus_part(&docs.join("scaling.md"));
        std::fs::write(docs.join("scaling.md"), doc).expect("writing docs/scaling.md");
        std::fs::write(docs.join("scaling.svg"), plot(&rows)).expect("writing docs/scaling.svg");
        eprintln!("wrote docs/scaling.md and docs/scaling.svg");
    }
}

/// The part of docs/scaling.md that the corpus_goals bench of sdem-cli writes
/// (between its `corpus-goals` markers), kept as it is; empty when there is none.
fn corpus_part(doc: &Path) -> String {
    const BEGIN: &str = "<!-- corpus-goals: begin";
    const END: &str = "<!-- corpus-goals: end -->";
    let old = std::fs::read_to_string(doc).unwrap_or_default();
    match (old.find(BEGIN), old.find(END)) {
        (Some(a), Some(b)) if a < b => format!("\n{}\n", &old[a..b + END.len()]),
        _ => String::new(),
    }
}

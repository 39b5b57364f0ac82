//! Generated C, generated Rust and the numeric oracle, in one run: inverse
//! dynamics, mass matrix and forward dynamics of examples/puma560.toml and
//! examples/arm7.urdf; then the same three (generated C and the oracle) for
//! random serial chains of 15 and 30 joints (`--method aba`: their polynomials
//! are out of reach; forward dynamics by the articulated-body algorithm), and the floating-base functions of examples/quadruped.toml
//! and examples/humanoid.toml (`floating_inverse_dynamics` against the oracle's
//! free-body RNEA, `floating_mass_matrix` against its CRBA,
//! `floating_forward_dynamics` against its CRBA + bias + Cholesky solve, the
//! base wrench read from the same ring as the base accelerations). For the
//! PUMA 560 and the 7-joint arm also `inverse_dynamics_derivatives` against the
//! oracle's central differences (4n RNEA calls).
//!
//! The C code is generated at -O2 (twice: with the default batched inline
//! `sin`/`cos`, and with `--trig libm`) into a temporary directory together with a
//! small timing program (clock_gettime, many calls over a ring of random
//! states), compiled with `cc -O3 -march=native`, and run. The generated Rust is
//! the `sdem-downstream` crate's (its build.rs runs the `Builder` at -O2; built
//! here with the bench profile, without `-C target-cpu=native`). The oracle
//! (`sdem_num::Oracle`, its allocation-free `*_into` calls; forward dynamics as
//! CRBA + RNEA bias + an in-place Cholesky solve) and the Rust code are timed
//! here over the same states. Prints ns per call and the oracle's time divided
//! by each generated variant's.
//!
//! Run: `cargo bench -p sdem-tests --bench codegen_speed`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use nalgebra::DMatrix;
use sdem_codegen::backend::c::{self, Options};
use sdem_codegen::backend::{write_files, Trig, Unit};
use sdem_codegen::builder::derive_options_for;
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_downstream::{arm7, puma560};
use sdem_dynamics::{DeriveOptions, FrameSelection, Model, Robot};
use sdem_num::fixtures::{random_chain, SplitMix64};
use sdem_num::Oracle;

/// States in the ring the timed calls walk through.
pub(crate) const STATES: usize = 64;
/// Timed calls per function (after as many warm-up calls).
const CALLS: usize = 200_000;
/// Repetitions; the fastest is reported.
const REPEATS: usize = 5;

pub(crate) const FUNCTIONS: [&str; 3] = ["inverse_dynamics", "mass_matrix", "forward_dynamics"];

/// The floating-base functions timed.
const FLOATING: [&str; 3] = [
    "floating_inverse_dynamics",
    "floating_mass_matrix",
    "floating_forward_dynamics",
];

/// A ring of random states: `n` joint coordinates each, and a base state
/// (pose with a unit quaternion, velocity, acceleration) for floating robots.
pub(crate) struct States {
    pub(crate) n: usize,
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) qdd: Vec<f64>,
    pub(crate) tau: Vec<f64>,
    pub(crate) pose: Vec<f64>,
    pub(crate) base_vel: Vec<f64>,
    pub(crate) base_acc: Vec<f64>,
}

pub(crate) fn states(n: usize, seed: u64) -> States {
    let mut rng = SplitMix64::new(seed);
    let mut v = |len: usize, scale: f64| -> Vec<f64> {
        (0..STATES * len)
            .map(|_| rng.uniform(-scale, scale))
            .collect()
    };
    let (q, qd, qdd, tau) = (v(n, 3.0), v(n, 2.0), v(n, 2.0), v(n, 10.0));
    let (base_vel, base_acc) = (v(6, 2.0), v(6, 2.0));
    let mut pose = v(7, 1.0);
    for p in pose.chunks_exact_mut(7) {
        let norm = p[3..].iter().map(|x| x * x).sum::<f64>().sqrt();
        p[3..].iter_mut().for_each(|x| *x /= norm);
    }
    States {
        n,
        q,
        qd,
        qdd,
        tau,
        pose,
        base_vel,
        base_acc,
    }
}

/// The C call of function `f` on state `k` of the ring, writing `out`.
fn c_call(prefix: &str, f: &str, n: usize) -> String {
    match f {
        "inverse_dynamics" => format!("{prefix}_{f}(Q + k, QD + k, QDD + k, out)"),
        "inverse_dynamics_derivatives" => format!(
            "{prefix}_{f}(Q + k, QD + k, QDD + k, out, out + {n}, out + {})",
            n + n * n
        ),
        "mass_matrix" | "floating_mass_matrix" => format!("{prefix}_{f}(Q + k, out)"),
        "forward_dynamics" => format!("{prefix}_{f}(Q + k, QD + k, TAU + k, out)"),
        "floating_inverse_dynamics" => format!(
            "{prefix}_{f}(POSE + 7 * s, BV + 6 * s, BA + 6 * s, Q + k, QD + k, QDD + k, out, out + 6)"
        ),
        "floating_forward_dynamics" => format!(
            "{prefix}_{f}(POSE + 7 * s, BV + 6 * s, BA + 6 * s, Q + k, QD + k, TAU + k, out, out + 6)"
        ),
        _ => unreachable!("no timing call for {f}"),
    }
}

fn c_array(name: &str, xs: &[f64]) -> String {
    let body: Vec<String> = xs.iter().map(|x| format!("{x:.17e}")).collect();
    format!(
        "static const double {name}[{}] = {{{}}};\n",
        xs.len(),
        body.join(",")
    )
}

/// The timing program: for each function, the fastest of REPEATS runs of CALLS
/// calls, in ns per call; a checksum keeps the calls alive.
fn timing_program(prefix: &str, functions: &[&str], s: &States) -> String {
    let n = s.n;
    let mut p = format!(
        "#define _POSIX_C_SOURCE 199309L\n#include <stdio.h>\n#include <time.h>\n#include \"{prefix}.h\"\n"
    );
    for (name, xs) in [
        ("Q", &s.q),
        ("QD", &s.qd),
        ("QDD", &s.qdd),
        ("TAU", &s.tau),
        ("POSE", &s.pose),
        ("BV", &s.base_vel),
        ("BA", &s.base_acc),
    ] {
        p.push_str(&c_array(name, xs));
    }
    let _ = writeln!(
        p,
        "static double now(void) {{ struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec * 1e9 + t.tv_nsec; }}"
    );
    let _ = writeln!(p, "static volatile double sink;");
    let dim = n + 6;
    let _ = writeln!(
        p,
        "int main(void) {{ static double out[{}]; double best, t0, t; long i; int r;",
        dim * dim + dim
    );
    for f in functions {
        let call = c_call(prefix, f, n);
        let _ = writeln!(
            p,
            "best = 1e300; for (r = 0; r <= {REPEATS}; r++) {{ t0 = now(); for (i = 0; i < {CALLS}; i++) {{ long s = i % {STATES}, k = s * {n}; {call}; sink += out[0]; }} t = (now() - t0) / {CALLS}; if (r > 0 && t < best) best = t; }} printf(\"{f} %.2f\\n\", best);"
        );
    }
    p.push_str("return 0; }\n");
    p
}

pub(crate) fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-bench-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("creating a scratch directory");
    dir
}

/// The outputs of a fixed-base robot's dynamics, derived by `method`
/// (`Method::Recursive` and `Method::Articulated` derive no polynomials for them).
pub(crate) fn dynamics_outputs(robot: &Robot, method: Method) -> RobotOutputs {
    let options = match method {
        Method::Recursive | Method::Articulated => {
            derive_options_for(&[], method, robot).expect("known functions")
        }
        _ => DeriveOptions::dynamics(),
    };
    let options = DeriveOptions {
        frames: FrameSelection::Named(Vec::new()),
        jacobians: false,
        regressor: false,
        loops: false,
        ..options
    };
    let model = Model::derive(robot, &options).expect("deriving");
    RobotOutputs::from_model(&model)
        .expect("outputs")
        .with_robot(robot)
        .with_method(method)
}

/// Compiles `kinds` of `outputs` to C with a timing program for `functions`;
/// runs it.
pub(crate) fn time_generated(
    outputs: &RobotOutputs,
    kinds: &[Kind],
    functions: &[&str],
    dir: &Path,
    s: &States,
    trig: Trig,
) -> Vec<(String, f64)> {
    let pipeline = Pipeline {
        level: OptLevel::O2,
        verify_each: false,
    };
    let (unit, _): (Unit, _) = outputs.compile(kinds, &pipeline).expect("compiling");
    let copt = Options {
        prefix: Some("bot".into()),
        trig,
        ..Options::default()
    };
    write_files(dir, &c::write(&unit, &copt).expect("writing C")).expect("writing files");
    std::fs::write(dir.join("timing.c"), timing_program("bot", functions, s))
        .expect("writing the timing program");
    let exe = dir.join("timing");
    let cc = Command::new("cc")
        .args(["-std=c99", "-O3", "-march=native", "-o"])
        .arg(&exe)
        .arg(dir.join("timing.c"))
        .arg(dir.join("bot.c"))
        .arg("-lm")
        .output()
        .expect("running cc");
    assert!(
        cc.status.success(),
        "cc: {}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let run = Command::new(&exe)
        .output()
        .expect("running the timing program");
    assert!(run.status.success());
    String::from_utf8(run.stdout)
        .expect("utf-8")
        .lines()
        .map(|l| {
            let (f, ns) = l.split_once(' ').expect("two fields");
            (f.to_string(), ns.parse().expect("a number"))
        })
        .collect()
}

/// Solves `m x = b` in place by Cholesky (m overwritten by its factor).
fn cholesky_solve(m: &mut DMatrix<f64>, b: &mut [f64]) {
    let n = b.len();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        let d = d.sqrt();
        m[(j, j)] = d;
        for i in j + 1..n {
            let mut x = m[(i, j)];
            for k in 0..j {
                x -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = x / d;
        }
    }
    for i in 0..n {
        let mut x = b[i];
        for k in 0..i {
            x -= m[(i, k)] * b[k];
        }
        b[i] = x / m[(i, i)];
    }
    for i in (0..n).rev() {
        let mut x = b[i];
        for k in i + 1..n {
            x -= m[(k, i)] * b[k];
        }
        b[i] = x / m[(i, i)];
    }
}

/// Times `call(k)` over the ring of states: the fastest of REPEATS, ns per call.
pub(crate) fn time_rust(mut call: impl FnMut(usize) -> f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for r in 0..=REPEATS {
        let t = Instant::now();
        for i in 0..CALLS {
            sink += call(i % STATES);
        }
        let ns = t.elapsed().as_secs_f64() * 1e9 / CALLS as f64;
        if r > 0 {
            best = best.min(ns);
        }
    }
    std::hint::black_box(sink);
    best
}

/// State `k` of a ring of `N`-vectors, as the generated Rust's array argument.
fn slot<const N: usize>(xs: &[f64], k: usize) -> &[f64; N] {
    xs[k * N..(k + 1) * N].try_into().expect("N values")
}

/// Times the generated Rust module `$m` over the ring of states `$s`: the rows
/// of [`FUNCTIONS`] in ns per call.
macro_rules! time_generated_rust {
    ($m:ident, $s:expr) => {{
        const N: usize = $m::DOF;
        let s: &States = $s;
        let mut out = [0.0; N];
        let mut m = [[0.0; N]; N];
        let id = time_rust(|k| {
            $m::inverse_dynamics(slot(&s.q, k), slot(&s.qd, k), slot(&s.qdd, k), &mut out);
            out[0]
        });
        let mm = time_rust(|k| {
            $m::mass_matrix(slot(&s.q, k), &mut m);
            m[0][0]
        });
        let fd = time_rust(|k| {
            $m::forward_dynamics(slot(&s.q, k), slot(&s.qd, k), slot(&s.tau, k), &mut out);
            out[0]
        });
        vec![
            ("inverse_dynamics".to_string(), id),
            ("mass_matrix".to_string(), mm),
            ("forward_dynamics".to_string(), fd),
        ]
    }};
}

pub(crate) fn time_oracle(robot: &Robot, s: &States) -> Vec<(String, f64)> {
    let mut o = Oracle::new(robot).expect("oracle");
    let n = o.dof();
    let zero = vec![0.0; n];
    let mut tau = vec![0.0; n];
    let mut m = DMatrix::zeros(n, n);
    let at = |k: usize| k * n..(k + 1) * n;
    let id = time_rust(|k| {
        let r = at(k);
        o.inverse_dynamics_into(&s.q[r.clone()], &s.qd[r.clone()], &s.qdd[r], &mut tau)
            .expect("rnea");
        tau[0]
    });
    let mm = time_rust(|k| {
        o.mass_matrix_into(&s.q[at(k)], &mut m).expect("crba");
        m[(0, 0)]
    });
    let fd = time_rust(|k| {
        let r = at(k);
        o.mass_matrix_into(&s.q[r.clone()], &mut m).expect("crba");
        o.inverse_dynamics_into(&s.q[r.clone()], &s.qd[r.clone()], &zero, &mut tau)
            .expect("rnea");
        for (t, f) in tau.iter_mut().zip(&s.tau[r]) {
            *t = f - *t;
        }
        cholesky_solve(&mut m, &mut tau);
        tau[0]
    });
    vec![
        ("inverse_dynamics".into(), id),
        ("mass_matrix".into(), mm),
        ("forward_dynamics".into(), fd),
    ]
}

/// The oracle's τ-derivatives by central differences (4n RNEA calls, step 1e-6),
/// as `inverse_dynamics_derivatives` returns them.
fn time_oracle_derivatives(robot: &Robot, s: &States) -> f64 {
    const STEP: f64 = 1e-6;
    let mut o = Oracle::new(robot).expect("oracle");
    let n = o.dof();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
    let mut jac = vec![0.0; 2 * n * n];
    time_rust(|k| {
        let r = k * n..(k + 1) * n;
        let qdd = &s.qdd[r.clone()];
        q.copy_from_slice(&s.q[r.clone()]);
        qd.copy_from_slice(&s.qd[r]);
        for block in 0..2 {
            for j in 0..n {
                let x = if block == 0 { &mut q } else { &mut qd };
                let x0 = x[j];
                x[j] = x0 + STEP;
                o.inverse_dynamics_into(&q, &qd, qdd, &mut plus)
                    .expect("rnea");
                let x = if block == 0 { &mut q } else { &mut qd };
                x[j] = x0 - STEP;
                o.inverse_dynamics_into(&q, &qd, qdd, &mut minus)
                    .expect("rnea");
                let x = if block == 0 { &mut q } else { &mut qd };
                x[j] = x0;
                for i in 0..n {
                    jac[block * n * n + i * n + j] = (plus[i] - minus[i]) / (2.0 * STEP);
                }
            }
        }
        jac[0]
    })
}

/// The oracle's floating-base functions over the ring: the rows of [`FLOATING`].
fn time_oracle_floating(robot: &Robot, s: &States) -> Vec<(String, f64)> {
    let mut o = Oracle::new(robot).expect("oracle");
    let n = o.floating_dof().expect("a floating base");
    let mut out = vec![0.0; 6 + n];
    let mut m = DMatrix::zeros(6 + n, 6 + n);
    let at = |k: usize, len: usize| k * len..(k + 1) * len;
    let id = time_rust(|k| {
        o.floating_inverse_dynamics_into(
            &s.pose[at(k, 7)],
            &s.base_vel[at(k, 6)],
            &s.base_acc[at(k, 6)],
            &s.q[at(k, n)],
            &s.qd[at(k, n)],
            &s.qdd[at(k, n)],
            &mut out,
        )
        .expect("floating rnea");
        out[0]
    });
    let mm = time_rust(|k| {
        o.floating_mass_matrix_into(&s.q[at(k, n)], &mut m)
            .expect("floating crba");
        m[(0, 0)]
    });
    let mut b = vec![0.0; 6 + n];
    let fd = time_rust(|k| {
        let q = &s.q[at(k, n)];
        o.floating_mass_matrix_into(q, &mut m)
            .expect("floating crba");
        o.floating_bias_into(
            &s.pose[at(k, 7)],
            &s.base_vel[at(k, 6)],
            q,
            &s.qd[at(k, n)],
            &mut b,
        )
        .expect("floating bias");
        // [base_wrench; tau] − bias, the wrench read from the BA ring as in the C call
        for (i, x) in b.iter_mut().enumerate() {
            let f = if i < 6 {
                s.base_acc[6 * k + i]
            } else {
                s.tau[n * k + i - 6]
            };
            *x = f - *x;
        }
        cholesky_solve(&mut m, &mut b);
        b[0]
    });
    vec![
        (FLOATING[0].into(), id),
        (FLOATING[1].into(), mm),
        (FLOATING[2].into(), fd),
    ]
}

/// One table row: C with inline and with libm trig, Rust (if timed), the oracle.
fn row(tag: &str, f: &str, c: (f64, f64), rust: Option<f64>, oracle: f64) {
    let (r, ratio) = match rust {
        Some(r) => (format!("{r:.1}"), format!("{:.1}x", oracle / r)),
        None => ("—".into(), "—".into()),
    };
    println!(
        "| {tag} | {f} | {:.1} | {:.1} | {r} | {oracle:.1} | {:.1}x | {:.1}x | {ratio} |",
        c.0,
        c.1,
        oracle / c.0,
        oracle / c.1
    );
}

/// [`time_generated`] with inline and with libm trig: (function, (inline ns, libm ns)).
fn time_generated_both(
    outputs: &RobotOutputs,
    kinds: &[Kind],
    functions: &[&str],
    tag: &str,
    s: &States,
) -> Vec<(String, (f64, f64))> {
    let mut times = Vec::new();
    for trig in [Trig::Inline, Trig::Libm] {
        let dir = scratch(tag);
        times.push(time_generated(outputs, kinds, functions, &dir, s, trig));
        let _ = std::fs::remove_dir_all(&dir);
    }
    times[0]
        .iter()
        .zip(&times[1])
        .map(|((f, a), (_, b))| (f.clone(), (*a, *b)))
        .collect()
}

/// The examples' directory.
pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Prints the head of a Markdown table: `columns`, the first `text` of them
/// left-aligned, the figures after them right-aligned.
pub(crate) fn table_head(columns: &[&str], text: usize) {
    let align: Vec<&str> = (0..columns.len())
        .map(|k| if k < text { "---" } else { "---:" })
        .collect();
    println!("| {} |", columns.join(" | "));
    println!("| {} |", align.join(" | "));
}

/// The kinds timed on both arms.
pub(crate) const KINDS: [Kind; 3] = [
    Kind::InverseDynamics,
    Kind::MassMatrix,
    Kind::ForwardDynamics,
];

/// One of the two arms both benches time (the PUMA 560 and the 7-joint arm),
/// with its ring of states and the outputs of its dynamics.
pub(crate) struct Arm {
    pub(crate) tag: &'static str,
    pub(crate) robot: Robot,
    pub(crate) states: States,
    pub(crate) outputs: RobotOutputs,
}

/// The PUMA 560 and the 7-joint arm, each derived when the iteration reaches it.
pub(crate) fn arms() -> impl Iterator<Item = Arm> {
    [
        ("puma560", "examples/puma560.toml"),
        ("arm7", "examples/arm7.urdf"),
    ]
    .into_iter()
    .map(|(tag, file)| {
        let robot = sdem_dynamics::model::load(root().join(file)).expect("loading the robot");
        let n = Oracle::new(&robot).expect("oracle").dof();
        let states = states(n, 0x5eed ^ n as u64);
        let outputs = dynamics_outputs(&robot, Method::Auto);
        Arm {
            tag,
            robot,
            states,
            outputs,
        }
    })
}

fn main() {
    let root = root();
    table_head(
        &[
            "robot",
            "function",
            "generated C ns",
            "C, libm trig ns",
            "generated Rust ns",
            "oracle ns",
            "oracle / C",
            "oracle / C libm",
            "oracle / Rust",
        ],
        2,
    );
    let kinds = KINDS;
    for Arm {
        tag,
        robot,
        states: s,
        outputs,
    } in arms()
    {
        let mut with_derivatives = kinds.to_vec();
        with_derivatives.push(Kind::InverseDynamicsDerivatives);
        let mut functions = FUNCTIONS.to_vec();
        functions.push("inverse_dynamics_derivatives");
        let generated = time_generated_both(&outputs, &with_derivatives, &functions, tag, &s);
        let rust = match tag {
            "puma560" => time_generated_rust!(puma560, &s),
            _ => time_generated_rust!(arm7, &s),
        };
        let oracle = time_oracle(&robot, &s);
        for (((f, g), (_, r)), (_, o)) in generated.iter().zip(&rust).zip(&oracle) {
            row(tag, f, *g, Some(*r), *o);
        }
        let (f, g) = &generated[FUNCTIONS.len()];
        row(tag, f, *g, None, time_oracle_derivatives(&robot, &s));
    }
    for n in [15, 30] {
        let robot = random_chain(7 + n as u64, n);
        let tag = format!("chain{n}");
        let s = states(n, 0x5eed ^ n as u64);
        let outputs = dynamics_outputs(&robot, Method::Articulated);
        let generated = time_generated_both(&outputs, &kinds, &FUNCTIONS, &tag, &s);
        let oracle = time_oracle(&robot, &s);
        for ((f, g), (_, o)) in generated.iter().zip(&oracle) {
            row(&tag, f, *g, None, *o);
        }
    }
    for (tag, file) in [
        ("quadruped", "examples/quadruped.toml"),
        ("humanoid", "examples/humanoid.toml"),
    ] {
        let robot = sdem_dynamics::model::load(root.join(file)).expect("loading the robot");
        let n = Oracle::new(&robot)
            .and_then(|o| o.floating_dof())
            .expect("a floating base");
        let s = states(n, 0x5eed ^ n as u64);
        let outputs = RobotOutputs::floating_only(&robot).expect("floating outputs");
        let kinds: Vec<Kind> = FLOATING.iter().map(|&f| Kind::Floating(f)).collect();
        let generated = time_generated_both(&outputs, &kinds, &FLOATING, tag, &s);
        let oracle = time_oracle_floating(&robot, &s);
        for ((f, g), (_, o)) in generated.iter().zip(&oracle) {
            row(tag, f, *g, None, *o);
        }
    }
}

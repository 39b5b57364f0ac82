//! The JIT (`sdem-jit`) against the generated C and the numeric oracle, in one
//! run: inverse dynamics, mass matrix and forward dynamics of
//! examples/puma560.toml and examples/arm7.urdf, over the ring of random states
//! of the `codegen_speed` bench (whose C timing program, compiled with
//! `cc -O3 -march=native`, and oracle timings this bench reuses). The JIT is timed
//! one call per state, and as one batch call over the ring (per state), also with
//! the code for two states at a time (`Options::pairs`). Then the
//! JIT's compile time: the 7-joint arm's functions of `sdem build` (every default
//! function) and of the compiled simulation model (mass matrix, Coriolis,
//! gravity, potential energy, forward dynamics), the fastest of twenty
//! compilations and the first (which also sets up Cranelift's target and
//! compiles the shared sin/cos routine), and the default functions with pairs.
//!
//! Run: `cargo bench -p sdem-tests --bench jit_speed`; `-- --compile` for the
//! compile times alone (quick).

#[allow(dead_code)]
#[path = "codegen_speed.rs"]
mod codegen_speed;

use codegen_speed::{
    arms, root, scratch, table_head, time_generated, time_oracle, time_rust, Arm, States,
    FUNCTIONS, KINDS, STATES,
};
use sdem_codegen::api::{generate, Options as GenerateOptions};
use sdem_codegen::backend::{Trig, Unit};
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_jit::{compile, compile_timed, Function, Options, Timings};

/// The JIT's functions of `unit` (with their code for two states at a time
/// where `pairs`).
fn jit(unit: &Unit, pairs: bool) -> Vec<Function<f64>> {
    let programs: Vec<_> = unit.functions.iter().map(|f| &f.program).collect();
    let options = Options {
        pairs,
        ..Options::default()
    };
    compile::<f64>(&programs, &options).expect("the JIT compiles")
}

/// The three functions of [`FUNCTIONS`], ns per call, one call per state.
fn time_single(f: &[Function<f64>], s: &States) -> [f64; 3] {
    let n = s.n;
    let mut out = vec![0.0; n * n];
    let at = |k: usize| k * n..(k + 1) * n;
    [
        time_rust(|k| {
            f[0].eval(
                &[&s.q[at(k)], &s.qd[at(k)], &s.qdd[at(k)]],
                &mut [&mut out[..n]],
            )
            .expect("inverse dynamics");
            out[0]
        }),
        time_rust(|k| {
            f[1].eval(&[&s.q[at(k)]], &mut [&mut out])
                .expect("mass matrix");
            out[0]
        }),
        time_rust(|k| {
            f[2].eval(
                &[&s.q[at(k)], &s.qd[at(k)], &s.tau[at(k)]],
                &mut [&mut out[..n]],
            )
            .expect("forward dynamics");
            out[0]
        }),
    ]
}

/// The three functions of [`FUNCTIONS`], ns per state, in one batch over the ring.
fn time_batch(f: &[Function<f64>], s: &States) -> [f64; 3] {
    let n = s.n;
    let mut ring = vec![0.0; STATES * n * n];
    [
        (0, vec![&s.q[..], &s.qd[..], &s.qdd[..]], n),
        (1, vec![&s.q[..]], n * n),
        (2, vec![&s.q[..], &s.qd[..], &s.tau[..]], n),
    ]
    .map(|(i, args, len)| {
        let out = &mut ring[..STATES * len];
        // time_rust walks the ring state by state: one batch per STATES calls.
        let mut k = 0;
        time_rust(|_| {
            if k % STATES == 0 {
                f[i].eval_batch(STATES, &args, &mut [&mut *out])
                    .expect("a batch");
            }
            k += 1;
            out[0]
        })
    })
}

/// Compilations of each unit: the fastest is the figure least disturbed by
/// other work on a shared machine.
const COMPILATIONS: usize = 20;

/// Fastest of [`COMPILATIONS`] compilations of `unit` (with where its time went) and the
/// first, in ms.
fn compile_times(unit: &Unit, first: bool, options: &Options) -> (Timings, Option<f64>) {
    let programs: Vec<_> = unit.functions.iter().map(|f| &f.program).collect();
    let mut best: Option<Timings> = None;
    let mut cold = None;
    for r in 0..COMPILATIONS {
        let (f, t) = compile_timed::<f64>(&programs, options).expect("the JIT compiles");
        std::hint::black_box(f);
        if r == 0 && first {
            cold = Some(t.total.as_secs_f64() * 1e3);
        }
        if best.is_none_or(|b| t.total < b.total) {
            best = Some(t);
        }
    }
    (best.expect("at least one compilation"), cold)
}

fn main() {
    let arm7 = sdem_dynamics::model::load(root().join("examples/arm7.urdf")).expect("arm7");

    // Compile times first, while Cranelift's target is still unset: the functions
    // `sdem build` makes by default and those of the compiled simulation model, as
    // the one driver makes them.
    let (everything, _) = generate(&arm7, &GenerateOptions::default()).expect("generating");
    let (simulation, _) = generate(
        &arm7,
        &GenerateOptions::functions([
            "mass_matrix",
            "coriolis",
            "gravity",
            "potential_energy",
            "forward_dynamics",
        ]),
    )
    .expect("generating");
    let compile_only = std::env::args().any(|a| a == "--compile");
    let mut compile_rows = Vec::new();
    let pairs = Options {
        pairs: true,
        ..Options::default()
    };
    for (what, unit, first, options) in [
        (
            "every default function",
            &everything,
            true,
            Options::default(),
        ),
        (
            "the simulation model's",
            &simulation,
            false,
            Options::default(),
        ),
        (
            "every default function, with pairs",
            &everything,
            false,
            pairs,
        ),
    ] {
        let ops: usize = unit
            .functions
            .iter()
            .map(|f| {
                let c = f.program.op_counts();
                c.mul + c.add + c.div + c.neg + c.trig + c.sqrt + c.sign
            })
            .sum();
        let (best, cold) = compile_times(unit, first, &options);
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        compile_rows.push(format!(
            "| arm7, {what} | {} | {ops} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {} |",
            unit.functions.len(),
            ms(best.total),
            ms(best.prepare),
            ms(best.translate),
            ms(best.codegen),
            ms(best.link),
            cold.map_or("—".into(), |c| format!("{c:.1}"))
        ));
    }

    if compile_only {
        print_compile_rows(&compile_rows);
        return;
    }
    table_head(
        &[
            "robot",
            "function",
            "JIT ns",
            "JIT batch ns/state",
            "pairs batch ns/state",
            "generated C ns",
            "oracle ns",
            "C / JIT",
            "oracle / JIT",
        ],
        2,
    );
    for Arm {
        tag,
        robot,
        states: s,
        outputs,
    } in arms()
    {
        let dir = scratch(&format!("jit-{tag}"));
        let c = time_generated(&outputs, &KINDS, &FUNCTIONS, &dir, &s, Trig::Inline);
        let _ = std::fs::remove_dir_all(&dir);
        let (unit, _) = outputs
            .compile(
                &KINDS,
                &Pipeline {
                    level: OptLevel::O2,
                    verify_each: false,
                },
            )
            .expect("compiling");
        let functions = jit(&unit, false);
        let (single, batch) = (time_single(&functions, &s), time_batch(&functions, &s));
        let paired = time_batch(&jit(&unit, true), &s);
        let oracle = time_oracle(&robot, &s);
        let rows = c.iter().zip(single).zip(batch).zip(paired).zip(&oracle);
        for (((((f, c), one), batch), pairs), (_, o)) in rows {
            println!(
                "| {tag} | {f} | {one:.1} | {batch:.1} | {pairs:.1} | {c:.1} | {o:.1} | {:.2} | {:.1}x |",
                c / one,
                o / one
            );
        }
    }
    println!();
    print_compile_rows(&compile_rows);
}

fn print_compile_rows(rows: &[String]) {
    table_head(
        &[
            "JIT compile",
            "functions",
            "operations",
            "fastest ms",
            "prepare",
            "CLIF",
            "codegen",
            "link",
            "first ms",
        ],
        1,
    );
    for r in rows {
        println!("{r}");
    }
}

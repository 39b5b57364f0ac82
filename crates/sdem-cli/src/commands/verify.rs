//! `sdem verify robot.toml [--states N] [--generated out/]`: every generated
//! function against the numeric reference at random states, as a short table;
//! exits with status 1 when a function exceeds the tolerance.
//!
//! The functions are derived and optimised as `sdem build` makes them and
//! evaluated in process (the arithmetic of the generated code, in f64): compiled
//! by the JIT and run by the IR interpreter, each against the reference, and the
//! JIT against the interpreter (within 1e-12 relative); `--engine interp` runs the
//! interpreter alone. With
//! `--generated DIR`, the C files `sdem build` wrote into DIR are compiled with
//! the system compiler (`$CC`, else `cc`) and run on the same states. What the
//! errors mean is documented in `sdem_cli::verify`.

use super::failure::Failure;
use std::path::PathBuf;
use std::process::ExitCode;

use super::generate_args::GenerateArgs;
use sdem_cli::engine::Engine;
use sdem_cli::verify::{
    compare, differences, evaluate_generated_c, evaluate_in_process, random_states, Row,
};
use sdem_codegen::api::{catalogue, generate, Options};
use sdem_codegen::backend::{c, Precision};
use sdem_num::Oracle;

/// Arguments of `sdem verify`.
#[derive(clap::Args)]
pub struct Args {
    /// The robot description (robot.toml or URDF).
    pub path: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
    /// Number of random states.
    #[arg(long, default_value_t = 200)]
    pub states: usize,
    /// Seed of the random states.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also compile and check the C code `sdem build` wrote into this directory.
    #[arg(long, value_name = "DIR")]
    pub generated: Option<PathBuf>,
    /// The functions to check (as for `sdem build --functions`; default all).
    #[arg(long, value_delimiter = ',')]
    pub functions: Vec<String>,
    /// The symbol prefix the generated C was built with (`sdem build --name`).
    #[arg(long)]
    pub name: Option<String>,
    /// The precision the generated C was built with.
    #[arg(long, default_value = "f64")]
    pub precision: Precision,
    /// Largest relative error accepted (default 1e-9, or 1e-4 for f32 code).
    #[arg(long)]
    pub tol: Option<f64>,
    /// How the programs are generated, as for `sdem build` (the generated C must
    /// have been built with the same; --friction also puts the friction into the
    /// reference's dynamics).
    #[command(flatten)]
    pub generate: GenerateArgs,
    /// Also write the IR of every program checked into this directory (FUNCTION.ir).
    #[arg(long, value_name = "DIR")]
    pub emit_ir: Option<PathBuf>,
    /// What runs the programs in process: `jit` (the default) also runs the
    /// interpreter and compares the two.
    #[arg(long, value_enum, default_value = "jit")]
    pub engine: super::EngineArg,
}

/// Largest relative difference accepted between the JIT and the interpreter
/// (they differ by the rounding of fused multiply-adds and the inline `sin`/`cos`;
/// forward dynamics by its residual, see `sdem::verify::differences`).
const JIT_TOL: f64 = 1e-12;

/// Runs `sdem verify`.
pub fn run(args: &Args) -> ExitCode {
    match verify(args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(failure) => failure.report(),
    }
}

fn verify(args: &Args) -> Result<bool, Failure> {
    if args.states == 0 {
        return Err("--states must be at least 1".into());
    }
    let robot = super::load_robot(&args.path, &args.load)?;
    // The base regressor needs the numeric base parameters: only when asked for.
    let base = if args
        .functions
        .iter()
        .any(|f| catalogue::normalise(f) == "base_regressor")
    {
        Some(sdem_cli::base::base_map(&robot).map_err(|e| format!("base parameters: {e}"))?)
    } else {
        None
    };
    let options = Options {
        base,
        ..args.generate.options(&args.functions)
    };
    let (unit, generated) = generate(&robot, &options)?;
    for note in &generated.notes {
        eprintln!("note: {note}");
    }
    if let Some(dir) = &args.emit_ir {
        super::generate_args::emit_ir(dir, &unit)?;
    }
    let mut oracle = Oracle::new(&robot)?.with_friction(args.generate.friction);
    let states = random_states(robot.dof(), args.states, args.seed);

    let interp = evaluate_in_process(&unit, &states, Engine::Interp)?;
    let interp_rows = compare(&mut oracle, &generated, &unit, &states, |si, k| {
        Ok(interp[si][k].clone())
    })?;
    let mut sections = Vec::new();
    let jit = match Engine::from(args.engine).resolve() {
        Engine::Jit => Some(evaluate_in_process(&unit, &states, Engine::Jit)?),
        Engine::Interp if args.engine == super::EngineArg::Jit => {
            eprintln!("note: no JIT for this machine; the interpreter alone is checked");
            None
        }
        Engine::Interp => None,
    };
    if let Some(jit) = &jit {
        sections.push((
            "in process, JIT (f64)".to_string(),
            args.tol.unwrap_or(1e-9),
            compare(&mut oracle, &generated, &unit, &states, |si, k| {
                Ok(jit[si][k].clone())
            })?,
        ));
    }
    sections.push((
        "in process, interpreter (f64)".to_string(),
        args.tol.unwrap_or(1e-9),
        interp_rows,
    ));
    if let Some(jit) = &jit {
        sections.push((
            "JIT against the interpreter".to_string(),
            JIT_TOL,
            differences(&mut oracle, &generated, &unit, &states, jit, &interp)?,
        ));
    }
    if let Some(dir) = &args.generated {
        let options = c::Options {
            precision: args.precision,
            prefix: args.name.clone(),
            ..c::Options::default()
        };
        let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
        let values = evaluate_generated_c(dir, &unit, &options, &compiler, &states)?;
        let tol = args.tol.unwrap_or(match args.precision {
            Precision::F64 => 1e-9,
            Precision::F32 => 1e-4,
        });
        sections.push((
            format!("generated C in {} ({:?})", dir.display(), args.precision),
            tol,
            compare(&mut oracle, &generated, &unit, &states, |si, k| {
                Ok(values[si][k].clone())
            })?,
        ));
    }

    let mut ok = true;
    println!(
        "{}: {} functions at {} random states (seed {}) against the numeric reference",
        robot.name,
        unit.functions.len(),
        args.states,
        args.seed
    );
    for (title, tol, rows) in &sections {
        println!("\n{title}, tolerance {tol:.0e} relative:");
        println!(
            "  {:<28} {:>11} {:>11} {:>7}  ",
            "function", "max abs", "max rel", "worst"
        );
        for row in rows {
            let pass = row.max_rel <= *tol;
            ok &= pass;
            println!("{}", line(row, pass));
        }
    }
    println!(
        "\n{}",
        if ok {
            "all functions agree with the reference"
        } else {
            "FAILED: some functions disagree with the reference"
        }
    );
    Ok(ok)
}

fn line(row: &Row, pass: bool) -> String {
    format!(
        "  {:<28} {:>11.2e} {:>11.2e} {:>7}  {}",
        row.function,
        row.max_abs,
        row.max_rel,
        format!("#{}", row.worst_state),
        if pass { "ok" } else { "FAIL" }
    )
}

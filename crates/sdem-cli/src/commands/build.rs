//! `sdem build robot.toml --target c|rust|wgsl -o out/`: derive, optimise and generate code.
//!
//! Phases: load the description, derive the symbolic model (only what the selected
//! functions need), run the optimiser on every function, write the files. Prints an
//! operation-count summary at the end; `--print-pass-stats` adds the per-pass
//! tables and `--timings` the time of each phase. While deriving, a progress line
//! is drawn on stderr when stderr is a terminal (nothing when piped). Exits 1 on
//! any error.

use super::failure::Failure;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use super::generate_args::GenerateArgs;
use super::progress::ProgressLine;
use sdem_codegen::api::{catalogue, generate, Options, Parameters};
use sdem_codegen::backend::namer::Namer;
use sdem_codegen::backend::{c, rust, wgsl, write_files, File, Precision, Target, Trig, Unit};
use sdem_codegen::ir::{text, OpCounts};
use sdem_codegen::passes::{OptLevel, Report};
use sdem_dynamics::model::{self, RenderOptions};
use sdem_dynamics::Robot;

/// Arguments of `sdem build`.
#[derive(clap::Args)]
pub struct Args {
    /// The robot description (robot.toml).
    pub path: PathBuf,
    /// How the description is loaded.
    #[command(flatten)]
    pub load: super::LoadArgs,
    /// The language to generate.
    #[arg(long, default_value = "c")]
    pub target: Target,
    /// The output directory (created if missing).
    #[arg(short = 'o', long = "out", default_value = "out")]
    pub out: PathBuf,
    /// Functions to generate, comma-separated (default: all): inverse_dynamics,
    /// mass_matrix, coriolis, gravity, forward_dynamics, fk_FRAME, jacobian_FRAME,
    /// regressor, …; `fk` and `jacobian` mean every frame; `_` or `-` between words.
    #[arg(long, value_delimiter = ',')]
    pub functions: Vec<String>,
    /// How the programs are generated (-O, --method, --max-terms, --friction).
    #[command(flatten)]
    pub generate: GenerateArgs,
    /// Inertial parameters: constant (folded into the code), runtime (an input
    /// `pi` of every dynamics function, 10 per body in the regressor's order, then the
    /// friction coefficients) or runtime-base (`pi` holds the base parameters, as
    /// base_regressor's columns).
    #[arg(
        long = "params",
        default_value = "constant",
        value_name = "constant|runtime|runtime-base"
    )]
    pub params: Parameters,
    /// Floating-point precision of the generated code (default: f64; f32 for wgsl,
    /// which has no other).
    #[arg(long)]
    pub precision: Option<Precision>,
    /// WGSL only: invocations per workgroup (1 to 256).
    #[arg(long, default_value_t = wgsl::DEFAULT_WORKGROUP_SIZE)]
    pub workgroup_size: u32,
    /// Symbol prefix (default: the robot's name), mangled to a safe identifier.
    #[arg(long)]
    pub name: Option<String>,
    /// Also write the optimised IR of every function (`ir`): PREFIX.FUNCTION.ir.
    #[arg(long, value_delimiter = ',')]
    pub emit: Vec<String>,
    /// Print the optimiser's per-pass statistics.
    #[arg(long)]
    pub print_pass_stats: bool,
    /// Print the time of each phase.
    #[arg(long)]
    pub timings: bool,
    /// Run the IR verifier after every pass.
    #[arg(long)]
    pub verify_each: bool,
    /// Rust only: maths through the `libm` crate instead of `std`, for
    /// `#![no_std]` crates (which then depend on `libm`).
    #[arg(long)]
    pub no_std: bool,
    /// C and Rust, f64: how sin and cos are computed: inline (every angle of a
    /// function at once, by a batched helper within 1 ulp of the maths library)
    /// or libm (a maths-library call each)
    #[arg(long, default_value = "inline", value_name = "inline|libm")]
    pub trig: Trig,
}

/// Runs the command.
pub fn run(args: &Args) -> ExitCode {
    match build(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => failure.report(),
    }
}

fn build(args: &Args) -> Result<(), Failure> {
    if args.no_std && args.target != Target::Rust {
        return Err("--no-std applies to --target rust only".into());
    }
    let precision = args.target.precision(args.precision).ok_or(
        "--target wgsl generates f32 only (WGSL has no portable f64); \
         drop --precision or pass --precision f32",
    )?;
    if let Some(bad) = args.emit.iter().find(|e| e.as_str() != "ir") {
        return Err(format!("unknown --emit kind {bad:?} (available: ir)").into());
    }
    let mut phases: Vec<(&str, Duration)> = Vec::new();
    let t = Instant::now();
    let render = RenderOptions {
        color: std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
        width: 100,
    };
    let loaded = model::load_with(&args.path, &args.load.options()).map_err(|d| {
        eprint!("{}", d.render(render));
        Failure::Reported
    })?;
    if !loaded.warnings.items.is_empty() {
        eprint!("{}", loaded.warnings.render(render));
    }
    let robot = loaded.robot;
    phases.push(("load", t.elapsed()));

    let line = std::sync::Arc::new(std::sync::Mutex::new(ProgressLine::on_terminal()));
    let shown = line.clone();
    let options = Options {
        parameters: args.params,
        precision,
        verify_each: args.verify_each,
        base: base_map(&robot, &args.functions, args.params)?,
        progress: Some(std::sync::Arc::new(move |p: &sdem_dynamics::Progress| {
            if let Ok(mut line) = shown.lock() {
                let detail = format!("{}/{}", p.done, p.total);
                line.show(
                    &format!("deriving {:<16}", p.group.name()),
                    p.done as f64,
                    p.total as f64,
                    &detail,
                );
            }
        })),
        ..args.generate.options(&args.functions)
    };
    let generated = generate(&robot, &options);
    if let Ok(mut line) = line.lock() {
        line.finish();
    }
    let (unit, report) = generated?;
    for note in &report.notes {
        eprintln!("note: {note}");
    }
    phases.push(("derive", report.derive_time));
    phases.push(("optimise", report.optimise_time));
    let reports = report.functions;

    let t = Instant::now();
    let files = target_files(args, &unit, precision)?;
    write_files(&args.out, &files)?;
    phases.push(("write", t.elapsed()));

    if args.print_pass_stats {
        for r in &reports {
            println!("{r}");
        }
        print!("{}", sdem_codegen::api::legend(&reports));
    }
    print!("{}", summary(&unit.robot, &reports, args.generate.opt));
    for f in &files {
        println!("wrote {}", args.out.join(&f.name).display());
    }
    if args.timings {
        println!("timings:");
        for (name, d) in &phases {
            println!("  {name:<9} {:>9.1} ms", d.as_secs_f64() * 1e3);
        }
    }
    Ok(())
}

/// The files of `--target` (and the IR texts `--emit ir` asks for) for `unit`.
fn target_files(args: &Args, unit: &Unit, precision: Precision) -> Result<Vec<File>, Failure> {
    let options = c::Options {
        precision,
        prefix: args.name.clone(),
        trig: args.trig,
    };
    let rust_options = rust::Options {
        precision,
        name: args.name.clone(),
        no_std: args.no_std,
        trig: args.trig,
        ..rust::Options::default()
    };
    let (mut files, prefix) = match args.target {
        Target::C => (
            c::write(unit, &options)?,
            c::writer::symbols(unit, &options).prefix,
        ),
        Target::Rust => (
            rust::write(unit, &rust_options)?,
            rust::writer::symbols(unit, &rust_options).name,
        ),
        Target::Wgsl => {
            let wgsl_options = wgsl::Options {
                workgroup_size: args.workgroup_size,
                name: args.name.clone(),
            };
            (
                wgsl::write(unit, &wgsl_options)?,
                wgsl::writer::file_stem(unit, &wgsl_options),
            )
        }
    };
    if args.emit.iter().any(|e| e == "ir") {
        for f in &unit.functions {
            files.push(File {
                name: format!("{prefix}.{}.ir", Namer::mangle(&f.program.name)),
                content: text::print(&f.program),
            });
        }
    }
    Ok(files)
}

/// The numeric base parameters, when `--params runtime-base` or the function
/// `base_regressor` needs them (computing them costs a numeric identification).
fn base_map(
    robot: &Robot,
    functions: &[String],
    params: Parameters,
) -> Result<Option<sdem_codegen::base::BaseMap>, Failure> {
    let wanted = params == Parameters::RuntimeBase
        || functions
            .iter()
            .any(|f| catalogue::normalise(f) == "base_regressor");
    if !wanted {
        return Ok(None);
    }
    sdem_cli::base::base_map(robot)
        .map(Some)
        .map_err(|e| format!("base parameters: {e}").into())
}

/// The operation-count table printed at the end of every build.
pub fn summary(robot: &str, reports: &[Report], level: OptLevel) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} functions at -{level:?}",
        Namer::mangle(robot),
        reports.len()
    );
    let row = |s: &mut String, name: &str, o: &OpCounts, route: &str| {
        let _ = writeln!(
            s,
            "  {:<28} {:>7} {:>7} {:>5} {:>5} {:>5} {:>5}  {}",
            name, o.mul, o.add, o.div, o.neg, o.trig, o.sqrt, route
        );
    };
    let _ = writeln!(
        s,
        "  {:<28} {:>7} {:>7} {:>5} {:>5} {:>5} {:>5}  route",
        "function", "mul", "add", "div", "neg", "trig", "sqrt"
    );
    let mut total = OpCounts::default();
    for r in reports {
        total = total + r.result.ops;
        let route = r.route.to_string();
        row(&mut s, &Namer::mangle(&r.function), &r.result.ops, &route);
    }
    row(&mut s, "total", &total, "");
    s
}

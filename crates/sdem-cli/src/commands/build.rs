//! `sdem build robot.toml --target c|rust|wgsl -o out/`: derive, optimise and generate code.
//!
//! Phases: load the description, derive the symbolic model (only what the selected
//! functions need), run the optimiser on every function, write the files. Prints an
//! operation-count summary at the end; `--print-pass-stats` adds the per-pass
//! tables and `--timings` the time of each phase. While deriving, a progress line
//! is drawn on stderr when stderr is a terminal (nothing when piped). Exits 1 on
//! any error.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use super::progress::ProgressLine;
use sdem_codegen::backend::namer::Namer;
use sdem_codegen::backend::{c, rust, wgsl, write_files, File, Precision, Target, Trig};
use sdem_codegen::builder::derive_options_for;
use sdem_codegen::floating;
use sdem_codegen::ir::{text, OpCounts};
use sdem_codegen::passes::{sum_order, OptLevel, Pipeline, Report};
use sdem_codegen::robot::{Kind, Method, Parameters, RobotOutputs};
use sdem_dynamics::model::{self, RenderOptions};
use sdem_dynamics::Model;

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
    /// regressor; `fk` and `jacobian` mean every frame.
    #[arg(long, value_delimiter = ',')]
    pub functions: Vec<String>,
    /// Optimisation level: -O0 (none), -O1 (cleanups), -O2 (everything).
    #[arg(short = 'O', default_value = "2", value_name = "LEVEL")]
    pub opt: OptLevel,
    /// Derivation of inverse_dynamics, mass_matrix, coriolis, gravity and
    /// forward_dynamics: le (Lagrange-Euler polynomials), ne (recursive Newton-Euler
    /// and composite rigid body over the tree; the polynomials are then not derived at
    /// all, so large trees build quickly), aba (as ne, and forward_dynamics by the
    /// articulated-body algorithm), auto (every route at -O2, the cheapest kept).
    #[arg(long, default_value = "auto", value_name = "le|ne|aba|auto")]
    pub method: Method,
    /// Expression-size budget: the most polynomial terms a function's Lagrange-Euler
    /// form may have; larger ones take the recursive route (auto) or fail with a message.
    #[arg(long, value_name = "N")]
    pub max_terms: Option<usize>,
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
        Err(message) => {
            if !message.is_empty() {
                eprintln!("error: {message}");
            }
            ExitCode::from(1)
        }
    }
}

fn build(args: &Args) -> Result<(), String> {
    if args.no_std && args.target != Target::Rust {
        return Err("--no-std applies to --target rust only".into());
    }
    let precision = match (args.target, args.precision) {
        (Target::Wgsl, Some(Precision::F64)) => {
            return Err(
                "--target wgsl generates f32 only (WGSL has no portable f64); \
                 drop --precision or pass --precision f32"
                    .into(),
            )
        }
        (Target::Wgsl, _) => Precision::F32,
        (_, p) => p.unwrap_or_default(),
    };
    if let Some(bad) = args.emit.iter().find(|e| e.as_str() != "ir") {
        return Err(format!("unknown --emit kind {bad:?} (available: ir)"));
    }
    let mut phases: Vec<(&str, Duration)> = Vec::new();
    let t = Instant::now();
    let render = RenderOptions {
        color: std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
        width: 100,
    };
    let loaded = model::load_with(&args.path, &args.load.options()).map_err(|d| {
        eprint!("{}", d.render(render));
        String::new()
    })?;
    if !loaded.warnings.items.is_empty() {
        eprint!("{}", loaded.warnings.render(render));
    }
    let robot = loaded.robot;
    phases.push(("load", t.elapsed()));

    let t = Instant::now();
    let functions = selection(&robot, &args.functions);
    let outputs = if floating::only_floating(&functions) && args.params == Parameters::Constant {
        RobotOutputs::floating_only(&robot).map_err(|e| e.to_string())?
    } else {
        derive(&robot, &functions, args)?
    };
    phases.push(("derive", t.elapsed()));

    let t = Instant::now();
    let kinds: Vec<Kind> = if functions.is_empty() {
        outputs.kinds()
    } else {
        outputs.select(&functions).map_err(|e| e.to_string())?
    };
    let pipeline = Pipeline {
        level: args.opt,
        verify_each: args.verify_each,
    };
    let (mut unit, mut reports) = outputs
        .compile(&kinds, &pipeline)
        .map_err(|e| e.to_string())?;
    if precision == Precision::F32 {
        let ranges = sum_order::Ranges::for_robot(&robot, &unit.joints);
        sum_order::apply(&mut unit, &mut reports, &ranges, &pipeline);
    }
    phases.push(("optimise", t.elapsed()));

    let t = Instant::now();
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
            c::write(&unit, &options).map_err(|e| e.to_string())?,
            c::writer::symbols(&unit, &options).prefix,
        ),
        Target::Rust => (
            rust::write(&unit, &rust_options).map_err(|e| e.to_string())?,
            rust::writer::symbols(&unit, &rust_options).name,
        ),
        Target::Wgsl => {
            let wgsl_options = wgsl::Options {
                workgroup_size: args.workgroup_size,
                name: args.name.clone(),
            };
            (
                wgsl::write(&unit, &wgsl_options).map_err(|e| e.to_string())?,
                wgsl::writer::file_stem(&unit, &wgsl_options),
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
    write_files(&args.out, &files).map_err(|e| e.to_string())?;
    phases.push(("write", t.elapsed()));

    if args.print_pass_stats {
        for r in &reports {
            println!("{r}");
        }
    }
    print!("{}", summary(&unit.robot, &reports, args.opt));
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

/// The functions to build: `--functions`, or, for a floating-base robot too large
/// for the Lagrange-Euler derivation, its floating functions (with a note).
fn selection(robot: &sdem_dynamics::Robot, functions: &[String]) -> Vec<String> {
    if !functions.is_empty() {
        return functions.to_vec();
    }
    match floating::default_selection(robot) {
        Some((names, note)) => {
            eprintln!("note: {note}");
            names
        }
        None => Vec::new(),
    }
}

/// The symbolic model of the selected functions, as outputs.
fn derive(
    robot: &sdem_dynamics::Robot,
    functions: &[String],
    args: &Args,
) -> Result<RobotOutputs, String> {
    let mut line = ProgressLine::on_terminal();
    let runtime = args.params != Parameters::Constant;
    // The base regressor needs the numeric base parameters: only when asked for.
    let base =
        args.params == Parameters::RuntimeBase || functions.iter().any(|f| f == "base_regressor");
    let mut options = derive_options_for(functions, args.method, robot);
    options.regressor |= runtime || base;
    let model = Model::derive_with_progress(robot, &options, &mut |p| {
        let detail = format!("{}/{}", p.done, p.total);
        line.show(
            &format!("deriving {:<16}", p.group.name()),
            p.done as f64,
            p.total as f64,
            &detail,
        )
    });
    line.finish();
    let model = model.map_err(|e| format!("deriving the model: {e}"))?;
    let mut outputs = RobotOutputs::from_model(&model)
        .map_err(|e| e.to_string())?
        .with_robot(robot)
        .with_friction(robot)
        .map_err(|e| e.to_string())?
        .with_method(args.method)
        .with_max_terms(args.max_terms);
    if base {
        let map = sdem_cli::base::base_map(robot).map_err(|e| format!("base parameters: {e}"))?;
        outputs = outputs
            .with_base_parameters(&map)
            .map_err(|e| e.to_string())?;
    }
    outputs = match args.params {
        Parameters::Constant => outputs,
        Parameters::Runtime => outputs
            .with_runtime_parameters()
            .map_err(|e| e.to_string())?,
        Parameters::RuntimeBase => outputs
            .with_runtime_base_parameters()
            .map_err(|e| e.to_string())?,
    };
    Ok(outputs)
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

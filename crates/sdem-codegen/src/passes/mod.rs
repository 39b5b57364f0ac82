//! The optimiser: passes and the [`Pipeline`] that runs them.
//!
//! Every pass preserves the value of every output (up to floating-point
//! rounding) and is tested for it alone, at random points, on random programs.
//! The first law: **a pass never makes code worse**. The pipeline measures the
//! cost ([`OpCounts::cost`]) before and after each rewriting pass and keeps the
//! old version if the new one costs more.
//!
//! Passes at the polynomial stage ([`SopFunction`]) are measured by lowering
//! literally; the `factor` pass is the lowering itself (literal vs Horner);
//! the rest work on the [`Program`].

pub mod cse;
pub mod dce;
pub mod fold;
pub mod info;
pub mod merge;
pub mod schedule;
pub mod structure;
pub mod sum_order;
pub mod trig;

use std::fmt;
use std::time::{Duration, Instant};

use crate::ir::{verify::verify, OpCounts, Program};
/// The `factor` pass is the Horner lowering, which lives with the lowerings.
pub use crate::lower::factor;
use crate::lower::{lower, Strategy};
use crate::sop::SopFunction;
use crate::Result;
pub use info::{OptLevel, PassInfo};

/// An optimised program and its report.
pub type Made = (Program, Report);

/// The cheapest (by [`crate::OpCounts::cost`]) of optimised programs for one
/// function: the first with its report, then each of `rest` compared in turn.
/// Each comparison is recorded in the kept report as a pass (the candidate's
/// table row, before and after, whether it was kept), every candidate's time is
/// added to it, and a kept candidate's route replaces the report's.
pub fn keep_cheapest(first: Made, rest: Vec<(Made, PassInfo, Option<Route>)>) -> Made {
    let (mut program, mut report) = first;
    for ((candidate, candidate_report), info, route) in rest {
        let kept = candidate_report.result.ops.cost() < report.result.ops.cost();
        report.passes.push(PassStat {
            info,
            before: report.result,
            after: if kept {
                candidate_report.result
            } else {
                report.result
            },
            time: candidate_report.time,
            kept,
        });
        report.time += candidate_report.time;
        if kept {
            report.result = candidate_report.result;
            if let Some(route) = route {
                report.route = route;
            }
            program = candidate;
        }
    }
    (program, report)
}

/// A snapshot of a program's size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Size {
    /// Operation counts of the live code.
    pub ops: OpCounts,
    /// Expressions in the arena, dead ones included.
    pub nodes: usize,
    /// The most temporaries live at once in arena order.
    pub max_live: usize,
}

impl Size {
    /// Measures `program`.
    pub fn of(program: &Program) -> Size {
        Size {
            ops: program.op_counts(),
            nodes: program.exprs.len(),
            max_live: schedule::max_live(program),
        }
    }
}

/// What one pass did.
#[derive(Clone, Debug, PartialEq)]
pub struct PassStat {
    /// The pass.
    pub info: PassInfo,
    /// Size before.
    pub before: Size,
    /// Size after (equal to `before` when the result was rejected).
    pub after: Size,
    /// Time the pass took.
    pub time: Duration,
    /// Whether the result was kept (false: it would have cost more).
    pub kept: bool,
}

/// Statistics of one pipeline run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// The function's name.
    pub function: String,
    /// One entry per pass that ran, in order.
    pub passes: Vec<PassStat>,
    /// Size of the final program.
    pub result: Size,
    /// Total time in the pipeline (lowering included).
    pub time: Duration,
    /// Which derivation the final program came from.
    pub route: Route,
}

/// Which derivation a function's program came from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Route {
    /// The deriver's Lagrange–Euler polynomials.
    #[default]
    LagrangeEuler,
    /// A recursion over the tree written into the IR (Newton–Euler for τ, c, g and
    /// the forward-dynamics bias; composite rigid body for the mass matrix).
    Recursive,
    /// Forward dynamics by the articulated-body algorithm ([`crate::aba`]).
    Articulated,
}

impl fmt::Display for Route {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Route::LagrangeEuler => "L-E",
            Route::Recursive => "recursive",
            Route::Articulated => "ABA",
        })
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}:", self.function)?;
        writeln!(
            f,
            "  {:<10} {:>7} {:>7} {:>5} {:>5} {:>5} {:>7} {:>6} {:>9}  note",
            "pass", "mul", "add", "div", "neg", "trig", "nodes", "live", "time"
        )?;
        for p in &self.passes {
            let a = p.after;
            writeln!(
                f,
                "  {:<10} {:>7} {:>7} {:>5} {:>5} {:>5} {:>7} {:>6} {:>7.2}ms  {}",
                p.info.name,
                a.ops.mul,
                a.ops.add,
                a.ops.div,
                a.ops.neg,
                a.ops.trig,
                a.nodes,
                a.max_live,
                p.time.as_secs_f64() * 1e3,
                if p.kept { "" } else { "rejected: costlier" }
            )?;
        }
        writeln!(f, "  result     {} ({})", self.result.ops, self.route)
    }
}

/// Runs the passes of an optimisation level, in order.
#[derive(Clone, Copy, Debug, Default)]
pub struct Pipeline {
    /// Which passes run.
    pub level: OptLevel,
    /// Run the verifier after every pass.
    pub verify_each: bool,
}

impl Pipeline {
    /// A pipeline for `level`.
    pub fn new(level: OptLevel) -> Self {
        Pipeline {
            level,
            verify_each: false,
        }
    }

    /// Optimises and lowers `function`.
    pub fn run(&self, function: &SopFunction) -> Result<(Program, Report)> {
        let start = Instant::now();
        let mut report = Report {
            function: function.name.clone(),
            ..Report::default()
        };
        let mut f = function.clone();
        self.sop_pass(&mut f, merge::INFO, merge::run, &mut report)?;
        self.sop_pass(&mut f, structure::INFO, structure::run, &mut report)?;
        self.sop_pass(&mut f, trig::INFO, trig::run, &mut report)?;
        let mut p = self.lowering(&f, &mut report)?;
        self.program_passes(&mut p, &mut report)?;
        report.result = Size::of(&p);
        report.time = start.elapsed();
        Ok((p, report))
    }

    /// Runs the program-level passes alone on a program built some other way.
    pub fn run_program(&self, program: Program) -> Result<(Program, Report)> {
        let start = Instant::now();
        verify(&program)?;
        let mut report = Report {
            function: program.name.clone(),
            ..Report::default()
        };
        let mut p = program;
        self.program_passes(&mut p, &mut report)?;
        report.result = Size::of(&p);
        report.time = start.elapsed();
        Ok((p, report))
    }

    fn program_passes(&self, p: &mut Program, report: &mut Report) -> Result<()> {
        self.pass(p, fold::INFO, fold::run, report)?;
        self.pass(p, cse::INFO, cse::run, report)?;
        self.pass(p, fold::INFO, fold::run, report)?;
        self.pass(p, dce::INFO, dce::run, report)?;
        self.pass(p, schedule::INFO, schedule::run, report)?;
        verify(p)?;
        Ok(())
    }

    fn enabled(&self, info: PassInfo) -> bool {
        self.level >= info.level
    }

    fn sop_pass(
        &self,
        f: &mut SopFunction,
        info: PassInfo,
        run: fn(&SopFunction) -> SopFunction,
        report: &mut Report,
    ) -> Result<()> {
        if !self.enabled(info) {
            return Ok(());
        }
        let before = Size::of(&lower(f, Strategy::Literal)?);
        let t = Instant::now();
        let g = run(f);
        let time = t.elapsed();
        let after = Size::of(&lower(&g, Strategy::Literal)?);
        let kept = after.ops.cost() <= before.ops.cost();
        if kept {
            *f = g;
        }
        report.passes.push(PassStat {
            info,
            before,
            after: if kept { after } else { before },
            time,
            kept,
        });
        Ok(())
    }

    fn lowering(&self, f: &SopFunction, report: &mut Report) -> Result<Program> {
        let literal = lower(f, Strategy::Literal)?;
        if !self.enabled(factor::INFO) {
            return Ok(literal);
        }
        let before = Size::of(&literal);
        let t = Instant::now();
        let mut horner = lower(f, Strategy::Horner)?;
        for order in &factor::ORDERS[1..] {
            let other = lower(f, Strategy::HornerOrdered(*order))?;
            if other.op_counts().cost() < horner.op_counts().cost() {
                horner = other;
            }
        }
        let time = t.elapsed();
        let after = Size::of(&horner);
        let kept = after.ops.cost() <= before.ops.cost();
        report.passes.push(PassStat {
            info: factor::INFO,
            before,
            after: if kept { after } else { before },
            time,
            kept,
        });
        Ok(if kept { horner } else { literal })
    }

    fn pass(
        &self,
        p: &mut Program,
        info: PassInfo,
        run: fn(&Program) -> Program,
        report: &mut Report,
    ) -> Result<()> {
        if !self.enabled(info) {
            return Ok(());
        }
        let before = Size::of(p);
        let t = Instant::now();
        let q = run(p);
        let time = t.elapsed();
        if self.verify_each {
            verify(&q)?;
        }
        let after = Size::of(&q);
        let kept = after.ops.cost() <= before.ops.cost();
        if kept {
            *p = q;
        }
        report.passes.push(PassStat {
            info,
            before,
            after: if kept { after } else { before },
            time,
            kept,
        });
        Ok(())
    }
}

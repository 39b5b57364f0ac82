//! The accuracy of generated `f32` code: programs evaluated in `f32` (as the
//! generated Rust, C and WGSL compute) against the same program in `f64`, at
//! random states with inputs rounded to `f32` first, so that only the
//! program's own arithmetic is measured.
//!
//! The `f64` program is the reference: it agrees with the numeric oracle to
//! about 1e-12 (tests/codegen_oracle.rs checks 1e-9), a million times below the
//! errors measured here.

use std::path::Path;

use sdem_codegen::backend::Unit;
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::passes::sum_order::{self, Ranges};
use sdem_codegen::passes::{Pipeline, Report};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_codegen::Program;
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_num::fixtures::SplitMix64;

/// The error of one program over many states.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Error32 {
    /// The largest `|y32 − y|∞ / |y|∞` over the states (`y`: the output arrays
    /// of one state, all together).
    pub normwise: f64,
    /// The median of `|y32 − y|∞ / |y|∞` over the states.
    pub median: f64,
    /// Its 99th percentile.
    pub p99: f64,
    /// The largest `|y32_i − y_i| / |y_i|` over states and the elements with
    /// `|y_i| ≥ 1e-3·|y|∞` (smaller ones are cancellations whose relative error
    /// says little about the code).
    pub elementwise: f64,
}

/// `count` random states of `program`'s inputs, drawn from `ranges` and rounded to `f32`.
pub fn states(program: &Program, ranges: &Ranges, count: usize, seed: u64) -> Vec<Vec<Vec<f64>>> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|_| {
            program
                .inputs
                .iter()
                .map(|a| {
                    (0..a.len)
                        .map(|i| {
                            let (lo, hi) = ranges.range(a, i);
                            rng.uniform(lo, hi) as f32 as f64
                        })
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// The `f32` error of `candidate` against `reference` evaluated in `f64` (the
/// two programs compute the same outputs).
pub fn measure(reference: &Program, candidate: &Program, states: &[Vec<Vec<f64>>]) -> Error32 {
    let mut exact = Evaluator::new(reference).expect("reference verifies");
    let mut single = Evaluator::new(candidate).expect("candidate verifies");
    let mut norms = Vec::with_capacity(states.len());
    let mut elementwise = 0.0f64;
    for st in states {
        let inputs: Vec<&[f64]> = st.iter().map(|a| a.as_slice()).collect();
        let want = exact.eval_to_vecs(&inputs).expect("inputs fit").concat();
        let st32: Vec<Vec<f32>> = st
            .iter()
            .map(|a| a.iter().map(|&x| x as f32).collect())
            .collect();
        let inputs32: Vec<&[f32]> = st32.iter().map(|a| a.as_slice()).collect();
        let mut got: Vec<Vec<f32>> = candidate
            .outputs
            .iter()
            .map(|o| vec![0.0; o.len()])
            .collect();
        {
            let mut refs: Vec<&mut [f32]> = got.iter_mut().map(|v| v.as_mut_slice()).collect();
            single.eval_f32(&inputs32, &mut refs).expect("inputs fit");
        }
        let got = got.concat();
        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if scale == 0.0 || !scale.is_finite() {
            continue;
        }
        let mut worst = 0.0f64;
        for (&g, &w) in got.iter().zip(&want) {
            let e = (g as f64 - w).abs();
            worst = worst.max(e);
            if w.abs() >= 1e-3 * scale {
                elementwise = elementwise.max(e / w.abs());
            }
        }
        norms.push(worst / scale);
    }
    norms.sort_by(f64::total_cmp);
    Error32 {
        normwise: norms.last().copied().unwrap_or(0.0),
        median: norms.get(norms.len() / 2).copied().unwrap_or(0.0),
        p99: norms.get(norms.len() * 99 / 100).copied().unwrap_or(0.0),
        elementwise,
    }
}

/// One row of the accuracy table: a function's error in the order of the
/// `f64` pipeline and after `sum-order`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The function's name.
    pub function: String,
    /// Its additions and subtractions before and after (never more after).
    pub adds: (usize, usize),
    /// The `f64` pipeline's order evaluated in `f32`.
    pub before: Error32,
    /// After `sum-order`, as the f32 targets generate it.
    pub after: Error32,
}

/// Whether `kind` is one of the dynamics functions the table covers.
pub fn is_dynamics(kind: &Kind) -> bool {
    matches!(
        kind,
        Kind::InverseDynamics
            | Kind::MassMatrix
            | Kind::Coriolis
            | Kind::Gravity
            | Kind::ForwardDynamics
            | Kind::Floating(_)
    )
}

/// The dynamics functions of a robot description, compiled at `-O2` for `f64`
/// and finished for `f32`: the two units and the f32 reports.
pub fn dynamics_units(path: &Path, method: Method) -> (Robot, Unit, Unit, Vec<Report>) {
    let robot = sdem_dynamics::model::load(path).expect("the robot loads");
    let outputs = match sdem_codegen::api::Budget::default().lagrange_euler_fits(&robot) {
        false => RobotOutputs::floating_only(&robot).expect("floating outputs"),
        true => {
            let options = DeriveOptions {
                loops: false,
                ..DeriveOptions::dynamics()
            };
            let model = Model::derive(&robot, &options).expect("derive");
            let mut o = RobotOutputs::from_model(&model)
                .expect("outputs")
                .with_robot(&robot);
            o.method = method;
            o
        }
    };
    let mut kinds: Vec<Kind> = outputs.kinds().into_iter().filter(is_dynamics).collect();
    if sdem_codegen::floating::applies(&robot) {
        for name in sdem_codegen::floating::FUNCTIONS {
            let k = Kind::Floating(name);
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
    }
    let pipeline = Pipeline::default();
    let (unit64, _) = outputs.compile(&kinds, &pipeline).expect("compile");
    let mut unit32 = unit64.clone();
    let mut reports = Vec::new();
    let (_, r) = outputs.compile(&kinds, &pipeline).expect("compile");
    reports.extend(r);
    let ranges = Ranges::for_robot(&robot, &unit32.joints);
    sum_order::apply(&mut unit32, &mut reports, &ranges, &pipeline);
    (robot, unit64, unit32, reports)
}

/// The accuracy table of one robot description: every dynamics function,
/// `count` states.
pub fn robot_rows(path: &Path, method: Method, count: usize, seed: u64) -> Vec<Row> {
    let (robot, unit64, unit32, _) = dynamics_units(path, method);
    let ranges = Ranges::for_robot(&robot, &unit64.joints);
    unit64
        .functions
        .iter()
        .zip(&unit32.functions)
        .map(|(f64_, f32_)| {
            let st = states(&f64_.program, &ranges, count, seed);
            let adds = (f64_.program.op_counts().add, f32_.program.op_counts().add);
            assert!(
                f32_.program.op_counts().cost() <= f64_.program.op_counts().cost(),
                "{}",
                f64_.program.name
            );
            Row {
                function: f64_.program.name.clone(),
                adds,
                before: measure(&f64_.program, &f64_.program, &st),
                after: measure(&f64_.program, &f32_.program, &st),
            }
        })
        .collect()
}

//! The one place where this crate turns a robot into optimised programs.
//!
//! **Seam for the one-driver issue.** [`generate`] writes out today's construction
//! chain (the one `sdem build` runs: derive only what the selection needs, then
//! `RobotOutputs::from_model → with_robot → with_friction → with_method →
//! with_max_terms → base map → parameters → compile`, and the f32 summation order).
//! When sdem-codegen's driver `generate(robot, &Options)` lands, this function's body
//! becomes one call to it and [`Options`] maps onto the driver's; nothing else in the
//! crate builds programs.

use sdem_codegen::backend::{Precision, Unit};
use sdem_codegen::builder::derive_options_for;
use sdem_codegen::floating;
use sdem_codegen::passes::{sum_order, OptLevel, Pipeline, Report};
use sdem_codegen::robot::{Kind, Method, Parameters, RobotOutputs};
use sdem_dynamics::{Model, Robot};

use crate::error::{Error, Result};

/// How to generate: one plain value, every field independent of the others.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The functions, by generated name (`inverse_dynamics`, `fk_tool`, `fk` for every
    /// frame, `jacobian_dot`, …); empty means the default set (`sdem build`'s).
    pub functions: Vec<String>,
    /// Optimisation level.
    pub level: OptLevel,
    /// Derivation route of the dynamics functions.
    pub method: Method,
    /// Where the inertial parameters live.
    pub parameters: Parameters,
    /// Floating-point precision the programs are arranged for.
    pub precision: Precision,
    /// The most polynomial terms a Lagrange–Euler form may have.
    pub max_terms: Option<usize>,
}

impl Default for Options {
    /// `sdem build`'s defaults.
    fn default() -> Self {
        Options {
            functions: Vec::new(),
            level: OptLevel::O2,
            method: Method::Auto,
            parameters: Parameters::Constant,
            precision: Precision::F64,
            max_terms: None,
        }
    }
}

/// The generated programs and what they were made from.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The symbolic outputs the programs were lowered from (the verifier reads them).
    pub outputs: RobotOutputs,
    /// The function kinds, in the order of `unit.functions`.
    pub kinds: Vec<Kind>,
    /// One optimised program per function.
    pub unit: Unit,
    /// The optimiser's report of each function.
    pub reports: Vec<Report>,
    /// Notes for the user (e.g. why a default selection was narrowed).
    pub notes: Vec<String>,
}

/// Generates the programs of `robot` as `options` say.
pub fn generate(robot: &Robot, options: &Options) -> Result<Generated> {
    let mut notes = Vec::new();
    let mut functions = options.functions.clone();
    if functions.is_empty() {
        if let Some((names, note)) = floating::default_selection(robot) {
            notes.push(note);
            functions = names;
        }
    }
    let outputs =
        if floating::only_floating(&functions) && options.parameters == Parameters::Constant {
            RobotOutputs::floating_only(robot)?
        } else {
            outputs(robot, &functions, options)?
        };
    let kinds = if functions.is_empty() {
        outputs.kinds()
    } else {
        outputs.select(&functions)?
    };
    let pipeline = Pipeline::new(options.level);
    let (mut unit, mut reports) = outputs.compile(&kinds, &pipeline)?;
    if options.precision == Precision::F32 {
        let ranges = sum_order::Ranges::for_robot(robot, &unit.joints);
        sum_order::apply(&mut unit, &mut reports, &ranges, &pipeline);
    }
    Ok(Generated {
        outputs,
        kinds,
        unit,
        reports,
        notes,
    })
}

/// The symbolic model of the selected functions, configured as `options` say.
fn outputs(robot: &Robot, functions: &[String], options: &Options) -> Result<RobotOutputs> {
    let runtime = options.parameters != Parameters::Constant;
    // The base regressor needs the numeric base parameters: only when asked for.
    let base = options.parameters == Parameters::RuntimeBase
        || functions.iter().any(|f| f == "base_regressor");
    let mut derive = derive_options_for(functions, options.method, robot);
    derive.regressor |= runtime || base;
    let model = Model::derive(robot, &derive)?;
    let mut outputs = RobotOutputs::from_model(&model)?
        .with_robot(robot)
        .with_friction(robot)?
        .with_method(options.method)
        .with_max_terms(options.max_terms);
    if base {
        let map = sdem_cli::base::base_map(robot)
            .map_err(|e| Error::Numeric(format!("base parameters: {e}")))?;
        outputs = outputs.with_base_parameters(&map)?;
    }
    Ok(match options.parameters {
        Parameters::Constant => outputs,
        Parameters::Runtime => outputs.with_runtime_parameters()?,
        Parameters::RuntimeBase => outputs.with_runtime_base_parameters()?,
    })
}

//! The one place where this crate turns a robot into optimised programs: one
//! call to sdem-codegen's driver ([`sdem_codegen::generate`]), the same that
//! `sdem build`, `verify` and `eval` make, so the package evaluates exactly the
//! programs `sdem build` writes.

use sdem_codegen::api::catalogue::normalise;
use sdem_codegen::backend::{Precision, Unit};
use sdem_codegen::passes::{OptLevel, Report};
use sdem_codegen::robot::{Kind, Method, Parameters};
use sdem_dynamics::Robot;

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
    /// The driver's account of the programs (the verifier reads it).
    pub driver: sdem_codegen::api::Generated,
    /// The function kinds, in the order of `unit.functions`.
    pub kinds: Vec<Kind>,
    /// One optimised program per function.
    pub unit: Unit,
    /// The optimiser's report of each function.
    pub reports: Vec<Report>,
    /// Notes for the user (e.g. why a default selection was narrowed).
    pub notes: Vec<String>,
}

/// Generates the programs of `robot` as `options` say. Friction enters the
/// dynamics wherever the robot still has it: [`crate::robot`] removes it at
/// load time unless the user asked for it.
pub fn generate(robot: &Robot, options: &Options) -> Result<Generated> {
    // The base regressor needs the numeric base parameters: only when asked for.
    let base = options.parameters == Parameters::RuntimeBase
        || options
            .functions
            .iter()
            .any(|f| normalise(f) == "base_regressor");
    let base = if base {
        Some(
            sdem::base::base_map(robot)
                .map_err(|e| Error::Numeric(format!("base parameters: {e}")))?,
        )
    } else {
        None
    };
    let driver_options = sdem_codegen::Options {
        functions: options.functions.clone(),
        level: options.level,
        method: options.method,
        friction: true,
        parameters: options.parameters,
        base,
        precision: options.precision,
        budget: sdem_codegen::api::options::Budget {
            max_terms: options.max_terms,
            ..Default::default()
        },
        ..Default::default()
    };
    let (unit, driver) = sdem_codegen::generate(robot, &driver_options)?;
    Ok(Generated {
        kinds: driver.kinds.clone(),
        reports: driver.functions.clone(),
        notes: driver.notes.clone(),
        unit,
        driver,
    })
}

//! `Robot.build`: the files `sdem build` writes, from Python keyword arguments.
//!
//! The keywords are `sdem build`'s flags with `_` for `-`: `functions`, `level`
//! (0, 1, 2), `method`, `params`, `precision`, `name`, `trig`, `no_std`,
//! `workgroup_size`, `emit_ir`.

use std::path::{Path, PathBuf};

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sdem_codegen::backend::namer::Namer;
use sdem_codegen::backend::{c, rust, wgsl, write_files, File, Precision, Target, Trig};
use sdem_codegen::ir::text;
use sdem_codegen::OptLevel;
use sdem_dynamics::Robot;

use crate::error::{Error, Result};
use crate::generate::{generate, Options};
use crate::robot::parse;

/// The optimisation level of `level` (0, 1 or 2).
pub fn level(level: u8) -> Result<OptLevel> {
    parse("level", &level.to_string())
}

/// What `Robot.build` was asked to write.
#[derive(Clone, Debug)]
pub struct BuildOptions {
    target: Target,
    generate: Options,
    name: Option<String>,
    trig: Trig,
    no_std: bool,
    workgroup_size: u32,
    emit_ir: bool,
}

impl BuildOptions {
    /// Reads the target and the keyword arguments; an unknown keyword is a `TypeError`.
    pub fn from_kwargs(target: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<BuildOptions> {
        let target: Target = parse("target", target)?;
        let mut o = BuildOptions {
            target,
            generate: Options::default(),
            name: None,
            trig: Trig::default(),
            no_std: false,
            workgroup_size: wgsl::DEFAULT_WORKGROUP_SIZE,
            emit_ir: false,
        };
        let mut precision: Option<Precision> = None;
        for (key, value) in kwargs.into_iter().flat_map(|d| d.iter()) {
            let key: String = key.extract()?;
            let text = |v: &Bound<'_, PyAny>| v.extract::<String>();
            match key.as_str() {
                "functions" => o.generate.functions = value.extract()?,
                "level" => o.generate.level = level(value.extract()?)?,
                "method" => o.generate.method = parse("method", &text(&value)?)?,
                "params" => o.generate.parameters = parse("params", &text(&value)?)?,
                "precision" => precision = Some(parse("precision", &text(&value)?)?),
                "max_terms" => o.generate.max_terms = value.extract()?,
                "name" => o.name = value.extract()?,
                "trig" => o.trig = parse("trig", &text(&value)?)?,
                "no_std" => o.no_std = value.extract()?,
                "workgroup_size" => o.workgroup_size = value.extract()?,
                "emit_ir" => o.emit_ir = value.extract()?,
                other => {
                    return Err(PyTypeError::new_err(format!(
                        "build() got an unexpected keyword argument '{other}' (functions, level, \
                         method, params, precision, max_terms, name, trig, no_std, \
                         workgroup_size, emit_ir)"
                    )))
                }
            }
        }
        o.generate.precision = match (target, precision) {
            (Target::Wgsl, Some(Precision::F64)) => {
                return Err(Error::Option {
                    name: "precision".into(),
                    message: "target \"wgsl\" generates f32 only (WGSL has no portable f64)".into(),
                }
                .into())
            }
            (Target::Wgsl, _) => Precision::F32,
            (_, p) => p.unwrap_or_default(),
        };
        if o.no_std && target != Target::Rust {
            return Err(Error::Option {
                name: "no_std".into(),
                message: "applies to target \"rust\" only".into(),
            }
            .into());
        }
        Ok(o)
    }
}

/// Generates and writes the files into `out`; the paths written.
pub fn build(robot: &Robot, out: &Path, options: &BuildOptions) -> Result<Vec<PathBuf>> {
    let generated = generate(robot, &options.generate)?;
    let unit = &generated.unit;
    let precision = options.generate.precision;
    let (mut files, prefix) = match options.target {
        Target::C => {
            let c_options = c::Options {
                precision,
                prefix: options.name.clone(),
                trig: options.trig,
            };
            (
                c::write(unit, &c_options)?,
                c::writer::symbols(unit, &c_options).prefix,
            )
        }
        Target::Rust => {
            let rust_options = rust::Options {
                precision,
                name: options.name.clone(),
                no_std: options.no_std,
                trig: options.trig,
                ..rust::Options::default()
            };
            (
                rust::write(unit, &rust_options)?,
                rust::writer::symbols(unit, &rust_options).name,
            )
        }
        Target::Wgsl => {
            let wgsl_options = wgsl::Options {
                workgroup_size: options.workgroup_size,
                name: options.name.clone(),
            };
            (
                wgsl::write(unit, &wgsl_options)?,
                wgsl::writer::file_stem(unit, &wgsl_options),
            )
        }
    };
    if options.emit_ir {
        for f in &unit.functions {
            files.push(File {
                name: format!("{prefix}.{}.ir", Namer::mangle(&f.program.name)),
                content: text::print(&f.program),
            });
        }
    }
    write_files(out, &files)?;
    Ok(files.iter().map(|f| out.join(&f.name)).collect())
}

//! Shared by the runner's tests: the adapter policy and generating a robot's WGSL.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use sdem_codegen::backend::wgsl::{self, EntryPoint, Options};
use sdem_codegen::backend::Unit;
use sdem_codegen::passes::sum_order::{self, Ranges};
use sdem_codegen::passes::Pipeline;
use sdem_codegen::robot::{Kind, RobotOutputs};
use sdem_dynamics::{DeriveOptions, Model, Robot};
use sdem_gpu_runner::{Gpu, KernelSpec};

/// The device, or `None` with a printed reason; under `CI=true` a missing adapter
/// is a failure (CI installs lavapipe), never a silent skip.
pub fn gpu_or_skip(test: &str) -> Option<Gpu> {
    match Gpu::new() {
        Ok(gpu) => {
            eprintln!("{test}: adapter {:?}", gpu.adapter_name());
            Some(gpu)
        }
        Err(e) if std::env::var("CI").is_ok_and(|v| v == "true") => panic!(
            "{test}: CI=true but no GPU adapter ({e}); install mesa-vulkan-drivers and \
             libvulkan1 for the software adapter"
        ),
        Err(e) => {
            eprintln!("{test}: SKIPPED, no GPU adapter ({e})");
            None
        }
    }
}

/// `examples/NAME` at the workspace root.
pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(name)
}

/// A robot's derived outputs (every function; loops are not part of the API).
pub fn outputs(robot: &Robot) -> RobotOutputs {
    let options = DeriveOptions {
        loops: false,
        ..DeriveOptions::default()
    };
    let model = Model::derive(robot, &options).expect("derive");
    RobotOutputs::from_model(&model)
        .expect("outputs")
        .with_robot(robot)
}

/// The unit for `kinds` at -O2 finished for f32 (`sum-order`, as `sdem build
/// --target wgsl` does), its WGSL and its entry points.
pub fn generate(
    outputs: &RobotOutputs,
    kinds: &[Kind],
    options: &Options,
) -> (Unit, String, Vec<EntryPoint>) {
    let pipeline = Pipeline::default();
    let (mut unit, mut reports) = outputs.compile(kinds, &pipeline).expect("compile");
    let ranges = match &outputs.tree {
        Some(robot) => Ranges::for_robot(robot, &unit.joints),
        None => Ranges::new(&unit.joints, &[]),
    };
    sum_order::apply(&mut unit, &mut reports, &ranges, &pipeline);
    let files = wgsl::write(&unit, options).expect("write");
    let points = wgsl::entry_points(&unit, options);
    (unit, files[0].content.clone(), points)
}

/// The runner's description of an entry point.
pub fn spec(p: &EntryPoint) -> KernelSpec {
    KernelSpec {
        entry_point: p.name.clone(),
        input_stride: p.input_stride,
        output_stride: p.output_stride,
        workgroup_size: p.workgroup_size,
    }
}

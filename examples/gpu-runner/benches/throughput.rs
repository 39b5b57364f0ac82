//! WGSL throughput: states per second for inverse dynamics (τ), the mass matrix
//! (D) and forward dynamics (q̈) of one robot, at batch sizes 4,096, 65,536 and
//! 1,048,576, on the default adapter (lavapipe where there is no GPU; a real
//! GPU is where it counts).
//!
//! ```text
//! cargo bench -p sdem-gpu-runner                         # the PUMA 560
//! cargo bench -p sdem-gpu-runner -- examples/arm7.urdf   # another robot
//! ```
//!
//! For each function and batch size: `dispatch` is the median of several
//! dispatch-and-wait rounds on inputs already on the device (the kernel's own
//! rate); `round trip` adds the upload of the inputs and the readback of the
//! outputs (one call of `Kernel::run`). A batch larger than one storage binding
//! holds runs in chunks ([`sdem_gpu_runner::Kernel::max_states`]); its dispatch
//! figure is then one full chunk's.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use sdem_codegen::backend::wgsl::{self, Options};
use sdem_codegen::passes::Pipeline;
use sdem_codegen::robot::{Kind, RobotOutputs};
use sdem_dynamics::{DeriveOptions, FrameSelection, Model};
use sdem_gpu_runner::{Gpu, KernelSpec};

const BATCHES: [usize; 3] = [4_096, 65_536, 1 << 20];

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let path = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../puma560.toml"));
    let gpu = match Gpu::new() {
        Ok(gpu) => gpu,
        Err(e) => {
            eprintln!("throughput: no GPU adapter ({e}); nothing measured");
            return;
        }
    };
    let info = gpu.adapter_info();
    println!(
        "adapter: {} ({:?}, {:?})",
        info.name, info.device_type, info.backend
    );
    let robot = sdem_dynamics::model::load(&path).unwrap_or_else(|d| panic!("{d}"));
    let options = DeriveOptions {
        frames: FrameSelection::Named(Vec::new()),
        loops: false,
        ..DeriveOptions::dynamics()
    };
    let model = Model::derive(&robot, &options).expect("derive");
    let outputs = RobotOutputs::from_model(&model)
        .expect("outputs")
        .with_robot(&robot);
    let kinds = [
        Kind::InverseDynamics,
        Kind::MassMatrix,
        Kind::ForwardDynamics,
    ];
    let (unit, _) = outputs
        .compile(&kinds, &Pipeline::default())
        .expect("compile");
    let wgsl_options = Options::default();
    let source = wgsl::write(&unit, &wgsl_options).expect("write")[0]
        .content
        .clone();
    let module = gpu.compile(&source).expect("module");
    println!(
        "robot: {} ({} DOF), workgroup size {}",
        unit.robot,
        unit.joints.len(),
        wgsl_options.workgroup_size
    );
    println!(
        "{:<18} {:>9} {:>14} {:>12} {:>16} {:>12}",
        "function", "states", "dispatch/s", "dispatch", "round trip/s", "round trip"
    );
    for (p, f) in wgsl::entry_points(&unit, &wgsl_options)
        .iter()
        .zip(&unit.functions)
    {
        let kernel = module
            .kernel(&KernelSpec {
                entry_point: p.name.clone(),
                input_stride: p.input_stride,
                output_stride: p.output_stride,
                workgroup_size: p.workgroup_size,
            })
            .expect("pipeline");
        for states in BATCHES {
            let inputs: Vec<f32> = (0..states * p.input_stride)
                .map(|i| ((i * 7919) % 6283) as f32 * 1e-3 - 3.1)
                .collect();
            // A batch past the device's largest binding runs in chunks: its dispatch
            // figure is that of one full chunk, its round trip all of them.
            let chunk = states.min(kernel.max_states());
            let batch = kernel
                .upload(&inputs[..chunk * p.input_stride])
                .expect("upload");
            batch.dispatch().expect("warm-up");
            let rounds = if states >= 1 << 20 { 5 } else { 11 };
            let times: Vec<Duration> = (0..rounds)
                .map(|_| {
                    let t = Instant::now();
                    batch.dispatch().expect("dispatch");
                    t.elapsed()
                })
                .collect();
            let dispatch = median(times);
            drop(batch);
            let t = Instant::now();
            let out = kernel.run(&inputs).expect("run");
            let round_trip = t.elapsed();
            assert_eq!(out.len(), states * p.output_stride);
            let rate = |d: Duration| states as f64 / d.as_secs_f64();
            let note = if chunk < states {
                format!(" (chunks of {chunk})")
            } else {
                String::new()
            };
            println!(
                "{:<18} {:>9} {:>14.3e} {:>9.2} ms {:>16.3e} {:>9.2} ms{note}",
                f.program.name,
                states,
                chunk as f64 / dispatch.as_secs_f64(),
                dispatch.as_secs_f64() * 1e3,
                rate(round_trip),
                round_trip.as_secs_f64() * 1e3
            );
        }
    }
}
